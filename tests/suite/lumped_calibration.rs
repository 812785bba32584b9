//! Contract: running at the calibrated eccentricity gives the target x2 within 0.1 %,
//! in both amplitude conventions.

use flipflow::engine::RunOptions;
use flipflow::lumped::calibrate::calibrate_eccentricity;
use flipflow::lumped::simulate;
use flipflow::scenario::{AmplitudeConvention, Scenario};

#[test]
fn calibration_round_trip() {
    for (conv, target) in [
        (AmplitudeConvention::ZeroToPeak, 9.58e-3),
        (AmplitudeConvention::PeakToPeak, 12.0e-3),
    ] {
        let mut s = Scenario::default();
        s.analysis.amplitude = conv;
        s.machine.exciter.eccentricity_m = 5e-3;
        let c = calibrate_eccentricity(&s, target).unwrap();
        s.machine.exciter.eccentricity_m = c.eccentricity_m;
        let x2 = simulate(&s, RunOptions::default())
            .unwrap()
            .steady
            .x2
            .steady_mean;
        assert!(
            (x2 - target).abs() / target < 1e-3,
            "{conv:?}: {x2:e} vs {target:e}"
        );
        let f0 = s.machine.exciter.force_amplitude_n();
        assert!((c.f0_n - f0).abs() < 1e-9 * f0);
    }
}
