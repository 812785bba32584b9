//! Contracts of `flipflow run` and `flipflow compare` as a user runs them: a short
//! run writes a finished recording and a JSON summary; bad input gets a one-line
//! error naming the file and field, a non-zero exit and no output file; `compare`
//! exits non-zero beyond its tolerance.

use crate::common;

use std::path::Path;
use std::process::{Command, Output};

const FRAMES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/frames.ron");

fn flipflow(args: &[&str], extra: &[&Path]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .args(args)
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn short_run_writes_a_recording_and_a_json_summary() {
    let dir = common::scratch("runcli", "ok");
    let out = dir.join("frames.mcap");
    let o = flipflow(
        &["run", FRAMES, "--duration", "0.3", "--json", "--out"],
        &[&out],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_slice(&o.stdout).expect("one JSON document on stdout");
    let dt = j["dt_s"].as_f64().unwrap();
    // dt = 2π/(ω·steps_per_period) from worlds/frames.ron (70 rad/s, 2048).
    assert!((dt - std::f64::consts::TAU / (70.0 * 2048.0)).abs() < 1e-18);
    assert_eq!(j["steps"].as_u64().unwrap(), (0.3 / dt).round() as u64);
    assert_eq!(j["completed"], true);
    assert!(out.exists() && flipflow::output::temp_files_in(&dir).is_empty());
    let bytes = std::fs::read(&out).unwrap();
    let s = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(
        s.stats.unwrap().message_count,
        j["recorded_messages"].as_u64().unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `flipflow run FILE --out DIR/x.mcap ARGS…` fails with one stderr line holding
/// every `expect` fragment, and writes nothing.
fn run_fails(name: &str, ron: Option<&str>, args: &[&str], expect: &[&str]) {
    let dir = common::scratch("runcli", name);
    let file = crate::cli_support::case_file(&dir, name, ron, Path::new(FRAMES));
    let out = dir.join("x.mcap");
    let mut all = vec![
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    all.extend_from_slice(args);
    let o = flipflow(&all, &[]);
    crate::cli_support::one_line_failure(name, &o, expect);
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| !n.to_string_lossy().ends_with(".ron"))
        .collect();
    assert!(left.is_empty(), "{name}: output written: {left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_fails_with_a_clear_error_and_no_file() {
    run_fails(
        "negative_dt",
        None,
        &["--set", "testbed.dt_s=-1e-4"],
        &["frames.ron", "testbed.dt_s", "-0.0001"],
    );
    run_fails(
        "x_only_off_steep_deck",
        None,
        &[
            "--set",
            "testbed.x_only=false",
            "--set",
            "testbed.frames_3d.deck_inclination_deg=60",
        ],
        &["testbed.frames_3d.deck_inclination_deg", "60", "(-45, 45)"],
    );
    run_fails(
        "duration",
        None,
        &["--duration=-2"],
        &["--duration", "positive"],
    );
    run_fails(
        "unknown_field",
        Some("(\n  testbed: (\n    x_onlyy: true,\n  ),\n)\n"),
        &[],
        &["unknown_field.ron", "3:", "x_onlyy"],
    );
    run_fails(
        "substeps",
        None,
        &["--set", "testbed.solver_iterations=4"],
        &[
            "frames.ron",
            "testbed.solver_iterations",
            "= 4",
            "set testbed.solver_iterations=1",
        ],
    );
    run_fails(
        "zero_rate",
        None,
        &["--set", "testbed.display_rate_hz=0"],
        &["testbed.display_rate_hz"],
    );
}

#[test]
fn compare_exits_non_zero_beyond_tolerance() {
    // A short (2 s) run: the engines' amplitudes differ by far more than 1e-6 %.
    let o = flipflow(
        &[
            "compare",
            FRAMES,
            "--set",
            "solver.duration_s=2",
            "--tolerance-pct",
            "1e-6",
        ],
        &[],
    );
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("beyond --tolerance-pct"), "{err}");
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("x1") && table.contains("x2"), "{table}");
}
