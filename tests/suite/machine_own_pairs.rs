//! Our own particle pairs on the loaded machine (`particles.pair_contacts: Own` with a
//! panel chain between the frames, `dem::OwnPairs::on_panel_deck`): the pair solve
//! leans on the panel segments, baffles and end walls as cuboids of its own (rapier
//! makes no particle contact), and
//! - the bed landed on the running panel does not sink into itself or through the panel
//!   (overlaps like rapier's pairs give), and the frames move as with rapier's pairs;
//! - particles that pass an aperture leave the pair solve with the world: fine ones
//!   pass, coarse ones never do, none is lost;
//! - the same scenario and seed give identical traces;
//! - the scenario takes `Own` on the loaded machine and still refuses it on a screen
//!   deck of many panels.

use crate::common;
use flipflow::dem::PairContacts;
use flipflow::engine::RunOptions;
use flipflow::machine::{self, DeckState};
use flipflow::scenario::Scenario;
use flipflow::testbed::Testbed;

/// The loaded machine of the shipped worlds (dt 4e-4 s, the deck's three substeps) with
/// `particles` of the paper's sizes, pair contacts `pairs`.
fn loaded(particles: usize, pairs: PairContacts) -> Scenario {
    let mut s = Scenario {
        name: "loaded_own_test".into(),
        seed: 3,
        ..Default::default()
    };
    s.testbed.dt_s = Some(4e-4);
    s.panel_chain = Some(flipflow::panel::PanelChainConfig::taut());
    s.particles.count = particles;
    s.particles.pair_contacts = pairs;
    s
}

/// Mean and largest overlap of the overlapping pairs of particles still in the deck's
/// world (brute force), m, and the number of pairs in contact (gap below
/// [`CONTACT_GAP_M`]).
fn overlaps(d: &DeckState) -> (f64, f64, usize) {
    overlaps_in(&d.world, &d.deck.bed, &d.alive)
}

/// [`overlaps`] of the particles of `bed` in `world` that are `alive`.
fn overlaps_in(
    world: &rapier3d_f64::prelude::PhysicsWorld,
    bed: &flipflow::dem::ParticleBed,
    alive: &[bool],
) -> (f64, f64, usize) {
    let live: Vec<usize> = (0..bed.len()).filter(|&i| alive[i]).collect();
    let c: Vec<[f64; 3]> = live
        .iter()
        .map(|&i| {
            let p = world.bodies[bed.bodies[i]].translation();
            [p.x, p.y, p.z]
        })
        .collect();
    let r: Vec<f64> = live.iter().map(|&i| bed.spawned[i].radius_m).collect();
    let (mean, max, _, near) = common::pair_overlaps(&c, &r, CONTACT_GAP_M);
    (mean, max, near)
}

/// A pair closer than this is in contact, m (our pairs push overlaps out to a gap of
/// about zero, rapier's leave them at its allowed error, so overlaps alone undercount).
const CONTACT_GAP_M: f64 = 5e-5;

/// Run `s` for `steps` steps; the frames' x2 trace, and the deck's overlaps and lowest
/// sphere bottom relative to the panel segment's upper face under it at the end.
fn run(s: &Scenario, steps: usize) -> (Vec<f64>, (f64, f64, usize), f64, f64) {
    let mut tb = Testbed::new(s).unwrap();
    machine::install(&mut tb, s).unwrap();
    for _ in 0..steps {
        tb.step().unwrap();
    }
    let d = tb.world().resource::<DeckState>();
    let o = overlaps(d);
    // The deepest sphere bottom below the upper face of the segment under it.
    let chain = &d.deck.chain;
    let half_t = 0.5 * chain.config.thickness_m;
    let seg: Vec<(f64, f64)> = chain
        .segments
        .iter()
        .map(|h| {
            let p = d.world.bodies[*h].translation();
            (p.x, p.y + half_t)
        })
        .collect();
    let mut lowest = f64::INFINITY;
    for (i, h) in d.deck.bed.bodies.iter().enumerate() {
        if !d.alive[i] || d.screening.has_passed(i) {
            continue;
        }
        let p = d.world.bodies[*h].translation();
        let top = seg
            .iter()
            .min_by(|a, b| (a.0 - p.x).abs().total_cmp(&(b.0 - p.x).abs()))
            .unwrap()
            .1;
        lowest = lowest.min(p.y - d.deck.bed.spawned[i].radius_m - top);
    }
    let allowed = d.world.integration_parameters.allowed_linear_error();
    let trace = tb.take_trace();
    (trace.channel("x2_m").unwrap().to_vec(), o, lowest, allowed)
}

#[test]
fn the_bed_on_the_running_panel_holds_and_the_frames_move_as_with_rapiers_pairs() {
    // 0.5 s: the bed lands on the driven panel and is thrown for several periods.
    let steps = 1250;
    let (x2_r, (r_mean, r_max, r_n), r_low, _) = run(&loaded(300, PairContacts::Rapier), steps);
    let (x2_o, (mean, max, n), low, allowed) = run(&loaded(300, PairContacts::Own), steps);
    eprintln!(
        "overlaps own: mean {mean:e} m, max {max:e} m, {n} pairs, lowest {low:e} m; \
         rapier: mean {r_mean:e} m, max {r_max:e} m, {r_n} pairs, lowest {r_low:e} m"
    );
    assert!(n > 100, "the bed is in contact: {n} touching pairs");
    assert!(
        mean < allowed,
        "mean overlap {mean:e} m over the allowed error {allowed:e} m (rapier: {r_mean:e})"
    );
    assert!(
        max < 0.25 * 4.5e-3,
        "largest overlap {max:e} m (rapier: {r_max:e})"
    );
    // The sphere bottoms against the segments' upper faces: the segments tilt, so the
    // nearest centre's face is only an approximation; rapier's pairs give the reference.
    assert!(
        low > r_low.min(0.0) - 0.5e-3,
        "a sphere sinks {low:e} m into the panel (rapier: {r_low:e})"
    );
    // The frames: the same x2 within a small fraction of its range.
    let range = x2_r.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = x2_r
        .iter()
        .zip(&x2_o)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f64, f64::max);
    eprintln!("x2: largest |own − rapier| {worst:e} m of a range {range:e} m");
    assert!(range > 1e-3, "the floating frame moves: {range:e} m");
    assert!(
        worst < 0.02 * range,
        "x2 with our own pairs differs by {worst:e} m from rapier's (range {range:e} m)"
    );
}

#[test]
fn with_own_pairs_fine_particles_pass_and_coarse_ones_never_do() {
    crate::machine_coupling::fine_pass_and_coarse_never(loaded(240, PairContacts::Own));
}

#[test]
fn the_loaded_machine_with_own_pairs_is_deterministic() {
    let s = loaded(60, PairContacts::Own);
    let run = || machine::simulate(&s, RunOptions::for_duration(0.08)).unwrap();
    let (a, b) = (run(), run());
    let (a, da, b, db) = (a.trace, a.deck_trace, b.trace, b.deck_trace);
    assert!(a.len() > 150);
    common::assert_bit_equal(&a, &b, "frames");
    common::assert_bit_equal(&da, &db, "deck");
    // And our pairs are the ones stepping: rapier's pairs give another trace.
    let r = machine::simulate(
        &loaded(60, PairContacts::Rapier),
        RunOptions::for_duration(0.08),
    )
    .unwrap();
    assert_ne!(
        r.deck_trace.channel("deck_force_floating_n"),
        db.channel("deck_force_floating_n")
    );
}

#[test]
fn own_pairs_run_on_the_loaded_machine_and_not_on_a_screen_deck() {
    let s = loaded(10, PairContacts::Own);
    s.validate().unwrap();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/screen_deck.ron");
    let text = std::fs::read_to_string(path).unwrap();
    let mut deck = Scenario::from_ron_str(&text, "worlds/screen_deck.ron").unwrap();
    deck.particles.count = deck.particles.count.max(10);
    deck.particles.pair_contacts = PairContacts::Own;
    let e = deck.validate().unwrap_err().to_string();
    assert!(
        e.contains("particles.pair_contacts") && e.contains("screen"),
        "{e}"
    );
}

#[test]
fn the_identification_rig_with_own_pairs_carries_the_bed_as_with_rapiers() {
    use flipflow::panel::IdentificationRig;
    use flipflow::scenario::{IdentifyConfig, ParticlesConfig};
    let cfg = IdentifyConfig::default();
    let mut force = Vec::new();
    for pair_contacts in [PairContacts::Rapier, PairContacts::Own] {
        let p = ParticlesConfig {
            count: 200,
            pair_contacts,
            ..ParticlesConfig::default()
        };
        let mut rig =
            IdentificationRig::new(&flipflow::panel::PanelChainConfig::taut(), &cfg, &p, 1)
                .unwrap();
        let panel: f64 = rig
            .deck
            .chain
            .segments
            .iter()
            .map(|h| rig.world.bodies[*h].mass())
            .sum();
        let weight = (rig.deck.particle_mass_kg + panel) * 9.81;
        let f = rig.settle(cfg.settle_s, 0.1);
        let (mean, max, n) = overlaps_in(&rig.world, &rig.deck.bed, &[true; 200]);
        let allowed = rig.world.integration_parameters.allowed_linear_error();
        eprintln!(
            "{pair_contacts:?}: clamps carry {f:.3} N (bed and panel weigh {weight:.3} N); \
             overlaps mean {mean:e} m, max {max:e} m, {n} pairs in contact"
        );
        assert!(
            n > 200,
            "{pair_contacts:?}: the settled bed is in contact: {n} pairs"
        );
        assert!(
            mean < allowed && max < 0.25 * 4.5e-3,
            "{pair_contacts:?}: the settled bed overlaps {mean:e} m on average (allowed \
             {allowed:e} m), {max:e} m at most"
        );
        force.push(f);
    }
    // The clamps carry the bed alike. (Both carry 2–4 % more than the weight of bed
    // and panel at the settle's end: the panel still rings under the settle damping;
    // measured 21.77 N with rapier's pairs, 21.24 N with ours, 20.90 N of weight.)
    assert!(
        (force[1] - force[0]).abs() < 0.03 * force[0],
        "clamps carry {:.3} N with our pairs, {:.3} N with rapier's",
        force[1],
        force[0]
    );
}

/// The 12 800-particle machine of `flipflow bench --full --only machine-own` (the
/// panel widened to 2.4 m, dt 4e-4 s) with our own pairs, seeds 1 and 2, for 0.45 s:
/// the run neither diverges nor loses a sphere. With each support contact within its
/// own particle's travel only, seed 2 lost 2 685 spheres at the corner of an end wall
/// and a baffle and diverged at 0.23 s (docs/dem.md). About a minute a seed on two
/// cores, so `#[ignore]`d: `cargo test --release --test suite twelve_thousand --
/// --ignored`.
#[test]
#[ignore]
fn twelve_thousand_eight_hundred_particles_stay_on_the_wide_panel() {
    for seed in [1, 2] {
        let mut s = machine::bench::bench_scenario(12_800, 4e-4);
        s.seed = seed;
        s.particles.pair_contacts = PairContacts::Own;
        let mut tb = Testbed::new(&s).unwrap();
        machine::install(&mut tb, &s).unwrap();
        let steps = (0.45f64 / 4e-4).round() as usize;
        for k in 0..steps {
            if let Err(e) = tb.step() {
                panic!("seed {seed}: step {k} of {steps}: {e}");
            }
        }
        let d = tb.world().resource::<DeckState>();
        let alive = d.alive.iter().filter(|&&a| a).count();
        eprintln!(
            "seed {seed}: {alive} of 12 800 in the deck's world, {} lost",
            d.lost
        );
        assert_eq!(d.lost, 0, "seed {seed}: spheres lost");
    }
}
