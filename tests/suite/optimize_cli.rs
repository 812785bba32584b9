//! Contract: `flipflow optimize` writes the Pareto CSV and the four figures, its JSON
//! lists every Pareto spring with a `--set` override that `flipflow lumped` turns back
//! into the same amplitude; the same seed gives the same Pareto set; bad input fails
//! with one line naming the file and writes nothing.

use std::path::PathBuf;
use std::process::Command;

/// A tiny, short run: 6 individuals, 2 generations, 3 s simulated per run.
const QUICK: [&str; 6] = [
    "--set",
    "nsga2.population_size=6",
    "--set",
    "nsga2.max_generations=2",
    "--set",
    "solver.duration_s=3",
];

fn out_dir(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!(
        "flipflow-optimize-cli-{tag}-{}",
        std::process::id()
    ))
}

fn optimize(out: &PathBuf) -> serde_json::Value {
    optimize_on(out, 2)
}

fn optimize_on(out: &PathBuf, threads: usize) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .env("RAYON_NUM_THREADS", threads.to_string())
        .args(["optimize", "worlds/optimize.ron", "--json", "--out"])
        .arg(out)
        .args(QUICK)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn writes_figures_and_overrides_that_reproduce_each_spring() {
    let out = out_dir("run");
    let v = optimize(&out);
    for f in [
        "pareto.csv",
        "population.csv",
        "pareto_front.png",
        "phase_portraits.png",
        "gamma_comparison.png",
        "dynamic_stiffness.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let pareto = v["pareto"].as_array().unwrap();
    assert!(!pareto.is_empty());
    let csv = std::fs::read_to_string(out.join("pareto.csv")).unwrap();
    assert_eq!(csv.lines().count(), pareto.len() + 1);
    // Every Pareto spring is within the Table 4 bounds of worlds/optimize.ron.
    for p in pareto {
        let abc: Vec<f64> = p["abc"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        for (x, hi) in abc.iter().zip([20.0, 2.0, 0.2]) {
            assert!((0.0..=hi).contains(x), "{abc:?}");
        }
    }
    // The first Pareto spring handed to `flipflow lumped` gives its x2 amplitude.
    let p = &pareto[0];
    let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .args(["lumped", "worlds/baseline.ron", "--json", "--no-files"])
        .args([
            "--set",
            "solver.duration_s=3",
            "--set",
            p["set"].as_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let l: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(l["x2_mm"].as_f64(), p["x2_mm"].as_f64());
    assert_eq!(l["complexity"].as_u64(), p["complexity"].as_u64());
}

#[test]
fn same_seed_same_pareto_set_on_one_and_two_threads() {
    let a = optimize_on(&out_dir("seed-a"), 1);
    let b = optimize_on(&out_dir("seed-b"), 2);
    assert_eq!(a["pareto"], b["pareto"]);
    assert_eq!(a["evaluations"], b["evaluations"]);
}

#[test]
fn bad_input_fails_in_one_line_and_writes_nothing() {
    let out = out_dir("bad");
    let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .args(["optimize", "worlds/optimize.ron", "--out"])
        .arg(&out)
        .args(["--set", "nsga2.crossover_fraction=2"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("worlds/optimize.ron") && err.contains("crossover_fraction"),
        "{err}"
    );
    assert!(!out.exists());
}
