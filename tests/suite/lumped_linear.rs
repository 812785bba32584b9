//! Contract: with friction and the fractional term off and k_e constant, Eq. 18 is a
//! linear 2-DOF system, and the steady amplitudes of the Newmark solution equal the
//! closed-form frequency response X = (K − ω²M + iωC)⁻¹ F within 0.1 %.

use flipflow::engine::RunOptions;
use flipflow::lumped::simulate;
use flipflow::scenario::{Scenario, X0Policy};
use flipflow::spring::polynomial;

/// |X1|, |X2| and phase lags (degrees) of the linear system, solved with complex 2×2
/// Cramer's rule.
fn closed_form(s: &Scenario, k_e_n_per_m: f64) -> ([f64; 2], [f64; 2]) {
    let m = &s.machine;
    let (m1, m2) = (m.main_frame.mass_kg, m.floating_frame.mass_kg);
    let w = m.exciter.omega_rad_s;
    let f0 = m.exciter.force_amplitude_n();
    let k2 = m.panel.stiffness_n_per_m + m.shear_springs.count as f64 * k_e_n_per_m;
    // Z = K − ω²M + iωC as (re, im) pairs.
    let z11 = (
        m.support.stiffness_n_per_m - w * w * (m1 + m2),
        w * m.support.damping_n_s_per_m,
    );
    let z12 = (-w * w * m2, 0.0);
    let z22 = (k2 - w * w * m2, w * m.panel.damping_n_s_per_m);
    let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let div = |a: (f64, f64), b: (f64, f64)| {
        let d = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
    };
    let det = {
        let a = mul(z11, z22);
        let b = mul(z12, z12);
        (a.0 - b.0, a.1 - b.1)
    };
    let x1 = div(mul((f0, 0.0), z22), det);
    let x2 = div(mul((-f0, 0.0), z12), det);
    let abs = |c: (f64, f64)| (c.0 * c.0 + c.1 * c.1).sqrt();
    // x = Re(X e^{iωt}) = |X| cos(ωt + arg X): the lag is −arg X.
    let lag = |c: (f64, f64)| (-c.1.atan2(c.0)).to_degrees();
    ([abs(x1), abs(x2)], [lag(x1), lag(x2)])
}

fn linear_scenario(omega: f64) -> Scenario {
    let mut s = Scenario::default();
    s.machine.exciter.omega_rad_s = omega;
    s.machine.shear_springs.friction.enabled = false;
    s.machine.shear_springs.viscous.enabled = false;
    s.machine.shear_springs.x0_policy = X0Policy::Fixed { x0_mm: 9.58 };
    // Damping on the relative coordinate so the free transient has died out within
    // the run: ζ ≈ 0.03, time constant ≈ 0.5 s, run 8 s.
    s.machine.panel.damping_n_s_per_m = 5000.0;
    s.solver.duration_s = 8.0;
    s.analysis.settle_tolerance = 1e-5;
    s.validate().unwrap();
    s
}

#[test]
fn linear_system_matches_closed_form_frequency_response() {
    for omega in [40.0, 70.0, 100.0] {
        let s = linear_scenario(omega);
        let k_e = polynomial::stiffness_n_per_m(&s.machine.shear_springs.elastic_poly, 9.58e-3);
        let (amp, lag) = closed_form(&s, k_e);
        let run = simulate(&s, RunOptions::default()).unwrap();
        let st = &run.steady;
        assert!(st.window.settled, "ω = {omega}: not settled");
        for (name, got, want) in [
            ("x1", st.x1.steady_mean, amp[0]),
            ("x2", st.x2.steady_mean, amp[1]),
        ] {
            let rel = (got - want).abs() / want;
            assert!(
                rel < 1e-3,
                "ω = {omega}: {name} {got:e} vs closed form {want:e} (rel {rel:e})"
            );
        }
        for (name, got, want) in [
            ("x1", st.x1.phase_lag_deg, lag[0]),
            ("x2", st.x2.phase_lag_deg, lag[1]),
        ] {
            let d = (got - want + 540.0).rem_euclid(360.0) - 180.0;
            assert!(d.abs() < 0.5, "ω = {omega}: {name} phase {got} vs {want}");
        }
    }
}
