//! Calibration of the exciter eccentricity r, which the paper does not give: the r
//! for which the steady x2 amplitude equals a target (the paper's 9.58 mm at
//! 70 rad/s with the loaded panel).
//!
//! x2 grows monotonically with F0 = m·r·ω² but not linearly (k_e depends on x0), so
//! the search starts with proportional updates r ← r·target/x2(r) and finishes with
//! secant steps.

use crate::scenario::Scenario;

use super::{LumpedError, simulate};

/// Relative accuracy of the calibrated amplitude.
pub const CALIBRATION_TOLERANCE: f64 = 1e-5;
/// Iteration limit.
pub const MAX_ITERATIONS: usize = 40;

/// Result of a calibration.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Calibration {
    /// The eccentricity found, m.
    pub eccentricity_m: f64,
    /// The exciter force amplitude F0 = m·r·ω² there, N.
    pub f0_n: f64,
    /// The x2 amplitude reached, m.
    pub x2_m: f64,
    /// Simulations used.
    pub evaluations: usize,
}

fn x2_at(s: &Scenario, r: f64) -> Result<f64, LumpedError> {
    let mut s = s.clone();
    s.machine.exciter.eccentricity_m = r;
    Ok(simulate(&s, crate::engine::RunOptions::motion())?
        .completed()?
        .steady
        .x2
        .steady_mean)
}

/// Find r such that the steady x2 amplitude (the scenario's convention) is `target_m`.
pub fn calibrate_eccentricity(s: &Scenario, target_m: f64) -> Result<Calibration, LumpedError> {
    if !(target_m.is_finite() && target_m > 0.0) {
        return Err(LumpedError::Search(format!(
            "--target-x2-mm must be positive, got {} mm",
            target_m * 1e3
        )));
    }
    let mut r0 = if s.machine.exciter.eccentricity_m > 0.0 {
        s.machine.exciter.eccentricity_m
    } else {
        1e-2
    };
    let mut y0 = x2_at(s, r0)?;
    let mut evaluations = 1;
    let mut r1 = r0 * target_m / y0;
    let mut y1 = x2_at(s, r1)?;
    evaluations += 1;
    while evaluations < MAX_ITERATIONS {
        if (y1 - target_m).abs() <= CALIBRATION_TOLERANCE * target_m {
            let mut at = s.machine.exciter.clone();
            at.eccentricity_m = r1;
            return Ok(Calibration {
                eccentricity_m: r1,
                f0_n: at.force_amplitude_n(),
                x2_m: y1,
                evaluations,
            });
        }
        let slope = (y1 - y0) / (r1 - r0);
        let r2 = if slope.is_finite() && slope > 0.0 {
            r1 + (target_m - y1) / slope
        } else {
            r1 * target_m / y1
        };
        let r2 = r2.clamp(0.2 * r1, 5.0 * r1);
        (r0, y0) = (r1, y1);
        r1 = r2;
        y1 = x2_at(s, r1)?;
        evaluations += 1;
    }
    Err(LumpedError::Search(format!(
        "calibration did not reach {:.4} mm within {MAX_ITERATIONS} simulations (last r = {r1:.6e} m gave {:.4} mm); the amplitude may not be reachable at this ω",
        target_m * 1e3,
        y1 * 1e3
    )))
}
