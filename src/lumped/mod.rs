//! The lumped two-degree-of-freedom machine of Eq. 18: simulation, steady state,
//! frequency sweeps, calibration of the eccentricity and the paper's §4.1 cases.
//!
//! [`simulate`] runs a scenario with [`LumpedModel`] (implicit Newmark + Newton, see
//! [`model`]) and reduces the trace with [`crate::analysis`] into a [`SteadyState`].

pub mod bench;
pub mod calibrate;
pub mod cases;
pub mod model;
pub mod sweep;

pub use cases::{PaperCase, PaperCases, paper_cases};
pub use model::{Forces, LumpedModel, State};

use crate::analysis;
use crate::engine::{RunEnd, RunOptions};
use crate::scenario::Scenario;
use crate::spring::SpringError;
use crate::trace::Trace;

/// Errors of a lumped simulation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LumpedError {
    /// The spring parameters are not physical.
    #[error(transparent)]
    Spring(#[from] SpringError),
    /// Newton iterations did not converge.
    #[error(
        "Newton iterations did not converge at t = {time_s:.6} s after {iterations} iterations (last correction {correction_m:.3e} m); reduce the time step (solver.steps_per_period) or raise solver.max_newton_iterations"
    )]
    NewtonFailed {
        /// Simulated time, s.
        time_s: f64,
        /// Iterations made.
        iterations: u32,
        /// Size of the last correction, m.
        correction_m: f64,
    },
    /// The solution blew up (the watchdog's finding; [`simulate`] reports it as
    /// [`RunEnd::Diverged`] and [`LumpedRun::completed`] turns it back into this).
    #[error("{0}")]
    Diverged(crate::watchdog::Divergence),
    /// A search (calibration) found no answer.
    #[error("{0}")]
    Search(String),
}

pub use crate::engine::Detail;

pub use crate::analysis::SteadyState;

/// A finished lumped run.
#[derive(Debug, Clone)]
pub struct LumpedRun {
    /// The time history.
    pub trace: Trace,
    /// Its steady-state reduction (of the steps that ran, when interrupted).
    pub steady: SteadyState,
    /// Whether every step ran.
    pub end: RunEnd,
}

impl LumpedRun {
    /// This run if every step ran or it was stopped by its stop flag; its divergence
    /// as [`LumpedError::Diverged`] if the watchdog ended it. For callers that use the
    /// steady state (sweeps, calibration, optimisation).
    pub fn completed(self) -> Result<Self, LumpedError> {
        match self.end {
            RunEnd::Diverged(d) => Err(LumpedError::Diverged(d)),
            _ => Ok(self),
        }
    }
}

/// Simulate a validated scenario under `options` (duration, stop flag, observer, trace
/// detail). A run the watchdog stops ends with [`RunEnd::Diverged`] and the trace up
/// to the last good step (see [`LumpedRun::completed`]).
pub fn simulate(s: &Scenario, options: RunOptions) -> Result<LumpedRun, LumpedError> {
    simulate_with_rows(s, options, &mut |_, _| {})
}

/// [`simulate`], handing every row of the trace to `on_row` (time, then one value per
/// channel) as it is recorded, so a caller can write it while the run goes on (see
/// [`crate::trace_files`]).
pub fn simulate_with_rows(
    s: &Scenario,
    mut options: RunOptions,
    on_row: &mut dyn FnMut(f64, &[f64]),
) -> Result<LumpedRun, LumpedError> {
    let detail = options.detail;
    let mut model = LumpedModel::new(s)?;
    let dt = model.dt_s();
    let n_steps = (options.duration_or(s.solver.duration_s) / dt).round() as u64;
    let channels: &[(&str, &str)] = match detail {
        Detail::Full => &crate::channels::ALL,
        Detail::Motion => crate::channels::MOTION,
    };
    let mut trace = Trace::new(channels);
    trace.reserve(n_steps as usize + 1);
    let mut row = vec![0.0; channels.len()];
    let mut record = |m: &LumpedModel, trace: &mut Trace| {
        let st = m.state();
        row[..4].copy_from_slice(&[st.x[0], st.x[1], st.v[0], st.v[1]]);
        if detail == Detail::Full {
            let f = m.forces();
            row[4..].copy_from_slice(&[
                f.exciter_n,
                f.springs.elastic_n,
                f.springs.friction_n,
                f.springs.viscous_n,
                f.panel_n,
                f.support_n,
                m.spring().x0_m(),
            ]);
        }
        trace.push(st.t_s, &row);
        on_row(st.t_s, &row);
    };
    record(&model, &mut trace);
    let mut end = RunEnd::Completed;
    let mut lp = options.step_loop(n_steps, dt);
    for i in 0..n_steps {
        if lp.stopped() {
            end = RunEnd::Interrupted;
            break;
        }
        match model.step() {
            Ok(()) => {}
            Err(LumpedError::Diverged(d)) => {
                end = RunEnd::Diverged(d);
                break;
            }
            Err(e) => return Err(e),
        }
        record(&model, &mut trace);
        lp.tick(i + 1);
    }
    let steady = analyse(s, &trace);
    Ok(LumpedRun { trace, steady, end })
}

/// Steady-state reduction of a lumped trace by the scenario's analysis settings
/// ([`analysis::steady_state`]).
pub fn analyse(s: &Scenario, trace: &Trace) -> SteadyState {
    analysis::steady_state(&analysis::SteadySettings::of(s), trace)
        .expect("a lumped trace has the motion channels")
}
