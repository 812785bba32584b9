//! The lumped model against the testbed on one scenario: steady-state amplitudes and
//! phases of x1 and x2 from both traces, over the same excitation periods.
//!
//! This module sits above both engines (it runs each through its
//! [`simulate`](crate::lumped::simulate)); neither engine knows the other.

use crate::analysis::cycles::{amplitudes, cycle_bounds};
use crate::analysis::{SteadySettings, SteadyWindow, steady};
use crate::channels;
use crate::engine::RunOptions;
use crate::scenario::Scenario;
use crate::testbed::TestbedError;
use crate::trace::Trace;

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

/// The 3D machine's motion projected on the excitation direction (at β to the deck, in
/// its x–y plane), against the lumped model: Eq. 18 is the machine projected on that
/// line, so these rows show how far the 3D machine departs from it there.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LineComparison {
    /// The excitation direction's angle β to the deck, degrees.
    pub angle_deg: f64,
    /// The main frame's centre of mass along the line against the lumped x1.
    pub x1: SignalComparison,
    /// The floating frame's centre of mass relative to the main frame's, along the line,
    /// against the lumped x2.
    pub x2: SignalComparison,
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
    /// For a 3D testbed (`testbed.x_only: false`): the motion along the excitation line.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub along_excitation: Option<LineComparison>,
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
    let settings = SteadySettings::of(scenario);
    let a = &settings.analysis;
    let omega = settings.omega_rad_s;
    let period = settings.period_s();
    let missing = |e: steady::MissingChannel| TestbedError::Invalid {
        file: "<trace>".into(),
        field: e.0,
        value: String::new(),
        reason: "the trace has no such channel".into(),
    };
    let bl = cycle_bounds(&lumped.time_s, period);
    let bt = cycle_bounds(&testbed.time_s, period);
    let n = bl.len().min(bt.len());
    let (bl, bt) = (&bl[..n], &bt[..n]);
    let wl = steady::window_over(&settings, lumped, bl).map_err(missing)?;
    let wt = steady::window_over(&settings, testbed, bt).map_err(missing)?;
    let first = wl.first_cycle.max(wt.first_cycle).min(n.saturating_sub(1));
    let common = SteadyWindow {
        first_cycle: first,
        cycles: n - first,
        settled: wl.settled && wt.settled,
        start_s: first as f64 * period,
    };
    let signal_of = |tb: &Trace, name: &str| -> Result<SignalComparison, TestbedError> {
        let over_common = |trace: &Trace, bounds| -> Result<_, TestbedError> {
            let x = channel(trace, name)?;
            Ok(amplitudes(
                &trace.time_s,
                x,
                bounds,
                &common,
                omega,
                a.amplitude,
            ))
        };
        let (l, t) = (over_common(lumped, bl)?, over_common(tb, bt)?);
        Ok(SignalComparison {
            lumped_amplitude_m: l.steady_mean,
            testbed_amplitude_m: t.steady_mean,
            lumped_phase_deg: l.phase_lag_deg,
            testbed_phase_deg: t.phase_lag_deg,
        })
    };
    let along_excitation = match (scenario.testbed.x_only, along_line(scenario, testbed)) {
        (false, Some(line)) => Some(LineComparison {
            angle_deg: scenario.testbed.frames_3d.exciter.angle_deg,
            x1: signal_of(&line, channels::X1)?,
            x2: signal_of(&line, channels::X2)?,
        }),
        _ => None,
    };
    Ok(Comparison {
        omega_rad_s: omega,
        x1: signal_of(testbed, channels::X1)?,
        x2: signal_of(testbed, channels::X2)?,
        first_steady_cycle: common.first_cycle,
        steady_cycles: common.cycles,
        settled: common.settled,
        along_excitation,
    })
}

/// A 3D trace's centre-of-mass displacements projected on the excitation direction, as
/// a trace with channels x1 (main frame) and x2 (floating relative to main); `None`
/// when the trace has no 3D channels.
fn along_line(scenario: &Scenario, testbed: &Trace) -> Option<Trace> {
    let beta = scenario.testbed.frames_3d.exciter.angle_deg.to_radians();
    let (c, s) = (beta.cos(), beta.sin());
    let [mx, my, fx, fy] =
        ["main_x_m", "main_y_m", "floating_x_m", "floating_y_m"].map(|n| testbed.channel(n));
    let (mx, my, fx, fy) = (mx?, my?, fx?, fy?);
    let mut line = Trace::new(&[(channels::X1, "m"), (channels::X2, "m")]);
    line.reserve(testbed.len());
    for (i, &t) in testbed.time_s.iter().enumerate() {
        let x1 = mx[i] * c + my[i] * s;
        let x2 = (fx[i] - mx[i]) * c + (fy[i] - my[i]) * s;
        line.push(t, &[x1, x2]);
    }
    Some(line)
}

/// Run the lumped model and the testbed on `scenario` and compare them.
pub fn compare(scenario: &Scenario) -> Result<Comparison, TestbedError> {
    let testbed = crate::testbed::simulate(scenario, RunOptions::default())?
        .completed()?
        .trace;
    let lumped = lumped_trace(scenario)?;
    compare_traces(scenario, &lumped, &testbed)
}

fn lumped_trace(scenario: &Scenario) -> Result<Trace, TestbedError> {
    Ok(crate::lumped::simulate(scenario, RunOptions::default())?
        .completed()?
        .trace)
}
