//! Contract: the divergence watchdog stops every engine whose state stops making
//! physical sense, with a message naming the time, the body and the quantity; the
//! command finishes the outputs written so far (readable, marked incomplete) and exits
//! with status 3. Through the real binary for the lumped model and the frames testbed;
//! through the library for the loaded machine, the identification rig and the DEM tray
//! (a particle thrown out of the world by hand: no setting that passes validation blows
//! their contacts up reliably).

use std::path::Path;

use flipflow::dem::{ParticlesConfig, Tray, TrayConfig};
use flipflow::engine::{RunEnd, RunOptions};
use flipflow::panel::{IdentificationRig, IdentifyConfig, PanelChainConfig};
use flipflow::scenario::Scenario;
use flipflow::testbed::Testbed;
use rapier3d_f64::prelude::Vector;

use crate::cli_support::{check_csv, check_mcap, run_in, scratch, temp_files_under, world};

/// A 1e4 m eccentricity: F0 = 1.2e10 N throws the frames past the main frame's length
/// (3.2 m) within milliseconds.
const HUGE_EXCITER: &str = "machine.exciter.eccentricity_m=1e4";

/// `flipflow COMMAND WORLD --set HUGE_EXCITER --json --out OUT` in `dir`: exit status
/// 3, one stderr line holding every one of `parts`, no temporary file left. Gives the
/// JSON summary.
fn diverge(
    dir: &Path,
    command: &str,
    world_file: &str,
    out: &Path,
    parts: &[&str],
) -> serde_json::Value {
    let (o, _) = run_in(
        dir,
        &[
            command,
            &world(world_file),
            "--set",
            HUGE_EXCITER,
            "--json",
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    for part in parts {
        assert!(err.contains(part), "`{part}` missing from {err}");
    }
    assert!(temp_files_under(dir).is_empty());
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn a_testbed_run_beyond_the_frame_bound_stops_with_a_finished_recording() {
    let dir = scratch("div-run");
    let out = dir.join("frames.mcap");
    let s = diverge(
        &dir,
        "run",
        "frames.ron",
        &out,
        &[
            "error: flipflow run",
            "diverged at t = ",
            "main_frame x displacement from rest (m)",
            "bound of 3.2e0",
            "marked incomplete",
        ],
    );
    let end = check_mcap(&out);
    assert_eq!(end["complete"], "false", "{end}");
    assert_eq!(end["end"], "diverged");
    assert_eq!(s["end"], "diverged");
    assert_eq!(s["divergence"]["body"], "main_frame");
    assert!(s["divergence"]["value"].as_f64().unwrap().abs() > 3.2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_lumped_run_beyond_the_frame_bound_stops_with_finished_files() {
    let dir = scratch("div-lumped");
    let out = dir.join("out");
    let summary = diverge(
        &dir,
        "lumped",
        "baseline.ron",
        &out,
        &[
            "diverged at t = ",
            "(step ",
            "displacement",
            "beyond the watchdog's bound",
        ],
    );
    let rows = check_csv(&out.join("lumped.csv"), true);
    assert!(rows >= 1);
    let end = check_mcap(&out.join("lumped.mcap"));
    assert_eq!(end["end"], "diverged", "{end}");
    // Every `file_every_steps`-th step that ran, and the last one before the bound.
    let steps: usize = end["steps"].as_str().unwrap().parse().unwrap();
    let every = summary["file_every_steps"].as_u64().unwrap() as usize;
    assert_eq!(
        rows,
        flipflow::trace::Trace::decimated_len(steps + 1, every)
    );
    // Every row written is below the bound: the offending step is not in the trace.
    let trace = flipflow::record::read_trace_mcap(&out.join("lumped.mcap")).unwrap();
    for ch in ["x1_m", "x2_m"] {
        assert!(
            trace.channel(ch).unwrap().iter().all(|x| x.abs() <= 3.2),
            "{ch}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A small loaded machine: the paper's panel with `n` particles.
fn loaded(n: usize) -> Scenario {
    let mut s = Scenario::load_with(
        Path::new(&world("loaded_800.ron")),
        &[format!("particles.count={n}")],
    )
    .unwrap();
    s.solver.duration_s = 0.02;
    s
}

#[test]
fn the_loaded_machine_stops_on_a_particle_that_left_the_world() {
    let s = loaded(20);
    let mut tb = Testbed::new(&s).unwrap();
    flipflow::machine::install(&mut tb, &s).unwrap();
    assert_eq!(
        tb.run(&mut RunOptions::for_duration(4.0 * tb.dt_s()))
            .unwrap(),
        RunEnd::Completed
    );
    {
        let mut deck = tb
            .world_mut()
            .resource_mut::<flipflow::machine::DeckState>();
        let deck = &mut *deck;
        let h = deck.deck.bed.bodies[7];
        deck.world.bodies[h].set_translation(Vector::new(0.0, 1.0e3, 0.0), true);
    }
    let end = tb.run(&mut RunOptions::for_duration(0.01)).unwrap();
    let d = end.divergence().expect("diverged").clone();
    assert_eq!(d.body, "particle 7");
    assert!(d.quantity.contains("distance"), "{d}");
    assert!(d.value > 900.0 && d.bound.unwrap() < 100.0, "{d}");
    assert_eq!(d.step, 5, "the step after the jump");
    // The run stopped at that step (its sample of t_4 is the last one kept).
    assert_eq!(tb.step_count(), 5);
    assert!((d.time_s - 5.0 * tb.dt_s()).abs() < 1e-12);
}

#[test]
fn the_identification_rig_stops_on_a_particle_that_left_the_world() {
    let cfg = IdentifyConfig {
        settle_s: 0.01,
        ..IdentifyConfig::default()
    };
    let p = ParticlesConfig {
        count: 6,
        ..ParticlesConfig::default()
    };
    let mut rig = IdentificationRig::new(&PanelChainConfig::taut(), &cfg, &p, 3).unwrap();
    let h = rig.deck.bed.bodies[2];
    rig.world.bodies[h].set_translation(Vector::new(0.0, 500.0, 0.0), true);
    let run = rig.run_with(RunOptions::default());
    let d = run.end.divergence().expect("diverged");
    assert_eq!(d.body, "particle 2");
    assert_eq!(d.step, 1);
    assert!(run.summary.stiffness_n_per_m.is_nan(), "no loop figures");
}

#[test]
fn the_dem_tray_stops_on_a_particle_that_left_the_world() {
    let p = ParticlesConfig {
        count: 10,
        ..ParticlesConfig::default()
    };
    let mut t = Tray::new(&p, &TrayConfig::default(), 1).unwrap();
    assert_eq!(t.run(5, 5), RunEnd::Completed);
    let h = t.bed.bodies[4];
    t.world.bodies[h].set_translation(Vector::new(200.0, 0.5, 0.0), true);
    let end = t.run(100, 5);
    let d = end.divergence().expect("diverged");
    assert_eq!(d.body, "particle 4");
    assert_eq!(d.step, 6);
    // Falling through the floor (an aperture, over a wall) is not a divergence.
    let mut t = Tray::new(&p, &TrayConfig::default(), 1).unwrap();
    let h = t.bed.bodies[4];
    t.world.bodies[h].set_translation(Vector::new(0.0, -200.0, 0.0), true);
    assert_eq!(t.run(5, 5), RunEnd::Completed);
}

#[test]
fn steppings_that_cannot_resolve_the_contacts_are_refused() {
    // The tray: 2 substeps of 5e-4 s sample the 3.5 kHz contacts 0.6 times per period.
    let p = ParticlesConfig::paper();
    let coarse = TrayConfig {
        dt_s: 1e-3,
        ..TrayConfig::default()
    };
    let e = Tray::new(&p, &coarse, 1)
        .err()
        .expect("refused")
        .to_string();
    assert!(e.contains("tray.dt_s") && e.contains("use dt_s <="), "{e}");
    // The rig: one substep of 2e-4 s.
    let cfg = IdentifyConfig {
        dt_s: 2e-4,
        solver_iterations: 1,
        ..IdentifyConfig::default()
    };
    let e = IdentificationRig::new(&PanelChainConfig::taut(), &cfg, &p, 1)
        .err()
        .expect("refused")
        .to_string();
    assert!(
        e.contains("identify.solver_iterations") && e.contains("set identify.solver_iterations=2"),
        "{e}"
    );
    // Without particles there are no contacts to resolve.
    let bare = ParticlesConfig {
        count: 0,
        ..p.clone()
    };
    assert!(flipflow::panel::rig::check_stepping(&cfg, &bare).is_ok());
}
