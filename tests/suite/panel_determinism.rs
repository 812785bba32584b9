//! The same panel, `dem` particles and seed give bit-identical end-force traces (both
//! clamps); another seed gives a different particle bed and trace.

use flipflow::dem::ParticlesConfig;
use flipflow::panel::{IdentificationRig, IdentifyConfig, PanelChainConfig};

fn run(seed: u64) -> (Vec<f64>, Vec<f64>) {
    let panel = PanelChainConfig::taut();
    let cfg = IdentifyConfig {
        settle_s: 0.1,
        ramp_cycles: 1,
        drive_cycles: 1,
        steady_cycles: 1,
        ..Default::default()
    };
    let particles = ParticlesConfig {
        count: 40,
        ..Default::default()
    };
    let r = IdentificationRig::new(&panel, &cfg, &particles, seed)
        .expect("rig")
        .run();
    let ch = |name: &str| r.trace.channel(name).expect("channel").to_vec();
    (ch("force_n"), ch("transfer_force_n"))
}

#[test]
fn same_seed_same_trace() {
    let a = run(3);
    let b = run(3);
    assert!(!a.0.is_empty());
    let same = |x: &[f64], y: &[f64]| {
        x.len() == y.len() && x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits())
    };
    assert!(same(&a.0, &b.0));
    assert!(same(&a.1, &b.1));
    let c = run(4);
    assert!(a.0.iter().zip(&c.0).any(|(x, y)| x != y));
}
