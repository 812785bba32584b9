//! Contract of `flipflow run` / `flipflow compare` on a loaded world: the run summary
//! reports screening per class and the recording holds the deck's topics; a time step
//! beyond the validated one, or a deck substep too long for the contacts, is refused
//! with one line naming the file, the field and the fix, and no recording is left
//! behind.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn world(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("worlds")
        .join(name)
}

#[test]
fn run_reports_screening_and_records_the_deck() {
    let dir = common::scratch("machine", "run");
    let out = dir.join("loaded.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .args(["run"])
        .arg(world("loaded_screening.ron"))
        .args([
            "--duration",
            "0.05",
            "--set",
            "particles.count=40",
            "--json",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let sc = &v["screening"];
    let classes = sc["classes"].as_array().unwrap();
    assert_eq!(classes.len(), 4, "the world's four size classes");
    let total: u64 = classes.iter().map(|c| c["total"].as_u64().unwrap()).sum();
    assert_eq!(total, 40);
    assert!(
        classes[0]["undersize"].as_bool().unwrap(),
        "6 mm < 8 mm cut"
    );
    assert!(
        !classes[1]["undersize"].as_bool().unwrap(),
        "9 mm > 8 mm cut"
    );
    assert_eq!(
        v["particles_on_deck"].as_u64().unwrap() + sc["passed_total"].as_u64().unwrap(),
        40
    );
    let bytes = std::fs::read(&out).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let topics: Vec<&str> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    for t in ["/trace", "/scene", "/tf", "/deck", "/screening"] {
        assert!(topics.contains(&t), "{t} missing from {topics:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `flipflow run worlds/loaded_800.ron --set SETTING` fails with one line holding every
/// string of `expected`, and writes no recording.
fn assert_refused(case: &str, setting: &str, expected: &[&str]) {
    let dir = common::scratch("machine", case);
    let out = dir.join("loaded.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .args(["run"])
        .arg(world("loaded_800.ron"))
        .args(["--set", setting, "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    for e in expected {
        assert!(err.contains(e), "`{e}` missing from: {err}");
    }
    assert!(!out.exists(), "no recording written");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_time_step_the_panel_cannot_take_is_refused() {
    assert_refused(
        "dt",
        "testbed.dt_s=6e-4",
        &["loaded_800.ron", "testbed.dt_s", "4e-4"],
    );
}

#[test]
fn a_deck_substep_too_long_for_the_contacts_is_refused() {
    // dt 4e-4 s in 2 substeps is a 200 µs substep, 0.69 of the 4.5 mm spheres' contact
    // period; the deck allows half a period, which takes 3.
    assert_refused(
        "substeps",
        "testbed.deck_solver_substeps=2",
        &[
            "loaded_800.ron",
            "testbed.deck_solver_substeps",
            "deck_solver_substeps=3",
        ],
    );
}
