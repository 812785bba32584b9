//! The lumped model against the testbed on one scenario: steady-state amplitudes and
//! phases of x1 and x2 from both traces, over the same excitation periods.

use crate::analysis::SteadyWindow;
use crate::analysis::cycles::{amplitudes, cycle_bounds, per_cycle, steady_window};
use crate::engine::RunOptions;
use crate::scenario::Scenario;
use crate::trace::Trace;

use super::{TestbedError, channels};

/// One signal (x1 or x2) in both engines.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SignalComparison {
    /// Steady mean per-cycle amplitude of the lumped model, m (scenario convention).
    pub lumped_amplitude_m: f64,
    /// The same from the testbed, m.
    pub testbed_amplitude_m: f64,
    /// Phase lag of the fundamental against cos(ωt), lumped model, degrees.
    pub lumped_phase_deg: f64,
    /// The same from the testbed, degrees.
    pub testbed_phase_deg: f64,
}

impl SignalComparison {
    /// (testbed − lumped)/lumped amplitude difference in percent.
    pub fn amplitude_diff_pct(&self) -> f64 {
        100.0 * (self.testbed_amplitude_m - self.lumped_amplitude_m) / self.lumped_amplitude_m
    }

    /// Testbed minus lumped phase, wrapped to (−180°, 180°].
    pub fn phase_diff_deg(&self) -> f64 {
        let d = (self.testbed_phase_deg - self.lumped_phase_deg).rem_euclid(360.0);
        if d > 180.0 { d - 360.0 } else { d }
    }

    /// Whether both differences are within the tolerances.
    pub fn within(&self, tolerance_pct: f64, tolerance_deg: f64) -> bool {
        self.amplitude_diff_pct().abs() <= tolerance_pct
            && self.phase_diff_deg().abs() <= tolerance_deg
    }
}

/// The comparison of x1 and x2.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Comparison {
    /// Excitation frequency, rad/s.
    pub omega_rad_s: f64,
    /// x1, main frame.
    pub x1: SignalComparison,
    /// x2, floating frame relative to main frame.
    pub x2: SignalComparison,
    /// First excitation period of the common steady window.
    pub first_steady_cycle: usize,
    /// Number of periods compared.
    pub steady_cycles: usize,
    /// Whether both runs met the settle criterion.
    pub settled: bool,
}

impl Comparison {
    /// Whether x1 and x2 are both within the tolerances.
    pub fn within(&self, tolerance_pct: f64, tolerance_deg: f64) -> bool {
        self.x1.within(tolerance_pct, tolerance_deg) && self.x2.within(tolerance_pct, tolerance_deg)
    }
}

fn channel<'a>(trace: &'a Trace, name: &str) -> Result<&'a [f64], TestbedError> {
    trace.channel(name).ok_or_else(|| TestbedError::Invalid {
        file: "<trace>".into(),
        field: name.into(),
        value: String::new(),
        reason: "the trace has no such channel".into(),
    })
}

/// Compare two traces of `scenario` (channels `x1_m`, `x2_m` in both), over the
/// periods where both are steady by the scenario's analysis settings (judged on x2).
pub fn compare_traces(
    scenario: &Scenario,
    lumped: &Trace,
    testbed: &Trace,
) -> Result<Comparison, TestbedError> {
    let a = &scenario.analysis;
    let omega = scenario.machine.exciter.omega_rad_s;
    let period = scenario.period_s();
    let bl = cycle_bounds(&lumped.time_s, period);
    let bt = cycle_bounds(&testbed.time_s, period);
    let n = bl.len().min(bt.len());
    let (bl, bt) = (&bl[..n], &bt[..n]);
    let window = |tr: &Trace, b: &[(usize, usize)]| -> Result<SteadyWindow, TestbedError> {
        let per = per_cycle(channel(tr, channels::X2)?, b, a.amplitude);
        Ok(steady_window(
            &per,
            a.settle_tolerance,
            a.min_steady_cycles as usize,
            period,
        ))
    };
    let (wl, wt) = (window(lumped, bl)?, window(testbed, bt)?);
    let first = wl.first_cycle.max(wt.first_cycle).min(n.saturating_sub(1));
    let common = SteadyWindow {
        first_cycle: first,
        cycles: n - first,
        settled: wl.settled && wt.settled,
        start_s: first as f64 * period,
    };
    let signal = |name: &str| -> Result<SignalComparison, TestbedError> {
        let l = amplitudes(
            &lumped.time_s,
            channel(lumped, name)?,
            bl,
            &common,
            omega,
            a.amplitude,
        );
        let t = amplitudes(
            &testbed.time_s,
            channel(testbed, name)?,
            bt,
            &common,
            omega,
            a.amplitude,
        );
        Ok(SignalComparison {
            lumped_amplitude_m: l.steady_mean,
            testbed_amplitude_m: t.steady_mean,
            lumped_phase_deg: l.phase_lag_deg,
            testbed_phase_deg: t.phase_lag_deg,
        })
    };
    Ok(Comparison {
        omega_rad_s: omega,
        x1: signal(channels::X1)?,
        x2: signal(channels::X2)?,
        first_steady_cycle: common.first_cycle,
        steady_cycles: common.cycles,
        settled: common.settled,
    })
}

/// Run the lumped model and the testbed on `scenario` and compare them.
pub fn compare(scenario: &Scenario) -> Result<Comparison, TestbedError> {
    let testbed = super::simulate(scenario, RunOptions::default())?.trace;
    let lumped = lumped_trace(scenario)?;
    compare_traces(scenario, &lumped, &testbed)
}

fn lumped_trace(scenario: &Scenario) -> Result<Trace, TestbedError> {
    Ok(crate::lumped::simulate(scenario, RunOptions::default())?.trace)
}

/// Steady-state amplitudes and phases of one trace (x1, x2).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SteadyAmplitudes {
    /// Steady mean per-cycle amplitude of x1, m (scenario convention).
    pub x1_amplitude_m: f64,
    /// Steady mean per-cycle amplitude of x2, m.
    pub x2_amplitude_m: f64,
    /// Phase lag of x1's fundamental against cos(ωt), degrees.
    pub x1_phase_deg: f64,
    /// Phase lag of x2's fundamental, degrees.
    pub x2_phase_deg: f64,
    /// Periods averaged.
    pub steady_cycles: usize,
    /// Whether the settle criterion was met (else the last half of the run is used).
    pub settled: bool,
}

/// The steady state of a testbed (or lumped) trace by the scenario's analysis settings.
pub fn steady_amplitudes(
    scenario: &Scenario,
    trace: &Trace,
) -> Result<SteadyAmplitudes, TestbedError> {
    let a = &scenario.analysis;
    let omega = scenario.machine.exciter.omega_rad_s;
    let period = scenario.period_s();
    let bounds = cycle_bounds(&trace.time_s, period);
    let x1 = channel(trace, channels::X1)?;
    let x2 = channel(trace, channels::X2)?;
    let w = steady_window(
        &per_cycle(x2, &bounds, a.amplitude),
        a.settle_tolerance,
        a.min_steady_cycles as usize,
        period,
    );
    let a1 = amplitudes(&trace.time_s, x1, &bounds, &w, omega, a.amplitude);
    let a2 = amplitudes(&trace.time_s, x2, &bounds, &w, omega, a.amplitude);
    Ok(SteadyAmplitudes {
        x1_amplitude_m: a1.steady_mean,
        x2_amplitude_m: a2.steady_mean,
        x1_phase_deg: a1.phase_lag_deg,
        x2_phase_deg: a2.phase_lag_deg,
        steady_cycles: w.cycles,
        settled: w.settled,
    })
}
