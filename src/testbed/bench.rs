//! Speed figures of the testbed for `flipflow bench`: steps per second of the frames
//! world (x_only, 70 rad/s, defaults), with and without an MCAP recording, and of the
//! same world with both frames free in six degrees of freedom (`x_only: false`, the
//! default 3D mounts: 4 supports, 24 shear springs, the panel element).

use crate::engine::RunOptions;

use super::Testbed;
use crate::bench::{Figure, median_seconds};
use crate::record::Metadata;
use crate::scenario::Scenario;

/// Steps timed per run (0.5 s of simulated time at the default dt ≈ 4.4e-5 s).
const BENCH_STEPS: u64 = 11_400;
/// Timed runs (median taken) after one warm-up.
const BENCH_RUNS: usize = 5;

fn steps_per_s(scenario: &Scenario, record_to: Option<&std::path::Path>) -> f64 {
    let secs = median_seconds(BENCH_RUNS, || {
        let mut tb = Testbed::new(scenario).expect("default scenario builds");
        if let Some(p) = record_to {
            let meta = Metadata::new("testbed", &scenario.to_ron(), scenario.seed, tb.dt_s());
            tb.start_recording(p, &meta).expect("recording opens");
        }
        tb.run(&mut RunOptions::for_duration(
            BENCH_STEPS as f64 * tb.dt_s(),
        ))
        .expect("bench run");
        tb.finish_recording().expect("recording finishes");
    });
    BENCH_STEPS as f64 / secs
}

/// Steps per second of the frames world, bare and while recording to MCAP.
pub fn bench_figures() -> Vec<Figure> {
    let scenario = Scenario::default();
    let dir = std::env::temp_dir().join(format!("flipflow-bench-{}", std::process::id()));
    let path = dir.join("bench.mcap");
    let bare = steps_per_s(&scenario, None);
    let recorded = steps_per_s(&scenario, Some(&path));
    let _ = std::fs::remove_dir_all(&dir);
    let mut free = scenario.clone();
    free.testbed.x_only = false;
    let free_steps = steps_per_s(&free, None);
    vec![
        Figure::new(
            "testbed: frames world, x_only, no recording",
            bare,
            "steps/s",
            "",
        ),
        Figure::new(
            "testbed: frames world, x_only, MCAP (1 kHz trace, 100 Hz scene)",
            recorded,
            "steps/s",
            "",
        ),
        Figure::new(
            "testbed: frames world, 3D (x_only false), no recording",
            free_steps,
            "steps/s",
            "",
        ),
        Figure::new(
            "testbed: 3D over x_only steps/s",
            free_steps / bare,
            "×",
            "≥ 0.5",
        ),
    ]
}
