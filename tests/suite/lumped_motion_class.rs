//! Regression: a run that settles to a period-1 orbit while its phase is still
//! drifting early in the steady window must be classified period-1. (The §4.1
//! combined case, peak-to-peak reading, was once reported quasi-periodic because the
//! Poincaré section included the early, drifting cycles; over 20 s its per-cycle
//! amplitude is constant to 1e-5.) The case is built as `flipflow paper` builds it:
//! r calibrated to the paper's baseline x2 in the peak-to-peak reading, then the
//! "all three" overrides of `lumped::cases`.

use flipflow::analysis::MotionClass;
use flipflow::engine::RunOptions;
use flipflow::lumped::calibrate::calibrate_eccentricity;
use flipflow::lumped::cases::{PAPER_BASELINE_X2_MM, case_overrides};
use flipflow::lumped::simulate;
use flipflow::scenario::{AmplitudeConvention, Scenario};

#[test]
fn settled_orbit_with_early_phase_drift_is_period_one() {
    let mut s = Scenario::default();
    s.analysis.amplitude = AmplitudeConvention::PeakToPeak;
    s.machine.exciter.eccentricity_m = calibrate_eccentricity(&s, PAPER_BASELINE_X2_MM * 1e-3)
        .unwrap()
        .eccentricity_m;
    // The README's table gives r = 9.683 mm for this reading.
    assert!(
        (s.machine.exciter.eccentricity_m - 9.683e-3).abs() < 0.5e-6,
        "r = {:e} m",
        s.machine.exciter.eccentricity_m
    );
    let (name, overrides, _, _) = case_overrides(&s).pop().unwrap();
    assert_eq!(name, "all three");
    s.apply_overrides(&overrides).unwrap();
    let run = simulate(&s, RunOptions::default()).unwrap();
    assert!(run.steady.window.settled);
    assert_eq!(run.steady.motion.class, MotionClass::Periodic(1));
    assert_eq!(run.steady.motion.complexity, 1);
}
