//! Pairwise friction, really applied: a particle sliding on a static collider tagged
//! panel, particle or baffle decelerates at μ g with the pair's μ (0.48, 0.45, 0.63),
//! through the Max combine rule and through the contact-modification hook, at the DEM
//! default stepping and at the loaded machine deck's (dt 4e-4 s, 3 substeps).
//!
//! Expected values are Coulomb's law: while the contact slips, the friction force is
//! μ N = μ m g, so dv/dt = −μ g for a sliding (rotation-locked) sphere; a free sphere
//! slips at the same deceleration until v = 5/7 v₀ (its angular momentum about the
//! contact point is conserved: m v₀ r = m v r + (2/5) m r² ω, v = ω r) and then rolls.

use crate::common;

use flipflow::constants::GRAVITY_M_S2;
use flipflow::dem::{
    MaterialTable, MaterialTag, PairwiseMaterials, PairwiseMode, ParticlesConfig, particle_body,
};
use rapier3d_f64::prelude::{ColliderBuilder, LockedAxes, PhysicsWorld, RigidBodyBuilder, Vector};

const RADIUS_M: f64 = 7.5e-3;
const DT_S: f64 = 2e-4;
const V0_M_S: f64 = 1.0;
const SETTLE_STEPS: usize = 250;

/// Velocity history `(t, v_x)` of a sphere launched at `V0_M_S` on a static slab
/// tagged `surface`, stepped at `dt_s` in `substeps` solver substeps.
fn slide(
    surface: MaterialTag,
    mode: PairwiseMode,
    rolling: bool,
    (dt_s, substeps): (f64, usize),
) -> Vec<(f64, f64)> {
    let config = ParticlesConfig {
        pairwise: mode,
        ..ParticlesConfig::paper()
    };
    let table = config.material_table();
    let mut world = flipflow::dem::particle_world(dt_s, RADIUS_M, 15.0);
    world.integration_parameters.num_solver_iterations = substeps;
    let ground = world.insert_body(RigidBodyBuilder::fixed());
    let slab = ColliderBuilder::cuboid(2.0, 0.01, 0.5).translation(Vector::new(0.0, -0.01, 0.0));
    world.insert_collider(table.collider(slab, surface, 0), Some(ground));
    let mut body = particle_body([-1.0, RADIUS_M, 0.0]);
    if !rolling {
        body = body.locked_axes(LockedAxes::ROTATION_LOCKED);
    }
    let ball = table.collider(
        ColliderBuilder::ball(RADIUS_M).density(config.density_kg_m3),
        MaterialTag::Particle,
        0,
    );
    let (h, _) = world.insert(body, ball);
    let hooks = PairwiseMaterials {
        table: table.clone(),
    };
    let step = |w: &mut PhysicsWorld| {
        if table.needs_hooks() {
            w.step_with_events(&hooks, &());
        } else {
            w.step();
        }
    };
    for _ in 0..SETTLE_STEPS {
        step(&mut world);
    }
    world.bodies[h].set_linvel(Vector::new(V0_M_S, 0.0, 0.0), true);
    let mut out = Vec::new();
    let stop_s = V0_M_S / (0.3 * GRAVITY_M_S2); // beyond the slip time of μ ≥ 0.3
    let mut t = 0.0;
    while t < stop_s {
        step(&mut world);
        t += dt_s;
        out.push((t, world.bodies[h].linvel().x));
    }
    out
}

/// Least-squares slope of `v(t)` over samples with `lo < v < hi`.
fn slope(samples: &[(f64, f64)], lo: f64, hi: f64) -> f64 {
    let pts: Vec<_> = samples.iter().filter(|(_, v)| *v > lo && *v < hi).collect();
    assert!(pts.len() > 20, "too few sliding samples: {}", pts.len());
    let n = pts.len() as f64;
    let (mt, mv) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - mv)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
    sxy / sxx
}

fn check_deceleration(surface: MaterialTag, mode: PairwiseMode, mu: f64) {
    for stepping in common::dem_steppings(flipflow::dem::PAPER_RADII_M[0]) {
        let v = slide(surface, mode, false, stepping);
        let a = -slope(&v, 0.1 * V0_M_S, 0.9 * V0_M_S);
        let expected = mu * GRAVITY_M_S2;
        let err = (a / expected - 1.0).abs();
        eprintln!(
            "{surface:?} {mode:?} {stepping:?}: a = {a:.5}, mu g = {expected:.5}, err {:.3} %",
            err * 100.0
        );
        assert!(
            err < 0.03,
            "{surface:?} ({mode:?}, dt and substeps {stepping:?}): deceleration {a:.4} m/s², expected μg = {expected:.4} (μ = {mu}), error {:.2} %",
            err * 100.0
        );
    }
}

#[test]
fn particle_on_panel_decelerates_at_0_48_g() {
    check_deceleration(MaterialTag::Panel, PairwiseMode::Auto, 0.48);
    check_deceleration(MaterialTag::Panel, PairwiseMode::Hooks, 0.48);
}

#[test]
fn particle_on_particle_decelerates_at_0_45_g() {
    check_deceleration(MaterialTag::Particle, PairwiseMode::Auto, 0.45);
    check_deceleration(MaterialTag::Particle, PairwiseMode::Hooks, 0.45);
}

#[test]
fn particle_on_baffle_decelerates_at_0_63_g() {
    check_deceleration(MaterialTag::Baffle, PairwiseMode::Auto, 0.63);
    check_deceleration(MaterialTag::Baffle, PairwiseMode::Hooks, 0.63);
}

#[test]
fn free_sphere_slips_at_mu_g_then_rolls_at_five_sevenths() {
    let mu = 0.48;
    for stepping in common::dem_steppings(flipflow::dem::PAPER_RADII_M[0]) {
        let v = slide(MaterialTag::Panel, PairwiseMode::Auto, true, stepping);
        let roll = 5.0 / 7.0 * V0_M_S;
        // Slip phase: from v0 down to just above the rolling speed.
        let a = -slope(&v, roll + 0.05, 0.95 * V0_M_S);
        assert!(
            (a / (mu * GRAVITY_M_S2) - 1.0).abs() < 0.03,
            "{stepping:?}: slip deceleration {a}, expected {}",
            mu * GRAVITY_M_S2
        );
        let last = v.last().unwrap().1;
        assert!(
            (last / roll - 1.0).abs() < 0.03,
            "{stepping:?}: rolling speed {last}, expected 5/7 v0 = {roll}"
        );
    }
}

#[test]
fn max_rule_reproduces_the_paper_table_and_hooks_take_over_otherwise() {
    let table = ParticlesConfig::paper().material_table();
    let c = table
        .max_rule_coefficients()
        .expect("paper values are Max-representable");
    use MaterialTag::*;
    for a in MaterialTag::ALL {
        for b in MaterialTag::ALL {
            assert_eq!(
                c[a as usize].0.max(c[b as usize].0),
                table.friction_of(a, b)
            );
        }
    }
    assert_eq!(table.friction_of(Particle, Particle), 0.45);
    assert_eq!(table.friction_of(Particle, Panel), 0.48);
    assert_eq!(table.friction_of(Baffle, Particle), 0.63);
    assert!(!table.needs_hooks());

    // A panel more slippery than particle on particle cannot come from Max.
    let mut config = ParticlesConfig::paper();
    config.friction.particle_panel = 0.3;
    let table: MaterialTable = config.material_table();
    assert!(table.max_rule_coefficients().is_none());
    assert!(table.needs_hooks());
}

#[test]
fn hooks_apply_a_table_the_max_rule_cannot_express() {
    // Particle–panel 0.30 below particle–particle 0.45: only the hook gives it.
    let mut config = ParticlesConfig::paper();
    config.friction.particle_panel = 0.30;
    assert!(config.material_table().needs_hooks());
    let v = {
        // Reuse `slide` with a custom table: rebuild here with the modified config.
        let table = config.material_table();
        let mut world = flipflow::dem::particle_world(DT_S, RADIUS_M, 15.0);
        let ground = world.insert_body(RigidBodyBuilder::fixed());
        let slab =
            ColliderBuilder::cuboid(2.0, 0.01, 0.5).translation(Vector::new(0.0, -0.01, 0.0));
        world.insert_collider(table.collider(slab, MaterialTag::Panel, 0), Some(ground));
        let body = particle_body([-1.0, RADIUS_M, 0.0]).locked_axes(LockedAxes::ROTATION_LOCKED);
        let ball = table.collider(
            ColliderBuilder::ball(RADIUS_M).density(config.density_kg_m3),
            MaterialTag::Particle,
            0,
        );
        let (h, _) = world.insert(body, ball);
        let hooks = PairwiseMaterials { table };
        for _ in 0..SETTLE_STEPS {
            world.step_with_events(&hooks, &());
        }
        world.bodies[h].set_linvel(Vector::new(V0_M_S, 0.0, 0.0), true);
        let mut out = Vec::new();
        for i in 1..2000 {
            world.step_with_events(&hooks, &());
            out.push((i as f64 * DT_S, world.bodies[h].linvel().x));
        }
        out
    };
    let a = -slope(&v, 0.1 * V0_M_S, 0.9 * V0_M_S);
    assert!(
        (a / (0.30 * GRAVITY_M_S2) - 1.0).abs() < 0.03,
        "deceleration {a}, expected {}",
        0.30 * GRAVITY_M_S2
    );
}
