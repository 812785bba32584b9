//! Contract: the lumped commands write what they promise, `show` round-trips, and
//! `--set`/`--vary` reach the scenario.

use crate::common;

use std::process::Command;

fn flipflow(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// `flipflow ARGS` succeeded and printed one JSON document (ARGS hold `--json`).
fn flipflow_json(args: &[&str]) -> serde_json::Value {
    let (ok, out, err) = flipflow(args);
    assert!(ok, "{err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"))
}

#[test]
fn show_round_trips_with_overrides() {
    let (ok, out, err) = flipflow(&[
        "show",
        "worlds/baseline.ron",
        "--set",
        "machine.floating_frame.mass_kg=1505.35",
    ]);
    assert!(ok, "{err}");
    let s = flipflow::scenario::Scenario::from_ron_str(&out, "show output").unwrap();
    assert_eq!(s.machine.floating_frame.mass_kg, 1505.35);
    let mut expected = flipflow::scenario::Scenario::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/baseline.ron"
    )))
    .unwrap();
    expected.machine.floating_frame.mass_kg = 1505.35;
    expected.source = None;
    assert_eq!(s, expected);
}

#[test]
fn lumped_writes_trace_and_plots() {
    let dir = common::scratch("cli", "lumped");
    let v = flipflow_json(&[
        "lumped",
        "worlds/baseline.ron",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(v["motion"], "period-1");
    for f in [
        "lumped.csv",
        "lumped.mcap",
        "time_response.png",
        "phase_x2.png",
    ] {
        let p = dir.join(f);
        assert!(
            std::fs::metadata(&p)
                .map(|m| m.len() > 1000)
                .unwrap_or(false),
            "{f}"
        );
    }
    let csv = std::fs::read_to_string(dir.join("lumped.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("time_s,x1_m,x2_m"), "{header}");
    // The CSV holds every `file_every_steps`-th step and the last one.
    let every = v["file_every_steps"].as_u64().unwrap() as usize;
    assert_eq!(every, 8, "64 samples per period at 512 steps per period");
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len() as u64, v["file_samples"].as_u64().unwrap());
    let dt = v["dt_s"].as_f64().unwrap();
    for pair in rows.windows(2).take(100) {
        assert!((pair[1][0] - pair[0][0] - every as f64 * dt).abs() < 1e-9 * dt.max(1.0));
    }
    assert_eq!(rows.last().unwrap()[0], v["simulated_s"].as_f64().unwrap());
    // Its x2 column reproduces the reported amplitude over the steady window (64
    // samples per period miss a peak by at most 1 − cos(π/64) = 0.12 %).
    let from = v["steady_from_s"].as_f64().unwrap();
    let last: Vec<f64> = rows.iter().filter(|r| r[0] >= from).map(|r| r[2]).collect();
    assert!(last.len() > 8 * 64, "{} steady samples", last.len());
    let half_pp = 0.5
        * (last.iter().cloned().fold(f64::MIN, f64::max)
            - last.iter().cloned().fold(f64::MAX, f64::min));
    let reported = v["x2_mm"].as_f64().unwrap() * 1e-3;
    assert!(
        (half_pp - reported).abs() / reported < 5e-3,
        "{half_pp} vs {reported}"
    );
    // --every-step writes every step of the same run.
    let w = flipflow_json(&[
        "lumped",
        "worlds/baseline.ron",
        "--every-step",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(w["file_every_steps"], 1);
    assert_eq!(
        w["x2_mm"], v["x2_mm"],
        "the analysis does not depend on the files"
    );
    let full = flipflow::trace::Trace::read_csv(&dir.join("lumped.csv")).unwrap();
    assert_eq!(full.len() as u64, w["file_samples"].as_u64().unwrap());
    let decimated = full.decimated(every);
    let x2 = decimated.channel("x2_m").unwrap();
    assert_eq!(x2.len(), rows.len());
    assert!(
        rows.iter().zip(x2).all(|(r, x)| r[2] == *x),
        "the same samples"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sweep_vary_gives_one_curve_per_value() {
    let dir = common::scratch("cli", "sweep");
    let v = flipflow_json(&[
        "sweep",
        "worlds/baseline.ron",
        "--omega",
        "60:80:3",
        "--vary",
        "machine.panel.stiffness_n_per_m=0,7200,72000",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let curves = v.as_array().unwrap();
    assert_eq!(curves.len(), 3);
    // F0 = m r ω² follows ω.
    let p = &curves[0]["points"].as_array().unwrap();
    let (f60, f80) = (
        p[0]["f0_n"].as_f64().unwrap(),
        p[2]["f0_n"].as_f64().unwrap(),
    );
    assert!((f80 / f60 - (80.0f64 / 60.0).powi(2)).abs() < 1e-12);
    // A stiffer panel changes the response: the curves differ.
    let x = |c: usize| curves[c]["points"][1]["x2_m"].as_f64().unwrap();
    assert!((x(0) - x(2)).abs() > 1e-5, "{} {}", x(0), x(2));
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 9);
    assert!(dir.join("sweep.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sweep_rejects_a_bad_range_before_running() {
    let dir = common::scratch("cli", "badsweep").join("out");
    let (ok, _, err) = flipflow(&[
        "sweep",
        "worlds/baseline.ron",
        "--omega",
        "60:80",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(err.contains("FROM:TO:POINTS"), "{err}");
    assert!(!dir.exists());
}

#[test]
fn sweep_shards_partition_the_points() {
    let dir = common::scratch("cli", "shards");
    let d = dir.to_str().unwrap();
    let mut rows = Vec::new();
    for shard in ["0/2", "1/2"] {
        let (ok, _, err) = flipflow(&[
            "sweep",
            "worlds/baseline.ron",
            "--omega",
            "60:80:5",
            "--shard",
            shard,
            "--out",
            d,
        ]);
        assert!(ok, "{err}");
        let name = format!("shard-{}-of-2/sweep.csv", &shard[..1]);
        let csv = std::fs::read_to_string(dir.join(name)).unwrap();
        rows.extend(csv.lines().skip(1).map(|l| l.to_string()));
    }
    let (ok, _, err) = flipflow(&[
        "sweep",
        "worlds/baseline.ron",
        "--omega",
        "60:80:5",
        "--out",
        d,
    ]);
    assert!(ok, "{err}");
    let whole = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut whole: Vec<String> = whole.lines().skip(1).map(|l| l.to_string()).collect();
    rows.sort();
    whole.sort();
    assert_eq!(
        rows, whole,
        "the shards together are the whole sweep, bit for bit"
    );
    let (ok, _, err) = flipflow(&[
        "sweep",
        "worlds/baseline.ron",
        "--omega",
        "60:80:5",
        "--shard",
        "2/2",
        "--out",
        d,
    ]);
    assert!(!ok && err.contains("--shard"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
