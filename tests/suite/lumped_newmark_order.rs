//! Contract: the lumped model's Newmark scheme (average acceleration) is second order.
//! On the linear machine (friction and fractional force off, x0 fixed) the steady
//! phasors of x1 and x2, fitted over whole periods, approach the closed-form response
//! (`flipflow::reference`) with errors that shrink ≈4× per halving of dt: the observed
//! order log2(e(dt)/e(dt/2)) lies within 2 ± 0.02 at dt = T/64, T/128, T/256.

use crate::common;

use flipflow::analysis::cycles::harmonic;
use flipflow::engine::RunOptions;
use flipflow::lumped::simulate;
use flipflow::reference::Harmonic;
use flipflow::scenario::{Scenario, X0Policy};
use flipflow::spring::polynomial;

const X0_MM: f64 = 9.58;
/// Band around the theoretical order 2. Measured: x1 1.994 / 1.999, x2 1.994 / 1.998
/// (errors 1.0e-2 → 6.5e-4 on x1, 1.2e-2 → 7.8e-4 on x2); the band is 3× the largest
/// deviation.
const ORDER_BAND: f64 = 0.02;

fn linear(steps_per_period: u32) -> Scenario {
    let mut s = Scenario::default();
    s.machine.shear_springs.friction.enabled = false;
    s.machine.shear_springs.viscous.enabled = false;
    s.machine.shear_springs.x0_policy = X0Policy::Fixed { x0_mm: X0_MM };
    // ζ ≈ 0.03 on the relative mode: the free transient decays as e^(−1.9 t), to
    // ~1e-9 of the response by t = 11 s, below the integration error at T/256.
    s.machine.panel.damping_n_s_per_m = 5000.0;
    s.solver.steps_per_period = steps_per_period;
    s.solver.duration_s = 13.0;
    s.validate().unwrap();
    s
}

/// Relative phasor errors of x1 and x2 against the closed form, over the last 20
/// whole periods.
fn errors(steps_per_period: u32) -> [f64; 2] {
    let s = linear(steps_per_period);
    let m = &s.machine;
    let k_e = polynomial::stiffness_n_per_m(&m.shear_springs.elastic_poly, X0_MM * 1e-3);
    let exact = common::linear_two_dof(&s, k_e)
        .phasors(m.exciter.force_amplitude_n(), m.exciter.omega_rad_s);
    let tr = simulate(&s, RunOptions::default()).unwrap().trace;
    let n = 20 * steps_per_period as usize;
    let i0 = tr.len() - 1 - n;
    let w = m.exciter.omega_rad_s;
    let mut e = [0.0; 2];
    for (k, name) in ["x1_m", "x2_m"].iter().enumerate() {
        let (amplitude, lag_deg) = harmonic(
            &tr.time_s[i0..i0 + n],
            &tr.channel(name).unwrap()[i0..i0 + n],
            w,
        );
        let got = Harmonic { amplitude, lag_deg }.phasor();
        e[k] = (got - exact[k]).norm() / exact[k].norm();
    }
    e
}

#[test]
fn errors_shrink_fourfold_per_halving_of_dt() {
    let e: Vec<[f64; 2]> = [64, 128, 256].map(errors).to_vec();
    for k in 0..2 {
        let orders: Vec<f64> = e.windows(2).map(|p| (p[0][k] / p[1][k]).log2()).collect();
        let msg = format!(
            "x{}: errors {:.3e} / {:.3e} / {:.3e} at T/64, T/128, T/256, orders {:.3} / {:.3}",
            k + 1,
            e[0][k],
            e[1][k],
            e[2][k],
            orders[0],
            orders[1]
        );
        eprintln!("{msg}");
        assert!(e[0][k] > 1e-6, "the coarsest error is measurable: {msg}");
        for p in orders {
            assert!((p - 2.0).abs() < ORDER_BAND, "{msg}");
        }
    }
}
