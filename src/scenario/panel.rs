//! [`PanelChainConfig`] and [`IdentifyConfig`]: the `panel_chain` and `identify` blocks
//! of a scenario, with their defaults (the paper's §3.2 panel, Tables 1–2) and checks.

use serde::{Deserialize, Serialize};

use crate::material::PanelMaterial;

/// Density of the polyurethane elastomer of the panel, kg/m³. The paper does not give
/// it; cast polyurethane screen media are 1.1–1.25 g/cm³, we take 1.2 g/cm³.
pub const POLYURETHANE_DENSITY_KG_M3: f64 = 1200.0;

/// The identification rig's default drive amplitude, m: the paper's x2 of 9.58 mm.
pub const DEFAULT_DRIVE_AMPLITUDE_M: f64 = 9.58e-3;

/// The flexible screen panel as a chain of rigid segments (`panel_chain` in a scenario).
///
/// Geometry (§3.2): x along the span (the deck direction), y normal to the panel,
/// z across its width. The panel is clamped across its width at both ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PanelChainConfig {
    /// Unstretched span between the two clamped edges, m (paper: 328 mm).
    pub length_m: f64,
    /// Width across the deck, m (paper: 150 mm).
    pub width_m: f64,
    /// Thickness, m (paper: 4 mm).
    pub thickness_m: f64,
    /// Aperture size along the span, m (paper: 8 mm).
    pub aperture_length_m: f64,
    /// Aperture size across the width, m (paper: 25 mm).
    pub aperture_width_m: f64,
    /// Width of the ribs between neighbouring apertures across the width, m.
    pub rib_width_m: f64,
    /// Number of rigid segments (at least 16 by default; one aperture row each).
    pub segments: u32,
    /// Density of the panel material, kg/m³ (see [`POLYURETHANE_DENSITY_KG_M3`]).
    pub density_kg_m3: f64,
    /// Ogden law (Table 1, taken as the instantaneous response) and Prony terms
    /// (Table 2).
    pub material: PanelMaterial,
    /// Distance between the clamps over the unstretched length at rest: < 1 mounts the
    /// panel slack, > 1 pretensioned.
    pub mount_stretch: f64,
    /// Stiffness of a link in compression (slack) as a fraction of its small-strain
    /// tensile stiffness: a thin panel buckles instead of carrying compression.
    pub slack_stiffness_ratio: f64,
    /// Include the plate bending moment at each link.
    pub bending: bool,
    /// Damping of each link's motors as a fraction of critical for one segment:
    /// numerical damping of the chain's own kHz modes (see `panel::chain`).
    pub damping_ratio: f64,
    /// Height of the side baffles above the panel, m.
    pub baffle_height_m: f64,
    /// The relative stroke of clamp B, m, that the loaded machine's end walls leave
    /// room for (default 9.58 mm, the identification rig's default drive amplitude,
    /// so the machine's bed has the geometry of the bed that was identified). A
    /// larger x2 is harmless: the panel slides under the end walls.
    pub end_wall_stroke_m: f64,
}

impl Default for PanelChainConfig {
    fn default() -> Self {
        Self {
            length_m: 0.328,
            width_m: 0.150,
            thickness_m: 0.004,
            aperture_length_m: 0.008,
            aperture_width_m: 0.025,
            rib_width_m: 0.006,
            segments: 16,
            density_kg_m3: POLYURETHANE_DENSITY_KG_M3,
            material: PanelMaterial::default(),
            mount_stretch: 1.0,
            slack_stiffness_ratio: 1.0e-3,
            bending: true,
            damping_ratio: 0.05,
            baffle_height_m: 0.25,
            end_wall_stroke_m: DEFAULT_DRIVE_AMPLITUDE_M,
        }
    }
}

/// Mount stretch of the taut panel (4 % pretension across the span), as
/// `worlds/panel_identify.ron` and the loaded worlds mount it: the bed's weight then
/// sags it only slightly (docs/panel.md, "Slack vs taut").
pub const TAUT_MOUNT_STRETCH: f64 = 1.04;

impl PanelChainConfig {
    /// The default panel mounted taut ([`TAUT_MOUNT_STRETCH`]).
    pub fn taut() -> Self {
        Self {
            mount_stretch: TAUT_MOUNT_STRETCH,
            ..Default::default()
        }
    }

    /// Gross cross-section carrying the tension, width × thickness, m².
    pub fn cross_section_m2(&self) -> f64 {
        self.width_m * self.thickness_m
    }

    /// Length of one rigid segment, m.
    pub fn segment_length_m(&self) -> f64 {
        self.length_m / self.segments as f64
    }

    /// Check the settings; `v(field, value, reason)` builds the error.
    pub fn validate<E>(&self, v: &dyn Fn(&str, f64, &str) -> E) -> Result<(), E> {
        let positive = [
            ("panel_chain.length_m", self.length_m),
            ("panel_chain.width_m", self.width_m),
            ("panel_chain.thickness_m", self.thickness_m),
            ("panel_chain.aperture_length_m", self.aperture_length_m),
            ("panel_chain.aperture_width_m", self.aperture_width_m),
            ("panel_chain.rib_width_m", self.rib_width_m),
            ("panel_chain.density_kg_m3", self.density_kg_m3),
            ("panel_chain.mount_stretch", self.mount_stretch),
            ("panel_chain.baffle_height_m", self.baffle_height_m),
            ("panel_chain.end_wall_stroke_m", self.end_wall_stroke_m),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(v(field, value, "must be positive"));
            }
        }
        if self.segments < 2 {
            return Err(v(
                "panel_chain.segments",
                self.segments as f64,
                "needs at least 2 segments (16 or more recommended)",
            ));
        }
        if self.aperture_length_m >= self.segment_length_m() {
            return Err(v(
                "panel_chain.aperture_length_m",
                self.aperture_length_m,
                "must be shorter than a segment (length_m / segments); use fewer segments",
            ));
        }
        if self.aperture_width_m + 2.0 * self.rib_width_m > self.width_m {
            return Err(v(
                "panel_chain.aperture_width_m",
                self.aperture_width_m,
                "one aperture and two ribs must fit across width_m",
            ));
        }
        if !(0.0..=1.0).contains(&self.damping_ratio) {
            return Err(v(
                "panel_chain.damping_ratio",
                self.damping_ratio,
                "must be within 0..=1",
            ));
        }
        if !(0.0..=1.0).contains(&self.slack_stiffness_ratio) {
            return Err(v(
                "panel_chain.slack_stiffness_ratio",
                self.slack_stiffness_ratio,
                "must be within 0..=1",
            ));
        }
        let g_sum: f64 = self.material.prony.iter().map(|p| p.g).sum();
        for (i, p) in self.material.prony.iter().enumerate() {
            if !(p.g.is_finite() && p.g >= 0.0) {
                return Err(v(
                    &format!("panel_chain.material.prony[{i}].g"),
                    p.g,
                    "must be ≥ 0",
                ));
            }
            if !(p.tau_s.is_finite() && p.tau_s > 0.0) {
                return Err(v(
                    &format!("panel_chain.material.prony[{i}].tau_s"),
                    p.tau_s,
                    "must be positive",
                ));
            }
        }
        if g_sum >= 1.0 {
            return Err(v(
                "panel_chain.material.prony",
                g_sum,
                "the g_i must sum to less than 1 (g_R(∞) = 1 − Σg_i > 0)",
            ));
        }
        let model = self.material.hyperelastic.build();
        if model.initial_shear_modulus_pa().is_nan() || model.initial_shear_modulus_pa() <= 0.0 {
            return Err(v(
                "panel_chain.material.hyperelastic",
                model.initial_shear_modulus_pa(),
                "the initial shear modulus μ0 must be positive",
            ));
        }
        Ok(())
    }
}

/// The identification rig (§3.3, `identify` in a scenario): one panel end fixed, the
/// other driven harmonically, particles resting on the panel between side baffles.
///
/// The particles are the scenario's `particles` section ([`crate::dem::ParticlesConfig`]:
/// count, size classes, density, pairwise friction, restitution); the rapier
/// parameters are [`crate::dem::particle_integration_parameters`] (length unit = the
/// smallest diameter, Hertz-frequency contact softness) with this block's `dt_s` and
/// `solver_iterations`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdentifyConfig {
    /// Drive amplitude of the moving clamp, m (zero-to-peak; the paper's x2 amplitude).
    pub amplitude_m: f64,
    /// Drive frequency, rad/s.
    pub omega_rad_s: f64,
    /// Time for particles to fall and settle before the drive starts, s.
    pub settle_s: f64,
    /// Linear and angular damping (1/s) of the panel segments during the settle phase
    /// only, to bring the panel's lightly damped sagging mode (~10 Hz) to rest; it acts
    /// on velocities, so it does not change the equilibrium, and is removed when the
    /// drive starts.
    pub settle_damping_per_s: f64,
    /// Cycles over which the drive amplitude ramps up from zero.
    pub ramp_cycles: u32,
    /// Driven cycles after the ramp; the last `steady_cycles` are analysed.
    pub drive_cycles: u32,
    /// Cycles analysed for K, D and θ (Eqs. 10–12).
    pub steady_cycles: u32,
    /// Rapier time step, s.
    pub dt_s: f64,
    /// Rapier solver iterations (substeps) per step.
    pub solver_iterations: u32,
    /// Samples per drive period kept in the trace.
    pub samples_per_period: u32,
    /// Runs per particle count with different particle beds (seeds `seed`, `seed` + 1,
    /// …); K, D and θ are their means, and their spread is reported. A bed of DEM
    /// particles is one random arrangement: single runs scatter by ~0.5 % in K.
    pub replicates: u32,
}

impl Default for IdentifyConfig {
    fn default() -> Self {
        Self {
            amplitude_m: DEFAULT_DRIVE_AMPLITUDE_M,
            omega_rad_s: 70.0,
            settle_s: 0.4,
            settle_damping_per_s: 30.0,
            ramp_cycles: 2,
            drive_cycles: 8,
            steady_cycles: 4,
            dt_s: 1.0e-4,
            solver_iterations: 4,
            samples_per_period: 200,
            replicates: 1,
        }
    }
}

impl IdentifyConfig {
    /// Drive period 2π/ω, s.
    pub fn period_s(&self) -> f64 {
        std::f64::consts::TAU / self.omega_rad_s
    }

    /// Check the settings; `v(field, value, reason)` builds the error.
    pub fn validate<E>(&self, v: &dyn Fn(&str, f64, &str) -> E) -> Result<(), E> {
        let positive = [
            ("identify.amplitude_m", self.amplitude_m),
            ("identify.omega_rad_s", self.omega_rad_s),
            ("identify.dt_s", self.dt_s),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(v(field, value, "must be positive"));
            }
        }
        let non_negative = [
            ("identify.settle_s", self.settle_s),
            ("identify.settle_damping_per_s", self.settle_damping_per_s),
        ];
        for (field, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(v(field, value, "must be zero or positive"));
            }
        }
        if self.dt_s > self.period_s() / 32.0 {
            return Err(v(
                "identify.dt_s",
                self.dt_s,
                "needs at least 32 steps per drive period (1e-4 s is typical)",
            ));
        }
        if self.steady_cycles == 0 || self.steady_cycles > self.drive_cycles {
            return Err(v(
                "identify.steady_cycles",
                self.steady_cycles as f64,
                "must be within 1..=drive_cycles",
            ));
        }
        if self.solver_iterations == 0 {
            return Err(v("identify.solver_iterations", 0.0, "must be at least 1"));
        }
        if self.replicates == 0 {
            return Err(v("identify.replicates", 0.0, "must be at least 1"));
        }
        if self.samples_per_period < 16 {
            return Err(v(
                "identify.samples_per_period",
                self.samples_per_period as f64,
                "needs at least 16 samples per period for the loop area",
            ));
        }
        Ok(())
    }
}
