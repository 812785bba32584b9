//! Time-integration and analysis settings of a scenario.

use serde::{Deserialize, Serialize};

use super::ScenarioError;

/// Fewest time steps per excitation period accepted: below this the Newmark
/// solution's period error and the fractional-derivative discretisation error grow
/// past the amplitudes' reporting precision.
pub const MIN_STEPS_PER_PERIOD: f64 = 50.0;

/// Time integration settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Solver {
    /// Time steps per excitation period; dt = 2π/(ω·steps). Used unless `dt_s` is set.
    pub steps_per_period: u32,
    /// A fixed time step in s, overriding `steps_per_period` when set.
    pub dt_s: Option<f64>,
    /// Simulated duration in s.
    pub duration_s: f64,
    /// Newton convergence: displacement correction below this, in m.
    pub newton_tol_m: f64,
    /// Newton iteration limit per step.
    pub max_newton_iterations: u32,
    /// Samples per excitation period that `flipflow lumped` writes to its trace files
    /// (`lumped.csv`, `lumped.mcap`) and plots: every ⌊steps per period / this⌋-th
    /// step, and the last step. The analysis (amplitudes, phases, motion class) always
    /// uses every step. Set it to `steps_per_period` (or pass `--every-step`) to write
    /// every step.
    pub output_samples_per_period: u32,
}

impl Default for Solver {
    fn default() -> Self {
        Self {
            steps_per_period: 512,
            dt_s: None,
            duration_s: 6.0,
            newton_tol_m: 1e-12,
            max_newton_iterations: 40,
            output_samples_per_period: 64,
        }
    }
}

impl Solver {
    /// The time step in s at excitation frequency `omega_rad_s`.
    pub fn dt_s(&self, omega_rad_s: f64) -> f64 {
        self.dt_s
            .unwrap_or(std::f64::consts::TAU / omega_rad_s / self.steps_per_period as f64)
    }

    /// Steps between two samples of the trace files at `omega_rad_s` (at least 1).
    pub fn output_decimation(&self, omega_rad_s: f64) -> usize {
        let steps_per_period = std::f64::consts::TAU / omega_rad_s / self.dt_s(omega_rad_s);
        ((steps_per_period / self.output_samples_per_period.max(1) as f64 + 1e-9).floor() as usize)
            .max(1)
    }

    pub(super) fn validate(
        &self,
        omega_rad_s: f64,
        v: &dyn Fn(&str, f64, &str) -> ScenarioError,
    ) -> Result<(), ScenarioError> {
        let period = std::f64::consts::TAU / omega_rad_s;
        if let Some(dt) = self.dt_s {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(v("solver.dt_s", dt, "the time step must be positive"));
            }
            if period / dt < MIN_STEPS_PER_PERIOD {
                return Err(v(
                    "solver.dt_s",
                    dt,
                    &format!(
                        "gives {:.1} steps per excitation period; at least {MIN_STEPS_PER_PERIOD} are needed (use dt_s <= {:.3e})",
                        period / dt,
                        period / MIN_STEPS_PER_PERIOD
                    ),
                ));
            }
        } else if (self.steps_per_period as f64) < MIN_STEPS_PER_PERIOD {
            return Err(v(
                "solver.steps_per_period",
                self.steps_per_period as f64,
                &format!("at least {MIN_STEPS_PER_PERIOD} steps per excitation period are needed"),
            ));
        }
        if !(self.duration_s.is_finite() && self.duration_s > 0.0) {
            return Err(v(
                "solver.duration_s",
                self.duration_s,
                "the duration must be positive",
            ));
        }
        if self.duration_s < 4.0 * period {
            return Err(v(
                "solver.duration_s",
                self.duration_s,
                &format!(
                    "shorter than 4 excitation periods ({:.3} s): no steady state can be found",
                    4.0 * period
                ),
            ));
        }
        if !(self.newton_tol_m.is_finite() && self.newton_tol_m > 0.0) {
            return Err(v(
                "solver.newton_tol_m",
                self.newton_tol_m,
                "must be positive",
            ));
        }
        if self.max_newton_iterations == 0 {
            return Err(v("solver.max_newton_iterations", 0.0, "must be at least 1"));
        }
        if self.output_samples_per_period == 0 {
            return Err(v(
                "solver.output_samples_per_period",
                0.0,
                "must be at least 1 (the default 64 writes every 8th step at 512 steps per period)",
            ));
        }
        Ok(())
    }
}

/// Which amplitude is reported (the paper does not say which it uses).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum AmplitudeConvention {
    /// Half the peak-to-peak excursion within each period.
    #[default]
    ZeroToPeak,
    /// The full peak-to-peak excursion within each period.
    PeakToPeak,
}

impl AmplitudeConvention {
    /// The factor applied to half the peak-to-peak excursion.
    pub fn factor(self) -> f64 {
        match self {
            AmplitudeConvention::ZeroToPeak => 1.0,
            AmplitudeConvention::PeakToPeak => 2.0,
        }
    }
}

/// Steady-state detection and amplitude settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Analysis {
    /// Amplitude convention.
    pub amplitude: AmplitudeConvention,
    /// Steady from the first cycle after which every per-cycle amplitude differs from
    /// the last cycle's by less than this fraction.
    pub settle_tolerance: f64,
    /// Fewest steady cycles averaged; with fewer the run is reported as not settled
    /// and the last half of the cycles is used.
    pub min_steady_cycles: u32,
}

impl Default for Analysis {
    fn default() -> Self {
        Self {
            amplitude: AmplitudeConvention::ZeroToPeak,
            settle_tolerance: 1e-3,
            min_steady_cycles: 8,
        }
    }
}

impl Analysis {
    pub(super) fn validate(
        &self,
        v: &dyn Fn(&str, f64, &str) -> ScenarioError,
    ) -> Result<(), ScenarioError> {
        if !(self.settle_tolerance.is_finite() && self.settle_tolerance > 0.0) {
            return Err(v(
                "analysis.settle_tolerance",
                self.settle_tolerance,
                "must be positive",
            ));
        }
        if self.min_steady_cycles == 0 {
            return Err(v("analysis.min_steady_cycles", 0.0, "must be at least 1"));
        }
        Ok(())
    }
}
