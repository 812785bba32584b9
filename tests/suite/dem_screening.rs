//! Screening through real apertures: spheres smaller than the aperture's short side
//! pass, larger ones never do, and the counter agrees with the particles' positions.
//!
//! The paper's apertures are 8 × 25 mm, so the limit radius is 4 mm (half the short
//! side); radii 3.8 mm and 4.2 mm sit 5 % either side of it.

use crate::common;

use flipflow::dem::{
    AperturePlate, MaterialTag, PAPER_APERTURE_M, ParticleBed, ParticlesConfig, SizeClass, Tray,
    TrayConfig,
};
use rapier3d_f64::prelude::{RigidBodyBuilder, Vector};

const LIMIT_RADIUS_M: f64 = 0.5 * PAPER_APERTURE_M[0];
const UNDER_M: f64 = 0.95 * LIMIT_RADIUS_M;
const OVER_M: f64 = 1.05 * LIMIT_RADIUS_M;

fn classes(radii: &[f64]) -> Vec<SizeClass> {
    radii
        .iter()
        .map(|&radius_m| SizeClass {
            radius_m,
            fraction: 1.0,
        })
        .collect()
}

/// Drop one sphere of `radius_m` over every hole of the paper panel (still, fixed) for
/// `duration_s`, stepped at `dt_s` in `substeps`; returns how many ended wholly below
/// the plate, and the holes.
fn drop_over_holes(
    radius_m: f64,
    duration_s: f64,
    (dt_s, substeps): (f64, usize),
) -> (usize, usize) {
    let plate = AperturePlate::paper_panel();
    let mut config = ParticlesConfig::paper();
    config.size_classes = classes(&[radius_m]);
    let table = config.material_table();
    let mut world = flipflow::dem::particle_world(dt_s, radius_m, 15.0);
    world.integration_parameters.num_solver_iterations = substeps;
    let ground = world.insert_body(RigidBodyBuilder::fixed());
    let collider = flipflow::dem::aperture_plate(&plate).unwrap();
    world.insert_collider(
        table.collider(collider, MaterialTag::Panel, 0),
        Some(ground),
    );
    let holes = plate.hole_centers();
    let mut bodies = Vec::new();
    for (i, [x, z]) in holes.iter().enumerate() {
        // Off-centre by up to a quarter of the clearance and the long side, so spheres
        // touch an edge and must roll in rather than fall straight through.
        let dx = ((i % 3) as f64 - 1.0) * 0.25 * (LIMIT_RADIUS_M - radius_m).abs();
        let dz = ((i % 5) as f64 - 2.0) * 0.1 * PAPER_APERTURE_M[1];
        let body = flipflow::dem::particle_body([x + dx, 0.03, z + dz]);
        let ball = table.collider(
            rapier3d_f64::prelude::ColliderBuilder::ball(radius_m).density(config.density_kg_m3),
            MaterialTag::Particle,
            i as u64,
        );
        bodies.push(world.insert(body, ball).0);
    }
    for _ in 0..(duration_s / dt_s).round() as usize {
        world.step();
    }
    let bottom = -0.5 * plate.thickness_m;
    let below = bodies
        .iter()
        .filter(|&&h| world.bodies[h].translation().y < bottom - radius_m)
        .count();
    (below, holes.len())
}

#[test]
fn spheres_just_smaller_than_the_aperture_fall_through_every_hole() {
    for stepping in common::dem_steppings(flipflow::dem::PAPER_RADII_M[0]) {
        let (below, n) = drop_over_holes(UNDER_M, 0.3, stepping);
        assert_eq!(
            below, n,
            "{stepping:?}: {below} of {n} spheres of r = {UNDER_M} m passed"
        );
    }
}

#[test]
fn spheres_just_larger_than_the_aperture_stay_on_every_hole() {
    for stepping in common::dem_steppings(flipflow::dem::PAPER_RADII_M[0]) {
        let (below, n) = drop_over_holes(OVER_M, 0.3, stepping);
        assert_eq!(
            below, 0,
            "{stepping:?}: {below} of {n} spheres of r = {OVER_M} m passed"
        );
    }
}

#[test]
fn on_a_vibrated_apertured_deck_only_undersize_passes_and_the_counter_agrees() {
    let plate = AperturePlate::paper_panel();
    let mut particles = ParticlesConfig::paper();
    particles.count = 240;
    particles.size_classes = classes(&[UNDER_M, OVER_M]);
    particles.cut_size_m = PAPER_APERTURE_M[0];
    let tray = TrayConfig {
        apertures: Some((plate.aperture_m, plate.pitch_m)),
        ..TrayConfig::default()
    };
    let mut t = Tray::new(&particles, &tray, 11).unwrap();
    let steps = 3000; // 0.6 s: more than six excitation periods at 70 rad/s
    t.run(steps, 50);
    let s = t.screening.summary();
    assert_eq!(s.oversize_passed, 0, "oversize passed: {s:?}");
    assert!(s.classes[0].undersize && !s.classes[1].undersize);
    assert!(s.classes[0].passed > 0, "no undersize passed: {s:?}");
    // Independent count from the final positions (nothing comes back up).
    let bottom = t.deck_y_m(t.time_s()) - tray.thickness_m;
    let bed: &ParticleBed = &t.bed;
    let under_below = bed
        .centers_m(&t.world)
        .iter()
        .zip(&bed.spawned)
        .filter(|(c, p)| p.class == 0 && c[1] < bottom - p.radius_m)
        .count();
    assert_eq!(under_below, s.classes[0].passed);
    let recovery = s.undersize_recovery.unwrap();
    assert_eq!(
        recovery,
        s.classes[0].passed as f64 / s.classes[0].total as f64
    );
    // The passing trace ends at the total and never decreases.
    let tr = t.screening.trace();
    let total = tr.channel("passed_total").unwrap();
    assert_eq!(*total.last().unwrap(), s.passed_total as f64);
    assert!(total.windows(2).all(|w| w[1] >= w[0]));
    eprintln!("vibrated deck: {s:?}");
}

#[test]
fn the_compound_has_real_gaps_and_the_right_volume() {
    let plate = AperturePlate::paper_segment(16);
    assert_eq!(plate.hole_counts(), [1, 5]);
    let shape = plate.shape().unwrap();
    let [nx, nz] = plate.hole_counts();
    let solid = plate.length_m * plate.width_m * plate.thickness_m
        - (nx * nz) as f64 * plate.aperture_m[0] * plate.aperture_m[1] * plate.thickness_m;
    let volume = shape.mass_properties(1.0).mass();
    assert!(
        (volume / solid - 1.0).abs() < 1e-9,
        "volume {volume} vs {solid}"
    );
    // Every hole centre is outside the solid; a point between two holes is inside.
    use rapier3d_f64::prelude::Pose;
    let id = Pose::identity();
    for [x, z] in plate.hole_centers() {
        assert!(!shape.contains_point(&id, Vector::new(x, 0.0, z)));
        let edge = Vector::new(x + 0.49 * plate.aperture_m[0], 0.0, z);
        assert!(!shape.contains_point(&id, edge));
        let web = Vector::new(x + 0.51 * plate.aperture_m[0], 0.0, z);
        assert!(shape.contains_point(&id, web));
    }
    let between = Vector::new(0.0, 0.0, 0.5 * plate.pitch_m[1]);
    assert!(shape.contains_point(&id, between));
    // Apertures that do not fit their pitch are an error naming the sizes.
    let bad = AperturePlate {
        pitch_m: [0.005, 0.030],
        ..plate
    };
    assert!(bad.shape().is_err());
}
