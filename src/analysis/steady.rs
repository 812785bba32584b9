//! The steady state of a machine's trace, the one reduction every engine and command
//! uses: the lumped model's summary, `flipflow run`, `compare` and the optimiser all
//! call [`steady_state`].
//!
//! A trace with the channels `x1_m`, `x2_m` and `v2_m_s` ([`crate::channels`]) is cut
//! into excitation periods ([`cycles::cycle_bounds`]); the steady window is judged on
//! x2's per-cycle amplitudes ([`cycles::steady_window`], the scenario's
//! `analysis.settle_tolerance` and `analysis.min_steady_cycles`); x1 and x2 are averaged
//! over it ([`cycles::amplitudes`]) and x2's motion is classified from its Poincaré
//! section and spectrum ([`complexity::classify`]).
//!
//! ## Poincaré section
//! One sample per excitation period, at each period's first sample, taken from the
//! later half of the steady window: the settle criterion bounds the amplitude drift,
//! not the phase drift, which is largest early on. The phase portrait's plotted section
//! ([`SteadyState::poincare_samples`]) uses the same samples.

use super::complexity::{self, Motion};
use super::cycles::{self, CycleAmplitudes, SteadyWindow};
use crate::channels;
use crate::scenario::{Analysis, Scenario};
use crate::trace::Trace;

/// What the steady-state reduction needs to know about the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadySettings {
    /// Excitation frequency ω, rad/s.
    pub omega_rad_s: f64,
    /// The scenario's analysis settings (amplitude convention, settle criterion).
    pub analysis: Analysis,
}

impl SteadySettings {
    /// The settings of `scenario`.
    pub fn of(scenario: &Scenario) -> Self {
        Self {
            omega_rad_s: scenario.machine.exciter.omega_rad_s,
            analysis: scenario.analysis,
        }
    }

    /// Excitation period 2π/ω, s.
    pub fn period_s(&self) -> f64 {
        std::f64::consts::TAU / self.omega_rad_s
    }
}

/// Errors of the reduction: the trace lacks a channel it needs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the trace has no channel {0} (the steady state needs x1_m, x2_m and v2_m_s)")]
pub struct MissingChannel(pub String);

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
    /// Excitation frequency, rad/s.
    pub omega_rad_s: f64,
    /// Trace indices of the Poincaré section (see the module docs).
    #[serde(skip)]
    pub poincare_samples: Vec<usize>,
}

/// The excitation periods of `trace` and its steady window, judged on x2.
pub fn window(
    settings: &SteadySettings,
    trace: &Trace,
) -> Result<(Vec<(usize, usize)>, SteadyWindow), MissingChannel> {
    let bounds = cycles::cycle_bounds(&trace.time_s, settings.period_s());
    let w = window_over(settings, trace, &bounds)?;
    Ok((bounds, w))
}

/// The steady window of `trace` judged on x2 over the periods `bounds` only (a
/// comparison of two traces judges both over the periods they share).
pub fn window_over(
    settings: &SteadySettings,
    trace: &Trace,
    bounds: &[(usize, usize)],
) -> Result<SteadyWindow, MissingChannel> {
    let a = &settings.analysis;
    let x2 = channel(trace, channels::X2)?;
    let per2 = cycles::per_cycle(x2, bounds, a.amplitude);
    Ok(cycles::steady_window(
        &per2,
        a.settle_tolerance,
        a.min_steady_cycles as usize,
        settings.period_s(),
    ))
}

/// The steady state of a machine trace (channels `x1_m`, `x2_m`, `v2_m_s`), by the
/// settings of the scenario that made it.
pub fn steady_state(
    settings: &SteadySettings,
    trace: &Trace,
) -> Result<SteadyState, MissingChannel> {
    let omega = settings.omega_rad_s;
    let conv = settings.analysis.amplitude;
    let x1 = channel(trace, channels::X1)?;
    let x2 = channel(trace, channels::X2)?;
    let v2 = channel(trace, channels::V2)?;
    let (bounds, window) = window(settings, trace)?;
    let a1 = cycles::amplitudes(&trace.time_s, x1, &bounds, &window, omega, conv);
    let a2 = cycles::amplitudes(&trace.time_s, x2, &bounds, &window, omega, conv);
    let poincare_from = window.first_cycle + window.cycles / 2;
    let starts: Vec<usize> = bounds[poincare_from.min(bounds.len())..]
        .iter()
        .map(|b| b.0)
        .collect();
    let samples = match (bounds.get(window.first_cycle), bounds.last()) {
        (Some(a), Some(b)) => a.0..b.1,
        _ => 0..0,
    };
    let dt = match trace.time_s.as_slice() {
        [t0, t1, ..] => t1 - t0,
        _ => settings.period_s(),
    };
    let motion = complexity::classify(
        x2,
        v2,
        &starts,
        samples,
        omega,
        dt,
        a2.steady_mean / conv.factor(),
    );
    Ok(SteadyState {
        window,
        x1: a1,
        x2: a2,
        motion,
        omega_rad_s: omega,
        poincare_samples: starts,
    })
}

fn channel<'a>(trace: &'a Trace, name: &str) -> Result<&'a [f64], MissingChannel> {
    trace
        .channel(name)
        .ok_or_else(|| MissingChannel(name.to_string()))
}
