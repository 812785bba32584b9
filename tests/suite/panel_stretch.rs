//! Quasi-static stretch of the bare panel: the end force at the driven clamp against
//! the stretch follows the Ogden planar curve (Table 1) times the cross-section w·t
//! within 2 %.

use flipflow::panel::{End, IdentificationRig, IdentifyConfig, PanelChainConfig};
use rapier3d_f64::prelude::Vector;

#[test]
fn quasi_static_stretch_follows_ogden_planar_times_cross_section() {
    let panel = PanelChainConfig::default();
    let cfg = IdentifyConfig::default();
    let mut rig = IdentificationRig::new(&panel, &cfg, &Default::default(), 0).expect("rig");
    rig.world.gravity = Vector::ZERO;
    let model = panel.material.hyperelastic.build();
    let area = panel.cross_section_m2();
    let l = panel.length_m;
    // Ramp to 30 % stretch over 0.3 s: slow against the chain's axial modes (~kHz),
    // fast against Table 2's relaxation times (49 s, 2016 s: < 0.1 % relaxed).
    let (ramp_s, max_stretch) = (0.3, 0.3);
    let steps = (ramp_s / cfg.dt_s).round() as usize;
    let mut checked = 0;
    for i in 1..=steps {
        let f = i as f64 / steps as f64;
        // Smooth start and stop: zero clamp velocity at both ends of the ramp.
        let u = max_stretch * l * (f - (std::f64::consts::TAU * f).sin() / std::f64::consts::TAU);
        rig.step(u);
        if i % (steps / 6) == 0 {
            let lambda = 1.0 + u / l;
            let want = model.planar_nominal_stress_pa(lambda) * area;
            let got = -rig.deck.chain.anchor_force_n(&rig.world, End::B).x;
            let got_a = rig.deck.chain.anchor_force_n(&rig.world, End::A).x;
            eprintln!("λ {lambda:.3}: force {got:.2} N (A {got_a:.2}), Ogden·A {want:.2} N");
            assert!(
                (got - want).abs() < 0.02 * want,
                "λ {lambda}: {got} vs {want}"
            );
            assert!(
                (got_a - want).abs() < 0.02 * want,
                "clamp A at λ {lambda}: {got_a}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 6);
}
