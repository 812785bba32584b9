//! The deck's 3D scene entities: one cube per panel segment coloured by its tension
//! (as the loaded machine's), the baffles and back wall translucent, and the particles
//! as spheres coloured by size class (finest yellow). The deck's world has the deck's
//! axes; the scene turns it by the inclination about the first clamp A, so the deck
//! is drawn falling towards its discharge end.

use foxglove::messages::{CubePrimitive, Pose, Quaternion, SceneEntity, SpherePrimitive, Vector3};
use rapier3d_f64::prelude::{Rotation, Vector};

use super::state::ScreenDeckState;
use crate::machine::scene::{colour, deck_scene, v3};
use crate::machine::tension_colour;
use crate::record::{foxglove_timestamp, sim_time_ns};

/// Colours of the feed's size classes, finest first (yellow, orange, red, purple,
/// blue, navy; further classes repeat the last).
pub const CLASS_COLOURS: [(f64, f64, f64); 6] = [
    (0.98, 0.82, 0.10),
    (0.96, 0.55, 0.12),
    (0.86, 0.24, 0.18),
    (0.52, 0.26, 0.72),
    (0.20, 0.45, 0.80),
    (0.12, 0.20, 0.50),
];

/// Scene entities of the deck at `t_s`: `panel`, `deck_walls`, `particles`.
pub(super) fn entities(deck: &ScreenDeckState, t_s: f64) -> Vec<SceneEntity> {
    let stamp = Some(foxglove_timestamp(sim_time_ns(t_s).unwrap_or(0)));
    let o = deck.geometry.origins_m[0];
    let origin = Vector::new(o[0], o[1], o[2]);
    // On the 3D frames the recording's display transform already inclines the deck.
    let tilt = if deck.frames_3d.is_some() {
        Rotation::IDENTITY
    } else {
        Rotation::from_rotation_z(-deck.geometry.inclination_rad)
    };
    let pose = |p: Vector, q: Rotation| {
        let q = tilt * q;
        Some(Pose {
            position: Some(v3(origin + tilt * (p - origin))),
            orientation: Some(Quaternion {
                x: q.x,
                y: q.y,
                z: q.z,
                w: q.w,
            }),
        })
    };
    let world = &deck.world;
    let mut cubes = Vec::new();
    for chain in &deck.chains {
        let cfg = &chain.config;
        let size = Vector3 {
            x: cfg.segment_length_m(),
            y: cfg.thickness_m,
            z: cfg.width_m,
        };
        let area = cfg.width_m * cfg.thickness_m;
        for (i, h) in chain.segments.iter().enumerate() {
            let b = &world.bodies[*h];
            let t = 0.5 * (chain.links[i].tension_n + chain.links[i + 1].tension_n);
            cubes.push(CubePrimitive {
                pose: pose(b.translation(), *b.rotation()),
                size: Some(size),
                color: colour(tension_colour(t / area), 1.0),
            });
        }
    }
    let walls = world
        .colliders
        .iter()
        .filter(|(_, c)| c.parent() == Some(deck.walls))
        .filter_map(|(_, c)| {
            let half = c.shape().as_cuboid()?.half_extents;
            Some(CubePrimitive {
                pose: pose(c.translation(), c.rotation()),
                size: Some(v3(half * 2.0)),
                color: colour((0.6, 0.6, 0.65), 0.15),
            })
        })
        .collect();
    let spheres = deck
        .live
        .iter()
        .filter_map(|&i| {
            let b = &world.bodies[deck.bodies[i]?];
            let class = deck.class_of[i];
            let d = deck.classes[class].diameter_m;
            Some(SpherePrimitive {
                pose: pose(b.translation(), *b.rotation()),
                size: Some(Vector3 { x: d, y: d, z: d }),
                color: colour(CLASS_COLOURS[class.min(CLASS_COLOURS.len() - 1)], 1.0),
            })
        })
        .collect();
    deck_scene(stamp, cubes, walls, spheres)
}
