//! [`ParticlesConfig`]: the `particles` section of a scenario.

use serde::{Deserialize, Serialize};

/// Particle density, kg/m³ (§3.2, the particle parameters of Figure 7b).
pub const PAPER_DENSITY_KG_M3: f64 = 2860.0;
/// Particle radii of the three size classes, m (§3.2: 4.5, 7.5 and 12.5 mm).
pub const PAPER_RADII_M: [f64; 3] = [4.5e-3, 7.5e-3, 12.5e-3];
/// Particle–particle friction coefficient (§3.2, ref. [26]).
pub const PAPER_FRICTION_PARTICLE_PARTICLE: f64 = 0.45;
/// Particle–panel friction coefficient (§3.2, ref. [26]).
pub const PAPER_FRICTION_PARTICLE_PANEL: f64 = 0.48;
/// Particle–baffle friction coefficient (§3.2, ref. [26]).
pub const PAPER_FRICTION_PARTICLE_BAFFLE: f64 = 0.63;
/// Particle count of the loaded panel of §3.2 (Figure 7b).
pub const PAPER_PARTICLE_COUNT: usize = 800;
/// Coefficient of restitution. The paper does not give one; 0.5 is a common value for
/// mineral particles on polyurethane and steel in DEM screening studies. A scenario input.
pub const DEFAULT_RESTITUTION: f64 = 0.5;
/// Panel span along x, m (§3.2: 328 mm), the default spawn footprint's length.
pub const PAPER_PANEL_SPAN_M: f64 = 0.328;
/// Panel width along z, m (§3.2: 150 mm), the default spawn footprint's width.
pub const PAPER_PANEL_WIDTH_M: f64 = 0.150;
/// Short side of the paper's 8 × 25 mm aperture, m: the default cut size of screening.
pub const PAPER_APERTURE_SHORT_M: f64 = 8.0e-3;

/// One size class of particles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SizeClass {
    /// Sphere radius, m.
    pub radius_m: f64,
    /// Fraction of the particle *count* in this class; fractions are normalised by
    /// their sum, so `[1, 1, 1]` means a third each.
    pub fraction: f64,
}

/// Friction coefficients of the particle contacts, applied pairwise (see
/// [`MaterialTable`](crate::dem::MaterialTable)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrictionPairs {
    /// Particle on particle.
    pub particle_particle: f64,
    /// Particle on the screen panel (segments, apertured plates).
    pub particle_panel: f64,
    /// Particle on a side baffle.
    pub particle_baffle: f64,
    /// Particle on anything else (tray floor, frames); defaults to the baffle value
    /// (steel).
    pub particle_other: f64,
}

impl Default for FrictionPairs {
    fn default() -> Self {
        Self {
            particle_particle: PAPER_FRICTION_PARTICLE_PARTICLE,
            particle_panel: PAPER_FRICTION_PARTICLE_PANEL,
            particle_baffle: PAPER_FRICTION_PARTICLE_BAFFLE,
            particle_other: PAPER_FRICTION_PARTICLE_BAFFLE,
        }
    }
}

/// Where particles are spawned: a footprint in x–z above a surface at `y_bottom_m`;
/// the region grows upward as far as the count needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpawnRegion {
    /// Footprint along x (min, max), m.
    pub x_m: [f64; 2],
    /// Footprint along z (min, max), m.
    pub z_m: [f64; 2],
    /// Lowest point of any spawned sphere, m (just above the deck).
    pub y_bottom_m: f64,
    /// Solid fraction the first guess of the region's height assumes; the region grows
    /// when it is too dense to place a sphere.
    pub packing_fraction: f64,
    /// Smallest surface-to-surface gap between spawned spheres, m.
    pub gap_m: f64,
}

impl Default for SpawnRegion {
    fn default() -> Self {
        Self {
            x_m: [-0.5 * PAPER_PANEL_SPAN_M, 0.5 * PAPER_PANEL_SPAN_M],
            z_m: [-0.5 * PAPER_PANEL_WIDTH_M, 0.5 * PAPER_PANEL_WIDTH_M],
            y_bottom_m: 0.005,
            packing_fraction: 0.3,
            gap_m: 0.5e-3,
        }
    }
}

/// The material group: DEM particles as rapier rigid spheres.
///
/// `count` defaults to 0 (no particles), so scenarios without a material group are
/// unchanged; `--set particles.count=800` loads the paper's panel. The spawn seed is
/// the scenario's `seed`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ParticlesConfig {
    /// Number of particles.
    pub count: usize,
    /// Size classes (radius and count fraction).
    pub size_classes: Vec<SizeClass>,
    /// Particle density, kg/m³.
    pub density_kg_m3: f64,
    /// Friction coefficients per contact pair.
    pub friction: FrictionPairs,
    /// Coefficient of restitution of every particle contact (rapier's velocity-level
    /// restitution on impact; see docs/dem.md for what it gives).
    pub restitution: f64,
    /// How the pairwise coefficients are enforced.
    pub pairwise: PairwiseMode,
    /// Who solves the particle–particle contacts: rapier (default) or flipflow's own
    /// pair solver (`crate::dem::OwnPairs`; the tray world only).
    pub pair_contacts: PairContacts,
    /// How our own pair solver steps (`pair_contacts: Own` only).
    pub own_pairs: OwnPairSettings,
    /// Where particles are spawned.
    pub spawn: SpawnRegion,
    /// Screening cut size, m: particles with a diameter below it are undersize.
    pub cut_size_m: f64,
}

impl Default for ParticlesConfig {
    fn default() -> Self {
        Self {
            count: 0,
            size_classes: PAPER_RADII_M
                .iter()
                .map(|&radius_m| SizeClass {
                    radius_m,
                    fraction: 1.0,
                })
                .collect(),
            density_kg_m3: PAPER_DENSITY_KG_M3,
            friction: FrictionPairs::default(),
            restitution: DEFAULT_RESTITUTION,
            pairwise: PairwiseMode::default(),
            pair_contacts: PairContacts::default(),
            own_pairs: OwnPairSettings::default(),
            spawn: SpawnRegion::default(),
            cut_size_m: PAPER_APERTURE_SHORT_M,
        }
    }
}

impl ParticlesConfig {
    /// The paper's material group: 800 particles and every default.
    pub fn paper() -> Self {
        Self {
            count: PAPER_PARTICLE_COUNT,
            ..Self::default()
        }
    }

    /// Count fractions of the size classes, normalised to sum to one.
    pub fn fractions(&self) -> Vec<f64> {
        let sum: f64 = self.size_classes.iter().map(|c| c.fraction).sum();
        self.size_classes.iter().map(|c| c.fraction / sum).collect()
    }

    /// The largest radius of any class, m (0 without classes).
    pub fn max_radius_m(&self) -> f64 {
        self.size_classes
            .iter()
            .map(|c| c.radius_m)
            .fold(0.0, f64::max)
    }

    /// The smallest radius of any class, m.
    pub fn min_radius_m(&self) -> f64 {
        self.size_classes
            .iter()
            .map(|c| c.radius_m)
            .fold(f64::INFINITY, f64::min)
    }

    /// Check every physical constraint; `v(field, value, reason)` builds the error.
    pub fn validate<E>(&self, v: &dyn Fn(&str, f64, &str) -> E) -> Result<(), E> {
        let positive = |field: &str, x: f64, what: &str| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(v(field, x, &format!("{what} must be positive")))
            }
        };
        let unit = |field: &str, x: f64, what: &str| {
            if x.is_finite() && (0.0..=1.0).contains(&x) {
                Ok(())
            } else {
                Err(v(field, x, &format!("{what} must be within [0, 1]")))
            }
        };
        if self.count > 0 && self.size_classes.is_empty() {
            return Err(v(
                "particles.size_classes",
                0.0,
                "give at least one size class (radius_m, fraction)",
            ));
        }
        for (i, c) in self.size_classes.iter().enumerate() {
            positive(
                &format!("particles.size_classes[{i}].radius_m"),
                c.radius_m,
                "a radius",
            )?;
            if !(c.fraction.is_finite() && c.fraction >= 0.0) {
                return Err(v(
                    &format!("particles.size_classes[{i}].fraction"),
                    c.fraction,
                    "a count fraction must be zero or positive",
                ));
            }
        }
        let total: f64 = self.size_classes.iter().map(|c| c.fraction).sum();
        if self.count > 0 && total <= 0.0 {
            return Err(v(
                "particles.size_classes",
                total,
                "the fractions sum to zero: give at least one class a positive fraction",
            ));
        }
        positive("particles.density_kg_m3", self.density_kg_m3, "density")?;
        let f = &self.friction;
        for (field, x) in [
            ("particles.friction.particle_particle", f.particle_particle),
            ("particles.friction.particle_panel", f.particle_panel),
            ("particles.friction.particle_baffle", f.particle_baffle),
            ("particles.friction.particle_other", f.particle_other),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(v(
                    field,
                    x,
                    "a friction coefficient must be zero or positive",
                ));
            }
        }
        unit("particles.restitution", self.restitution, "restitution")?;
        let s = &self.spawn;
        for (field, r) in [
            ("particles.spawn.x_m", s.x_m),
            ("particles.spawn.z_m", s.z_m),
        ] {
            if !(r[0].is_finite() && r[1].is_finite() && r[1] - r[0] > 2.0 * self.max_radius_m()) {
                return Err(v(
                    field,
                    r[1] - r[0],
                    "the footprint (max − min) must be wider than the largest particle diameter",
                ));
            }
        }
        if !s.y_bottom_m.is_finite() {
            return Err(v(
                "particles.spawn.y_bottom_m",
                s.y_bottom_m,
                "must be finite",
            ));
        }
        if !(s.packing_fraction > 0.0 && s.packing_fraction < 0.6) {
            return Err(v(
                "particles.spawn.packing_fraction",
                s.packing_fraction,
                "random sequential placement cannot exceed ~0.38; use 0.1–0.35",
            ));
        }
        if !(s.gap_m.is_finite() && s.gap_m >= 0.0) {
            return Err(v(
                "particles.spawn.gap_m",
                s.gap_m,
                "must be zero or positive",
            ));
        }
        positive("particles.cut_size_m", self.cut_size_m, "the cut size")?;
        Ok(())
    }
}

/// How the pairwise coefficients are enforced.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum PairwiseMode {
    /// The Max combine rule when it reproduces the table exactly, hooks otherwise.
    #[default]
    Auto,
    /// Always the contact-modification hook ([`PairwiseMaterials`](crate::dem::PairwiseMaterials)).
    Hooks,
}

/// How our own pair solver (`pair_contacts: Own`) steps: `substeps` pair solves per
/// step, each at `dt / substeps` and re-linearised at the positions the previous one
/// moved the particles to, with `iterations` biased Gauss–Seidel iterations each
/// (then one unbiased relaxation). The default, 2 and 1, is rapier's substep
/// structure ([`OwnPairSettings::SUBSTEPPED`]); 1 and 4 is the solver as first measured
/// ([`OwnPairSettings::SINGLE`]), further from LIGGGHTS (docs/dem.md). Settling
/// ([`crate::dem::Tray::settle`]) always uses [`OwnPairSettings::SINGLE`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OwnPairSettings {
    /// Pair solves per step (at least 1).
    pub substeps: usize,
    /// Biased velocity iterations per substep (at least 1).
    pub iterations: usize,
}

impl OwnPairSettings {
    /// One solve of [`crate::dem::PAIR_ITERATIONS`] iterations per step: the solver as
    /// first measured, and what settling uses.
    pub const SINGLE: Self = Self {
        substeps: 1,
        iterations: crate::dem::PAIR_ITERATIONS,
    };
    /// Two substeps of one biased iteration each, rapier's substep structure: the
    /// default, nearer LIGGGHTS than [`Self::SINGLE`] on every observable at the same
    /// cost (docs/dem.md).
    pub const SUBSTEPPED: Self = Self {
        substeps: 2,
        iterations: 1,
    };
}

impl Default for OwnPairSettings {
    fn default() -> Self {
        Self::SUBSTEPPED
    }
}

/// Who solves the particle–particle contacts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum PairContacts {
    /// Rapier's contacts, like every other pair.
    #[default]
    Rapier,
    /// flipflow's own pair solver on compact arrays (`crate::dem::OwnPairs`); the
    /// particles stay rapier bodies. The tray world (one f64 world: its deck and walls
    /// are solved with the pairs, rapier makes no particle contact), the loaded machine
    /// and the identification rig (the panel deck: its segments, baffles and end walls
    /// solved with the pairs as cuboids, rapier makes no particle contact).
    Own,
}
