//! What a DEM step costs and why: contacts per particle ([`contact_counts`]) and the
//! wall time of rapier's stages ([`StageTimes`], from its `profiler` counters).
//!
//! Rapier's step runs user changes, the broad phase (BVH of the colliders' AABBs,
//! giving candidate pairs), the narrow phase (contact manifolds of every candidate
//! pair, solver-graph upkeep), islands, then `num_solver_iterations` substeps of the
//! contact solver (constraint update, warm start, PGS solve, integration), then the
//! final broad-phase update and CCD. The broad and narrow phases run once per step and
//! scale with the number of candidate pairs; the solver runs per substep and scales
//! with the touching (solver) contacts. Counting both per particle tells whether a
//! cost that grows with the particle count comes from more work per particle or from
//! slower work (docs/dem.md, "Speed").
//!
//! ## References
//! - Rapier 0.36 sources: `pipeline/physics_pipeline/substep.rs` (stages and their
//!   counters), `counters/` (the `profiler` feature's timers).

use rapier3d_f64::counters::Counters;
use rapier3d_f64::prelude::PhysicsWorld;

use super::MaterialTag;

/// Contacts per particle in the narrow phase, counted over pair ends on particles
/// (a particle on the deck touching two others has three touching contacts).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct ContactCounts {
    /// Narrow-phase pairs (broad-phase AABB overlaps, touching or not) per particle.
    pub pairs_per_particle: f64,
    /// Pairs with at least one solver contact (touching or within the prediction
    /// distance) per particle.
    pub touching_per_particle: f64,
}

/// Count the contacts of the particles (colliders tagged
/// [`MaterialTag::Particle`](super::MaterialTag::Particle)) of `world`.
pub fn contact_counts(world: &PhysicsWorld) -> ContactCounts {
    let is_particle = |h| {
        world
            .colliders
            .get(h)
            .is_some_and(|c: &rapier3d_f64::prelude::Collider| {
                MaterialTag::from_user_data(c.user_data) == MaterialTag::Particle
            })
    };
    let particles = world
        .colliders
        .iter()
        .filter(|(_, c)| MaterialTag::from_user_data(c.user_data) == MaterialTag::Particle)
        .count();
    let (mut pairs, mut touching) = (0usize, 0usize);
    for p in world.narrow_phase.contact_pairs() {
        let ends = is_particle(p.collider1) as usize + is_particle(p.collider2) as usize;
        pairs += ends;
        if p.has_any_active_contact() {
            touching += ends;
        }
    }
    let n = particles.max(1) as f64;
    ContactCounts {
        pairs_per_particle: pairs as f64 / n,
        touching_per_particle: touching as f64 / n,
    }
}

/// Whether rapier's stage timers are compiled in (`--features profiler`); without them
/// every [`StageTimes`] reads zero and the benchmarks leave the stage split out.
pub const STAGE_TIMES_ENABLED: bool = cfg!(feature = "profiler");

/// Wall time of rapier's stages over one or more steps, s (rapier's `profiler`
/// counters; wall clock, so a preempted step inflates whichever stage was running).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct StageTimes {
    /// Whole step.
    pub step_s: f64,
    /// Broad phase, including the final BVH update after the substeps.
    pub broad_phase_s: f64,
    /// Narrow phase: contact manifolds and solver-graph upkeep.
    pub narrow_phase_s: f64,
    /// Constraint solver: all substeps (constraint update, warm start, solve,
    /// integration).
    pub solver_s: f64,
}

impl StageTimes {
    /// Add the stage times of the step `counters` last recorded.
    pub fn add(&mut self, counters: &Counters) {
        let ms = 1e-3;
        self.step_s += counters.step_time_ms() * ms;
        self.broad_phase_s += (counters.cd.broad_phase_time.time_ms()
            + counters.cd.final_broad_phase_time.time_ms())
            * ms;
        self.narrow_phase_s += counters.cd.narrow_phase_time.time_ms() * ms;
        self.solver_s += counters.stages.solver_time.time_ms() * ms;
    }

    /// Every time multiplied by `k`.
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            step_s: self.step_s * k,
            broad_phase_s: self.broad_phase_s * k,
            narrow_phase_s: self.narrow_phase_s * k,
            solver_s: self.solver_s * k,
        }
    }

    /// The sum of two records.
    pub fn plus(&self, o: &Self) -> Self {
        Self {
            step_s: self.step_s + o.step_s,
            broad_phase_s: self.broad_phase_s + o.broad_phase_s,
            narrow_phase_s: self.narrow_phase_s + o.narrow_phase_s,
            solver_s: self.solver_s + o.solver_s,
        }
    }

    /// The rest of the step: user changes, islands, CCD, body updates.
    pub fn other_s(&self) -> f64 {
        (self.step_s - self.broad_phase_s - self.narrow_phase_s - self.solver_s).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::{ParticlesConfig, particle_body, particle_world};
    use rapier3d_f64::prelude::{ColliderBuilder, RigidBodyBuilder, Vector};

    /// Two overlapping balls, one of them on a small slab, and a lone ball: 3 pair
    /// ends on particles (ball–ball counts twice, ball–slab once) over 3 particles.
    #[test]
    fn contact_counts_count_pair_ends_on_particles() {
        let r = 5e-3;
        let table = ParticlesConfig::paper().material_table();
        let mut world = particle_world(1e-5, r, 15.0);
        world.gravity = Vector::ZERO;
        let ball = |i| table.collider(ColliderBuilder::ball(r), MaterialTag::Particle, i);
        for (i, x) in [0.0, 2.0 * r - 1e-5, 1.0].into_iter().enumerate() {
            world.insert(particle_body([x, 0.0, 0.0]), ball(i as u64));
        }
        let ground = world.insert_body(RigidBodyBuilder::fixed());
        let slab = ColliderBuilder::cuboid(0.5 * r, 1e-3, 0.5 * r).translation(Vector::new(
            0.0,
            -r - 1e-3 + 1e-5,
            0.0,
        ));
        world.insert_collider(table.collider(slab, MaterialTag::Panel, 0), Some(ground));
        world.step();
        let c = contact_counts(&world);
        assert_eq!(c.pairs_per_particle, 1.0, "{c:?}");
        assert_eq!(c.touching_per_particle, 1.0, "{c:?}");
    }
}
