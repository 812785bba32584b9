//! [`SlabTray`]: the vibrated tray decomposed along the deck into slabs, one rapier
//! world each, coupled through dynamic ghost copies in a halo band.
//!
//! The deck's x range is cut into `K` equal slabs. A particle is *owned* by the slab
//! its centre lies in (the end slabs reach past the end walls); a slab also holds a
//! *ghost* of every particle owned by another slab whose centre is within `halo_m` of
//! its own x range. Every world holds the whole tray (deck, baffles, end walls: a few
//! colliders), so each world is a small tray with a cut bed, whose working set stays
//! near the cache-sized one of a small count.
//!
//! One step:
//! 1. every world's deck is moved to its position at the end of the step;
//! 2. the worlds step, independently (on the rayon pool when `K > 1`);
//! 3. for every particle, its owner's new state (position, orientation, velocities)
//!    is authoritative: every other copy is overwritten with it, copies are inserted in
//!    the slabs whose halo it entered and removed from those it left, and it changes
//!    owner when its centre crossed into another slab.
//!
//! **Why dynamic ghosts.** A ghost takes part in its slab's contact solve as a normal
//! dynamic body of the particle's mass, and its own result is thrown away at the
//! exchange. A pair across a boundary is thus solved twice, once in each slab, each
//! time with the right effective mass `m_i m_j / (m_i + m_j)`, and each owner keeps the
//! impulse its own world gave it. A kinematic ghost would be an infinite mass: the
//! owned particle would bounce off its neighbour as off a moving wall, with the
//! reduced mass `m_i` instead, which puts energy into the bed in a constraint solver
//! (the impulse that should have been shared goes all into the owned particle). The
//! error of dynamic ghosts is at the halo's outer edge, where a ghost misses some of
//! its own neighbours; the default halo (two largest diameters) keeps every neighbour
//! of a ghost that touches an owned particle. Momentum is exchanged pairwise, so it is
//! conserved only to the difference between the two slabs' solutions of a pair.
//!
//! **Determinism.** Each world steps alone, from a state built by the same sequential
//! exchange, so the result does not depend on the number of threads at all (tested).

use rapier3d_f64::prelude::{
    ColliderBuilder, PhysicsWorld, RigidBodyHandle, RigidBodyType, Vector,
};
use rayon::prelude::*;

use super::params::particle_body;
use super::spawn::{SpawnedParticle, spawn_particles};
use super::{DemError, MaterialTable, MaterialTag, PairwiseMaterials, ParticlesConfig, TrayConfig};
use crate::watchdog::{self, Divergence};

/// One slab: its world, its deck body, and the copy of every particle present in it.
struct Slab {
    world: PhysicsWorld,
    deck: RigidBodyHandle,
    /// The body of each particle's copy in this slab, if it has one.
    copy: Vec<Option<RigidBodyHandle>>,
    hooks: Option<PairwiseMaterials>,
}

impl Slab {
    fn step(&mut self, deck_y_m: f64) {
        self.world.bodies[self.deck]
            .set_next_kinematic_translation(Vector::new(0.0, deck_y_m, 0.0));
        super::step_world(&mut self.world, self.hooks.as_ref());
    }
}

/// The state a particle's owner hands to its copies.
#[derive(Clone, Copy)]
struct State {
    pose: rapier3d_f64::prelude::Pose,
    linvel: Vector,
    angvel: rapier3d_f64::prelude::AngVector,
}

/// A particle's owned body: mass kg, centre m, linear velocity m/s, angular velocity
/// rad/s.
pub type OwnedState = (f64, [f64; 3], [f64; 3], [f64; 3]);

/// The tray's particles in `K` slab worlds along the deck (see the module docs).
pub struct SlabTray {
    slabs: Vec<Slab>,
    /// Owner slab of each particle.
    owner: Vec<usize>,
    /// Class, radius and spawn centre of each particle.
    pub spawned: Vec<SpawnedParticle>,
    particles: ParticlesConfig,
    table: MaterialTable,
    /// x of the inner slab boundaries, m (K − 1 of them, increasing).
    cuts_m: Vec<f64>,
    halo_m: f64,
    config: TrayConfig,
    step: u64,
    divergence: Option<Divergence>,
}

/// The default halo: two largest particle diameters, m.
pub fn default_halo_m(particles: &ParticlesConfig) -> f64 {
    4.0 * particles.max_radius_m()
}

impl SlabTray {
    /// Build the tray of `config` cut into `slabs` slabs with a halo of `halo_m`, and
    /// spawn `particles` with `seed` exactly as [`Tray::new`](super::Tray::new) does.
    pub fn new(
        particles: &ParticlesConfig,
        config: &TrayConfig,
        seed: u64,
        slabs: usize,
        halo_m: f64,
    ) -> Result<Self, DemError> {
        config.validate(particles)?;
        let p = config.spawn_particles_config(particles);
        let spawned = spawn_particles(&p, seed)?;
        Self::with_spawned(&p, config, spawned, slabs, halo_m)
    }

    /// The tray of `config` cut into `slabs` slabs with a halo of `halo_m`, holding the
    /// given `spawned` particles at rest (`particles` gives their material).
    pub fn with_spawned(
        particles: &ParticlesConfig,
        config: &TrayConfig,
        spawned: Vec<SpawnedParticle>,
        slabs: usize,
        halo_m: f64,
    ) -> Result<Self, DemError> {
        let p = particles;
        if slabs == 0 {
            return Err(DemError::invalid(
                "tray.slabs",
                0.0,
                "give at least one slab (1: one world)",
            ));
        }
        let width = config.length_m / slabs as f64;
        if slabs > 1 && !(halo_m.is_finite() && halo_m > 0.0 && halo_m <= width) {
            return Err(DemError::invalid(
                "tray.halo_m",
                halo_m,
                &format!(
                    "the halo must be positive and at most a slab's width ({width:.4} m with \
                     {slabs} slabs): use fewer slabs or a narrower halo"
                ),
            ));
        }
        let x0 = -0.5 * config.length_m;
        let cuts_m = (1..slabs).map(|k| x0 + k as f64 * width).collect();
        let mut out = Self {
            slabs: Vec::with_capacity(slabs),
            owner: vec![0; spawned.len()],
            spawned,
            particles: p.clone(),
            table: p.material_table(),
            cuts_m,
            halo_m,
            config: config.clone(),
            step: 0,
            divergence: None,
        };
        let table = p.material_table();
        for _ in 0..slabs {
            let (world, deck) = config.world(p)?;
            out.slabs.push(Slab {
                world,
                deck,
                copy: vec![None; out.spawned.len()],
                hooks: table.needs_hooks().then(|| PairwiseMaterials {
                    table: table.clone(),
                }),
            });
        }
        for i in 0..out.spawned.len() {
            let c = out.spawned[i].center_m;
            let o = out.slab_of(c[0]);
            out.owner[i] = o;
            let state = State {
                pose: rapier3d_f64::prelude::Pose::from_translation(Vector::new(c[0], c[1], c[2])),
                linvel: Vector::ZERO,
                angvel: Default::default(),
            };
            for s in 0..slabs {
                if out.wants(s, c[0]) {
                    out.insert_copy(s, i, &state);
                }
            }
        }
        Ok(out)
    }

    /// Number of slabs.
    pub fn slab_count(&self) -> usize {
        self.slabs.len()
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.spawned.len()
    }

    /// True without particles.
    pub fn is_empty(&self) -> bool {
        self.spawned.is_empty()
    }

    /// The halo's width, m.
    pub fn halo_m(&self) -> f64 {
        self.halo_m
    }

    /// Bodies in each slab's world (owned particles and ghosts, without the deck).
    pub fn bodies_per_slab(&self) -> Vec<usize> {
        self.slabs
            .iter()
            .map(|s| s.copy.iter().filter(|c| c.is_some()).count())
            .collect()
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

    /// The watchdog's finding, once a step produced a diverged particle.
    pub fn divergence(&self) -> Option<&Divergence> {
        self.divergence.as_ref()
    }

    /// The slab owning a particle centred at `x_m`.
    fn slab_of(&self, x_m: f64) -> usize {
        self.cuts_m.partition_point(|&c| c <= x_m)
    }

    /// Whether slab `s` holds a copy of a particle centred at `x_m`: its own, or one
    /// within the halo of its x range.
    fn wants(&self, s: usize, x_m: f64) -> bool {
        let lo = if s == 0 {
            f64::NEG_INFINITY
        } else {
            self.cuts_m[s - 1] - self.halo_m
        };
        let hi = if s + 1 == self.slabs.len() {
            f64::INFINITY
        } else {
            self.cuts_m[s] + self.halo_m
        };
        x_m >= lo && x_m < hi
    }

    fn insert_copy(&mut self, s: usize, i: usize, state: &State) {
        let p = &self.spawned[i];
        let collider = self.table.collider(
            ColliderBuilder::ball(p.radius_m).density(self.particles.density_kg_m3),
            MaterialTag::Particle,
            i as u64,
        );
        let body = particle_body([0.0; 3])
            .pose(state.pose)
            .linvel(state.linvel)
            .angvel(state.angvel);
        let (b, _) = self.slabs[s].world.insert(body, collider);
        self.slabs[s].copy[i] = Some(b);
    }

    fn state(&self, s: usize, i: usize) -> State {
        let b = &self.slabs[s].world.bodies[self.slabs[s].copy[i].expect("the owner's copy")];
        State {
            pose: *b.position(),
            linvel: b.linvel(),
            angvel: b.angvel(),
        }
    }

    /// Step every slab to the deck height `deck_y_m` at the end of the step, then
    /// exchange owners' states with their copies.
    fn advance(&mut self, deck_y_m: f64) {
        if self.slabs.len() > 1 {
            self.slabs.par_iter_mut().for_each(|s| s.step(deck_y_m));
        } else {
            self.slabs[0].step(deck_y_m);
        }
        if self.slabs.len() > 1 {
            self.exchange();
        }
    }

    fn exchange(&mut self) {
        for i in 0..self.spawned.len() {
            let o = self.owner[i];
            let st = self.state(o, i);
            let x = st.pose.translation.x;
            for s in 0..self.slabs.len() {
                if s == o {
                    continue;
                }
                let want = self.wants(s, x);
                match (self.slabs[s].copy[i], want) {
                    (Some(h), true) => {
                        let b = &mut self.slabs[s].world.bodies[h];
                        b.set_position(st.pose, false);
                        b.set_linvel(st.linvel, false);
                        b.set_angvel(st.angvel, false);
                    }
                    (Some(h), false) => {
                        self.slabs[s].world.remove_body(h);
                        self.slabs[s].copy[i] = None;
                    }
                    (None, true) => self.insert_copy(s, i, &st),
                    (None, false) => {}
                }
            }
            // The old owner's copy stays while the particle is in its halo (it always
            // is right after crossing: the halo is wider than a step's travel).
            let new = self.slab_of(x);
            if new != o {
                debug_assert!(self.slabs[new].copy[i].is_some());
                self.owner[i] = new;
                if !self.wants(o, x) {
                    let h = self.slabs[o].copy[i].take().expect("the owner's copy");
                    self.slabs[o].world.remove_body(h);
                }
            }
        }
    }

    /// Let the bed fall onto the still deck for `duration_s` at `dt_s` (see
    /// [`Tray::settle`](super::Tray::settle)); returns the largest particle speed, m/s.
    pub fn settle(&mut self, duration_s: f64, dt_s: f64) -> f64 {
        let run_dt = self.config.dt_s;
        for s in &mut self.slabs {
            s.world.integration_parameters.dt = dt_s;
        }
        let y = self.deck_y_m(self.time_s());
        for _ in 0..(duration_s / dt_s).ceil() as u64 {
            self.advance(y);
        }
        for s in &mut self.slabs {
            s.world.integration_parameters.dt = run_dt;
        }
        (0..self.len())
            .map(|i| self.state(self.owner[i], i).linvel.length())
            .fold(0.0, f64::max)
    }

    /// One step: the deck to its position at the end of the step, every slab stepped,
    /// the states exchanged, and the watchdog run on the owned particles.
    pub fn step(&mut self) {
        let t_next = (self.step + 1) as f64 * self.config.dt_s;
        let y = self.deck_y_m(t_next);
        self.advance(y);
        self.step += 1;
        if self.divergence.is_none() {
            let world = self.config.watchdog_world();
            let positions = (0..self.len()).map(|i| {
                let p = self.state(self.owner[i], i).pose.translation;
                (i, [p.x, p.y, p.z])
            });
            self.divergence =
                watchdog::check_positions(positions, &world, "particle", t_next, self.step)
                    .map(|d| d.with_hint("reduce the tray's dt_s"));
        }
    }

    /// The slab owning particle `i`.
    pub fn owner_of(&self, i: usize) -> usize {
        self.owner[i]
    }

    /// Set particle `i`'s linear velocity, m/s (its owner and every ghost).
    pub fn set_linvel(&mut self, i: usize, v_m_s: [f64; 3]) {
        for s in &mut self.slabs {
            if let Some(h) = s.copy[i] {
                s.world.bodies[h].set_linvel(Vector::new(v_m_s[0], v_m_s[1], v_m_s[2]), true);
            }
        }
    }

    /// Check the decomposition: every particle is owned by the slab its centre lies
    /// in, has a copy exactly in the slabs whose x range plus halo holds its centre,
    /// and every ghost carries its owner's state bit for bit. The first violation.
    pub fn check_copies(&self) -> Result<(), String> {
        for i in 0..self.len() {
            let o = self.owner[i];
            let st = self.state(o, i);
            let x = st.pose.translation.x;
            if self.slab_of(x) != o {
                return Err(format!("particle {i} at x = {x} owned by slab {o}"));
            }
            for (k, s) in self.slabs.iter().enumerate() {
                match (s.copy[i], self.wants(k, x)) {
                    (Some(h), true) => {
                        let b = &s.world.bodies[h];
                        if k != o
                            && (*b.position() != st.pose
                                || b.linvel() != st.linvel
                                || b.angvel() != st.angvel)
                        {
                            return Err(format!("ghost of particle {i} in slab {k} is stale"));
                        }
                    }
                    (None, false) => {}
                    (c, _) => {
                        return Err(format!(
                            "particle {i} at x = {x}: copy in slab {k} is {c:?}, halo {}",
                            self.halo_m
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Each particle's owned body: (mass, centre, linear velocity, angular velocity).
    pub fn owned_states(&self) -> Vec<OwnedState> {
        (0..self.len())
            .map(|i| {
                let s = &self.slabs[self.owner[i]];
                let b = &s.world.bodies[s.copy[i].expect("the owner's copy")];
                debug_assert_eq!(b.body_type(), RigidBodyType::Dynamic);
                let (p, v, w) = (b.translation(), b.linvel(), b.angvel());
                (b.mass(), [p.x, p.y, p.z], [v.x, v.y, v.z], [w.x, w.y, w.z])
            })
            .collect()
    }
}
