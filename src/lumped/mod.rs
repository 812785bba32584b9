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

use crate::analysis::{self, CycleAmplitudes, Motion, SteadyWindow};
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
    /// The solution blew up.
    #[error(
        "the simulation diverged at t = {time_s:.6} s (x1 = {x1_m:.3e} m, x2 = {x2_m:.3e} m); check masses, stiffnesses and the excitation"
    )]
    Diverged {
        /// Simulated time, s.
        time_s: f64,
        /// x1, m.
        x1_m: f64,
        /// x2, m.
        x2_m: f64,
    },
    /// A search (calibration) found no answer.
    #[error("{0}")]
    Search(String),
}

pub use crate::engine::Detail;

/// Steady-state results of a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SteadyState {
    /// The steady window (from the x2 per-cycle amplitudes).
    pub window: SteadyWindow,
    /// x1 amplitudes, m.
    pub x1: CycleAmplitudes,
    /// x2 amplitudes, m.
    pub x2: CycleAmplitudes,
    /// Motion class and complexity of x2.
    pub motion: Motion,
    /// Excitation force amplitude F0, N.
    pub f0_n: f64,
    /// Excitation frequency, rad/s.
    pub omega_rad_s: f64,
}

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

/// Trace channel names and units, in order, for [`Detail::Full`].
pub const FULL_CHANNELS: [(&str, &str); 11] = [
    ("x1_m", "m"),
    ("x2_m", "m"),
    ("v1_m_s", "m/s"),
    ("v2_m_s", "m/s"),
    ("exciter_force_n", "N"),
    ("rss_elastic_force_n", "N"),
    ("rss_friction_force_n", "N"),
    ("rss_viscous_force_n", "N"),
    ("panel_force_n", "N"),
    ("support_force_n", "N"),
    ("rss_x0_m", "m"),
];

/// Simulate a validated scenario under `options` (duration, stop flag, observer, trace
/// detail).
pub fn simulate(s: &Scenario, mut options: RunOptions) -> Result<LumpedRun, LumpedError> {
    let detail = options.detail;
    let mut model = LumpedModel::new(s)?;
    let dt = model.dt_s();
    let n_steps = (options.duration_or(s.solver.duration_s) / dt).round() as u64;
    let channels: &[(&str, &str)] = match detail {
        Detail::Full => &FULL_CHANNELS,
        Detail::Motion => &FULL_CHANNELS[..4],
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
    };
    record(&model, &mut trace);
    let mut end = RunEnd::Completed;
    let mut lp = options.step_loop(n_steps, dt);
    for i in 0..n_steps {
        if lp.stopped() {
            end = RunEnd::Interrupted;
            break;
        }
        model.step()?;
        record(&model, &mut trace);
        lp.tick(i + 1);
    }
    let steady = analyse(s, &trace, dt);
    Ok(LumpedRun { trace, steady, end })
}

/// Steady-state reduction of a trace with channels `x1_m`, `x2_m`, `v2_m_s`.
pub fn analyse(s: &Scenario, trace: &Trace, dt_s: f64) -> SteadyState {
    let period = s.period_s();
    let omega = s.machine.exciter.omega_rad_s;
    let conv = s.analysis.amplitude;
    let x1 = trace.channel("x1_m").expect("x1 channel");
    let x2 = trace.channel("x2_m").expect("x2 channel");
    let v2 = trace.channel("v2_m_s").expect("v2 channel");
    let bounds = analysis::cycles::cycle_bounds(&trace.time_s, period);
    let per2 = analysis::cycles::per_cycle(x2, &bounds, conv);
    let window = analysis::cycles::steady_window(
        &per2,
        s.analysis.settle_tolerance,
        s.analysis.min_steady_cycles as usize,
        period,
    );
    let a1 = analysis::cycles::amplitudes(&trace.time_s, x1, &bounds, &window, omega, conv);
    let a2 = analysis::cycles::amplitudes(&trace.time_s, x2, &bounds, &window, omega, conv);
    // Poincaré samples from the later half of the steady window: the settle criterion
    // bounds the amplitude drift, not the phase drift, which is largest early on.
    let poincare_from = window.first_cycle + window.cycles / 2;
    let starts: Vec<usize> = bounds[poincare_from.min(bounds.len())..]
        .iter()
        .map(|b| b.0)
        .collect();
    let samples = match (bounds.get(window.first_cycle), bounds.last()) {
        (Some(a), Some(b)) => a.0..b.1,
        _ => 0..0,
    };
    let motion = analysis::complexity::classify(
        x2,
        v2,
        &starts,
        samples,
        omega,
        dt_s,
        a2.steady_mean / conv.factor(),
    );
    SteadyState {
        window,
        x1: a1,
        x2: a2,
        motion,
        f0_n: s.machine.exciter.force_amplitude_n(),
        omega_rad_s: omega,
    }
}
