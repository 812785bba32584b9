//! The per-panel load and the machine: a screen run's mean particle count on each
//! panel, through the identification's fits ([`crate::panel::FitFile`]) to each
//! panel's Kelvin–Voigt element k_ez(n_i), c_dz(n_i) (Eqs. 14–17), and the lumped
//! model (Eq. 18) with the sum of those elements beside the testbed's frame amplitudes
//! over the screen's steady window (`flipflow screen --identification FILE`,
//! docs/screen.md).
//!
//! The deck's panels all hang between the two frames (clamp A on the main frame,
//! clamp B on the floating one), so their elements act in parallel between x1 and x2:
//! the lumped element is Σ_i k_ez(n_i) and Σ_i c_dz(n_i), times
//! `testbed.panel_chain_copies` (the deck's forces are applied to the frames that
//! many times). The mass of Eq. 16 follows the identification's rule
//! ([`FitFile::mass_kg`]).
//!
//! Like [`crate::compare`], this sits above the engines: it takes a finished
//! [`ScreenRun`] and runs [`crate::lumped::simulate`].

use serde::Serialize;

use crate::analysis::SteadySettings;
use crate::analysis::cycles::{self, CycleAmplitudes, SteadyWindow};
use crate::engine::RunOptions;
use crate::lumped;
use crate::panel::FitFile;
use crate::scenario::Scenario;
use crate::screen_deck::ScreenReport;
use crate::trace::Trace;

/// One panel's element.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PanelElement {
    /// Panel index from the feed end.
    pub panel: usize,
    /// Mean particle count on it over the screen's window, n_i.
    pub mean_count: f64,
    /// k_ez(n_i), N/m (Eq. 14).
    pub stiffness_n_per_m: f64,
    /// D(n_i) (Eq. 17).
    pub loss_factor: f64,
    /// The mass m of Eq. 16, kg.
    pub mass_kg: f64,
    /// c_dz(n_i) = 2 D √(k_ez m), N·s/m (Eq. 16).
    pub damping_n_s_per_m: f64,
    /// Whether n_i lies outside the identified counts (the fit extrapolates).
    pub outside_fit: bool,
}

/// Steady amplitudes of x1 and x2 of one engine.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameAmplitudes {
    /// Start of the periods reduced, s.
    pub from_s: f64,
    /// End of the periods reduced, s.
    pub to_s: f64,
    /// Excitation periods reduced.
    pub cycles: usize,
    /// Whether the window is steady (the screen's test for the testbed, the
    /// scenario's settle criterion on x2 for the lumped model).
    pub settled: bool,
    /// x1: mean per-cycle amplitude (the scenario's convention), m.
    pub x1_m: f64,
    /// x2: mean per-cycle amplitude, m.
    pub x2_m: f64,
    /// x1's fundamental at ω over those periods, m.
    pub x1_fundamental_m: f64,
    /// x2's fundamental at ω, m.
    pub x2_fundamental_m: f64,
    /// x1's phase lag against cos ωt, degrees.
    pub x1_phase_lag_deg: f64,
    /// x2's phase lag against cos ωt, degrees.
    pub x2_phase_lag_deg: f64,
}

impl FrameAmplitudes {
    fn of(
        window: &SteadyWindow,
        bounds: &[(usize, usize)],
        x1: CycleAmplitudes,
        x2: CycleAmplitudes,
        t: &[f64],
    ) -> Self {
        let (from_s, to_s) = match (bounds.get(window.first_cycle), bounds.last()) {
            (Some(a), Some(b)) if window.cycles > 0 => (t[a.0], t[b.1]),
            _ => (f64::NAN, f64::NAN),
        };
        Self {
            from_s,
            to_s,
            cycles: window.cycles,
            settled: window.settled,
            x1_m: x1.steady_mean,
            x2_m: x2.steady_mean,
            x1_fundamental_m: x1.fundamental,
            x2_fundamental_m: x2.fundamental,
            x1_phase_lag_deg: x1.phase_lag_deg,
            x2_phase_lag_deg: x2.phase_lag_deg,
        }
    }
}

/// The per-panel load and the machine of one screen run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MachineLoad {
    /// The fit file read.
    pub fit_file: String,
    /// The identified panel's mount stretch and drive frequency (rad/s), and the
    /// deck's: where they differ the fit describes another panel (the summary says so).
    pub fit_mount_stretch: f64,
    /// See `fit_mount_stretch`.
    pub fit_omega_rad_s: f64,
    /// The deck's `panel_chain.mount_stretch`.
    pub deck_mount_stretch: f64,
    /// The deck's `machine.exciter.omega_rad_s`.
    pub deck_omega_rad_s: f64,
    /// Each panel's element.
    pub panels: Vec<PanelElement>,
    /// `testbed.panel_chain_copies`.
    pub copies: u32,
    /// The lumped element: copies × Σ_i k_ez(n_i), N/m.
    pub stiffness_n_per_m: f64,
    /// copies × Σ_i c_dz(n_i), N·s/m.
    pub damping_n_s_per_m: f64,
    /// The testbed's frames over the screen's steady window.
    pub testbed: FrameAmplitudes,
    /// Simulated duration of the lumped run (the screen run's), s.
    pub lumped_duration_s: f64,
    /// The lumped model with that element (None: it did not run, see `lumped_error`).
    pub lumped: Option<FrameAmplitudes>,
    /// Why the lumped model did not run, if it did not.
    pub lumped_error: Option<String>,
}

/// Each panel's element from the mean counts of `report` and the fits `fit`, and their
/// sum times `copies`: (elements, k, c).
pub fn panel_elements(
    report: &ScreenReport,
    fit: &FitFile,
    copies: u32,
) -> (Vec<PanelElement>, f64, f64) {
    let (lo, hi) = fit.count_range();
    let panels: Vec<PanelElement> = report
        .panels
        .iter()
        .map(|p| {
            let n = p.mean_count;
            PanelElement {
                panel: p.panel,
                mean_count: n,
                stiffness_n_per_m: fit.stiffness_n_per_m(n),
                loss_factor: fit.loss_factor(n),
                mass_kg: fit.mass_kg(n),
                damping_n_s_per_m: fit.damping_n_s_per_m(n),
                outside_fit: n < lo as f64 || n > hi as f64,
            }
        })
        .collect();
    let c = copies as f64;
    let k = c * panels.iter().map(|p| p.stiffness_n_per_m).sum::<f64>();
    let d = c * panels.iter().map(|p| p.damping_n_s_per_m).sum::<f64>();
    (panels, k, d)
}

/// The amplitudes of x1 and x2 of the frames' `trace` of `scenario` over the whole
/// excitation periods within `from_s..to_s` (`settled`: whether that window is
/// steady): per-cycle amplitudes by the scenario's convention and the fundamental at
/// ω ([`cycles::amplitudes`], the reduction of [`crate::analysis::steady`]).
pub fn frame_amplitudes(
    scenario: &Scenario,
    trace: &Trace,
    from_s: f64,
    to_s: f64,
    settled: bool,
) -> FrameAmplitudes {
    let settings = SteadySettings::of(scenario);
    let period = settings.period_s();
    let eps = 1e-9 * period;
    let all = cycles::cycle_bounds(&trace.time_s, period);
    let bounds: Vec<(usize, usize)> = all
        .into_iter()
        .filter(|&(a, b)| trace.time_s[a] >= from_s - eps && trace.time_s[b] <= to_s + eps)
        .collect();
    let window = SteadyWindow {
        first_cycle: 0,
        cycles: bounds.len(),
        settled,
        start_s: bounds.first().map_or(from_s, |b| trace.time_s[b.0]),
    };
    let channel = |name| {
        trace
            .channel(name)
            .expect("the frames' trace has x1 and x2")
    };
    let (x1, x2) = (channel(crate::channels::X1), channel(crate::channels::X2));
    let conv = settings.analysis.amplitude;
    let omega = settings.omega_rad_s;
    let a1 = cycles::amplitudes(&trace.time_s, x1, &bounds, &window, omega, conv);
    let a2 = cycles::amplitudes(&trace.time_s, x2, &bounds, &window, omega, conv);
    FrameAmplitudes::of(&window, &bounds, a1, a2, &trace.time_s)
}

/// The scenario of the lumped run: `scenario` with the panel element (k, c), enabled,
/// and `duration_s`.
pub fn lumped_scenario(scenario: &Scenario, k: f64, c: f64, duration_s: f64) -> Scenario {
    let mut s = scenario.clone();
    s.machine.panel.enabled = true;
    s.machine.panel.stiffness_n_per_m = k;
    s.machine.panel.damping_n_s_per_m = c;
    s.solver.duration_s = duration_s;
    s
}

/// The per-panel load and the machine of a screen run of `scenario` (its report
/// `report` and frames' trace `trace`, `duration_s` simulated) with the fits `fit`
/// read from `fit_file`. A lumped model that cannot run (an element that is not
/// physical, Newton's failure, a divergence) is reported in `lumped_error`, so the
/// screen run's own outputs are written whatever it does.
pub fn machine_load(
    scenario: &Scenario,
    report: &ScreenReport,
    trace: &Trace,
    duration_s: f64,
    fit: &FitFile,
    fit_file: &str,
) -> MachineLoad {
    let copies = scenario.testbed.panel_chain_copies;
    let (panels, k, c) = panel_elements(report, fit, copies);
    let w = &report.window;
    let testbed = frame_amplitudes(scenario, trace, w.from_s, w.to_s, w.settled);
    let s = lumped_scenario(scenario, k, c, duration_s);
    let (lumped, lumped_error) = match s.validate() {
        Err(e) => (None, Some(e.to_string())),
        Ok(()) => match lumped::simulate(&s, RunOptions::for_duration(duration_s))
            .and_then(|r| r.completed())
        {
            Err(e) => (None, Some(e.to_string())),
            Ok(run) => {
                let st = &run.steady;
                let period = SteadySettings::of(&s).period_s();
                let bounds = cycles::cycle_bounds(&run.trace.time_s, period);
                let a = FrameAmplitudes::of(
                    &st.window,
                    &bounds,
                    st.x1.clone(),
                    st.x2.clone(),
                    &run.trace.time_s,
                );
                (Some(a), None)
            }
        },
    };
    MachineLoad {
        fit_file: fit_file.into(),
        fit_mount_stretch: fit.mount_stretch,
        fit_omega_rad_s: fit.omega_rad_s,
        deck_mount_stretch: scenario
            .panel_chain
            .as_ref()
            .map_or(f64::NAN, |p| p.mount_stretch),
        deck_omega_rad_s: scenario.machine.exciter.omega_rad_s,
        panels,
        copies,
        stiffness_n_per_m: k,
        damping_n_s_per_m: c,
        testbed,
        lumped_duration_s: duration_s,
        lumped,
        lumped_error,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_amplitudes_take_the_whole_periods_inside_the_window() {
        let s = Scenario::default();
        let omega = s.machine.exciter.omega_rad_s;
        let period = std::f64::consts::TAU / omega;
        let dt = period / 200.0;
        let mut trace = Trace::new(&crate::channels::ALL);
        let mut row = vec![0.0; crate::channels::ALL.len()];
        // x1 grows by half after 1 s: a window after it sees only the later amplitude.
        for i in 0..=(2.0 / dt) as usize {
            let t = i as f64 * dt;
            let a1 = if t < 1.0 { 1e-3 } else { 1.5e-3 };
            row[0] = a1 * (omega * t).cos();
            row[1] = 9e-3 * (omega * t - 0.5).cos();
            trace.push(t, &row);
        }
        let a = frame_amplitudes(&s, &trace, 1.05, 1.95, true);
        let whole = ((1.95 / period).floor() - (1.05 / period).ceil()) as usize;
        assert_eq!(a.cycles, whole);
        assert!(a.from_s >= 1.05 && a.to_s <= 1.95 + 1e-9);
        assert!(
            (a.x1_fundamental_m - 1.5e-3).abs() < 1e-9,
            "{}",
            a.x1_fundamental_m
        );
        assert!((a.x2_fundamental_m - 9e-3).abs() < 1e-9);
        assert!((a.x2_phase_lag_deg - 0.5f64.to_degrees()).abs() < 1e-6);
        assert!((a.x1_m - 1.5e-3).abs() < 1.5e-3 * 1e-3, "{}", a.x1_m);
    }
}
