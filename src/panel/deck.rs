//! [`PanelDeck`]: a loaded panel — the [`PanelChain`] between its two clamps, side
//! baffles and end walls on one kinematic body of their own, and a [`ParticleBed`]
//! spawned above the panel. The identification rig uses it with the walls at rest; the
//! loaded machine places it between the main and the floating frame and moves the
//! clamps and the walls with the frames.
//!
//! Geometry (x along the span from clamp A at `origin`, y the panel normal, z across):
//!
//! - **Baffles**: two plates at z = ±(w/2 + [`BAFFLE_GAP_M`]) (the gap is below the
//!   smallest particle diameter), from [`BAFFLE_DEPTH_M`] below the clamp line (below
//!   the deepest sag of a loaded panel) to `baffle_height_m` above it, long enough to
//!   cover the span and the stroke at both ends.
//! - **End walls**: plates across the width standing *over* the panel, their lower edge
//!   [`END_WALL_GAP_M`] above the panel's upper face, their outer face `stroke_m` +
//!   [`END_WALL_CLEARANCE_M`] inside each clamp. The panel (which never collides with
//!   walls) slides beneath them, so a clamp moving by the stroke relative to the walls
//!   never meets a wall, and no particle can be trapped between a wall and a clamp or
//!   a panel end. The gap under a wall (its 1 mm plus the panel's sag there, a few mm)
//!   stays below the smallest diameter.
//! - **Walls on their own body**: with the end walls on the clamp bodies, particles
//!   pressed between a wall and the sagging panel close a force loop through the clamp
//!   body that the joint reaction does not see (measured: 153 N of clamp reaction
//!   against a 79 N weight). On a separate body every wall contact is an external force
//!   on the bed, and the clamps carry the rest.
//! - **Particles** spawn over the area between the end walls and the baffles (the
//!   panel's area less the two end strips), from [`SPAWN_CLEARANCE_M`] above the panel:
//!   the `spawn` footprint of the particles section is replaced by this one (its
//!   packing fraction and gap are kept).
//!
//! Friction is pairwise through the bed's [`crate::dem::MaterialTable`]: segments are
//! tagged `Panel`, baffles and end walls `Baffle` (the paper's 0.48 and 0.63).
//!
//! ## References
//! - The paper, §3.1–3.3 (panel with baffles and a material group, Figure 6).
//! - docs/panel.md (the chain and the deck), docs/dem.md (the particles).

use rapier3d_f64::prelude::*;

use super::chain::{GROUP_PARTICLE, GROUP_WALL, PanelChain};
use crate::dem::{DemError, MaterialTag, PairwiseMaterials, ParticleBed, ParticlesConfig};
use crate::scenario::PanelChainConfig;

/// Thickness of baffles and end walls, m.
pub const WALL_THICKNESS_M: f64 = 0.005;
/// Clearance between a baffle and the panel's edge, m (below the smallest diameter).
pub const BAFFLE_GAP_M: f64 = 1.0e-3;
/// How far the baffles reach below the clamp line, m: below the deepest sag of the
/// loaded panel (~20 mm taut, ~40 mm slack with 800 particles).
pub const BAFFLE_DEPTH_M: f64 = 0.1;
/// Gap between an end wall's lower edge and the panel's upper face at rest, m.
pub const END_WALL_GAP_M: f64 = 1.0e-3;
/// Clearance beyond the stroke between a clamp and the outer face of its end wall, m.
pub const END_WALL_CLEARANCE_M: f64 = 1.0e-3;
/// Height of the spawn region's floor above the panel's upper face, m.
pub const SPAWN_CLEARANCE_M: f64 = 1.0e-3;

/// A loaded panel in a [`PhysicsWorld`].
#[derive(Debug, Clone)]
pub struct PanelDeck {
    /// The panel between clamp A (at `origin_m`) and clamp B.
    pub chain: PanelChain,
    /// The particles.
    pub bed: ParticleBed,
    /// The kinematic body carrying the baffles and end walls.
    pub walls: RigidBodyHandle,
    /// The wall colliders: two baffles, then end wall A, end wall B.
    pub wall_colliders: Vec<ColliderHandle>,
    /// Rest position of clamp A and of the walls body, m.
    pub origin_m: Vector,
    /// Inner faces of the end walls along x, relative to `origin_m`, m.
    pub bed_x_m: [f64; 2],
    /// Total particle mass, kg.
    pub particle_mass_kg: f64,
}

impl PanelDeck {
    /// Build the panel `panel` with clamp A at `origin`, the baffles and end walls on a
    /// kinematic body at `origin` (clear of a relative clamp stroke of ±`stroke_m`), and
    /// `particles.count` particles spawned above the panel with `seed`.
    pub fn build(
        world: &mut PhysicsWorld,
        panel: &PanelChainConfig,
        particles: &ParticlesConfig,
        origin: Vector,
        stroke_m: f64,
        seed: u64,
    ) -> Result<Self, DemError> {
        if !(stroke_m.is_finite() && stroke_m >= 0.0) {
            return Err(DemError::invalid(
                "panel_deck.stroke_m",
                stroke_m,
                "must be zero or positive",
            ));
        }
        let table = particles.material_table();
        let chain = PanelChain::build(world, panel, origin, &table)?;
        let span = panel.mount_stretch * panel.length_m;
        let (t, h, half_w) = (
            panel.thickness_m,
            panel.baffle_height_m,
            0.5 * panel.width_m,
        );
        let inset = stroke_m + END_WALL_CLEARANCE_M;
        let bed_x_m = [inset + WALL_THICKNESS_M, span - inset - WALL_THICKNESS_M];
        if bed_x_m[1] - bed_x_m[0] <= 2.0 * particles.max_radius_m() {
            return Err(DemError::invalid(
                "panel_deck.stroke_m",
                stroke_m,
                "leaves no room for particles between the end walls: use a smaller stroke \
                 or a longer panel",
            ));
        }
        let walls =
            world.insert_body(RigidBodyBuilder::kinematic_position_based().translation(origin));
        let groups = InteractionGroups::new(GROUP_WALL, GROUP_PARTICLE, InteractionTestMode::And);
        let mut wall_colliders = Vec::with_capacity(4);
        let baffle_len = span + 2.0 * (inset + WALL_THICKNESS_M);
        let mut add = |world: &mut PhysicsWorld, c: ColliderBuilder, i: u64| {
            let c = table
                .collider(c, MaterialTag::Baffle, i)
                .density(0.0)
                .collision_groups(groups);
            wall_colliders.push(world.insert_collider(c, Some(walls)));
        };
        let baffle_half = Vector::new(
            0.5 * baffle_len,
            0.5 * (BAFFLE_DEPTH_M + h),
            0.5 * WALL_THICKNESS_M,
        );
        for (i, side) in [-1.0, 1.0].into_iter().enumerate() {
            let at = Vector::new(
                0.5 * span,
                0.5 * (h - BAFFLE_DEPTH_M),
                side * (half_w + BAFFLE_GAP_M + baffle_half.z),
            );
            let b = ColliderBuilder::cuboid(baffle_half.x, baffle_half.y, baffle_half.z)
                .translation(at);
            add(world, b, i as u64);
        }
        let y0 = 0.5 * t + END_WALL_GAP_M;
        let half = Vector::new(
            0.5 * WALL_THICKNESS_M,
            0.5 * (h - y0),
            half_w + BAFFLE_GAP_M,
        );
        let y_mid = 0.5 * (h + y0);
        for (i, x) in [bed_x_m[0] - half.x, bed_x_m[1] + half.x]
            .into_iter()
            .enumerate()
        {
            let wall = ColliderBuilder::cuboid(half.x, half.y, half.z)
                .translation(Vector::new(x, y_mid, 0.0));
            add(world, wall, 2 + i as u64);
        }
        let mut cfg = particles.clone();
        cfg.spawn.x_m = [origin.x + bed_x_m[0], origin.x + bed_x_m[1]];
        cfg.spawn.z_m = [origin.z - half_w, origin.z + half_w];
        cfg.spawn.y_bottom_m = origin.y + 0.5 * t + SPAWN_CLEARANCE_M;
        let bed = ParticleBed::insert(world, &cfg, seed)?;
        let particle_mass_kg = bed
            .bodies
            .iter()
            .fold(0.0, |m, b| m + world.bodies[*b].mass());
        Ok(Self {
            chain,
            bed,
            walls,
            wall_colliders,
            origin_m: origin,
            bed_x_m,
            particle_mass_kg,
        })
    }

    /// Move the walls body to `offset` from its rest position at the end of the next
    /// step (as `PanelChain::set_anchor_offset` does for a clamp).
    pub fn set_walls_offset(&self, world: &mut PhysicsWorld, offset: Vector) {
        world.bodies[self.walls].set_next_kinematic_translation(self.origin_m + offset);
    }

    /// Move the walls body to `pose` at the end of the next step (its rest pose is
    /// `origin_m` unrotated): walls that turn with the 3D main frame.
    pub fn set_walls_pose(&self, world: &mut PhysicsWorld, pose: Pose) {
        world.bodies[self.walls].set_next_kinematic_position(pose);
    }

    /// The physics hooks to pass to every step, when the bed's friction table needs
    /// them (never for the paper's values: the Max rule is exact there).
    pub fn hooks(&self) -> Option<PairwiseMaterials> {
        self.bed.hooks()
    }

    /// Panel and particle mass, kg.
    pub fn mass_kg(&self) -> f64 {
        self.chain.mass_kg + self.particle_mass_kg
    }

    /// Particles whose centre is below the lower face of the panel segment nearest to
    /// them along the span (they went through the panel).
    pub fn particles_below_panel(&self, world: &PhysicsWorld) -> usize {
        let half_t = 0.5 * self.chain.config.thickness_m;
        let poses: Vec<Pose> = self
            .chain
            .segments
            .iter()
            .map(|s| *world.bodies[*s].position())
            .collect();
        self.bed
            .bodies
            .iter()
            .filter(|b| {
                let p = world.bodies[**b].translation();
                let local = poses
                    .iter()
                    .map(|pose| pose.inverse_transform_point(p))
                    .min_by(|a, b| a.x.abs().total_cmp(&b.x.abs()));
                local.is_some_and(|l| l.y < -half_t)
            })
            .count()
    }

    /// Particles now below the baffles or outside them (lost from the bed).
    pub fn particles_lost(&self, world: &PhysicsWorld) -> usize {
        let walls = world.bodies[self.walls].translation();
        let half_w = 0.5 * self.chain.config.width_m + BAFFLE_GAP_M + WALL_THICKNESS_M;
        self.bed
            .bodies
            .iter()
            .filter(|b| {
                let p = world.bodies[**b].translation() - walls;
                p.y < -BAFFLE_DEPTH_M || p.z.abs() > half_w
            })
            .count()
    }
}
