//! [`Tray32`]: the vibrated tray of [`Tray`](super::Tray) in rapier's single-precision
//! build (`rapier3d`), for the DEM at scale (`tray.precision: F32`).
//!
//! The f32 build halves every buffer rapier walks per step (bodies, colliders, contact
//! manifolds, solver constraints), and the step's cost at large counts is memory-bound
//! (docs/dem.md, "Why the cost per particle-step grows"). Everything that is not a
//! rapier type is shared with the f64 tray: the [`TrayConfig`] (geometry, stepping and
//! its validation), the seeded spawn (the same particles, rounded to f32 once), the
//! [`MaterialTable`] (the same Max-rule coefficients or, when it needs them, the same
//! pairwise hook logic), the integration parameters (the f64 recommendation converted
//! field by field, so both builds always run the same settings), the screening counter,
//! the watchdog, and the observables, which are accumulated in f64.
//!
//! **Why a second module and not generics.** `rapier3d` and `rapier3d-f64` are two
//! crates with no common trait over their types: a generic tray would need a trait
//! re-exporting the whole of rapier's API used here, and a macro-generated module would
//! turn the f64 API the machine's deck world uses (`ParticleBed`, `MaterialTable::
//! collider`, the apertured plate) into macro output. The rapier-facing code of the
//! tray is ~150 lines; it is written once more here for the f32 build, and the tests
//! hold this tray to the DEM contracts (no overlap at spawn, restitution, friction
//! deceleration, determinism) and to the f64 tray's observables.

use rapier3d::prelude::{
    ActiveHooks, CoefficientCombineRule, ColliderBuilder, ContactModificationContext,
    FrictionModel, IntegrationParameters, PhysicsHooks, PhysicsWorld, Pose, RigidBodyBuilder,
    RigidBodyHandle, SharedShape, Vector,
};

use super::aperture::{AperturePlate, side_baffles};
use super::params::{DEFAULT_MAX_SPEED_M_S, particle_integration_parameters};
use super::spawn::{SpawnedParticle, spawn_particles};
use super::tray::{WALL_HEIGHT_M, WALL_THICKNESS_M};
use super::{DemError, MaterialTable, MaterialTag, ParticlesConfig, ScreeningCounter, TrayConfig};
use crate::engine::RunEnd;
use crate::watchdog::{self, Divergence};

/// `ip` (the f64 build's parameters) in the f32 build, field by field.
pub fn integration_parameters_f32(
    ip: &rapier3d_f64::prelude::IntegrationParameters,
) -> IntegrationParameters {
    let mut out = IntegrationParameters {
        dt: ip.dt as f32,
        min_ccd_dt: ip.min_ccd_dt as f32,
        warmstart_coefficient: ip.warmstart_coefficient as f32,
        length_unit: ip.length_unit as f32,
        normalized_allowed_linear_error: ip.normalized_allowed_linear_error as f32,
        normalized_max_corrective_velocity: ip.normalized_max_corrective_velocity as f32,
        normalized_prediction_distance: ip.normalized_prediction_distance as f32,
        normalized_max_linear_velocity: ip.normalized_max_linear_velocity as f32,
        num_solver_iterations: ip.num_solver_iterations,
        num_internal_pgs_iterations: ip.num_internal_pgs_iterations,
        num_internal_stabilization_iterations: ip.num_internal_stabilization_iterations,
        max_ccd_substeps: ip.max_ccd_substeps,
        contact_clustering: ip.contact_clustering,
        contact_recycling: ip.contact_recycling,
        normalized_contact_recycle_distance: ip.normalized_contact_recycle_distance as f32,
        friction_in_bias_pass: ip.friction_in_bias_pass,
        warmstart_joints: ip.warmstart_joints,
        friction_model: match ip.friction_model {
            rapier3d_f64::prelude::FrictionModel::Coulomb => FrictionModel::Coulomb,
            _ => FrictionModel::Simplified,
        },
        ..IntegrationParameters::default()
    };
    out.contact_softness.natural_frequency = ip.contact_softness.natural_frequency as f32;
    out.contact_softness.damping_ratio = ip.contact_softness.damping_ratio as f32;
    out.static_contact_softness.natural_frequency =
        ip.static_contact_softness.natural_frequency as f32;
    out.static_contact_softness.damping_ratio = ip.static_contact_softness.damping_ratio as f32;
    out
}

/// The f32 build's physics hooks setting each manifold's friction and restitution from
/// the two colliders' tags (the f64 [`PairwiseMaterials`](super::PairwiseMaterials)
/// logic, for the f32 build's types).
#[derive(Debug, Clone)]
struct PairwiseMaterials32 {
    table: MaterialTable,
}

impl PhysicsHooks for PairwiseMaterials32 {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let tag = |h| {
            context.colliders.get(h).map_or(MaterialTag::Other, |c| {
                MaterialTag::from_user_data(c.user_data)
            })
        };
        let (a, b) = (tag(context.collider1), tag(context.collider2));
        if let Some(m) = context.rigid_mut() {
            *m.friction = self.table.friction_of(a, b) as f32;
            *m.restitution = self.table.restitution_of(a, b) as f32;
        }
    }
}

/// `builder` tagged and given `table`'s coefficients, as
/// [`MaterialTable::collider`] does in the f64 build.
fn tagged(
    table: &MaterialTable,
    builder: ColliderBuilder,
    tag: MaterialTag,
    index: u64,
) -> ColliderBuilder {
    let t = tag as usize;
    let (friction, restitution) = match table.max_rule_coefficients() {
        Some(c) => c[t],
        None => (table.friction_of(tag, tag), table.restitution_of(tag, tag)),
    };
    let b = builder
        .user_data(tag.user_data(index))
        .friction(friction as f32)
        .friction_combine_rule(CoefficientCombineRule::Max)
        .restitution(restitution as f32)
        .restitution_combine_rule(CoefficientCombineRule::Max);
    if table.needs_hooks() {
        b.active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
    } else {
        b
    }
}

fn v32(x: f64, y: f64, z: f64) -> Vector {
    Vector::new(x as f32, y as f32, z as f32)
}

/// The tray of `config` in the f32 build: the world (the particles' integration
/// parameters) with the deck, side baffles and end walls on one kinematic body.
fn tray_world(
    config: &TrayConfig,
    particles: &ParticlesConfig,
    table: &MaterialTable,
) -> Result<(PhysicsWorld, RigidBodyHandle), DemError> {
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
        gravity: v32(0.0, -crate::constants::GRAVITY_M_S2, 0.0),
        integration_parameters: integration_parameters_f32(&ip),
        ..PhysicsWorld::default()
    };
    let deck = world.insert_body(RigidBodyBuilder::kinematic_position_based());
    let t = config.thickness_m;
    let plate = match config.apertures {
        Some((aperture_m, pitch_m)) => {
            let plate = AperturePlate {
                length_m: config.length_m,
                width_m: config.width_m,
                thickness_m: t,
                aperture_m,
                pitch_m,
            };
            plate.validate()?;
            let hy = (0.5 * t) as f32;
            let parts = plate
                .pieces()
                .into_iter()
                .map(|([cx, cz], [hx, hz])| {
                    (
                        Pose::translation(cx as f32, 0.0, cz as f32),
                        SharedShape::cuboid(hx as f32, hy, hz as f32),
                    )
                })
                .collect();
            ColliderBuilder::new(SharedShape::compound(parts))
        }
        None => ColliderBuilder::cuboid(hl as f32, (0.5 * t) as f32, hw as f32),
    };
    let plate = plate.translation(v32(0.0, -0.5 * t, 0.0));
    world.insert_collider(tagged(table, plate, MaterialTag::Panel, 0), Some(deck));
    // The f64 baffles' geometry, rebuilt in f32.
    for (i, b) in side_baffles(config.length_m, hw, -t, WALL_HEIGHT_M, WALL_THICKNESS_M)
        .into_iter()
        .enumerate()
    {
        let c = b.build();
        let he = c
            .shape()
            .as_cuboid()
            .expect("a baffle is a cuboid")
            .half_extents;
        let p = c.translation();
        let b32 = ColliderBuilder::cuboid(he.x as f32, he.y as f32, he.z as f32)
            .translation(v32(p.x, p.y, p.z));
        world.insert_collider(
            tagged(table, b32, MaterialTag::Baffle, i as u64),
            Some(deck),
        );
    }
    for side in [-1.0, 1.0] {
        let wall = ColliderBuilder::cuboid(
            (0.5 * WALL_THICKNESS_M) as f32,
            (0.5 * WALL_HEIGHT_M) as f32,
            (hw + WALL_THICKNESS_M) as f32,
        )
        .translation(v32(
            side * (hl + 0.5 * WALL_THICKNESS_M),
            0.5 * WALL_HEIGHT_M - t,
            0.0,
        ));
        world.insert_collider(tagged(table, wall, MaterialTag::Other, 0), Some(deck));
    }
    Ok((world, deck))
}

/// Particles in a vibrated tray, in rapier's f32 build: the [`Tray`](super::Tray) of
/// the same config and seed, with the same spawned particles.
pub struct Tray32 {
    /// The rapier world (f32 build).
    pub world: PhysicsWorld,
    /// Body of each particle.
    pub bodies: Vec<RigidBodyHandle>,
    /// Class, radius and spawn centre of each particle (f64, as spawned).
    pub spawned: Vec<SpawnedParticle>,
    /// The screening counter (meaningful with an apertured deck).
    pub screening: ScreeningCounter,
    hooks: Option<PairwiseMaterials32>,
    deck: RigidBodyHandle,
    config: TrayConfig,
    step: u64,
    divergence: Option<Divergence>,
}

impl Tray32 {
    /// Build the tray and spawn `particles` on it with `seed` (the particles of
    /// [`Tray::new`](super::Tray::new) with the same arguments, rounded to f32).
    pub fn new(
        particles: &ParticlesConfig,
        config: &TrayConfig,
        seed: u64,
    ) -> Result<Self, DemError> {
        config.validate(particles)?;
        let p = config.spawn_particles_config(particles);
        let table = p.material_table();
        let (mut world, deck) = tray_world(config, &p, &table)?;
        let spawned = spawn_particles(&p, seed)?;
        let mut bodies = Vec::with_capacity(spawned.len());
        for (i, s) in spawned.iter().enumerate() {
            let collider = tagged(
                &table,
                ColliderBuilder::ball(s.radius_m as f32).density(p.density_kg_m3 as f32),
                MaterialTag::Particle,
                i as u64,
            );
            let [x, y, z] = s.center_m;
            let body = RigidBodyBuilder::dynamic()
                .translation(v32(x, y, z))
                .can_sleep(false);
            bodies.push(world.insert(body, collider).0);
        }
        let hl = 0.5 * config.length_m;
        let radii: Vec<f64> = p.size_classes.iter().map(|c| c.radius_m).collect();
        let classes: Vec<usize> = spawned.iter().map(|s| s.class).collect();
        let screening = ScreeningCounter::new(&radii, classes, p.cut_size_m, [-hl, hl]);
        let hooks = table.needs_hooks().then_some(PairwiseMaterials32 { table });
        Ok(Self {
            world,
            bodies,
            spawned,
            screening,
            hooks,
            deck,
            config: config.clone(),
            step: 0,
            divergence: None,
        })
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.bodies.len()
    }

    /// True without particles.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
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

    /// The watchdog's finding, if it stopped the tray.
    pub fn divergence(&self) -> Option<&Divergence> {
        self.divergence.as_ref()
    }

    /// Current centre of each particle, m.
    pub fn centers_m(&self) -> Vec<[f64; 3]> {
        self.bodies
            .iter()
            .map(|&h| {
                let p = self.world.bodies[h].translation();
                [p.x as f64, p.y as f64, p.z as f64]
            })
            .collect()
    }

    /// Current linear velocity of each particle, m/s.
    pub fn velocities_m_s(&self) -> Vec<[f64; 3]> {
        self.bodies
            .iter()
            .map(|&h| {
                let v = self.world.bodies[h].linvel();
                [v.x as f64, v.y as f64, v.z as f64]
            })
            .collect()
    }

    fn rapier_step(&mut self) {
        match &self.hooks {
            Some(h) => self.world.step_with_events(h, &()),
            None => self.world.step(),
        }
    }

    /// Let the bed fall onto the still deck for `duration_s` at `dt_s`
    /// ([`Tray::settle`](super::Tray::settle)); returns the largest particle speed, m/s.
    pub fn settle(&mut self, duration_s: f64, dt_s: f64) -> f64 {
        let run_dt = self.world.integration_parameters.dt;
        self.world.integration_parameters.dt = dt_s as f32;
        let y = self.deck_y_m(self.time_s());
        for _ in 0..(duration_s / dt_s).ceil() as u64 {
            self.world.bodies[self.deck].set_next_kinematic_translation(v32(0.0, y, 0.0));
            self.rapier_step();
        }
        self.world.integration_parameters.dt = run_dt;
        self.velocities_m_s()
            .iter()
            .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
            .fold(0.0, f64::max)
    }

    /// One step ([`Tray::step`](super::Tray::step)): deck to its end-of-step position,
    /// rapier's step, screening counter, watchdog.
    pub fn step(&mut self) {
        let t_next = (self.step + 1) as f64 * self.config.dt_s;
        let y = self.deck_y_m(t_next);
        self.world.bodies[self.deck].set_next_kinematic_translation(v32(0.0, y, 0.0));
        self.rapier_step();
        self.step += 1;
        let bottom = y - self.config.thickness_m;
        let centers = self.centers_m();
        for (i, c) in centers.iter().enumerate() {
            self.screening.observe(i, *c, bottom);
        }
        if self.divergence.is_none() {
            let world = watchdog::World {
                origin_m: [0.0; 3],
                radius_m: watchdog::particle_world_radius_m(
                    self.config.length_m.max(self.config.width_m),
                    DEFAULT_MAX_SPEED_M_S,
                    crate::constants::GRAVITY_M_S2,
                ),
                floor_y_m: bottom - WALL_HEIGHT_M,
            };
            self.divergence = watchdog::check_positions(
                centers.into_iter().enumerate(),
                &world,
                "particle",
                t_next,
                self.step,
            )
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

    /// One row of the tray trace ([`TRAY_CHANNELS`](super::TRAY_CHANNELS)), summed in
    /// f64: deck top, mass-weighted centre height, the same above the deck, kinetic
    /// energy per particle.
    pub fn sample(&self) -> [f64; 4] {
        let (mut m_sum, mut my, mut ke) = (0.0, 0.0, 0.0);
        for (h, p) in self.bodies.iter().zip(&self.spawned) {
            let b = &self.world.bodies[*h];
            let m = b.mass() as f64;
            let v = b.linvel();
            let w = b.angvel();
            let sq = |x: f32, y: f32, z: f32| {
                let (x, y, z) = (x as f64, y as f64, z as f64);
                x * x + y * y + z * z
            };
            m_sum += m;
            my += m * b.translation().y as f64;
            ke += 0.5 * m * sq(v.x, v.y, v.z)
                + 0.5 * 0.4 * m * p.radius_m * p.radius_m * sq(w.x, w.y, w.z);
        }
        let deck = self.deck_y_m(self.time_s());
        let com = if m_sum > 0.0 { my / m_sum } else { deck };
        [deck, com, com - deck, ke / self.len().max(1) as f64]
    }
}
