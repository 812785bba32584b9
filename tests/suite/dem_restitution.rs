//! Restitution: a sphere dropped on a static panel-tagged slab rebounds with the
//! configured coefficient, at the DEM default stepping and at the loaded machine
//! deck's (dt 4e-4 s, 3 substeps).
//!
//! Rapier's restitution is velocity-level and acts once, at the end of the step in which
//! a contact first carries an impulse: it targets a separating normal velocity of
//! `e · v_n`, `v_n` the approach speed at the start of that step. So the rebound speed
//! over the impact speed should be `e`, and the rebound height over the drop height
//! `e²` (free flight both ways: `v² = 2 g h`).

use crate::common;

use flipflow::constants::GRAVITY_M_S2;
use flipflow::dem::{MaterialTag, ParticlesConfig, particle_body};
use rapier3d_f64::prelude::{ColliderBuilder, RigidBodyBuilder, Vector};

const RADIUS_M: f64 = 7.5e-3;
const DROP_M: f64 = 0.10;
/// `(impact speed, rebound speed, rebound height)` of one drop with restitution `e`,
/// stepped at `dt_s` in `substeps` solver substeps.
fn drop(e: f64, length_unit_m: Option<f64>, (dt_s, substeps): (f64, usize)) -> (f64, f64, f64) {
    let config = ParticlesConfig {
        restitution: e,
        ..ParticlesConfig::paper()
    };
    let table = config.material_table();
    let mut world = flipflow::dem::particle_world(dt_s, RADIUS_M, 15.0);
    world.integration_parameters.num_solver_iterations = substeps;
    if let Some(l) = length_unit_m {
        world.integration_parameters.length_unit = l;
        world.integration_parameters.normalized_max_linear_velocity = 15.0 / l;
    }
    let ground = world.insert_body(RigidBodyBuilder::fixed());
    let slab = ColliderBuilder::cuboid(0.1, 0.01, 0.1).translation(Vector::new(0.0, -0.01, 0.0));
    world.insert_collider(table.collider(slab, MaterialTag::Panel, 0), Some(ground));
    let ball = table.collider(
        ColliderBuilder::ball(RADIUS_M).density(config.density_kg_m3),
        MaterialTag::Particle,
        0,
    );
    let (h, _) = world.insert(particle_body([0.0, RADIUS_M + DROP_M, 0.0]), ball);
    let (mut impact, mut rebound, mut apex) = (0.0f64, 0.0f64, 0.0f64);
    let mut bounced = false;
    let fall_s = (2.0 * DROP_M / GRAVITY_M_S2).sqrt();
    let steps = (2.5 * fall_s / dt_s) as usize;
    for _ in 0..steps {
        world.step();
        let v = world.bodies[h].linvel().y;
        let y = world.bodies[h].translation().y - RADIUS_M;
        if !bounced {
            impact = impact.max(-v);
            if v > 0.0 {
                bounced = true;
            }
        }
        if bounced {
            rebound = rebound.max(v);
            apex = apex.max(y);
        }
    }
    (impact, rebound, apex)
}

#[test]
fn rebound_speed_and_height_follow_the_configured_restitution() {
    let free_fall = (2.0 * GRAVITY_M_S2 * DROP_M).sqrt();
    let steppings = common::dem_steppings(flipflow::dem::PAPER_RADII_M[0]);
    for (e, stepping) in [0.3, 0.5, 0.8]
        .into_iter()
        .flat_map(|e| steppings.map(|s| (e, s)))
    {
        let (impact, rebound, apex) = drop(e, None, stepping);
        eprintln!(
            "e = {e}, {stepping:?}: impact {impact:.4} m/s, rebound {rebound:.4} m/s, apex {apex:.5} m"
        );
        // Impact at the free-fall speed (to within one step of gravity).
        assert!(
            (impact - free_fall).abs() < 2.0 * GRAVITY_M_S2 * stepping.0,
            "impact {impact}"
        );
        assert!(
            (rebound / impact / e - 1.0).abs() < 0.03,
            "e = {e}: rebound/impact = {}",
            rebound / impact
        );
        assert!(
            (apex / DROP_M / (e * e) - 1.0).abs() < 0.05,
            "e = {e}: apex/drop = {}, expected e² = {}",
            apex / DROP_M,
            e * e
        );
    }
}

#[test]
fn zero_restitution_does_not_bounce() {
    let (_, rebound, apex) = drop(
        0.0,
        None,
        common::dem_steppings(flipflow::dem::PAPER_RADII_M[0])[0],
    );
    // No more than the penetration recovery: a few tenths of a millimetre.
    assert!(apex < 1e-3, "apex {apex}, rebound {rebound}");
}

#[test]
fn restitution_of_a_single_impact_does_not_depend_on_the_length_unit() {
    // Rapier's restitution pass is killed by large prediction distances (docs/architecture.md). For one sphere on
    // a slab the restitution pass still acts on the first step with an impulse, so the
    // rebound ratio is e at L = 1 m too (the speculative contact carries no impulse
    // before impact, so the contact is still "new" when it does).
    let e = 0.5;
    let (impact, rebound, _) = drop(
        e,
        Some(1.0),
        common::dem_steppings(flipflow::dem::PAPER_RADII_M[0])[0],
    );
    eprintln!("L = 1 m: rebound/impact = {}", rebound / impact);
    assert!(
        (rebound / impact / e - 1.0).abs() < 0.03,
        "{}",
        rebound / impact
    );
}
