//! Contract: with friction and the fractional term off and k_e constant, Eq. 18 is a
//! linear 2-DOF system, and the steady amplitudes of the Newmark solution equal the
//! closed-form frequency response X = (K − ω²M + iωC)⁻¹ F within 0.1 %.

use crate::common;

use flipflow::engine::RunOptions;
use flipflow::lumped::simulate;
use flipflow::scenario::{Scenario, X0Policy};
use flipflow::spring::polynomial;

/// |X1|, |X2| and phase lags (degrees) of the linear system (`flipflow::reference`).
fn closed_form(s: &Scenario, k_e_n_per_m: f64) -> ([f64; 2], [f64; 2]) {
    let m = &s.machine;
    let [x1, x2] = common::linear_two_dof(s, k_e_n_per_m)
        .response(m.exciter.force_amplitude_n(), m.exciter.omega_rad_s);
    ([x1.amplitude, x2.amplitude], [x1.lag_deg, x2.lag_deg])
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
