//! Frequency sweeps: steady-state amplitudes against ω with F0 = m·r·ω² (Fig. 13).
//!
//! Points are independent simulations, run in parallel with rayon (across runs, not
//! within one: see docs/architecture.md on threads).

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use crate::analysis::MotionClass;
use crate::scenario::Scenario;

use super::{LumpedError, simulate};

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SweepPoint {
    /// Excitation frequency, rad/s.
    pub omega_rad_s: f64,
    /// Exciter force amplitude F0 = m·r·ω², N.
    pub f0_n: f64,
    /// Steady-state x1 amplitude, m.
    pub x1_m: f64,
    /// Steady-state x2 amplitude, m.
    pub x2_m: f64,
    /// x1 phase lag behind the excitation, degrees.
    pub x1_phase_deg: f64,
    /// x2 phase lag behind the excitation, degrees.
    pub x2_phase_deg: f64,
    /// Whether the steady state was reached.
    pub settled: bool,
    /// Motion class of x2.
    pub motion: MotionClass,
    /// Motion complexity N.
    pub complexity: usize,
}

/// Run `base` at every ω of `omegas` in parallel; `on_done` is called after each point.
pub fn sweep(
    base: &Scenario,
    omegas: &[f64],
    on_done: &(dyn Fn() + Sync),
) -> Result<Vec<SweepPoint>, LumpedError> {
    Ok(sweep_with(base, omegas, None, on_done)?
        .into_iter()
        .flatten()
        .collect())
}

/// [`sweep`] that `stop` can end early: the points not run (not started, or stopped
/// part-way) are `None`, the others are what [`sweep`] gives. Points are collected in
/// the order of `omegas`, so the result does not depend on the number of threads.
pub fn sweep_with(
    base: &Scenario,
    omegas: &[f64],
    stop: Option<&AtomicBool>,
    on_done: &(dyn Fn() + Sync),
) -> Result<Vec<Option<SweepPoint>>, LumpedError> {
    omegas
        .par_iter()
        .map(|&w| {
            if stop.is_some_and(|f| f.load(Ordering::Relaxed)) {
                return Ok(None);
            }
            let mut s = base.clone();
            s.machine.exciter.omega_rad_s = w;
            let mut options = crate::engine::RunOptions::motion();
            options.stop = stop;
            let run = simulate(&s, options)?.completed()?;
            if run.end != crate::engine::RunEnd::Completed {
                return Ok(None);
            }
            on_done();
            let st = run.steady;
            Ok(Some(SweepPoint {
                omega_rad_s: w,
                f0_n: s.machine.exciter.force_amplitude_n(),
                x1_m: st.x1.steady_mean,
                x2_m: st.x2.steady_mean,
                x1_phase_deg: st.x1.phase_lag_deg,
                x2_phase_deg: st.x2.phase_lag_deg,
                settled: st.window.settled,
                motion: st.motion.class,
                complexity: st.motion.complexity,
            }))
        })
        .collect()
}
