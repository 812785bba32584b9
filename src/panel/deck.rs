//! [`PanelDeck`]: a panel chain with its side baffles, end walls and a bed of DEM
//! particles, placed in a rapier world — what the identification rig and the loaded
//! machine share.
//!
//! The baffles and end walls are colliders of one kinematic body (`walls`) that a
//! caller can move (the loaded machine moves it with the main frame). The end walls
//! stand beyond the clamps with room for the stroke, so particles never wedge between
//! a wall and a clamp. The particles are spawned seeded and non-overlapping over the
//! panel's footprint (the `spawn` region's x/z/y are replaced by the footprint).

use rapier3d_f64::prelude::*;

use super::chain::PanelChain;
use super::config::PanelChainConfig;
use crate::dem::{DemError, MaterialTag, ParticleBed, ParticlesConfig, side_baffles};

/// Thickness of baffles and end walls, m.
pub const WALL_THICKNESS_M: f64 = 0.005;
/// Clearance between a baffle and the panel's edge, m (below the smallest radius).
pub const BAFFLE_GAP_M: f64 = 1.0e-3;
/// Extra clearance between a clamp and its end wall beyond the stroke, m.
pub const END_WALL_GAP_M: f64 = 1.0e-3;

/// A loaded panel in a rapier world.
pub struct PanelDeck {
    /// The panel chain (clamp A at the deck's origin, along +x).
    pub chain: PanelChain,
    /// The particles.
    pub bed: ParticleBed,
    /// The kinematic body carrying the baffles and end walls.
    pub walls: RigidBodyHandle,
    /// Rest position of the walls body, m.
    pub walls_rest_m: Vector,
    /// Mounted span between the clamps at rest, m.
    pub span_m: f64,
}

impl PanelDeck {
    /// Build the deck in `world`: clamp A at `origin`, the panel along +x, the end walls
    /// `stroke_m` (+ a gap) beyond each clamp, `particles.count` particles above it.
    pub fn build(
        world: &mut PhysicsWorld,
        panel: &PanelChainConfig,
        particles: &ParticlesConfig,
        origin: Vector,
        stroke_m: f64,
        seed: u64,
    ) -> Result<Self, DemError> {
        let table = particles.material_table();
        let friction = table.friction_of(MaterialTag::Particle, MaterialTag::Panel);
        let chain = PanelChain::build(world, panel, origin, friction);
        let span = panel.mount_stretch * panel.length_m;
        let t = panel.thickness_m;
        let h = panel.baffle_height_m;
        let half_w = 0.5 * panel.width_m;
        let walls_rest = origin + Vector::X * (0.5 * span);
        let walls = world.insert_body(
            RigidBodyBuilder::kinematic_position_based()
                .translation(walls_rest)
                .can_sleep(false),
        );
        let reach = 0.5 * span + stroke_m + END_WALL_GAP_M;
        let length = 2.0 * (reach + WALL_THICKNESS_M);
        // The baffles reach below the panel by a quarter span, so the panel's edges
        // never sag below them (a loaded panel sags by centimetres).
        let below = 0.25 * span;
        for b in side_baffles(
            length,
            half_w + BAFFLE_GAP_M,
            -0.5 * t - below,
            h + below,
            WALL_THICKNESS_M,
        ) {
            world.insert_collider(table.collider(b, MaterialTag::Baffle, 0), Some(walls));
        }
        let end_half = Vector::new(0.5 * WALL_THICKNESS_M, 0.5 * (h + t), half_w + BAFFLE_GAP_M);
        for side in [-1.0, 1.0] {
            let c = ColliderBuilder::cuboid(end_half.x, end_half.y, end_half.z)
                .translation(Vector::new(side * (reach + end_half.x), 0.5 * (h - t), 0.0));
            world.insert_collider(table.collider(c, MaterialTag::Baffle, 1), Some(walls));
        }
        // Clamp plates: each clamp carries a solid plate from the panel's end out under
        // its end wall, so the stroke's clearance is no hole in the deck.
        let plate_len = stroke_m + END_WALL_GAP_M + WALL_THICKNESS_M;
        for (body, side) in [(chain.anchor_a, -1.0), (chain.anchor_b, 1.0)] {
            let c = ColliderBuilder::cuboid(0.5 * plate_len, 0.5 * t, half_w)
                .translation(Vector::new(side * 0.5 * plate_len, 0.0, 0.0));
            world.insert_collider(table.collider(c, MaterialTag::Panel, 0), Some(body));
        }
        let mut cfg = particles.clone();
        let r_max = cfg.max_radius_m();
        let margin = r_max + BAFFLE_GAP_M;
        cfg.spawn.x_m = [origin.x + margin, origin.x + span - margin];
        cfg.spawn.z_m = [origin.z - half_w + margin, origin.z + half_w - margin];
        cfg.spawn.y_bottom_m = origin.y + 0.5 * t + cfg.spawn.gap_m;
        let bed = ParticleBed::insert(world, &cfg, seed)?;
        Ok(Self {
            chain,
            bed,
            walls,
            walls_rest_m: walls_rest,
            span_m: span,
        })
    }

    /// Move the walls body to `offset_m` from its rest position at the end of the
    /// next step.
    pub fn set_walls_offset(&self, world: &mut PhysicsWorld, offset_m: Vector) {
        world.bodies[self.walls].set_next_kinematic_translation(self.walls_rest_m + offset_m);
    }
}
