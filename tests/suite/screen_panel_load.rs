//! Contract of the per-panel load and the machine (`flipflow screen --identification
//! FILE`, `flipflow::panel_load`):
//! - `flipflow identify` writes `identify_fit.json`, and its k_ez(n) at every count
//!   identified is the `fitted_stiffness_n_per_m` of `identify.csv` (and c_dz at n = 0,
//!   where the mass is the panel's alone, its `damping_n_s_per_m`);
//! - a short screen run with a fit file gives each panel the element of its printed mean
//!   count: k_ez and c_dz = 2 D √(k_ez m) recomputed here from the file's coefficients
//!   and mass rule; the lumped element is their sum times `testbed.panel_chain_copies`;
//!   the lumped amplitudes are those of a separate `flipflow lumped` run with that
//!   element set by `--set`; the testbed's x1 and x2 are the mean half peak-to-peak
//!   excursions of the whole excitation periods in the screen's window, recomputed here
//!   from the frames' trace of the same run;
//! - without a fit file the summary says how to get one; a missing, malformed or
//!   unusable fit file exits 1 with one line naming the file and the fix, and writes
//!   nothing.

use std::path::Path;
use std::process::Command;

use crate::common;

fn flipflow() -> Command {
    Command::new(env!("CARGO_BIN_EXE_flipflow"))
}

fn world(name: &str) -> String {
    format!("{}/worlds/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn json_of(o: &std::process::Output) -> serde_json::Value {
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn poly(c: &serde_json::Value, x: f64) -> f64 {
    c.as_array()
        .unwrap()
        .iter()
        .rev()
        .fold(0.0, |acc, c| acc * x + f(c))
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs())
}

#[test]
fn identify_writes_a_fit_file_that_evaluates_to_its_table() {
    let dir = common::scratch("panel_load", "identify");
    let out = dir.join("id");
    let o = flipflow()
        .args(["identify", &world("panel_identify.ron")])
        .args(["--particles", "0,6", "--replicates", "1", "--degree", "1"])
        .args([
            "--set",
            "identify.settle_s=0.02",
            "--set",
            "identify.ramp_cycles=1",
        ])
        .args([
            "--set",
            "identify.drive_cycles=3",
            "--set",
            "identify.steady_cycles=2",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let path = out.join("identify_fit.json");
    let fit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    flipflow::panel::FitFile::read(&path).expect("the screen reads it back");
    let scale = f(&fit["n_scale"]);
    let mut r = csv::Reader::from_path(out.join("identify.csv")).unwrap();
    let rows: Vec<std::collections::HashMap<String, String>> =
        r.deserialize().collect::<Result<_, _>>().unwrap();
    assert_eq!(rows.len(), 2);
    for row in &rows {
        let n: f64 = row["particles"].parse().unwrap();
        let k: f64 = row["fitted_stiffness_n_per_m"].parse().unwrap();
        let k_file = poly(&fit["stiffness_coefficients"], n / scale);
        assert!(close(k_file, k, 1e-12), "n = {n}: {k_file} against {k}");
        if n == 0.0 {
            let d = poly(&fit["loss_factor_coefficients"], 0.0);
            let c: f64 = row["damping_n_s_per_m"].parse().unwrap();
            let c_file = 2.0 * d * (k_file * f(&fit["panel_mass_kg"])).sqrt();
            assert!(close(c_file, c, 1e-12), "c_dz(0) {c_file} against {c}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A fit of the documented format: k_ez(n) = 7000 + 2000 (n/1000) − 500 (n/1000)² N/m,
/// D(n) = 0.1 + 0.05 (n/1000), m(n) = 0.2 kg + n · 1 g.
const FIT: &str = r#"{
  "format": "flipflow-identify-fit-1",
  "scenario": "hand-written",
  "force": "DrivingPoint",
  "complete": true,
  "n_scale": 1000.0,
  "stiffness_coefficients": [7000.0, 2000.0, -500.0],
  "loss_factor_coefficients": [0.1, 0.05],
  "counts": [0, 400, 800],
  "panel_mass_kg": 0.2,
  "particle_mass_kg": 0.001,
  "connected_mass_kg": null,
  "mount_stretch": 0.98,
  "omega_rad_s": 70.0
}"#;

const SCREEN_SETS: [&str; 6] = [
    "screen.panels=2",
    "screen.bin_s=0.4",
    "screen.steady_window_s=0.8",
    "testbed.panel_chain_copies=2",
    "screen.feed_rate_t_h_per_m=30",
    "screen.inclination_deg=8",
];

fn screen_scenario() -> flipflow::scenario::Scenario {
    let mut s = flipflow::scenario::Scenario::load(Path::new(&world("screen_deck.ron"))).unwrap();
    let sets: Vec<String> = SCREEN_SETS.iter().map(|x| x.to_string()).collect();
    s.apply_overrides(&sets).unwrap();
    s.validate().unwrap();
    s
}

#[test]
fn the_lumped_element_is_the_sum_of_the_panels_and_runs_like_lumped() {
    const DURATION: f64 = 1.6;
    let dir = common::scratch("panel_load", "screen");
    let fit_path = dir.join("fit.json");
    std::fs::write(&fit_path, FIT).unwrap();
    let fit: serde_json::Value = serde_json::from_str(FIT).unwrap();
    let out = dir.join("out");
    let mut cmd = flipflow();
    cmd.args(["screen", &world("screen_deck.ron"), "--no-record", "--json"])
        .args(["--duration", &DURATION.to_string()]);
    for s in SCREEN_SETS {
        cmd.args(["--set", s]);
    }
    let o = cmd
        .arg("--identification")
        .arg(&fit_path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let j = json_of(&o);
    assert!(out.join("panel_load.csv").is_file());
    let m = &j["machine_load"];
    let panels = m["panels"].as_array().unwrap();
    let report = j["report"]["panels"].as_array().unwrap();
    assert_eq!(panels.len(), 2);
    let (mut k_sum, mut c_sum) = (0.0, 0.0);
    for (p, r) in panels.iter().zip(report) {
        let n = f(&r["mean_count"]);
        assert_eq!(
            f(&p["mean_count"]),
            n,
            "the element's count is the printed one"
        );
        assert!(n > 0.0, "panel {} carries particles", p["panel"]);
        let x = n / 1000.0;
        let k = poly(&fit["stiffness_coefficients"], x);
        let d = poly(&fit["loss_factor_coefficients"], x);
        let c = 2.0 * d * (k * (0.2 + n * 0.001)).sqrt();
        assert!(close(f(&p["stiffness_n_per_m"]), k, 1e-12), "{p}");
        assert!(close(f(&p["damping_n_s_per_m"]), c, 1e-12), "{p}");
        k_sum += k;
        c_sum += c;
    }
    assert_eq!(m["copies"], 2);
    let (k, c) = (f(&m["stiffness_n_per_m"]), f(&m["damping_n_s_per_m"]));
    assert!(close(k, 2.0 * k_sum, 1e-12), "{k} against 2 × {k_sum}");
    assert!(close(c, 2.0 * c_sum, 1e-12), "{c} against 2 × {c_sum}");

    // The lumped model with that element, run on its own.
    let mut cmd = flipflow();
    cmd.args(["lumped", &world("screen_deck.ron"), "--json", "--no-files"]);
    for s in SCREEN_SETS {
        cmd.args(["--set", s]);
    }
    let l = json_of(
        &cmd.args(["--set", &format!("machine.panel.stiffness_n_per_m={k}")])
            .args(["--set", &format!("machine.panel.damping_n_s_per_m={c}")])
            .args(["--set", &format!("solver.duration_s={DURATION}")])
            .output()
            .unwrap(),
    );
    let lm = &m["lumped"];
    for x in ["x1", "x2"] {
        let ours = f(&lm[format!("{x}_m")]) * 1e3;
        let theirs = f(&l[format!("{x}_mm")]);
        assert!(
            close(ours, theirs, 1e-12),
            "{x}: {ours} mm against {theirs} mm"
        );
    }
    assert_eq!(lm["settled"], l["settled"]);

    // The testbed's amplitudes over the window, from the frames' trace of the same run.
    let s = screen_scenario();
    let run =
        flipflow::screen_deck::simulate(&s, flipflow::engine::RunOptions::for_duration(DURATION))
            .unwrap();
    let w = &j["report"]["window"];
    assert_eq!(f(&w["from_s"]), run.report.window.from_s, "the same run");
    let (from, to) = (f(&w["from_s"]), f(&w["to_s"]));
    let period = std::f64::consts::TAU / s.machine.exciter.omega_rad_s;
    let t = &run.trace.time_s;
    let tb = &m["testbed"];
    for x in ["x1", "x2"] {
        let v = run.trace.channel(&format!("{x}_m")).unwrap();
        // Period k runs from the first sample at or after kT to the first at or after
        // (k + 1)T, both included; it counts if both samples lie in the window.
        let first_at = |time: f64| t.iter().position(|t| *t >= time - 1e-9 * period);
        let mut amps = Vec::new();
        let mut k = 0;
        while let (Some(a), Some(b)) = (
            first_at(k as f64 * period),
            first_at((k + 1) as f64 * period),
        ) {
            k += 1;
            if t[a] < from - 1e-9 * period || t[b] > to + 1e-9 * period {
                continue;
            }
            let hi = v[a..=b].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let lo = v[a..=b].iter().cloned().fold(f64::INFINITY, f64::min);
            amps.push(0.5 * (hi - lo));
        }
        assert_eq!(tb["cycles"].as_u64().unwrap() as usize, amps.len());
        let mean = amps.iter().sum::<f64>() / amps.len() as f64;
        let ours = f(&tb[format!("{x}_m")]);
        assert!(
            close(ours, mean, 1e-9),
            "testbed {x}: {ours} against {mean}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_study_tabulates_each_runs_element_and_amplitudes() {
    let dir = common::scratch("panel_load", "study");
    let fit_path = dir.join("fit.json");
    std::fs::write(&fit_path, FIT).unwrap();
    let out = dir.join("out");
    let o = flipflow()
        .args(["screen", &world("screen_deck.ron"), "--no-record"])
        .args(["--duration", "0.4", "--set", "screen.panels=1"])
        .args(["--vary", "screen.feed_rate_t_h_per_m=10,30"])
        .arg("--identification")
        .arg(&fit_path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut r = csv::Reader::from_path(out.join("study.csv")).unwrap();
    let rows: Vec<std::collections::HashMap<String, String>> =
        r.deserialize().collect::<Result<_, _>>().unwrap();
    assert_eq!(rows.len(), 2);
    for row in &rows {
        let run = out.join(format!("screen.feed_rate_t_h_per_m={}", row["value"]));
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(run.join("screen.json")).unwrap())
                .unwrap();
        let m = &j["machine_load"];
        let col = |c: &str| row[c].parse::<f64>().unwrap();
        assert_eq!(col("panel_stiffness_n_per_m"), f(&m["stiffness_n_per_m"]));
        assert_eq!(col("panel_damping_n_s_per_m"), f(&m["damping_n_s_per_m"]));
        assert_eq!(col("testbed_x2_m"), f(&m["testbed"]["x2_m"]));
        assert_eq!(col("lumped_x2_m"), f(&m["lumped"]["x2_m"]));
        assert!(run.join("panel_load.csv").is_file());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A fit whose element is not physical at the deck's counts (D < 0, so c_dz < 0): the
/// screen run's outputs are written, the lumped model is reported as not run and why.
#[test]
fn an_unphysical_element_is_reported_and_the_run_still_writes_its_outputs() {
    let dir = common::scratch("panel_load", "unphysical");
    let fit_path = dir.join("fit.json");
    std::fs::write(&fit_path, FIT.replace("[0.1, 0.05]", "[-0.1]")).unwrap();
    let out = dir.join("out");
    let o = flipflow()
        .args(["screen", &world("screen_deck.ron"), "--no-record", "--json"])
        .args(["--duration", "0.3", "--set", "screen.panels=1"])
        .arg("--identification")
        .arg(&fit_path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let j = json_of(&o);
    let m = &j["machine_load"];
    assert!(f(&m["damping_n_s_per_m"]) < 0.0);
    assert!(m["lumped"].is_null(), "{m}");
    let why = m["lumped_error"].as_str().unwrap();
    assert!(why.contains("machine.panel.damping_n_s_per_m"), "{why}");
    for file in ["screen.json", "panel_load.csv", "partition.csv"] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn without_a_fit_the_summary_says_how_to_get_one() {
    let dir = common::scratch("panel_load", "none");
    let o = flipflow()
        .args(["screen", &world("screen_deck.ron"), "--no-record"])
        .args(["--duration", "0.2", "--set", "screen.panels=1", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let hint: Vec<&str> = text
        .lines()
        .filter(|l| l.contains("--identification"))
        .collect();
    assert_eq!(hint.len(), 1, "{text}");
    assert!(hint[0].contains("flipflow identify"), "{}", hint[0]);
    assert!(!dir.join("out/panel_load.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_fit_file_is_one_line_naming_it_and_nothing_is_written() {
    let dir = common::scratch("panel_load", "bad");
    let nan = FIT.replace("[0.1, 0.05]", "[0.1, \"x\"]");
    let no_counts = FIT.replace("[0, 400, 800]", "[]");
    let wrong_format = FIT.replace("flipflow-identify-fit-1", "something-else");
    let cases: [(&str, Option<&str>, &str); 5] = [
        ("missing", None, "cannot read"),
        ("malformed", Some("{ not json"), "not an identification fit"),
        (
            "string_coefficient",
            Some(&nan),
            "not an identification fit",
        ),
        ("no_counts", Some(&no_counts), "counts"),
        ("format", Some(&wrong_format), "format"),
    ];
    for (name, text, expect) in cases {
        let path = dir.join(format!("{name}.json"));
        if let Some(t) = text {
            std::fs::write(&path, t).unwrap();
        }
        let out = dir.join(format!("out_{name}"));
        let o = flipflow()
            .args(["screen", &world("screen_deck.ron"), "--duration", "0.2"])
            .arg("--identification")
            .arg(&path)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{name}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        for e in [&*path.to_string_lossy(), expect, "flipflow identify"] {
            assert!(err.contains(e), "{name}: `{e}` missing from {err}");
        }
        assert!(!out.exists(), "{name}: nothing written");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
