//! Contract: `flipflow optimize` stopped by SIGTERM mid-run exits with 143 and leaves a
//! checkpoint; `--resume` continues it to the same Pareto set (and population), bit
//! for bit, as the uninterrupted run.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::common;

/// A small, fast study: 6 designs, 3 s runs, a fixed number of generations.
const SETS: [&str; 8] = [
    "--set",
    "nsga2.population_size=6",
    "--set",
    "nsga2.max_generations=40",
    "--set",
    "nsga2.function_tolerance=0",
    "--set",
    "solver.duration_s=3",
];

fn optimize(out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_flipflow"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["optimize", "worlds/optimize.ron"])
        .args(SETS)
        .arg("--out")
        .arg(out)
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

#[test]
fn an_optimisation_stopped_by_sigterm_resumes_to_the_same_pareto_set() {
    let dir = common::scratch("optimize_resume", "sigterm");
    let whole = dir.join("whole");
    let o = optimize(&whole, &[]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let cut = dir.join("cut");
    let checkpoint = cut.join("optimize.checkpoint.ron");
    let child = optimize(&cut, &[]).spawn().unwrap();
    let start = Instant::now();
    while !checkpoint.exists() {
        assert!(start.elapsed() < Duration::from_secs(60), "no checkpoint");
        std::thread::sleep(Duration::from_millis(5));
    }
    // SAFETY: signalling our own child by its pid.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGTERM);
    }
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(143), "{err}");
    assert!(err.contains("--resume"), "{err}");
    assert!(
        !cut.join("pareto.csv").exists(),
        "a stopped run wrote its results"
    );
    let saved = flipflow::optimize::checkpoint::Checkpoint::load(&checkpoint).unwrap();
    let g = saved.state.generation;
    assert!(
        (1..40).contains(&g),
        "stopped mid-run, after generation {g}"
    );
    assert!(saved.state.stop.is_none());

    let o = optimize(&cut, &["--resume"]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains(&format!("after generation {g}")), "{err}");
    for f in ["pareto.csv", "population.csv"] {
        let (a, b) = (
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(cut.join(f)).unwrap(),
        );
        assert!(
            a == b,
            "{f}: the resumed run differs from the uninterrupted one"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_checkpoint_of_other_settings_is_refused() {
    let dir = common::scratch("optimize_resume", "other");
    let mut c = optimize(&dir, &[]);
    c.args(["--set", "nsga2.max_generations=1"]);
    assert!(c.output().unwrap().status.success());
    let o = optimize(&dir, &["--resume", "--set", "nsga2.seed=2"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("optimize.checkpoint.ron") && err.contains("another study"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
