//! `worlds/dem_tray.ron`: the bare vibrated tray as a world `flipflow run` runs and
//! records; `--set particles.count=N` scales the deck with the count; the same seed
//! gives a bitwise-identical recording; bad values are refused with a one-line error.

use std::path::Path;
use std::process::{Command, Output};

use flipflow::dem::{TRAY_CHANNELS, TrayConfig, TraySection};

use crate::common;

const TRAY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/dem_tray.ron");

fn flipflow(args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .arg("run")
        .arg(TRAY)
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// A short run: 40 particles, 60 ms of vibration after settling, steady from 20 ms.
const SHORT: [&str; 7] = [
    "--set",
    "particles.count=40",
    "--set",
    "tray.steady_from_s=0.02",
    "--duration",
    "0.06",
    "--json",
];

#[test]
fn tray_world_runs_records_and_is_deterministic() {
    let dir = common::scratch("dem_tray_world", "runs");
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    let mut traces = Vec::new();
    for out in [&a, &b] {
        let o = flipflow(&SHORT, out);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON summary");
        assert_eq!(j["completed"], true);
        assert_eq!(j["particles"], 40);
        assert_eq!(j["steps"], 300, "0.06 s at the world's dt 2e-4 s");
        let steady = &j["steady"];
        let h = steady["com_height_above_deck_m"].as_f64().unwrap();
        assert!(h > 0.0045 && h < 0.1, "the bed sits on the deck: {h} m");
        assert!(steady["ke_per_particle_j"].as_f64().unwrap() > 0.0);
        assert_eq!(j["steady_timing"]["steps"], 200);
        assert!(
            j["steady_timing"]["cpu_per_particle_step_us"]
                .as_f64()
                .unwrap()
                > 0.0
        );
        let trace = flipflow::record::read_trace_mcap(out).unwrap();
        let names: Vec<&str> = trace.channels.iter().map(|c| c.name.as_str()).collect();
        let want: Vec<&str> = TRAY_CHANNELS.iter().map(|c| c.0).collect();
        assert_eq!(names, want);
        // One sample per ms (sample_rate_hz 1000) and the start.
        assert_eq!(trace.len(), 61);
        // The deck follows A sin ωt of the world file.
        let deck = trace.channel("deck_y_m").unwrap();
        for (t, y) in trace.time_s.iter().zip(deck) {
            assert!((y - 0.00958 * (70.0 * t).sin()).abs() < 1e-12, "t {t}: {y}");
        }
        traces.push(trace);
    }
    common::assert_bit_equal(&traces[0], &traces[1], "two runs of the same seed");
    // Another seed gives another bed.
    let c = dir.join("c.mcap");
    let mut args = SHORT.to_vec();
    args.extend(["--set", "seed=2"]);
    assert!(flipflow(&args, &c).status.success());
    let other = flipflow::record::read_trace_mcap(&c).unwrap();
    assert_ne!(
        other.channel("com_y_m").unwrap(),
        traces[0].channel("com_y_m").unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn particle_count_scales_the_deck_as_the_benchmark_does() {
    let s = flipflow::scenario::Scenario::load_with(
        Path::new(TRAY),
        &["particles.count=3200".to_string()],
    )
    .unwrap();
    let section = s.tray.as_ref().expect("a tray world");
    let tray = section.tray_config(&s.particles);
    assert_eq!(tray, TrayConfig::for_count(3200));
    let base = TraySection::default().tray_config(&flipflow::dem::ParticlesConfig::paper());
    // Twice the side for four times the particles: the same particles per deck area.
    assert!((tray.length_m / base.length_m - 2.0).abs() < 1e-12);
    assert!((tray.width_m / base.width_m - 2.0).abs() < 1e-12);
    // A given size is kept.
    let fixed = TraySection {
        length_m: Some(0.5),
        ..TraySection::default()
    }
    .tray_config(&s.particles);
    assert_eq!(fixed.length_m, 0.5);
    assert_eq!(fixed.width_m, tray.width_m);
}

#[test]
fn bad_tray_values_are_refused_in_one_line_without_output() {
    let dir = common::scratch("dem_tray_world", "bad");
    let out = dir.join("x.mcap");
    for (set, field) in [
        ("tray.dt_s=0", "tray.dt_s"),
        ("tray.sample_rate_hz=-5", "tray.sample_rate_hz"),
        ("tray.amplitude_m=-1", "tray.amplitude_m"),
        ("tray.bogus=1", "bogus"),
    ] {
        let o = flipflow(&["--set", set, "--duration", "0.01"], &out);
        assert!(!o.status.success(), "{set} accepted");
        let err = String::from_utf8_lossy(&o.stderr);
        let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{set}: {err}");
        assert!(
            lines[0].contains("dem_tray.ron") && lines[0].contains(field),
            "{set}: {err}"
        );
        assert!(!out.exists());
        assert!(flipflow::output::temp_files_in(&dir).is_empty());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
