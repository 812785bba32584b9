//! [`TestbedConfig`]: the settings of the rapier testbed that the lumped model does
//! not have (time step, geometry, locked axes, display rates, length unit).

use serde::{Deserialize, Serialize};

use super::Frames3d;

/// Default time steps per excitation period. dt = 2π/(ω·2048) ≈ 4.4e-5 s at 70 rad/s,
/// so dt·ω_max stays below 0.01 for the stiffest element (support springs
/// √(k1/m1) ≈ 30 rad/s, shear-spring bank √(24·k_e/μ) ≈ 70 rad/s): the explicit
/// force update is then far inside symplectic Euler's stability limit (dt·ω < 2) and
/// its phase error (about ω·dt/2) is below 0.2°.
pub const DEFAULT_STEPS_PER_PERIOD: u32 = 2048;

/// Fewest time steps per excitation period the testbed accepts, from
/// `testbed.steps_per_period` or `testbed.dt_s` alike: the explicit force update's
/// phase error is about ω·dt/2, 2.8° at 64 steps (1.8 steps per period, dt 0.05 s at
/// 70 rad/s, grows the frames to metres).
pub const MIN_TESTBED_STEPS_PER_PERIOD: u32 = 64;

/// Testbed settings, the `testbed` field of a scenario. Every field has a default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TestbedConfig {
    /// Time steps per excitation period; dt = 2π/(ω·steps). Used unless `dt_s` is set.
    pub steps_per_period: u32,
    /// A fixed rapier time step in s, overriding `steps_per_period` when set.
    pub dt_s: Option<f64>,
    /// Lock every degree of freedom except x translation (`LockedAxes`), which makes
    /// the world exactly Eq. 18. `false`: both frames free in six degrees of freedom,
    /// every element at its mount points ([`Frames3d`], the `frames_3d` block).
    pub x_only: bool,
    /// The three-dimensional machine (used when `x_only` is false): deck inclination,
    /// inertia, element mounts, exciter direction, named points (docs/machine_3d.md).
    pub frames_3d: Frames3d,
    /// Rapier's `IntegrationParameters::length_unit` in m: the scale of contact
    /// tolerances. 1 m suits the frames; set it near the particle size with particles.
    pub length_unit_m: f64,
    /// Rapier solver iterations (substeps) per step of the frames' world: must be 1.
    /// Rapier applies a constant external force in every substep and integrates
    /// positions after each, so with N substeps the explicit force generators gain
    /// energy (amplification determinant 1 + (N−1)/(2N)·(ω dt)² per step; measured at
    /// N = 4, dt 2e-4: x1 +12 %, x2 +10 %). A loaded machine's panel and particles run
    /// in a world of their own (`deck_solver_substeps`).
    pub solver_iterations: u32,
    /// Samples per excitation period kept in the in-memory trace (the one analysed
    /// and compared): every ⌊steps per period / this⌋-th step, at least every step.
    /// 512 matches the lumped model's default time step.
    pub trace_samples_per_period: u32,
    /// Rate of the 3D scene and transforms in the recording, Hz: the k-th message is
    /// the first step at or after k / rate (exact on average; at most one per step).
    pub display_rate_hz: f64,
    /// Rate of the numeric topics (`/trace`, `/plot`, a deck's `/deck`) in the
    /// recording, Hz, on the same time grid as `display_rate_hz`.
    pub numeric_rate_hz: f64,
    /// Main frame box size (x along the deck, y normal, z across), m.
    pub main_frame_size_m: [f64; 3],
    /// Floating frame box size, m.
    pub floating_frame_size_m: [f64; 3],
    /// Rest position of the floating frame's centre relative to the main frame's, m.
    pub floating_frame_offset_m: [f64; 3],
    /// With a `panel_chain`: how many identical loaded panels the simulated one stands
    /// for. Its forces on the frames are multiplied by this (1: the paper's single
    /// panel element k_ez, c_dz).
    pub panel_chain_copies: u32,
    /// With a `panel_chain`: rapier solver substeps of the deck's world (the panel and
    /// particles). Unset: the fewest whose substep samples the deck's contact frequency
    /// at least twice per period (`dem::MAX_SUBSTEP_CONTACT_PERIODS`; 3 at dt 4e-4 s
    /// with the paper's 4.5 mm spheres, 5 with 3 mm ones); fewer are refused. The
    /// chain's stiffness does not depend on it (its tensions are solved exactly,
    /// docs/machine.md).
    pub deck_solver_substeps: Option<u32>,
    /// With a `panel_chain`: the deck's contact softness frequency as a multiple of the
    /// particles' Hertz frequency (`dem::particle_integration_parameters`); 1 by default.
    /// With the earlier joint-motor chain (dt 2e-4 s, 4 substeps) a few 9 mm spheres
    /// squeezed through the 8 mm apertures at 1 (4 of 267 in 4 s) and 3 was the
    /// default; with the chain's tensions solved exactly none did in five 4 s runs
    /// (docs/machine.md). The cost is the same.
    pub deck_contact_frequency_scale: f64,
}

impl Default for TestbedConfig {
    fn default() -> Self {
        Self {
            steps_per_period: DEFAULT_STEPS_PER_PERIOD,
            dt_s: None,
            x_only: true,
            frames_3d: Frames3d::default(),
            length_unit_m: 1.0,
            solver_iterations: 1,
            trace_samples_per_period: 512,
            display_rate_hz: 100.0,
            numeric_rate_hz: 1000.0,
            // A plausible screen: a 3 m deck, 2 m wide; the main frame's side plates
            // and crossbeams are lumped into one box, the floating frame sits inside.
            main_frame_size_m: [3.2, 1.0, 2.2],
            floating_frame_size_m: [3.0, 0.3, 2.0],
            floating_frame_offset_m: [0.0, 0.75, 0.0],
            panel_chain_copies: 1,
            deck_solver_substeps: None,
            deck_contact_frequency_scale: 1.0,
        }
    }
}

impl TestbedConfig {
    /// The rapier time step in s at excitation frequency `omega_rad_s`.
    pub fn dt_s(&self, omega_rad_s: f64) -> f64 {
        self.dt_s
            .unwrap_or(std::f64::consts::TAU / omega_rad_s / self.steps_per_period as f64)
    }

    /// Check the settings; `v(field, value, reason)` builds the error.
    pub fn validate<E>(&self, omega_rad_s: f64, v: &dyn Fn(&str, f64, &str) -> E) -> Result<(), E> {
        let dt = self.dt_s(omega_rad_s);
        if !(dt.is_finite() && dt > 0.0) {
            return Err(v("testbed.dt_s", dt, "the time step must be positive"));
        }
        let min = MIN_TESTBED_STEPS_PER_PERIOD as f64;
        if self.dt_s.is_none() && (self.steps_per_period as f64) < min {
            return Err(v(
                "testbed.steps_per_period",
                self.steps_per_period as f64,
                &format!(
                    "the explicit force update needs at least {MIN_TESTBED_STEPS_PER_PERIOD} steps per \
                     excitation period (set testbed.steps_per_period={MIN_TESTBED_STEPS_PER_PERIOD} or more)"
                ),
            ));
        }
        let period = std::f64::consts::TAU / omega_rad_s;
        if self.dt_s.is_some() && period / dt < min * (1.0 - 1e-9) {
            return Err(v(
                "testbed.dt_s",
                dt,
                &format!(
                    "gives {:.1} steps per excitation period of {period:.4e} s; the explicit \
                     force update needs at least {MIN_TESTBED_STEPS_PER_PERIOD} (use testbed.dt_s <= {:.3e})",
                    period / dt,
                    period / min
                ),
            ));
        }
        if !self.x_only {
            self.frames_3d.validate(v)?;
        }
        let positive = [
            (
                "testbed.deck_contact_frequency_scale",
                self.deck_contact_frequency_scale,
            ),
            ("testbed.length_unit_m", self.length_unit_m),
            ("testbed.display_rate_hz", self.display_rate_hz),
            ("testbed.numeric_rate_hz", self.numeric_rate_hz),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(v(field, value, "must be positive"));
            }
        }
        if self.trace_samples_per_period == 0 {
            return Err(v(
                "testbed.trace_samples_per_period",
                0.0,
                "must be at least 1",
            ));
        }
        if self.panel_chain_copies == 0 {
            return Err(v(
                "testbed.panel_chain_copies",
                0.0,
                "must be at least 1 (the simulated panel itself)",
            ));
        }
        if self.deck_solver_substeps == Some(0) {
            return Err(v("testbed.deck_solver_substeps", 0.0, "must be at least 1"));
        }
        if self.solver_iterations != 1 {
            return Err(v(
                "testbed.solver_iterations",
                self.solver_iterations as f64,
                "the frames' explicit force generators are symplectic Euler only with one \
                 substep (more gain energy: +10 % on x2 at 4); set testbed.solver_iterations=1 \
                 (a panel deck has its own testbed.deck_solver_substeps)",
            ));
        }
        for (field, size) in [
            ("testbed.main_frame_size_m", self.main_frame_size_m),
            ("testbed.floating_frame_size_m", self.floating_frame_size_m),
        ] {
            if let Some(&bad) = size.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
                return Err(v(field, bad, "every box size must be positive"));
            }
        }
        Ok(())
    }

    /// Steps between two in-memory trace samples at `omega_rad_s` (at least 1).
    pub fn trace_decimation(&self, omega_rad_s: f64) -> u64 {
        let steps_per_period = std::f64::consts::TAU / omega_rad_s / self.dt_s(omega_rad_s);
        ((steps_per_period / self.trace_samples_per_period as f64 + 1e-9).floor() as u64).max(1)
    }

    /// Steps between two samples at `rate_hz` (at least 1).
    pub fn decimation(&self, rate_hz: f64, dt_s: f64) -> u64 {
        ((1.0 / (rate_hz * dt_s)).round() as u64).max(1)
    }
}
