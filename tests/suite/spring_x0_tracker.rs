//! Contract of the x0 amplitude tracker (`X0Policy::PreviousPeriod` in
//! `spring::ShearSpring`): driven by a harmonic x2 = c + A_k sin ωt whose amplitude
//! changes from period to period, x0 is `initial_mm` during the first period, then from
//! the first step at or after each period boundary half the peak-to-peak of the period
//! just ended (A_k up to the sampling of the crest, whatever the offset c), clamped to
//! [min_mm, max_mm], held constant within the period, and k_e follows it — also for a
//! step that does not divide the period.

use flipflow::scenario::{ShearSprings, X0Policy};
use flipflow::spring::{ShearSpring, polynomial};

const MIN_MM: f64 = 1.5;
const MAX_MM: f64 = 25.0;
const INITIAL_MM: f64 = 4.0;

fn check(steps_per_period: f64) {
    let omega = 70.0;
    let period = std::f64::consts::TAU / omega;
    let dt = period / steps_per_period;
    let cfg = ShearSprings {
        x0_policy: X0Policy::PreviousPeriod {
            min_mm: MIN_MM,
            max_mm: MAX_MM,
            initial_mm: INITIAL_MM,
        },
        ..Default::default()
    };
    let mut spring = ShearSpring::new(&flipflow::engine::spring_params(&cfg), dt, period).unwrap();
    // Amplitudes per period, mm: in range, above the clamp, below it, in range again.
    let amplitudes_mm = [3.0, 7.0, 12.0, 30.0, 0.8, 9.58, 5.0];
    let offset_m = 2e-3;
    // The first step at or after the start of period k (the step whose commit ends it).
    let boundary = |k: usize| (k as f64 * period / dt - 1e-9).ceil() as usize;
    let steps = boundary(amplitudes_mm.len());
    // The crest of a sine sampled every ω·dt is at least cos(ω·dt/2) of its amplitude.
    let sampling = (omega * dt / 2.0).cos();
    let mut period_of_step = 0;
    let mut expected_m = INITIAL_MM * 1e-3;
    for i in 1..=steps {
        let t = i as f64 * dt;
        // The period this sample belongs to (the boundary sample x = c belongs to both).
        let k = ((t / period) as usize).min(amplitudes_mm.len() - 1);
        let x = offset_m + amplitudes_mm[k] * 1e-3 * (omega * t).sin();
        spring.commit(x);
        if i == boundary(period_of_step + 1) {
            let a_m = amplitudes_mm[period_of_step] * 1e-3;
            let (lo, hi) = (MIN_MM * 1e-3, MAX_MM * 1e-3);
            let x0 = spring.x0_m();
            if a_m > hi {
                assert_eq!(x0, hi, "period {period_of_step}: clamped to max_mm");
            } else if a_m < lo {
                assert_eq!(x0, lo, "period {period_of_step}: clamped to min_mm");
            } else {
                assert!(
                    x0 <= a_m * (1.0 + 1e-12) && x0 >= a_m * sampling * (1.0 - 1e-12),
                    "period {period_of_step}: x0 {x0:e} m for amplitude {a_m:e} m ({steps_per_period} steps per period)"
                );
            }
            expected_m = x0;
            period_of_step += 1;
        }
        assert_eq!(
            spring.x0_m(),
            expected_m,
            "step {i} (period {period_of_step}): x0 held within the period"
        );
        let k_e =
            polynomial::stiffness_n_per_m(&cfg.elastic_poly, expected_m) * cfg.stiffness_scale;
        assert_eq!(spring.elastic_stiffness_n_per_m(), k_e, "step {i}: k_e(x0)");
    }
    assert_eq!(
        period_of_step,
        amplitudes_mm.len(),
        "every boundary was reached"
    );
}

#[test]
fn x0_is_the_previous_periods_half_peak_to_peak_when_dt_divides_the_period() {
    check(400.0);
}

#[test]
fn x0_is_the_previous_periods_half_peak_to_peak_when_dt_does_not_divide_the_period() {
    check(333.7);
}
