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
use super::params::{DEFAULT_MAX_SPEED_M_S, particle_integration_parameters};
use super::{
    DemError, MaterialTag, PairwiseMaterials, ParticleBed, ParticlesConfig, ScreeningCounter,
};
use crate::scenario::{PAPER_PANEL_SPAN_M, PAPER_PANEL_WIDTH_M, PAPER_PARTICLE_COUNT};

/// Vibration amplitude of the deck, m: the paper's loaded-panel target x2 = 9.58 mm.
pub const DEFAULT_AMPLITUDE_M: f64 = 9.58e-3;
/// Excitation frequency, rad/s (the paper's 70 rad/s operating point).
pub const DEFAULT_OMEGA_RAD_S: f64 = 70.0;
/// Default time step, s (stable with particles at 2e-4, docs/dem.md).
pub const DEFAULT_DT_S: f64 = 2e-4;
/// Height of the baffles and end walls, m.
const WALL_HEIGHT_M: f64 = 0.25;
/// Thickness of the baffles and end walls, m.
const WALL_THICKNESS_M: f64 = 0.01;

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

impl TrayConfig {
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
    deck: RigidBodyHandle,
    config: TrayConfig,
    step: u64,
}

impl Tray {
    /// Build the tray and spawn `particles` on it with `seed`; the particles' spawn
    /// footprint is replaced by the deck's.
    pub fn new(
        particles: &ParticlesConfig,
        config: &TrayConfig,
        seed: u64,
    ) -> Result<Self, DemError> {
        let mut p = particles.clone();
        let (hl, hw) = (0.5 * config.length_m, 0.5 * config.width_m);
        p.spawn.x_m = [-hl, hl];
        p.spawn.z_m = [-hw, hw];
        p.spawn.y_bottom_m = config.amplitude_m + p.spawn.gap_m;
        let mut ip =
            particle_integration_parameters(config.dt_s, p.min_radius_m(), DEFAULT_MAX_SPEED_M_S);
        if let Some(l) = config.length_unit_m {
            ip.normalized_max_linear_velocity = DEFAULT_MAX_SPEED_M_S / l;
            ip.length_unit = l;
        }
        let mut world = PhysicsWorld {
            gravity: Vector::new(0.0, -crate::constants::GRAVITY_M_S2, 0.0),
            integration_parameters: ip,
            ..PhysicsWorld::default()
        };
        let table = p.material_table();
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
        let bed = ParticleBed::insert(&mut world, &p, seed)?;
        let radii: Vec<f64> = p.size_classes.iter().map(|c| c.radius_m).collect();
        let screening = ScreeningCounter::new(&radii, bed.classes(), p.cut_size_m, [-hl, hl]);
        let hooks = bed.hooks();
        Ok(Self {
            world,
            bed,
            screening,
            hooks,
            deck,
            config: config.clone(),
            step: 0,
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
    /// run clock does not advance and the deck stays where it is. Returns the largest
    /// particle speed at the end, m/s.
    pub fn settle(&mut self, duration_s: f64, dt_s: f64) -> f64 {
        let run_dt = self.world.integration_parameters.dt;
        self.world.integration_parameters.dt = dt_s;
        let y = self.deck_y_m(self.time_s());
        for _ in 0..(duration_s / dt_s).ceil() as u64 {
            self.world.bodies[self.deck].set_next_kinematic_translation(Vector::new(0.0, y, 0.0));
            match &self.hooks {
                Some(h) => self.world.step_with_events(h, &()),
                None => self.world.step(),
            }
        }
        self.world.integration_parameters.dt = run_dt;
        self.bed
            .velocities_m_s(&self.world)
            .iter()
            .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
            .fold(0.0, f64::max)
    }

    /// One step: move the deck to its position at the end of the step, step rapier
    /// (with the pairwise hooks when needed), count passed particles.
    pub fn step(&mut self) {
        let t_next = (self.step + 1) as f64 * self.config.dt_s;
        let y = self.deck_y_m(t_next);
        self.world.bodies[self.deck].set_next_kinematic_translation(Vector::new(0.0, y, 0.0));
        match &self.hooks {
            Some(h) => self.world.step_with_events(h, &()),
            None => self.world.step(),
        }
        self.step += 1;
        let bottom = y - self.config.thickness_m;
        for (i, &h) in self.bed.bodies.iter().enumerate() {
            let p = self.world.bodies[h].translation();
            self.screening.observe(i, [p.x, p.y, p.z], bottom);
        }
    }

    /// Run `n` steps, sampling the screening trace every `sample_every` steps.
    pub fn run(&mut self, n: u64, sample_every: u64) {
        for _ in 0..n {
            self.step();
            if self.step % sample_every.max(1) == 0 {
                self.screening.sample(self.time_s());
            }
        }
    }
}
