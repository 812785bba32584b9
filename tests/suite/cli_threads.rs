//! Contract: sweeps, identification and optimisation give bit-identical results on one
//! and on two threads: the runs are independent and their results are combined in a
//! fixed order. Sweeps and the spring design through the real binary
//! (`RAYON_NUM_THREADS`), the identification through the library (rayon pools).

use std::path::Path;

use flipflow::dem::ParticlesConfig;
use flipflow::panel::{
    EndForce, Identification, IdentifyConfig, IdentifyFit, IdentifyStudy, PanelChainConfig,
    identify,
};

use crate::cli_support::{run_in, scratch, world};

/// `flipflow ARGS` with RAYON_NUM_THREADS=`threads`, in `dir`; its stdout.
fn on_threads(dir: &Path, threads: &str, args: &[&str]) -> String {
    let (o, _) = run_in(dir, args, &[("RAYON_NUM_THREADS", threads)]);
    assert!(
        o.status.success(),
        "{threads} threads: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn a_sweep_is_the_same_on_one_and_two_threads() {
    let dir = scratch("threads-sweep");
    let w = world("baseline.ron");
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(format!("t{threads}"));
        let json = on_threads(
            &dir,
            threads,
            &[
                "sweep",
                &w,
                "--omega",
                "55:85:7",
                "--vary",
                "machine.panel.stiffness_n_per_m=7200,40000",
                "--json",
                "--out",
                out.to_str().unwrap(),
            ],
        );
        let csv = std::fs::read(out.join("sweep.csv")).unwrap();
        outs.push((json, csv));
    }
    assert!(outs[0].0.contains("x2_m"), "{}", outs[0].0);
    assert_eq!(outs[0].0, outs[1].0, "JSON differs between 1 and 2 threads");
    assert_eq!(outs[0].1, outs[1].1, "CSV differs between 1 and 2 threads");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_spring_design_is_the_same_on_one_and_two_threads() {
    let dir = scratch("threads-optimize");
    let study = world("optimize.ron");
    let mut docs = Vec::new();
    for threads in ["1", "2"] {
        let json = on_threads(
            &dir,
            threads,
            &[
                "optimize",
                &study,
                "--set",
                "nsga2.population_size=8",
                "--set",
                "nsga2.max_generations=3",
                "--set",
                "solver.duration_s=1.5",
                "--json",
                "--no-files",
            ],
        );
        let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
        // Only the wall time may differ.
        v.as_object_mut().unwrap().remove("wall_s");
        docs.push(v);
    }
    assert!(!docs[0]["pareto"].as_array().unwrap().is_empty());
    assert_eq!(
        docs[0], docs[1],
        "the Pareto set differs between 1 and 2 threads"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn identify_on(threads: usize) -> Identification {
    let cfg = IdentifyConfig {
        settle_s: 0.02,
        ramp_cycles: 1,
        drive_cycles: 3,
        steady_cycles: 2,
        replicates: 2,
        ..IdentifyConfig::default()
    };
    let particles = ParticlesConfig::paper();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        identify(
            IdentifyStudy {
                panel: &PanelChainConfig::taut(),
                rig: &cfg,
                particles: &particles,
                counts: &[0, 6],
                seed: 1,
            },
            IdentifyFit {
                degree: 1,
                force: EndForce::DrivingPoint,
                connected_mass_kg: None,
            },
            &|_| {},
        )
        .unwrap()
    })
}

#[test]
fn an_identification_is_the_same_on_one_and_two_threads() {
    let (a, b) = (identify_on(1), identify_on(2));
    assert_eq!(a.rows.len(), 2);
    let figures = |id: &Identification| -> Vec<u64> {
        id.rows
            .iter()
            .flat_map(|r| {
                [
                    r.stiffness_n_per_m,
                    r.loss_factor,
                    r.loss_angle_deg,
                    r.transfer.stiffness_n_per_m,
                    r.stiffness_std_n_per_m,
                    r.damping_n_s_per_m,
                ]
            })
            .chain(a_fit(id))
            .map(f64::to_bits)
            .collect()
    };
    assert!(a.rows.iter().all(|r| r.stiffness_n_per_m > 0.0));
    assert_eq!(
        figures(&a),
        figures(&b),
        "rows differ between 1 and 2 threads"
    );
    for (x, y) in a.runs.iter().zip(&b.runs) {
        crate::common::assert_bit_equal(&x.trace, &y.trace, "rig trace");
    }
}

fn a_fit(id: &Identification) -> Vec<f64> {
    id.stiffness_fit
        .coefficients
        .iter()
        .chain(&id.loss_factor_fit.coefficients)
        .copied()
        .collect()
}
