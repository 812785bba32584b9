//! `PanelDeck` placed away from the world origin: particles spawn between the end walls
//! and baffles, above the panel; the walls are one kinematic body of their own (not a
//! clamp) that `set_walls_offset` moves; the end walls leave the stroke clear.

use flipflow::dem::ParticlesConfig;
use flipflow::panel::deck::{BAFFLE_GAP_M, END_WALL_CLEARANCE_M, WALL_THICKNESS_M};
use flipflow::panel::{End, PanelChainConfig, PanelDeck};
use rapier3d_f64::prelude::{PhysicsWorld, Vector};

#[test]
fn deck_spawns_inside_its_walls_and_moves_them() {
    let mut world = PhysicsWorld::default();
    let panel = PanelChainConfig::taut();
    let particles = ParticlesConfig {
        count: 60,
        ..Default::default()
    };
    let origin = Vector::new(1.0, 2.0, -0.5);
    let stroke = 0.01;
    let mut deck =
        PanelDeck::build(&mut world, &panel, &particles, origin, stroke, 5).expect("deck");
    assert_eq!(deck.bed.len(), 60);
    // End walls: outer faces a stroke plus clearance inside each clamp.
    let span = panel.mount_stretch * panel.length_m;
    let inset = stroke + END_WALL_CLEARANCE_M + WALL_THICKNESS_M;
    assert!((deck.bed_x_m[0] - inset).abs() < 1e-12);
    assert!((deck.bed_x_m[1] - (span - inset)).abs() < 1e-12);
    for (p, s) in deck.bed.bodies.iter().zip(&deck.bed.spawned) {
        let c = world.bodies[*p].translation() - origin;
        let r = s.radius_m;
        assert!(c.x - r >= deck.bed_x_m[0] - 1e-12 && c.x + r <= deck.bed_x_m[1] + 1e-12);
        assert!(c.z.abs() + r <= 0.5 * panel.width_m + 1e-12);
        assert!(c.y - r > 0.5 * panel.thickness_m, "above the panel");
    }
    // The walls are on their own body, never on a clamp.
    let chain = &deck.chain;
    for c in &deck.wall_colliders {
        let parent = world.colliders[*c].parent().expect("attached");
        assert_eq!(parent, deck.walls);
        assert!(parent != chain.anchor_a && parent != chain.anchor_b);
    }
    // Baffles clear the panel's edges by the gap.
    let half_w = 0.5 * panel.width_m;
    let baffle_inner = world.colliders[deck.wall_colliders[1]]
        .position()
        .translation
        .z
        - origin.z
        - 0.5 * WALL_THICKNESS_M;
    assert!((baffle_inner - (half_w + BAFFLE_GAP_M)).abs() < 1e-12);
    // Moving the walls: the kinematic body reaches the offset after one step.
    let offset = Vector::new(0.004, 0.0, 0.0);
    deck.set_walls_offset(&mut world, offset);
    deck.chain.set_anchor_offset(&mut world, End::B, offset);
    world.step();
    let at = world.bodies[deck.walls].translation();
    assert!((at - (origin + offset)).length() < 1e-12, "{at:?}");
}
