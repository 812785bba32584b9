//! Regression: a run that settles to a period-1 orbit while its phase is still
//! drifting early in the steady window must be classified period-1. (The §4.1
//! combined case, peak-to-peak reading, was once reported quasi-periodic because the
//! Poincaré section included the early, drifting cycles; over 20 s its per-cycle
//! amplitude is constant to 1e-5.)

use flipflow::analysis::MotionClass;
use flipflow::engine::RunOptions;
use flipflow::lumped::simulate;
use flipflow::scenario::{AmplitudeConvention, Scenario};

#[test]
fn settled_orbit_with_early_phase_drift_is_period_one() {
    let mut s = Scenario::default();
    s.analysis.amplitude = AmplitudeConvention::PeakToPeak;
    s.machine.exciter.eccentricity_m = 9.683_382e-3;
    s.machine.shear_springs.stiffness_scale = 1.05;
    s.machine.main_frame.mass_kg *= 1.05;
    s.machine.floating_frame.mass_kg *= 1.15;
    let run = simulate(&s, RunOptions::default()).unwrap();
    assert!(run.steady.window.settled);
    assert_eq!(run.steady.motion.class, MotionClass::Periodic(1));
    assert_eq!(run.steady.motion.complexity, 1);
}
