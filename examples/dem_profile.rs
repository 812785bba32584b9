//! Profile harness for the DEM tray: an interleaved A/B of a warmed tray
//! with chosen integration settings (B) against the recommended ones (A), with
//! contacts per particle and a few physical observables.
//!
//! `cargo run --release --example dem_profile -- COUNT STEPS [key=value ...]`
//!
//! Settings of B: `iters` (substeps), `pgs`, `stab`, `ccd` (max CCD substeps, 0 = off),
//! `recycle` (0/1), `recycle_d` (normalized recycle distance), `cluster` (0/1),
//! `coulomb` (0/1), `pred` (normalized prediction distance), `warm` (warm-start
//! coefficient), `adaptive=1` (adaptive broad-phase margin), `resort=1` (re-insert
//! the particles in Morton order once).
//! Modes: `only=1` times B alone and prints rapier's stage split; `phys=1` steps A and
//! B and prints deck penetration, mean bed height and kinetic energy; `every=K`
//! re-sorts B every K steps (the re-sort inside B's timing).
//! Under perf: `perf record ./target/release/examples/dem_profile 800 1500 only=1`.

use flipflow::dem::bench::{time_steps, warm_tray};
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
        "only" | "adaptive" | "phys" | "resort" | "every" => {}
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
    if flag("resort") {
        resort(&mut b);
        b.step();
    }
    if let Some(&(_, every)) = kv.iter().find(|(k, _)| k == "every") {
        let mut a = warm_tray(n, PairwiseMode::Auto, 1);
        let every = every as u64;
        let (mut ta, mut tb) = (0.0, 0.0);
        let mut k = 0;
        while k < steps {
            let t0 = flipflow::dem::bench::thread_cpu_s();
            for j in 0..10 {
                if (k + j) % every == 0 {
                    resort(&mut b);
                }
                b.step();
            }
            let t1 = flipflow::dem::bench::thread_cpu_s();
            for _ in 0..10 {
                a.step();
            }
            let t2 = flipflow::dem::bench::thread_cpu_s();
            tb += t1 - t0;
            ta += t2 - t1;
            k += 10;
        }
        let (pa, _, _, ya) = observe(&a);
        let (pb, _, _, yb) = observe(&b);
        println!(
            "n {n} resort every {every}: B/A cpu {:.3}; A {:.3} us/ps; pairs A {pa:.2} B {pb:.2}; mean_y A {:.1} B {:.1}",
            tb / ta,
            ta / steps as f64 / n as f64 * 1e6,
            ya * 1e3,
            yb * 1e3
        );
        return;
    }
    if flag("phys") {
        let mut a = warm_tray(n, PairwiseMode::Auto, 1);
        physics(&mut a, &mut b, steps);
        return;
    }
    if only {
        let r = time_steps(&mut b, steps);
        let (pairs, active, pen, y) = observe(&b);
        let st = &r.stages;
        println!(
            "stages (wall): solver {:.0} %, narrow {:.0} %, broad {:.0} %, other {:.0} %",
            100.0 * st.solver_s / st.step_s,
            100.0 * st.narrow_phase_s / st.step_s,
            100.0 * st.broad_phase_s / st.step_s,
            100.0 * st.other_s() / st.step_s
        );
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
    if flag("resort") {
        a.step();
    }
    let (mut ta, mut tb, mut done, mut b_first) = (0.0, 0.0, 0, true);
    while done < steps {
        let k = 10.min(steps - done);
        if b_first {
            tb += time_steps(&mut b, k).cpu_step_s * k as f64;
            ta += time_steps(&mut a, k).cpu_step_s * k as f64;
        } else {
            ta += time_steps(&mut a, k).cpu_step_s * k as f64;
            tb += time_steps(&mut b, k).cpu_step_s * k as f64;
        }
        b_first = !b_first;
        done += k;
    }
    let (pa, aa, pena, ya) = observe(&a);
    let (pb, ab, penb, yb) = observe(&b);
    let per = |t: f64| t / steps as f64 / n as f64 * 1e6;
    println!(
        "n {n} {kv:?}: B/A cpu {:.3}; A {:.3} B {:.3} us/ps; pairs/particle A {pa:.2} B {pb:.2}; touching A {aa:.2} B {ab:.2}; pen um A {:.1} B {:.1}; mean_y mm A {:.1} B {:.1}",
        tb / ta,
        per(ta),
        per(tb),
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

/// Remove every particle and insert it again in Morton order of its current cell, with
/// its pose and velocities (an experiment: does a fresh memory layout help?).
fn resort(t: &mut Tray) {
    use flipflow::dem::{MaterialTag, particle_body};
    use rapier3d_f64::prelude::ColliderBuilder;
    let cell = 2.0 * flipflow::dem::PAPER_RADII_M[2];
    let n = t.bed.len();
    let states: Vec<_> = t
        .bed
        .bodies
        .iter()
        .map(|&h| {
            let b = &t.world.bodies[h];
            (*b.position(), b.linvel(), b.angvel())
        })
        .collect();
    let key = |i: usize| {
        let p = states[i].0.translation;
        let spread = |v: f64| {
            let mut x = ((v / cell + 1000.0).max(0.0) as u64) & 0x1f_ffff;
            x = (x | (x << 32)) & 0x1f_0000_0000_ffff;
            x = (x | (x << 16)) & 0x1f_0000_ff00_00ff;
            x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
            x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
            (x | (x << 2)) & 0x1249_2492_4924_9249
        };
        spread(p.x) | (spread(p.y) << 1) | (spread(p.z) << 2)
    };
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| (key(i), i));
    // Free the slots from the highest index down, so the LIFO free list hands them
    // back in ascending order.
    let mut by_slot: Vec<usize> = (0..n).collect();
    by_slot.sort_by_key(|&i| std::cmp::Reverse(t.bed.bodies[i].into_raw_parts().0));
    for &i in &by_slot {
        t.world.remove_body_with_colliders(t.bed.bodies[i], true);
    }
    let density = flipflow::dem::PAPER_DENSITY_KG_M3;
    for &i in &order {
        let (pose, v, w) = states[i];
        let r = t.bed.spawned[i].radius_m;
        let c = t.bed.table.collider(
            ColliderBuilder::ball(r).density(density),
            MaterialTag::Particle,
            i as u64,
        );
        let body = particle_body([0.0; 3]).pose(pose).linvel(v).angvel(w);
        let (b, h) = t.world.insert(body, c);
        t.bed.bodies[i] = b;
        t.bed.colliders[i] = h;
    }
}
