//! Contract: SIGINT and SIGTERM to a real `flipflow run`, `flipflow lumped` (a long
//! run) and `flipflow identify` finish every open output (the MCAP reads back whole
//! with the independent Python reader, CRCs validated; the CSVs are whole), mark it
//! incomplete (the recording's run-end record and the JSON summary), leave no
//! temporary file and exit with 130 / 143.
//!
//! Each test waits for the command's first progress line (progress every 0.2 s: the
//! run is under way and its outputs are open), signals it, and gives it 60 s to end:
//! nothing here depends on how fast the machine is.

use std::time::Duration;

use crate::cli_support::{check_csv, check_mcap, scratch, start, temp_files_under, world};

const START: Duration = Duration::from_secs(60);
const END: Duration = Duration::from_secs(60);

fn code(signal: &str) -> i32 {
    match signal {
        "INT" => 130,
        "TERM" => 143,
        _ => unreachable!(),
    }
}

fn name(signal: &str) -> &'static str {
    match signal {
        "INT" => "SIGINT",
        _ => "SIGTERM",
    }
}

/// The JSON summary printed on stdout.
fn summary(stdout: &str) -> serde_json::Value {
    serde_json::from_str(stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"))
}

/// The last stderr line says which signal stopped the run and that the outputs are
/// marked incomplete.
fn assert_stopped_line(stderr: &[String], signal: &str) {
    let last = stderr.last().expect("a line on stderr");
    assert!(
        last.contains(&format!("stopped by {}", name(signal))) && last.contains("incomplete"),
        "{stderr:?}"
    );
}

/// Start `flipflow ARGS` in `dir`, wait for the stderr line holding `started`, send
/// `signal`, and check the common contract: the exit status, the last stderr line, no
/// temporary file left under `dir`. Gives the stdout.
fn stop_with(dir: &std::path::Path, args: &[&str], started: &str, signal: &str) -> String {
    let mut p = start(dir, args);
    p.wait_for_line(started, START);
    p.signal(signal);
    let (status, stdout, stderr) = p.finish(END);
    assert_eq!(status.code(), Some(code(signal)), "{stderr:?}");
    assert_stopped_line(&stderr, signal);
    assert!(temp_files_under(dir).is_empty());
    stdout
}

fn run_is_stopped_by(signal: &str) {
    let dir = scratch(&format!("sig-run-{signal}"));
    let out = dir.join("frames.mcap");
    let stdout = stop_with(
        &dir,
        &[
            "run",
            &world("frames.ron"),
            "--duration",
            "600",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ],
        "flipflow run: t = ",
        signal,
    );
    let end = check_mcap(&out);
    assert_eq!(end["complete"], "false", "{end}");
    assert_eq!(end["end"], "interrupted");
    assert_eq!(end["reason"], name(signal));
    let s = summary(&stdout);
    assert_eq!(s["completed"], false);
    assert_eq!(s["end"], "interrupted");
    // The recording holds every step up to the last one.
    let steps = s["steps"].as_u64().unwrap();
    assert!(steps > 0);
    assert_eq!(end["steps"], steps.to_string());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigterm_finishes_a_run_recording() {
    run_is_stopped_by("TERM");
}

#[test]
fn sigint_finishes_a_run_recording() {
    run_is_stopped_by("INT");
}

fn lumped_is_stopped_by(signal: &str) {
    let dir = scratch(&format!("sig-lumped-{signal}"));
    let out = dir.join("out");
    // A long run with a small trace: the full Grünwald–Letnikov memory costs O(N) per
    // step (about 30 s for these 285 000 steps).
    let stdout = stop_with(
        &dir,
        &[
            "lumped",
            &world("baseline.ron"),
            "--set",
            "machine.shear_springs.viscous.method=GrunwaldLetnikov",
            "--set",
            "solver.duration_s=200",
            "--set",
            "solver.steps_per_period=128",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ],
        "flipflow lumped: t = ",
        signal,
    );
    let s = summary(&stdout);
    assert_eq!(s["complete"], false);
    assert_eq!(s["end"], "interrupted");
    let simulated = s["simulated_s"].as_f64().unwrap();
    assert!(simulated > 0.0 && simulated < 200.0, "{simulated}");
    // The CSV and the MCAP hold the same steps, up to the last one.
    let rows = check_csv(&out.join("lumped.csv"), true);
    let end = check_mcap(&out.join("lumped.mcap"));
    assert_eq!(end["complete"], "false", "{end}");
    assert_eq!(end["reason"], name(signal));
    // The files hold every `file_every_steps`-th step of those that ran, and the last.
    let steps: usize = end["steps"].as_str().unwrap().parse().unwrap();
    let every = s["file_every_steps"].as_u64().unwrap() as usize;
    assert_eq!(
        rows,
        flipflow::trace::Trace::decimated_len(steps + 1, every)
    );
    assert_eq!(rows as u64, s["file_samples"].as_u64().unwrap());
    let trace = flipflow::record::read_trace_mcap(&out.join("lumped.mcap")).unwrap();
    assert_eq!(trace.len(), rows);
    // (MCAP log times are whole nanoseconds.)
    assert!((trace.time_s.last().unwrap() - simulated).abs() < 1e-9);
    for png in ["time_response.png", "phase_x2.png"] {
        assert!(out.join(png).exists(), "{png}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigterm_finishes_a_long_lumped_run() {
    lumped_is_stopped_by("TERM");
}

#[test]
fn sigint_finishes_a_long_lumped_run() {
    lumped_is_stopped_by("INT");
}

fn identify_is_stopped_by(signal: &str) {
    let dir = scratch(&format!("sig-identify-{signal}"));
    let out = dir.join("out");
    // Two rig runs of 400 drive cycles each (36 s simulated): far from done when the
    // signal comes.
    let stdout = stop_with(
        &dir,
        &[
            "identify",
            &world("panel_identify.ron"),
            "--particles",
            "0,10",
            "--replicates",
            "1",
            "--set",
            "identify.settle_s=0.02",
            "--set",
            "identify.drive_cycles=400",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ],
        " rig steps (",
        signal,
    );
    let s = summary(&stdout);
    assert_eq!(s["complete"], false);
    assert_eq!(s["end"], "interrupted");
    assert_eq!(s["reason"], name(signal));
    // No count completed: the table is its header; the trace of each run that started
    // (both, with two threads) is whole up to its last step.
    assert_eq!(check_csv(&out.join("identify.csv"), false), 0);
    let traces: Vec<_> = [0, 10]
        .iter()
        .map(|n| out.join(format!("identify_trace_{n}.csv")))
        .filter(|p| p.exists())
        .collect();
    assert!(!traces.is_empty(), "no trace written");
    for t in &traces {
        check_csv(t, true);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigterm_finishes_an_identification() {
    identify_is_stopped_by("TERM");
}

#[test]
fn sigint_finishes_an_identification() {
    identify_is_stopped_by("INT");
}

#[test]
fn sigterm_keeps_the_points_a_sweep_finished() {
    let dir = scratch("sig-sweep");
    let out = dir.join("out");
    let stdout = stop_with(
        &dir,
        &[
            "sweep",
            &world("baseline.ron"),
            "--omega",
            "40:130:3000",
            "--out",
            out.to_str().unwrap(),
        ],
        " points (",
        "TERM",
    );
    assert!(stdout.contains("incomplete: "), "{stdout}");
    let rows = check_csv(&out.join("sweep.csv"), false);
    assert!(rows > 0 && rows < 3000, "{rows} points");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigterm_finishes_a_screen_run() {
    // The scheduler's time limit on a screening run: every output written for the part
    // that ran, marked incomplete.
    let dir = scratch("sig-screen");
    let out = dir.join("out");
    let stdout = stop_with(
        &dir,
        &[
            "screen",
            &world("screen_deck.ron"),
            "--duration",
            "60",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ],
        "flipflow screen: t = ",
        "TERM",
    );
    let s = summary(&stdout);
    assert_eq!(s["completed"], false);
    assert_eq!(s["end"], "interrupted");
    assert_eq!(s["reason"], "SIGTERM");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("screen.json")).unwrap()).unwrap();
    assert_eq!(json["steps"], s["steps"]);
    let end = check_mcap(&out.join("screen_deck.mcap"));
    assert_eq!(end["complete"], "false", "{end}");
    assert_eq!(end["end"], "interrupted");
    for f in ["partition.csv", "passing_along_deck.csv", "screen_bins.csv"] {
        check_csv(&out.join(f), false);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
