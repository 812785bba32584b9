//! The deck's 3D scene entities: one cube per panel segment (a solid stand-in for the
//! apertured plate) coloured by its tension, the baffles and end walls as translucent
//! cubes, and the particles as spheres coloured by size class. Poses are in the
//! testbed's `world` frame.

use foxglove::messages::{
    Color, CubePrimitive, Pose, Quaternion, SceneEntity, SpherePrimitive, Vector3,
};
use rapier3d_f64::prelude::{PhysicsWorld, Vector};

use crate::panel::deck::PanelDeck;
use crate::record::{foxglove_timestamp, sim_time_ns};
use crate::testbed::recording::WORLD_FRAME;

/// Colours of the size classes by size, smallest first (yellow, red, purple, navy;
/// further classes repeat the last).
pub const CLASS_COLOURS: [(f64, f64, f64); 4] = [
    (0.98, 0.82, 0.10),
    (0.86, 0.24, 0.18),
    (0.52, 0.26, 0.72),
    (0.12, 0.20, 0.50),
];

/// A segment's colour when slack (no tension): pale khaki.
const SLACK_COLOUR: (f64, f64, f64) = (0.84, 0.82, 0.60);
/// A segment's colour at [`TAUT_STRESS_PA`] and above: deep green.
const TAUT_COLOUR: (f64, f64, f64) = (0.02, 0.42, 0.18);
/// Axial stress (tension over the panel's cross-section) drawn fully taut, Pa. The
/// loaded machine's 4 % pretensioned panel swings between about 0.1 and 1 MPa (57 to
/// 598 N mid-span over 0.3–1 s of `worlds/loaded_screening.ron`).
pub const TAUT_STRESS_PA: f64 = 1.0e6;

/// The colour of a segment carrying axial stress `stress_pa`: from [`SLACK_COLOUR`] at
/// 0 (or in compression) to [`TAUT_COLOUR`] at [`TAUT_STRESS_PA`], linear between.
pub fn tension_colour(stress_pa: f64) -> (f64, f64, f64) {
    let f = (stress_pa / TAUT_STRESS_PA).clamp(0.0, 1.0);
    let mix = |a: f64, b: f64| a + (b - a) * f;
    (
        mix(SLACK_COLOUR.0, TAUT_COLOUR.0),
        mix(SLACK_COLOUR.1, TAUT_COLOUR.1),
        mix(SLACK_COLOUR.2, TAUT_COLOUR.2),
    )
}

/// The size rank of each class (0 the smallest), from the classes and radii of the
/// particles spawned.
fn size_ranks(spawned: &[crate::dem::SpawnedParticle]) -> Vec<usize> {
    let classes = spawned.iter().map(|s| s.class).max().map_or(0, |c| c + 1);
    let mut radius = vec![f64::NAN; classes];
    for s in spawned {
        radius[s.class] = s.radius_m;
    }
    (0..classes)
        .map(|c| {
            (0..classes)
                .filter(|&d| radius[d] < radius[c] || (radius[d] == radius[c] && d < c))
                .count()
        })
        .collect()
}

/// A rapier vector as a Foxglove one.
pub(crate) fn v3(v: Vector) -> Vector3 {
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

/// An RGB colour `(r, g, b)` with opacity `a`.
pub(crate) fn colour((r, g, b): (f64, f64, f64), a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

/// A deck's three scene entities at `stamp` in the world frame: `panel` (the
/// segments' cubes), `deck_walls` and `particles` — the ids the loaded and the screen
/// layouts frame.
pub(crate) fn deck_scene(
    stamp: Option<foxglove::messages::Timestamp>,
    cubes: Vec<CubePrimitive>,
    walls: Vec<CubePrimitive>,
    spheres: Vec<SpherePrimitive>,
) -> Vec<SceneEntity> {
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

/// Scene entities of `deck` at time `t_s`: `panel` (segments, each coloured by the
/// mean tension of its two links, [`tension_colour`]), `deck_walls` and `particles`
/// (the particles still in the world, `alive`, coloured by size rank).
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
    let links = &deck.chain.links;
    let area_m2 = cfg.width_m * cfg.thickness_m;
    let cubes = deck
        .chain
        .segments
        .iter()
        .enumerate()
        .map(|(i, h)| {
            let b = &world.bodies[*h];
            // Segment i lies between links i and i + 1.
            let t = 0.5 * (links[i].tension_n + links[i + 1].tension_n);
            let c = tension_colour(t / area_m2);
            CubePrimitive {
                pose: Some(pose(b.translation(), *b.rotation())),
                size: Some(seg_size),
                color: colour(c, 1.0),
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
                color: colour((0.6, 0.6, 0.65), 0.15),
            })
        })
        .collect();
    let rank = size_ranks(&deck.bed.spawned);
    let spheres = deck
        .bed
        .bodies
        .iter()
        .zip(&deck.bed.spawned)
        .zip(alive)
        .filter(|(_, a)| **a)
        .map(|((h, s), _)| {
            let b = &world.bodies[*h];
            let c = CLASS_COLOURS[rank[s.class].min(CLASS_COLOURS.len() - 1)];
            let d = 2.0 * s.radius_m;
            SpherePrimitive {
                pose: Some(pose(b.translation(), *b.rotation())),
                size: Some(Vector3 { x: d, y: d, z: d }),
                color: colour(c, 1.0),
            }
        })
        .collect();
    deck_scene(stamp, cubes, walls, spheres)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::SpawnedParticle;

    #[test]
    fn classes_are_coloured_by_size_not_by_their_order() {
        let p = |class, radius_m| SpawnedParticle {
            class,
            radius_m,
            center_m: [0.0; 3],
        };
        // Class 0 is the largest here, class 2 the smallest.
        let spawned = [p(0, 0.0125), p(1, 0.0045), p(2, 0.003), p(1, 0.0045)];
        assert_eq!(size_ranks(&spawned), vec![2, 1, 0]);
    }

    #[test]
    fn segments_go_from_pale_when_slack_to_green_when_taut() {
        let near = |a: (f64, f64, f64), b: (f64, f64, f64)| {
            (a.0 - b.0).abs() + (a.1 - b.1).abs() + (a.2 - b.2).abs() < 1e-12
        };
        assert!(near(tension_colour(-5e5), SLACK_COLOUR));
        assert!(near(tension_colour(0.0), SLACK_COLOUR));
        assert!(near(tension_colour(2.0 * TAUT_STRESS_PA), TAUT_COLOUR));
        let half = tension_colour(0.5 * TAUT_STRESS_PA);
        let mid = |a: f64, b: f64| 0.5 * (a + b);
        assert!(near(
            half,
            (
                mid(SLACK_COLOUR.0, TAUT_COLOUR.0),
                mid(SLACK_COLOUR.1, TAUT_COLOUR.1),
                mid(SLACK_COLOUR.2, TAUT_COLOUR.2)
            )
        ));
    }
}
