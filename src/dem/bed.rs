//! [`ParticleBed`]: the particles of a [`ParticlesConfig`] inserted into a rapier world.

use rapier3d_f64::prelude::{ColliderBuilder, ColliderHandle, PhysicsWorld, RigidBodyHandle};

use super::params::particle_body;
use super::spawn::{SpawnedParticle, spawn_particles};
use super::{DemError, MaterialTable, MaterialTag, PairwiseMaterials, ParticlesConfig};

/// Particles living in a [`PhysicsWorld`]: one dynamic body with one sphere collider
/// each, tagged [`MaterialTag::Particle`] with the particle's index.
#[derive(Debug, Clone)]
pub struct ParticleBed {
    /// Body of each particle.
    pub bodies: Vec<RigidBodyHandle>,
    /// Collider of each particle.
    pub colliders: Vec<ColliderHandle>,
    /// Class, radius and spawn centre of each particle.
    pub spawned: Vec<SpawnedParticle>,
    /// The pairwise coefficients the colliders were built with.
    pub table: MaterialTable,
}

impl ParticleBed {
    /// Spawn `config.count` particles with `seed` (the scenario's seed) and insert them.
    pub fn insert(
        world: &mut PhysicsWorld,
        config: &ParticlesConfig,
        seed: u64,
    ) -> Result<Self, DemError> {
        let spawned = spawn_particles(config, seed)?;
        let table = config.material_table();
        let mut bodies = Vec::with_capacity(spawned.len());
        let mut colliders = Vec::with_capacity(spawned.len());
        for (i, p) in spawned.iter().enumerate() {
            let collider = table.collider(
                ColliderBuilder::ball(p.radius_m).density(config.density_kg_m3),
                MaterialTag::Particle,
                i as u64,
            );
            let (b, c) = world.insert(particle_body(p.center_m), collider);
            bodies.push(b);
            colliders.push(c);
        }
        Ok(Self {
            bodies,
            colliders,
            spawned,
            table,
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

    /// The hooks to pass to every step, when the table needs them.
    pub fn hooks(&self) -> Option<PairwiseMaterials> {
        self.table.needs_hooks().then(|| PairwiseMaterials {
            table: self.table.clone(),
        })
    }

    /// Class index of each particle.
    pub fn classes(&self) -> Vec<usize> {
        self.spawned.iter().map(|p| p.class).collect()
    }

    /// Current centre of each particle, m.
    pub fn centers_m(&self, world: &PhysicsWorld) -> Vec<[f64; 3]> {
        let mut out = Vec::with_capacity(self.len());
        self.centers_into(world, &mut out);
        out
    }

    /// [`centers_m`](Self::centers_m) into `out` (cleared first), reusing its storage.
    pub fn centers_into(&self, world: &PhysicsWorld, out: &mut Vec<[f64; 3]>) {
        out.clear();
        out.extend(self.bodies.iter().map(|&h| {
            let p = world.bodies[h].translation();
            [p.x, p.y, p.z]
        }));
    }

    /// Current linear velocity of each particle, m/s.
    pub fn velocities_m_s(&self, world: &PhysicsWorld) -> Vec<[f64; 3]> {
        self.bodies
            .iter()
            .map(|&h| {
                let v = world.bodies[h].linvel();
                [v.x, v.y, v.z]
            })
            .collect()
    }
}
