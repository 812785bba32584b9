//! Replicated identification: with `replicates: R` each loaded count runs R beds (seeds
//! `seed` … `seed + R − 1`) and its K, D, θ are the means of the single runs with
//! those seeds; the reported spread is their sample standard deviation; the bare
//! panel (no bed) runs once.

use flipflow::dem::ParticlesConfig;
use flipflow::panel::{
    EndForce, IdentifyConfig, IdentifyFit, IdentifyStudy, PanelChainConfig, identify,
};

fn cfg(replicates: u32) -> IdentifyConfig {
    IdentifyConfig {
        settle_s: 0.1,
        ramp_cycles: 1,
        drive_cycles: 2,
        steady_cycles: 1,
        replicates,
        ..Default::default()
    }
}

#[test]
fn replicated_figures_are_the_means_of_single_runs() {
    let panel = PanelChainConfig::taut();
    let p = ParticlesConfig::default();
    let run = |r: u32, seed: u64| {
        identify(
            IdentifyStudy {
                panel: &panel,
                rig: &cfg(r),
                particles: &p,
                counts: &[0, 30],
                seed,
            },
            IdentifyFit {
                degree: 1,
                force: EndForce::DrivingPoint,
                connected_mass_kg: None,
            },
            &|_| {},
        )
        .unwrap()
    };
    let both = run(2, 5);
    let (a, b) = (run(1, 5), run(1, 6));
    let row = &both.rows[1];
    assert_eq!(row.replicates, 2);
    assert_eq!(both.rows[0].replicates, 1, "the bare panel runs once");
    let (ka, kb) = (a.rows[1].stiffness_n_per_m, b.rows[1].stiffness_n_per_m);
    assert_ne!(ka, kb, "two beds differ");
    let mean = 0.5 * (ka + kb);
    assert!((row.stiffness_n_per_m - mean).abs() <= 1e-9 * mean);
    let (ta, tb) = (a.rows[1].loss_angle_deg, b.rows[1].loss_angle_deg);
    assert!((row.loss_angle_deg - 0.5 * (ta + tb)).abs() <= 1e-9 * ta.abs().max(1.0));
    // Sample standard deviation of two values: |a − b| / √2.
    let std = (ka - kb).abs() / 2f64.sqrt();
    assert!((row.stiffness_std_n_per_m - std).abs() <= 1e-9 * std.max(1.0));
    assert_eq!(
        both.rows[0].stiffness_n_per_m, a.rows[0].stiffness_n_per_m,
        "bare panel = its single run"
    );
}
