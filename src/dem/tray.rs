//! [`Tray`]: particles on a vibrated deck with side baffles and end walls — the DEM
//! benchmark world, and a small screening rig when the deck has apertures.
//!
//! The deck, baffles and walls are colliders of one kinematic body that moves
//! vertically as `y(t) = A sin ωt` (default: the floating frame's 9.58 mm at 70 rad/s
//! of §3.6), so the bed keeps being thrown and never settles into recycled contacts.

use rapier3d_f64::prelude::{
    ColliderBuilder, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle, Vector,
};

use super::aperture::{AperturePlate, PAPER_PANEL_THICKNESS_M, side_baffles};
use super::pairs::{DeckMotion, Supports};
use super::params::{
    DEFAULT_MAX_SPEED_M_S, MAX_SUBSTEP_CONTACT_PERIODS, particle_integration_parameters,
    substeps_resolving,
};
use super::{
    DemError, MaterialTag, OwnPairs, PairContacts, PairwiseMaterials, ParticleBed, ParticlesConfig,
    ScreeningCounter,
};
use crate::engine::RunEnd;
use crate::scenario::{PAPER_PANEL_SPAN_M, PAPER_PANEL_WIDTH_M, PAPER_PARTICLE_COUNT};
use crate::watchdog::{self, Divergence};

/// Vibration amplitude of the deck, m: the paper's loaded-panel target x2 = 9.58 mm.
pub const DEFAULT_AMPLITUDE_M: f64 = 9.58e-3;
/// Excitation frequency, rad/s (the paper's 70 rad/s operating point).
pub const DEFAULT_OMEGA_RAD_S: f64 = 70.0;
/// Default time step, s (stable with particles at 2e-4, docs/dem.md).
pub const DEFAULT_DT_S: f64 = 2e-4;
/// Height of the baffles and end walls, m.
pub(super) const WALL_HEIGHT_M: f64 = 0.25;
/// Thickness of the baffles and end walls, m.
pub(super) const WALL_THICKNESS_M: f64 = 0.01;

/// Geometry and motion of a [`Tray`].
#[derive(Debug, Clone, PartialEq)]
pub struct TrayConfig {
    /// Deck length along x, m.
    pub length_m: f64,
    /// Deck width along z (between the baffles), m.
    pub width_m: f64,
    /// Deck thickness, m.
    pub thickness_m: f64,
    /// Aperture size and pitch `(aperture_m, pitch_m)` along x and z; `None`: solid deck.
    pub apertures: Option<([f64; 2], [f64; 2])>,
    /// Vertical vibration amplitude, m (0: still deck).
    pub amplitude_m: f64,
    /// Vibration frequency, rad/s.
    pub omega_rad_s: f64,
    /// Time step, s.
    pub dt_s: f64,
    /// Rapier `length_unit`, m; `None`: the recommended smallest particle diameter.
    pub length_unit_m: Option<f64>,
}

impl Default for TrayConfig {
    fn default() -> Self {
        Self {
            length_m: PAPER_PANEL_SPAN_M,
            width_m: PAPER_PANEL_WIDTH_M,
            thickness_m: PAPER_PANEL_THICKNESS_M,
            apertures: None,
            amplitude_m: DEFAULT_AMPLITUDE_M,
            omega_rad_s: DEFAULT_OMEGA_RAD_S,
            dt_s: DEFAULT_DT_S,
            length_unit_m: None,
        }
    }
}

/// Fewest time steps per vibration period of a moving tray deck.
pub const MIN_STEPS_PER_PERIOD: f64 = 32.0;

impl TrayConfig {
    /// Check the stepping for `particles`: a positive time step with at least
    /// [`MIN_STEPS_PER_PERIOD`] steps per vibration period (a moving deck), and a
    /// solver substep (`dt_s` / the default substeps) that samples the particles'
    /// contact softness frequency at least twice per period
    /// ([`MAX_SUBSTEP_CONTACT_PERIODS`]).
    pub fn validate(&self, particles: &ParticlesConfig) -> Result<(), DemError> {
        let dt = self.dt_s;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(DemError::invalid(
                "tray.dt_s",
                dt,
                "the time step must be positive",
            ));
        }
        if !(self.omega_rad_s.is_finite() && self.omega_rad_s > 0.0) {
            return Err(DemError::invalid(
                "tray.omega_rad_s",
                self.omega_rad_s,
                "must be positive",
            ));
        }
        let period = std::f64::consts::TAU / self.omega_rad_s;
        if self.amplitude_m != 0.0 && period / dt < MIN_STEPS_PER_PERIOD {
            return Err(DemError::invalid(
                "tray.dt_s",
                dt,
                &format!(
                    "gives {:.1} steps per vibration period; at least {MIN_STEPS_PER_PERIOD} are \
                     needed (use dt_s <= {:.3e})",
                    period / dt,
                    period / MIN_STEPS_PER_PERIOD
                ),
            ));
        }
        if particles.count > 0 {
            let ip = particle_integration_parameters(
                dt,
                particles.min_radius_m(),
                DEFAULT_MAX_SPEED_M_S,
            );
            let f = ip.contact_softness.natural_frequency;
            let n = ip.num_solver_iterations.max(1) as f64;
            if dt / n * f > MAX_SUBSTEP_CONTACT_PERIODS * (1.0 + 1e-9) {
                return Err(DemError::invalid(
                    "tray.dt_s",
                    dt,
                    &format!(
                        "its {n} solver substeps of {:.3e} s sample the particles' {f:.0} Hz \
                         contacts less than twice per period ({} substeps would); use dt_s <= {:.3e}",
                        dt / n,
                        substeps_resolving(dt, f),
                        MAX_SUBSTEP_CONTACT_PERIODS * n / f
                    ),
                ));
            }
        }
        Ok(())
    }

    /// `particles` with their spawn footprint replaced by this deck's (just above the
    /// deck's highest position).
    pub fn spawn_particles_config(&self, particles: &ParticlesConfig) -> ParticlesConfig {
        let mut p = particles.clone();
        let (hl, hw) = (0.5 * self.length_m, 0.5 * self.width_m);
        p.spawn.x_m = [-hl, hl];
        p.spawn.z_m = [-hw, hw];
        p.spawn.y_bottom_m = self.amplitude_m + p.spawn.gap_m;
        p
    }

    /// An empty world with the particles' integration parameters (and this tray's
    /// length unit, if set) holding the tray: the deck (solid or apertured), side
    /// baffles and end walls on one kinematic body, whose handle is returned.
    pub fn world(
        &self,
        particles: &ParticlesConfig,
    ) -> Result<(PhysicsWorld, RigidBodyHandle), DemError> {
        let config = self;
        let (hl, hw) = (0.5 * config.length_m, 0.5 * config.width_m);
        let mut ip = particle_integration_parameters(
            config.dt_s,
            particles.min_radius_m(),
            DEFAULT_MAX_SPEED_M_S,
        );
        if let Some(l) = config.length_unit_m {
            ip.normalized_max_linear_velocity = DEFAULT_MAX_SPEED_M_S / l;
            ip.length_unit = l;
        }
        let mut world = PhysicsWorld {
            gravity: Vector::new(0.0, -crate::constants::GRAVITY_M_S2, 0.0),
            integration_parameters: ip,
            ..PhysicsWorld::default()
        };
        let table = particles.material_table();
        let deck = world.insert_body(RigidBodyBuilder::kinematic_position_based());
        let t = config.thickness_m;
        let plate = match config.apertures {
            Some((aperture_m, pitch_m)) => AperturePlate {
                length_m: config.length_m,
                width_m: config.width_m,
                thickness_m: t,
                aperture_m,
                pitch_m,
            }
            .shape()
            .map(ColliderBuilder::new)?,
            None => ColliderBuilder::cuboid(hl, 0.5 * t, hw),
        };
        // The deck's top face is at y = 0 in the body frame.
        let plate = plate.translation(Vector::new(0.0, -0.5 * t, 0.0));
        world.insert_collider(table.collider(plate, MaterialTag::Panel, 0), Some(deck));
        for (i, b) in side_baffles(config.length_m, hw, -t, WALL_HEIGHT_M, WALL_THICKNESS_M)
            .into_iter()
            .enumerate()
        {
            world.insert_collider(table.collider(b, MaterialTag::Baffle, i as u64), Some(deck));
        }
        for side in [-1.0, 1.0] {
            let wall = ColliderBuilder::cuboid(
                0.5 * WALL_THICKNESS_M,
                0.5 * WALL_HEIGHT_M,
                hw + WALL_THICKNESS_M,
            )
            .translation(Vector::new(
                side * (hl + 0.5 * WALL_THICKNESS_M),
                0.5 * WALL_HEIGHT_M - t,
                0.0,
            ));
            world.insert_collider(table.collider(wall, MaterialTag::Other, 0), Some(deck));
        }
        Ok((world, deck))
    }

    /// The divergence watchdog's world of this tray: centred on the deck, as large as
    /// the tray plus the farthest a particle under the velocity cap can be thrown.
    pub fn watchdog_world(&self) -> watchdog::World {
        watchdog::World {
            origin_m: [0.0; 3],
            radius_m: watchdog::particle_world_radius_m(
                self.length_m.max(self.width_m),
                DEFAULT_MAX_SPEED_M_S,
                crate::constants::GRAVITY_M_S2,
            ),
            floor_y_m: -self.amplitude_m - self.thickness_m - WALL_HEIGHT_M,
        }
    }

    /// The paper's 328 × 150 mm deck scaled by `√(count / 800)` in both directions, so
    /// `count` particles make a bed as deep as 800 on the paper's panel.
    pub fn for_count(count: usize) -> Self {
        let s = (count as f64 / PAPER_PARTICLE_COUNT as f64).sqrt();
        Self {
            length_m: PAPER_PANEL_SPAN_M * s,
            width_m: PAPER_PANEL_WIDTH_M * s,
            ..Self::default()
        }
    }
}

/// Particles in a vibrated tray.
pub struct Tray {
    /// The rapier world.
    pub world: PhysicsWorld,
    /// The particles.
    pub bed: ParticleBed,
    /// The screening counter (meaningful with an apertured deck).
    pub screening: ScreeningCounter,
    hooks: Option<PairwiseMaterials>,
    /// The particle–particle contacts of our own (`particles.pair_contacts: Own`).
    pub own_pairs: Option<OwnPairs>,
    deck: RigidBodyHandle,
    config: TrayConfig,
    step: u64,
    /// The watchdog's finding, if it stopped the tray.
    divergence: Option<Divergence>,
    /// The particles' centres after the last step, m.
    positions: Vec<[f64; 3]>,
}

impl Tray {
    /// Build the tray and spawn `particles` on it with `seed`; the particles' spawn
    /// footprint is replaced by the deck's. A stepping that cannot resolve the
    /// vibration or the contacts is refused ([`TrayConfig::validate`]).
    pub fn new(
        particles: &ParticlesConfig,
        config: &TrayConfig,
        seed: u64,
    ) -> Result<Self, DemError> {
        config.validate(particles)?;
        let p = config.spawn_particles_config(particles);
        let (mut world, deck) = config.world(&p)?;
        let hl = 0.5 * config.length_m;
        let bed = ParticleBed::insert(&mut world, &p, seed)?;
        let radii: Vec<f64> = p.size_classes.iter().map(|c| c.radius_m).collect();
        let screening = ScreeningCounter::new(&radii, bed.classes(), p.cut_size_m, [-hl, hl]);
        let hooks = bed.hooks();
        if p.pair_contacts == PairContacts::Own && config.apertures.is_some() {
            return Err(DemError::Invalid {
                field: "particles.pair_contacts".to_string(),
                value: "Own".to_string(),
                reason: "our own pair contacts lean on a solid deck: use Rapier with an \
                         apertured deck"
                    .to_string(),
            });
        }
        let supports = Supports {
            half_length_m: hl,
            half_width_m: 0.5 * config.width_m,
            friction: [MaterialTag::Panel, MaterialTag::Baffle, MaterialTag::Other]
                .map(|t| bed.table.friction_of(MaterialTag::Particle, t)),
        };
        let own_pairs = (p.pair_contacts == PairContacts::Own)
            .then(|| OwnPairs::new(&mut world, &bed, Some(supports)).with_settings(p.own_pairs));
        Ok(Self {
            world,
            bed,
            screening,
            hooks,
            own_pairs,
            deck,
            config: config.clone(),
            step: 0,
            divergence: None,
            positions: Vec::new(),
        })
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.step as f64 * self.config.dt_s
    }

    /// Height of the deck's top face at `t_s`, m.
    pub fn deck_y_m(&self, t_s: f64) -> f64 {
        self.config.amplitude_m * (self.config.omega_rad_s * t_s).sin()
    }

    /// The settings.
    pub fn config(&self) -> &TrayConfig {
        &self.config
    }

    /// Let the spawned bed fall onto the still deck for `duration_s` with time step
    /// `dt_s` (coarser than the run's is fine for settling) before the run starts; the
    /// run clock does not advance and the deck stays where it is. Our own particle
    /// pairs settle with their default settings ([`OwnPairs::set_settling`]). Returns
    /// the largest particle speed at the end, m/s.
    pub fn settle(&mut self, duration_s: f64, dt_s: f64) -> f64 {
        let run_dt = self.world.integration_parameters.dt;
        self.world.integration_parameters.dt = dt_s;
        if let Some(own) = &mut self.own_pairs {
            own.set_settling(true);
        }
        let y = self.deck_y_m(self.time_s());
        for _ in 0..(duration_s / dt_s).ceil() as u64 {
            self.world.bodies[self.deck].set_next_kinematic_translation(Vector::new(0.0, y, 0.0));
            self.step_rapier(y, y);
        }
        if let Some(own) = &mut self.own_pairs {
            own.set_settling(false);
        }
        self.world.integration_parameters.dt = run_dt;
        self.bed
            .velocities_m_s(&self.world)
            .iter()
            .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
            .fold(0.0, f64::max)
    }

    /// Our own particle pairs, if any (the deck's top face moving from `y_now` to
    /// `y_next`), then rapier's step (with the hooks when needed).
    fn step_rapier(&mut self, y_now: f64, y_next: f64) {
        if let Some(own) = &mut self.own_pairs {
            let deck = DeckMotion {
                top_y_m: y_now,
                speed_m_s: (y_next - y_now) / self.world.integration_parameters.dt,
            };
            own.apply(&mut self.world, Some(deck));
        }
        super::step_world(&mut self.world, self.hooks.as_ref());
        // The particles' centres after the step, with our own pairs read as they take
        // back what carried their push-out through rapier's integration.
        if let Some(own) = &mut self.own_pairs {
            self.positions.clear();
            self.positions.resize(self.bed.len(), [0.0; 3]);
            let positions = &mut self.positions;
            own.after_step(&mut self.world, |k, p| positions[k] = p);
        } else {
            self.bed.centers_into(&self.world, &mut self.positions);
        }
    }

    /// The divergence watchdog's finding, once a step produced a particle position
    /// that is not finite or left the tray's world
    /// ([`watchdog::particle_world_radius_m`]).
    pub fn divergence(&self) -> Option<&Divergence> {
        self.divergence.as_ref()
    }

    /// One step: move the deck to its position at the end of the step, step rapier
    /// (with the pairwise hooks when needed), count passed particles, and run the
    /// watchdog (see [`divergence`](Self::divergence)).
    pub fn step(&mut self) {
        let t_next = (self.step + 1) as f64 * self.config.dt_s;
        let y = self.deck_y_m(t_next);
        self.world.bodies[self.deck].set_next_kinematic_translation(Vector::new(0.0, y, 0.0));
        self.step_rapier(self.deck_y_m(self.time_s()), y);
        self.step += 1;
        let bottom = y - self.config.thickness_m;
        // The step's one pass through rapier's bodies gave the screening counter's and
        // the watchdog's positions.
        for (i, &p) in self.positions.iter().enumerate() {
            self.screening.observe(i, p, bottom);
        }
        if self.divergence.is_none() {
            let positions = self.positions.iter().copied().enumerate();
            // A particle that passed an aperture or went over a wall falls freely.
            let world = watchdog::World {
                origin_m: [0.0; 3],
                radius_m: watchdog::particle_world_radius_m(
                    self.config.length_m.max(self.config.width_m),
                    DEFAULT_MAX_SPEED_M_S,
                    crate::constants::GRAVITY_M_S2,
                ),
                floor_y_m: bottom - WALL_HEIGHT_M,
            };
            self.divergence =
                watchdog::check_positions(positions, &world, "particle", t_next, self.step)
                    .map(|d| d.with_hint("reduce the tray's dt_s"));
        }
    }

    /// Run `n` steps, sampling the screening trace every `sample_every` steps; stops
    /// early, with [`RunEnd::Diverged`], when the watchdog finds a diverged particle.
    pub fn run(&mut self, n: u64, sample_every: u64) -> RunEnd {
        for _ in 0..n {
            if let Some(d) = &self.divergence {
                return RunEnd::Diverged(d.clone());
            }
            self.step();
            if self.step.is_multiple_of(sample_every.max(1)) {
                self.screening.sample(self.time_s());
            }
        }
        match &self.divergence {
            Some(d) => RunEnd::Diverged(d.clone()),
            None => RunEnd::Completed,
        }
    }
}
