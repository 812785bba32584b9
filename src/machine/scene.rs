//! The deck's 3D scene entities: one cube per panel segment (a solid stand-in for the
//! apertured plate), the baffles as translucent cubes, and the particles as spheres
//! coloured by size class. Poses are in the testbed's `world` frame.

use foxglove::messages::{
    Color, CubePrimitive, Pose, Quaternion, SceneEntity, SpherePrimitive, Vector3,
};
use rapier3d_f64::prelude::{PhysicsWorld, Vector};

use crate::panel::deck::PanelDeck;
use crate::record::{foxglove_timestamp, sim_time_ns};
use crate::testbed::recording::WORLD_FRAME;

/// Colours of the size classes, smallest first (further classes repeat the last).
const CLASS_COLOURS: [(f64, f64, f64); 4] = [
    (0.95, 0.85, 0.20),
    (0.85, 0.35, 0.20),
    (0.45, 0.25, 0.60),
    (0.30, 0.30, 0.30),
];

fn v3(v: Vector) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn pose(p: Vector, q: rapier3d_f64::prelude::Rotation) -> Pose {
    Pose {
        position: Some(v3(p)),
        orientation: Some(Quaternion {
            x: q.x,
            y: q.y,
            z: q.z,
            w: q.w,
        }),
    }
}

fn colour(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

/// Scene entities of `deck` at time `t_s`: `panel` (segments), `deck_walls` and
/// `particles` (the particles still in the world, `alive`).
pub fn deck_entities(
    deck: &PanelDeck,
    alive: &[bool],
    world: &PhysicsWorld,
    t_s: f64,
) -> Vec<SceneEntity> {
    let stamp = Some(foxglove_timestamp(sim_time_ns(t_s).unwrap_or(0)));
    let cfg = &deck.chain.config;
    let seg_size = Vector3 {
        x: cfg.segment_length_m(),
        y: cfg.thickness_m,
        z: cfg.width_m,
    };
    let cubes = deck
        .chain
        .segments
        .iter()
        .map(|h| {
            let b = &world.bodies[*h];
            CubePrimitive {
                pose: Some(pose(b.translation(), *b.rotation())),
                size: Some(seg_size),
                color: colour(0.15, 0.55, 0.30, 0.9),
            }
        })
        .collect();
    let walls = world
        .colliders
        .iter()
        .filter(|(_, c)| c.parent() == Some(deck.walls))
        .filter_map(|(_, c)| {
            let half = c.shape().as_cuboid()?.half_extents;
            Some(CubePrimitive {
                pose: Some(pose(c.translation(), c.rotation())),
                size: Some(v3(half * 2.0)),
                color: colour(0.6, 0.6, 0.65, 0.25),
            })
        })
        .collect();
    let spheres = deck
        .bed
        .bodies
        .iter()
        .zip(&deck.bed.spawned)
        .zip(alive)
        .filter(|(_, a)| **a)
        .map(|((h, s), _)| {
            let b = &world.bodies[*h];
            let (r, g, bl) = CLASS_COLOURS[s.class.min(CLASS_COLOURS.len() - 1)];
            let d = 2.0 * s.radius_m;
            SpherePrimitive {
                pose: Some(pose(b.translation(), *b.rotation())),
                size: Some(Vector3 { x: d, y: d, z: d }),
                color: colour(r, g, bl, 1.0),
            }
        })
        .collect();
    let entity = |id: &str| SceneEntity {
        timestamp: stamp,
        frame_id: WORLD_FRAME.to_string(),
        id: id.to_string(),
        ..Default::default()
    };
    vec![
        SceneEntity {
            cubes,
            ..entity("panel")
        },
        SceneEntity {
            cubes: walls,
            ..entity("deck_walls")
        },
        SceneEntity {
            spheres,
            ..entity("particles")
        },
    ]
}
