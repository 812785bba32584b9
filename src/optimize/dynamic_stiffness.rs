//! Dynamic stiffness of one rubber shear spring against amplitude (Fig. 19): the
//! spring alone is driven harmonically, `x = X·sin(ωt)`, and Eq. 10 is applied to its
//! steady force–displacement loops,
//!
//! `K = (1/n) Σ (F_max,i − F_min,i) / (X_max,i − X_min,i)`   (Eq. 10).
//!
//! The spring is the scenario's, with its x0 policy: under `PreviousPeriod` x0 becomes
//! the drive amplitude X after the first period, so the elastic part contributes
//! k_e(X) and friction and the fractional damper add their loop-widening share.
//!
//! ## References
//! - Paper Eq. 10, §3.5 (the RSS model), Fig. 19.

use crate::analysis::{cycles, hysteresis};
use crate::scenario::ShearSprings;
use crate::spring::{ShearSpring, SpringError};

/// Periods driven before loops are measured (x0 settles after one period; the
/// Berg friction memory and the fractional history after a few).
pub const SETTLING_PERIODS: usize = 3;
/// Periods whose loops are averaged.
pub const MEASURED_PERIODS: usize = 3;
/// Time steps per period of the drive.
pub const STEPS_PER_PERIOD: usize = 512;

/// One point of the stiffness curve.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StiffnessPoint {
    /// Drive amplitude X, m.
    pub amplitude_m: f64,
    /// Dynamic stiffness K of one spring (Eq. 10), N/m.
    pub stiffness_n_per_m: f64,
}

/// K of one spring `springs` driven at `omega_rad_s` with each amplitude in
/// `amplitudes_m`.
pub fn dynamic_stiffness_curve(
    springs: &ShearSprings,
    omega_rad_s: f64,
    amplitudes_m: &[f64],
) -> Result<Vec<StiffnessPoint>, SpringError> {
    let period = std::f64::consts::TAU / omega_rad_s;
    let dt = period / STEPS_PER_PERIOD as f64;
    let n_periods = SETTLING_PERIODS + MEASURED_PERIODS;
    let n_steps = n_periods * STEPS_PER_PERIOD;
    amplitudes_m
        .iter()
        .map(|&amplitude_m| {
            let mut spring = ShearSpring::new(&crate::engine::spring_params(springs), dt, period)?;
            let mut t = Vec::with_capacity(n_steps + 1);
            let mut x = Vec::with_capacity(n_steps + 1);
            let mut f = Vec::with_capacity(n_steps + 1);
            for i in 0..=n_steps {
                let ti = i as f64 * dt;
                let xi = amplitude_m * (omega_rad_s * ti).sin();
                let force = spring.commit(xi);
                t.push(ti);
                x.push(xi);
                f.push(force.total_n());
            }
            let bounds = cycles::cycle_bounds(&t, period);
            let loops = &bounds[SETTLING_PERIODS.min(bounds.len())..];
            Ok(StiffnessPoint {
                amplitude_m,
                stiffness_n_per_m: hysteresis::analyse(&x, &f, loops).stiffness_n_per_m,
            })
        })
        .collect()
}
