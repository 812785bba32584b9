//! Profile harness for the DEM tray (issue 6): time a warmed tray with chosen
//! integration settings against the defaults (interleaved A/B) and print contacts per
//! particle and a few physical observables.
//!
//! `cargo run --release --example dem_profile -- COUNT STEPS [key=value ...]`
//! keys: iters, pgs, stab, ccd, recycle (0/1), coulomb (0/1), cluster (0/1),
//! pred (normalized prediction distance), warm (warmstart coefficient), only (0/1:
//! time the modified tray alone, no A/B).

use flipflow::dem::bench::{ab_cpu_ratio, time_steps, warm_tray};
use flipflow::dem::{PairwiseMode, Tray};
use rapier3d_f64::prelude::{FrictionModel, IntegrationParameters};

fn apply(ip: &mut IntegrationParameters, key: &str, v: f64) {
    match key {
        "iters" => ip.num_solver_iterations = v as usize,
        "pgs" => ip.num_internal_pgs_iterations = v as usize,
        "stab" => ip.num_internal_stabilization_iterations = v as usize,
        "ccd" => ip.max_ccd_substeps = v as usize,
        "recycle" => ip.contact_recycling = v != 0.0,
        "cluster" => ip.contact_clustering = v != 0.0,
        "coulomb" => {
            ip.friction_model = if v != 0.0 {
                FrictionModel::Coulomb
            } else {
                FrictionModel::Simplified
            }
        }
        "pred" => ip.normalized_prediction_distance = v,
        "warm" => ip.warmstart_coefficient = v,
        "recycle_d" => ip.normalized_contact_recycle_distance = v,
        "only" | "adaptive" | "phys" => {}
        _ => panic!("unknown key {key}"),
    }
}

/// (contact pairs, pairs with an active contact) per particle, deck penetration, mean height.
fn observe(t: &Tray) -> (f64, f64, f64, f64) {
    let n = t.bed.len() as f64;
    let (mut pairs, mut active) = (0usize, 0usize);
    for p in t.world.narrow_phase.contact_pairs() {
        pairs += 1;
        if p.has_any_active_contact() {
            active += 1;
        }
    }
    let deck = t.deck_y_m(t.time_s());
    let centers = t.bed.centers_m(&t.world);
    let pen = centers
        .iter()
        .zip(&t.bed.spawned)
        .map(|(c, p)| p.radius_m - (c[1] - deck))
        .fold(f64::MIN, f64::max);
    let mean_y = centers.iter().map(|c| c[1] - deck).sum::<f64>() / n;
    // Each pair touches two bodies: contacts per particle counts both ends.
    (2.0 * pairs as f64 / n, 2.0 * active as f64 / n, pen, mean_y)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args[0].parse().unwrap();
    let steps: u64 = args[1].parse().unwrap();
    let kv: Vec<(String, f64)> = args[2..]
        .iter()
        .map(|a| {
            let (k, v) = a.split_once('=').unwrap();
            (k.to_string(), v.parse().unwrap())
        })
        .collect();
    let flag = |name: &str| kv.iter().any(|(k, v)| k == name && *v != 0.0);
    let only = flag("only");
    let mut b = warm_tray(n, PairwiseMode::Auto, 1);
    for (k, v) in &kv {
        apply(&mut b.world.integration_parameters, k, *v);
    }
    b.world.broad_phase.adaptive_change_detection_margin = flag("adaptive");
    if flag("phys") {
        let mut a = warm_tray(n, PairwiseMode::Auto, 1);
        physics(&mut a, &mut b, steps);
        return;
    }
    if only {
        let r = time_steps(&mut b, steps);
        let (pairs, active, pen, y) = observe(&b);
        println!(
            "n {n} cpu {:.3} us/particle-step ({:.3} ms/step) pairs/particle {pairs:.2} touching {active:.2} pen {:.1} um mean_y {:.1} mm",
            r.cpu_step_s / n as f64 * 1e6,
            r.cpu_step_s * 1e3,
            pen * 1e6,
            y * 1e3
        );
        return;
    }
    let mut a = warm_tray(n, PairwiseMode::Auto, 1);
    let ratio = ab_cpu_ratio(&mut b, &mut a, steps);
    let ra = time_steps(&mut a, 10);
    let (pa, aa, pena, ya) = observe(&a);
    let (pb, ab, penb, yb) = observe(&b);
    println!(
        "n {n} {kv:?}: B/A cpu {ratio:.3}; A {:.3} us/ps; pairs/particle A {pa:.2} B {pb:.2}; touching A {aa:.2} B {ab:.2}; pen um A {:.1} B {:.1}; mean_y mm A {:.1} B {:.1}",
        ra.cpu_step_s / n as f64 * 1e6,
        pena * 1e6,
        penb * 1e6,
        ya * 1e3,
        yb * 1e3
    );
}

/// Step both trays `steps` times; print per tray the deepest deck penetration, the
/// time-averaged mean height above the deck and kinetic energy per particle.
fn physics(a: &mut Tray, b: &mut Tray, steps: u64) {
    for (name, t) in [("A", a), ("B", b)] {
        let (mut pen, mut y, mut ke) = (f64::MIN, 0.0, 0.0);
        for _ in 0..steps {
            t.step();
            let (_, _, p, my) = observe(t);
            pen = pen.max(p);
            y += my;
            ke += t
                .bed
                .bodies
                .iter()
                .map(|&h| {
                    let body = &t.world.bodies[h];
                    0.5 * body.mass() * body.linvel().length_squared()
                })
                .sum::<f64>()
                / t.bed.len() as f64;
        }
        let k = steps as f64;
        println!(
            "{name}: max pen {:.1} um, mean height {:.2} mm, mean KE {:.3e} J, passed {}",
            pen * 1e6,
            y / k * 1e3,
            ke / k,
            t.screening.summary().passed_total
        );
    }
}
