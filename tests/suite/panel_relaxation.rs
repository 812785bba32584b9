//! Step stretch of the bare panel: the end force relaxes by the Prony function g_R(t)
//! (Eq. 7) within 2 %. The reference is computed here independently: the hereditary
//! integral F(t) = A ∫ g_R(t − s) dP(λ(s)) evaluated by fine quadrature of the
//! prescribed clamp motion (a 20 ms smooth ramp, slow against the chain's 220 Hz axial mode, then held).

use flipflow::material::{PronySeries, PronyTerm};
use flipflow::panel::{End, IdentificationRig, IdentifyConfig, PanelChainConfig};
use rapier3d_f64::prelude::Vector;

fn ramp(t: f64, ramp_s: f64) -> f64 {
    let f = (t / ramp_s).min(1.0);
    f - (std::f64::consts::TAU * f).sin() / std::f64::consts::TAU
}

fn check(prony: Vec<PronyTerm>, hold_s: f64) {
    let mut panel = PanelChainConfig::default();
    panel.material.prony = prony.clone();
    let cfg = IdentifyConfig::default();
    let mut rig = IdentificationRig::new(&panel, &cfg, &Default::default(), 0).expect("rig");
    rig.world.gravity = Vector::ZERO;
    let model = panel.material.hyperelastic.build();
    let area = panel.cross_section_m2();
    let (l, ramp_s, stretch) = (panel.length_m, 20e-3, 0.1);
    let series = PronySeries::new(prony);
    let p_of = |t: f64| model.planar_nominal_stress_pa(1.0 + stretch * ramp(t, ramp_s)) * area;
    // Reference: Stieltjes sum of g_R(t − s) dF_e(s) over the ramp (F_e is constant
    // afterwards).
    let reference = |t: f64| {
        let n = 20_000;
        let ds = ramp_s / n as f64;
        (0..n)
            .map(|i| {
                let s = (i as f64 + 0.5) * ds;
                series.g_r(t - s) * (p_of(s + 0.5 * ds) - p_of(s - 0.5 * ds))
            })
            .sum::<f64>()
    };
    let dt = cfg.dt_s;
    let steps = ((ramp_s + hold_s) / dt).round() as usize;
    let f_end = p_of(ramp_s);
    let mut worst = 0.0_f64;
    for i in 1..=steps {
        let t = i as f64 * dt;
        rig.step(stretch * l * ramp(t, ramp_s));
        if t > 2.0 * ramp_s && i % 500 == 0 {
            let got = -rig.deck.chain.anchor_force_n(&rig.world, End::B).x;
            let want = reference(t);
            worst = worst.max((got - want).abs() / f_end);
            assert!(
                (got - want).abs() < 0.02 * f_end,
                "t {t}: {got} vs {want} (g_R {})",
                series.g_r(t)
            );
        }
    }
    // The check is meaningful: the force did relax by more than the tolerance.
    let relaxed = 1.0 - reference(ramp_s + hold_s) / f_end;
    eprintln!("relaxed by {relaxed:.4}, worst error {worst:.5} of F");
    assert!(relaxed > 0.05, "relaxed only {relaxed}");
}

#[test]
fn step_stretch_relaxes_by_prony_with_short_times() {
    // Table 2's g_i with relaxation times short enough to watch in a test.
    check(
        vec![
            PronyTerm {
                g: 0.173,
                tau_s: 0.05,
            },
            PronyTerm {
                g: 0.127,
                tau_s: 0.4,
            },
        ],
        1.0,
    );
}
