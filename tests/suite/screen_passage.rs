//! Contract: the apertured plate's holes are where and as large as they should be.
//! Spheres dropped one at a time (here: together, but unable to touch each other) at
//! random positions over whole hole cells of a still, horizontal paper plate pass it
//! without touching a bar with Gaudin's probability
//! p = (a − d)(b − d) / (pitch_x · pitch_z), within 3σ of the binomial sampling error
//! over 2 000 drops, for three sizes.
//!
//! "Without touching" is Gaudin's event: a sphere that clips an edge may still fall
//! through (the edge pushes it towards the hole), so every sphere that passed is also
//! counted, and that count is at least Gaudin's.

use flipflow::dem::{
    AperturePlate, DEFAULT_MAX_SPEED_M_S, particle_body, particle_integration_parameters,
};
use flipflow::screen::gaudin_passage;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d_f64::prelude::*;

const DROPS: usize = 2000;

/// Drop `DROPS` spheres of diameter `d_m`; gives (clean passes, all passes).
fn drop_spheres(d_m: f64, seed: u64) -> (usize, usize) {
    let plate = AperturePlate {
        length_m: 8.0 * 0.0205,
        width_m: 4.0 * 0.030,
        thickness_m: 0.004,
        aperture_m: [0.008, 0.025],
        pitch_m: [0.0205, 0.030],
    };
    let dt = 2e-4;
    let mut world = PhysicsWorld {
        integration_parameters: particle_integration_parameters(
            dt,
            0.5 * d_m,
            DEFAULT_MAX_SPEED_M_S,
        ),
        gravity: Vector::new(0.0, -9.81, 0.0),
        ..PhysicsWorld::default()
    };
    let plate_groups =
        InteractionGroups::new(Group::GROUP_2, Group::GROUP_1, InteractionTestMode::And);
    let sphere_groups =
        InteractionGroups::new(Group::GROUP_1, Group::GROUP_2, InteractionTestMode::And);
    let shape = plate.shape().unwrap();
    world.insert_collider(
        ColliderBuilder::new(shape)
            .friction(0.5)
            .restitution(0.5)
            .collision_groups(plate_groups),
        None,
    );
    // Whole cells of the hole grid: the 2 × 2 holes in the middle of the plate.
    let centres = plate.hole_centers();
    let (cx, cz) = centres
        .iter()
        .fold((0.0, 0.0), |a, c| (a.0 + c[0], a.1 + c[1]));
    let (cx, cz) = (cx / centres.len() as f64, cz / centres.len() as f64);
    let (px, pz) = (plate.pitch_m[0], plate.pitch_m[1]);
    let top = 0.5 * plate.thickness_m;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut spheres = Vec::with_capacity(DROPS);
    for _ in 0..DROPS {
        let x = cx + rng.random_range(-px..px);
        let z = cz + rng.random_range(-pz..pz);
        let body = world.insert_body(particle_body([x, top + 0.5 * d_m + 1e-3, z]));
        world.insert_collider(
            ColliderBuilder::ball(0.5 * d_m)
                .density(2860.0)
                .friction(0.5)
                .restitution(0.5)
                .collision_groups(sphere_groups),
            Some(body),
        );
        spheres.push(body);
    }
    // 0.12 s: a free fall of 70 mm, far past the plate's lower face.
    for _ in 0..600 {
        world.step();
    }
    let below = -0.5 * plate.thickness_m - d_m;
    let (mut clean, mut all) = (0, 0);
    for h in spheres {
        let b = &world.bodies[h];
        if b.translation().y < below {
            all += 1;
            let v = b.linvel();
            if v.x == 0.0 && v.z == 0.0 && b.angvel().length() == 0.0 {
                clean += 1;
            }
        }
    }
    (clean, all)
}

#[test]
fn spheres_pass_the_paper_apertures_with_gaudins_probability() {
    for (i, d_mm) in [2.0, 4.0, 6.0].into_iter().enumerate() {
        let d = d_mm * 1e-3;
        let want = gaudin_passage([0.008, 0.025], [0.0205, 0.030], d);
        let (clean, all) = drop_spheres(d, 11 + i as u64);
        let sigma = (want * (1.0 - want) / DROPS as f64).sqrt();
        let got = clean as f64 / DROPS as f64;
        assert!(
            (got - want).abs() < 3.0 * sigma,
            "d = {d_mm} mm: {got:.4} passed cleanly, Gaudin {want:.4} ± {:.4}",
            3.0 * sigma
        );
        assert!(all >= clean, "d = {d_mm} mm");
        eprintln!(
            "d = {d_mm} mm: {got:.4} passed cleanly, {:.4} passed, Gaudin {want:.4} ± {:.4} (3σ)",
            all as f64 / DROPS as f64,
            3.0 * sigma
        );
    }
}
