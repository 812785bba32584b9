//! Contract of the 3D machine on the command line (`worlds/machine_3d.ron`):
//! `flipflow modes --json` lists twelve modes, lowest first, with the excitation
//! frequency and a warning for exactly the modes within ±15 % of it, and writes the
//! mode-shape PNG; `flipflow run --json` reports each traced point's amplitude and phase
//! in three directions and records the `/frames_3d` topic beside `/trace`, `/tf` and
//! `/scene`; the loaded machine on the 3D frames (`worlds/machine_3d_loaded.ron`) runs,
//! reports its points and records the deck's topics beside them; a bad
//! `testbed.frames_3d` value, or a deck of panels inclined otherwise than the 3D
//! machine, is refused with one line naming the file and the field, and nothing is
//! written; the deck of panels runs on the 3D frames (`flipflow screen`).

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn world() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/machine_3d.ron")
}

fn flipflow(args: &[&str], extra: &[&Path]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .args(args)
        .args(extra)
        .output()
        .unwrap()
}

/// The topics of a recording's messages, each once, in order of first appearance.
fn mcap_topics(path: &Path) -> Vec<String> {
    let bytes = std::fs::read(path).unwrap();
    let mut out: Vec<String> = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let t = m.unwrap().channel.topic.clone();
        if !out.contains(&t) {
            out.push(t);
        }
    }
    out
}

#[test]
fn modes_lists_twelve_modes_warns_near_the_excitation_and_draws_them() {
    let dir = common::scratch("machine3d", "modes");
    let png = dir.join("modes.png");
    let w = world();
    let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .arg("modes")
        .arg(&w)
        .arg("--json")
        .arg("--out")
        .arg(&png)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 12);
    let f: Vec<f64> = modes
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .collect();
    assert!(f.windows(2).all(|w| w[0] <= w[1]) && f[0] > 0.0, "{f:?}");
    let fe = v["excitation_hz"].as_f64().unwrap();
    assert!((fe - 70.0 / std::f64::consts::TAU).abs() < 1e-9);
    let near = f.iter().filter(|x| (**x - fe).abs() <= 0.15 * fe).count();
    assert_eq!(v["warnings"].as_array().unwrap().len(), near);
    assert!(
        near > 0,
        "the world's floating x mode lies near 70 rad/s: {f:?}"
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
}

#[test]
fn run_reports_points_in_three_directions_and_records_the_3d_topic() {
    let dir = common::scratch("machine3d", "run");
    let out = dir.join("m3.mcap");
    let w = world();
    let o = flipflow(
        &["run", "--duration", "1.5", "--json", "--out"],
        &[&out, &w],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 9, "three points × three directions");
    for name in ["feed_end", "discharge_end", "exciter"] {
        for dir in ["x", "y", "z"] {
            let p = pts
                .iter()
                .find(|p| p["point"] == name && p["direction"] == dir)
                .unwrap_or_else(|| panic!("{name} {dir} missing"));
            let a = p["amplitude_m"].as_f64().unwrap();
            assert!(a.is_finite() && a >= 0.0);
        }
    }
    // The exciter's line misses the centre of mass and the frames pitch: the two ends
    // move differently normal to the deck.
    let y = |n: &str| {
        pts.iter()
            .find(|p| p["point"] == n && p["direction"] == "y")
            .unwrap()["amplitude_m"]
            .as_f64()
            .unwrap()
    };
    let (feed, discharge) = (y("feed_end"), y("discharge_end"));
    assert!(
        (feed - discharge).abs() > 0.05 * feed,
        "{feed} vs {discharge}"
    );
    let topics = mcap_topics(&out);
    for t in ["/trace", "/plot", "/scene", "/tf", "/frames_3d", "/plot_3d"] {
        assert!(topics.iter().any(|x| x == t), "{t} missing from {topics:?}");
    }
}

#[test]
fn bad_3d_input_is_refused_naming_the_field() {
    let dir = common::scratch("machine3d", "bad");
    let out = dir.join("never.mcap");
    let w = world();
    for (set, field) in [
        (
            "testbed.frames_3d.deck_inclination_deg=60",
            "testbed.frames_3d.deck_inclination_deg",
        ),
        (
            "machine.shear_springs.count=20",
            "testbed.frames_3d.shear_rows",
        ),
    ] {
        let o = flipflow(&["run", "--set", set, "--out"], &[&out, &w]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{set} was accepted");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(
            err.contains("machine_3d.ron") && err.contains(field),
            "{set}: {err}"
        );
        assert!(!out.exists());
    }
    // A deck of panels on the 3D frames is inclined by the machine's inclination: a
    // different screen.inclination_deg is refused.
    let screen = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/screen_deck.ron");
    let dir_out = dir.join("never_dir");
    let o = flipflow(
        &["screen", "--set", "testbed.x_only=false", "--out"],
        &[&dir_out, &screen],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("screen.inclination_deg"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!dir_out.exists());
}

#[test]
fn the_screen_deck_runs_on_the_3d_frames() {
    let dir = common::scratch("machine3d", "screen");
    let out = dir.join("screen3d");
    let screen = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/screen_deck.ron");
    let o = flipflow(
        &[
            "screen",
            "--duration",
            "0.3",
            "--json",
            "--set",
            "testbed.x_only=false",
            "--set",
            "testbed.frames_3d.deck_inclination_deg=8",
            "--out",
        ],
        &[&out, &screen],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("screen.json").exists() && out.join("screen_deck.mcap").exists());
    let topics = mcap_topics(&out.join("screen_deck.mcap"));
    assert!(topics.iter().any(|t| t == "/frames_3d"), "{topics:?}");
}

#[test]
fn the_loaded_3d_machine_runs_reports_points_and_records_the_deck() {
    let dir = common::scratch("machine3d", "loaded");
    let out = dir.join("loaded3d.mcap");
    let w = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/machine_3d_loaded.ron");
    let o = flipflow(
        &["run", "--duration", "0.4", "--json", "--out"],
        &[&out, &w],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["completed"], true);
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 9, "three points × three directions");
    let amp = |n: &str, d: &str| {
        pts.iter()
            .find(|p| p["point"] == n && p["direction"] == d)
            .unwrap_or_else(|| panic!("{n} {d} missing"))["amplitude_m"]
            .as_f64()
            .unwrap()
    };
    for name in ["feed_end", "discharge_end", "exciter"] {
        // The 45° exciter moves every point along and normal to the deck by a
        // fraction of a millimetre or more.
        for dir in ["x", "y"] {
            let a = amp(name, dir);
            assert!(a.is_finite() && a > 1e-4, "{name} {dir}: {a}");
        }
    }
    assert_eq!(v["particles_lost"], 0);
    assert_eq!(v["particles_on_deck"], 200);
    let topics = mcap_topics(&out);
    for t in [
        "/trace",
        "/frames_3d",
        "/deck",
        "/screening",
        "/deck_scene",
        "/tf",
    ] {
        assert!(topics.iter().any(|x| x == t), "{t} missing from {topics:?}");
    }
}
