//! Contract of `flipflow screen`: a short run of the default world (two panels) writes
//! `screen.json`, `partition.csv`, `passing_along_deck.csv`, `screen_bins.csv`, four
//! PNGs and the recording with the deck's topics, no temporary file is left, and the
//! JSON on stdout is `screen.json`; bad input (a field out of range, a world without a
//! `screen` section) exits 1 with one line naming the file and the field and writes
//! nothing; `flipflow run` refuses a screen world; `--vary PATH=V1,V2` runs each value
//! into its own folder and tabulates them in `study.csv`, and a malformed or unknown
//! `--vary` is refused before any run.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn world(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("worlds")
        .join(name)
}

#[test]
fn a_short_run_writes_every_output() {
    let dir = common::scratch("screen", "run");
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .arg("screen")
        .arg(world("screen_deck.ron"))
        .args([
            "--duration",
            "0.6",
            "--set",
            "screen.panels=2",
            "--set",
            "screen.feed_rate_t_h_per_m=20",
            "--json",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let file: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("screen.json")).unwrap()).unwrap();
    assert_eq!(v, file, "--json prints screen.json");
    assert_eq!(v["panels"], 2);
    assert!(v["completed"].as_bool().unwrap());
    assert!(v["fed"].as_u64().unwrap() > 100);
    assert!(v["sim_s_per_wall_s"].as_f64().unwrap() > 0.0);
    assert!(v["cpu_per_particle_step_us"].as_f64().unwrap() > 0.0);
    let window = &v["report"]["window"];
    assert!(
        !window["settled"].as_bool().unwrap(),
        "0.6 s is too short to settle, and the run says so"
    );
    let classes = v["report"]["classes"].as_array().unwrap().len();
    let csv = std::fs::read_to_string(out.join("partition.csv")).unwrap();
    assert_eq!(csv.lines().count(), classes + 1);
    assert!(csv.starts_with("diameter_m,feed_mass_fraction,oversize_kg,undersize_kg,partition"));
    let csv = std::fs::read_to_string(out.join("passing_along_deck.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "a header and two panels");
    for f in [
        "screen_bins.csv",
        "partition.png",
        "passing_along_deck.png",
        "holdup_rates.png",
        "bed_depth.png",
    ] {
        assert!(std::fs::metadata(out.join(f)).unwrap().len() > 0, "{f}");
    }
    assert!(flipflow::output::temp_files_in(&out).is_empty());
    let bytes = std::fs::read(out.join("screen_deck.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let topics: Vec<&str> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    for t in ["/screen", "/deck_scene", "/trace", "/scene"] {
        assert!(topics.contains(&t), "{t} in {topics:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_names_the_file_and_field_and_writes_nothing() {
    let dir = common::scratch("screen", "bad");
    let run = |args: &[&str], w: &str| {
        let out = dir.join(format!("out-{}", args.len()));
        let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
            .arg("screen")
            .arg(world(w))
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1));
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(!out.exists(), "nothing written for {args:?}");
        err
    };
    let e = run(&["--set", "screen.panels=0"], "screen_deck.ron");
    assert!(
        e.contains("screen_deck.ron") && e.contains("screen.panels"),
        "{e}"
    );
    let e = run(
        &["--set", "screen.step_m=0.005", "--duration", "0.1"],
        "screen_deck.ron",
    );
    assert!(e.contains("screen.step_m"), "{e}");
    let e = run(&[], "loaded_screening.ron");
    assert!(
        e.contains("loaded_screening.ron") && e.contains("screen"),
        "{e}"
    );
    let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .arg("run")
        .arg(world("screen_deck.ron"))
        .arg("--no-record")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("flipflow screen"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_study_runs_each_value_into_its_folder_and_tabulates_them() {
    let dir = common::scratch("screen", "vary");
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .arg("screen")
        .arg(world("screen_deck.ron"))
        .args([
            "--duration",
            "0.4",
            "--set",
            "screen.panels=1",
            "--vary",
            "screen.feed_rate_t_h_per_m=10,30",
            "--no-record",
            "--json",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = v["study"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["value"], "10");
    // Three times the feed rate, about three times the throughput of a 0.4 s run.
    let (a, b) = (
        rows[0]["throughput_t_h"].as_f64().unwrap(),
        rows[1]["throughput_t_h"].as_f64().unwrap(),
    );
    assert!(b > 2.0 * a && a > 0.0, "throughput {a} and {b} t/h");
    for value in ["10", "30"] {
        let d = out.join(format!("screen.feed_rate_t_h_per_m={value}"));
        assert!(d.join("screen.json").exists() && d.join("partition.csv").exists());
    }
    let csv = std::fs::read_to_string(out.join("study.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(std::fs::metadata(out.join("study.png")).unwrap().len() > 0);
    // A malformed or unknown --vary is refused before anything runs.
    for bad in ["screen.panels", "screen.no_such_field=1,2"] {
        let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
            .arg("screen")
            .arg(world("screen_deck.ron"))
            .args(["--vary", bad, "--out"])
            .arg(dir.join("bad"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(!dir.join("bad").exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
