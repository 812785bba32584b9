//! Contract: the tangent that `ShearSpring::trial` returns — elastic, Berg friction and
//! fractional viscous parts together, the ∂F/∂x the lumped model's Newton iterations
//! use — is the derivative of the trial force: against central finite differences at
//! random trial points after random histories (harmonic strokes with both fractional
//! methods and both x0 policies), on both sides of the last committed point.

use crate::common;

use flipflow::scenario::{FractionalMethod, ShearSprings, X0Policy};
use flipflow::spring::ShearSpring;
use proptest::prelude::*;

/// Cases (each a history of up to 600 steps).
const CASES: u32 = 400;

#[test]
fn trial_tangent_is_the_derivative_of_the_trial_force() {
    common::check(
        "spring_tangent",
        CASES,
        (
            (0.5e-3..20e-3f64, 0.0..6.3f64, 30usize..600),
            any::<bool>(),
            any::<bool>(),
            prop_oneof![-3e-3..-1e-6f64, 1e-6..3e-3f64],
        ),
        |((amplitude, phase, steps), gl, fixed, offset)| {
            let omega = 70.0;
            let period = std::f64::consts::TAU / omega;
            let dt = period / 200.0;
            let mut cfg = ShearSprings::default();
            cfg.viscous.method = if gl {
                FractionalMethod::GrunwaldLetnikov
            } else {
                FractionalMethod::SumOfExponentials
            };
            if fixed {
                cfg.x0_policy = X0Policy::Fixed { x0_mm: 9.58 };
            }
            let mut spring =
                ShearSpring::new(&flipflow::engine::spring_params(&cfg), dt, period).unwrap();
            let mut x = 0.0;
            for i in 1..=steps {
                x = amplitude * (omega * i as f64 * dt + phase).sin();
                spring.commit(x);
            }
            // A trial point away from the last committed one, where the friction
            // branch switches (a kink the derivative does not cross).
            let xt = x + offset;
            let h = 1e-9_f64.min(offset.abs() / 4.0);
            let f = |y: f64| spring.trial(y).total_n();
            let fd = (f(xt + h) - f(xt - h)) / (2.0 * h);
            let t = spring.trial(xt).tangent_n_per_m;
            prop_assert!(
                (fd - t).abs() <= 1e-6 * t.abs() + 1e-3,
                "x {:e} m, trial {:e} m: tangent {} N/m vs FD {} N/m",
                x,
                xt,
                t,
                fd
            );
            Ok(())
        },
    );
}
