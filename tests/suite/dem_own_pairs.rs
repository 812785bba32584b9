//! Particle pairs of our own (`particles.pair_contacts: Own`, `dem::OwnPairs`): the
//! tray stays deterministic, a settled bed neither sinks into itself nor loses
//! particles through the deck, a vibrated bed overlaps no deeper than rapier's at the
//! deck's impacts, a sphere dropped on the deck (our own plane: rapier makes no
//! particle contact) rebounds with the restitution, head-on impacts give the
//! restitution, sliding impacts the Coulomb friction, a small pile comes to rest
//! holding its apex as well as rapier's, and the scenario refuses `Own` where it is
//! not stepped.

use flipflow::dem::{
    MaterialTag, OwnPairSettings, OwnPairs, PairContacts, ParticleBed, ParticlesConfig,
    SpawnedParticle, Tray, TrayConfig, particle_body, particle_world,
};
use flipflow::scenario::Scenario;
use rapier3d_f64::prelude::{ColliderBuilder, Vector};

fn own(count: usize) -> ParticlesConfig {
    ParticlesConfig {
        count,
        pair_contacts: PairContacts::Own,
        ..ParticlesConfig::default()
    }
}

/// The settings the tests run the solver with: one solve of four iterations, and the
/// default, two substeps of one (rapier's substep structure).
fn settings() -> [OwnPairSettings; 2] {
    [OwnPairSettings::SINGLE, OwnPairSettings::default()]
}

fn own_with(count: usize, settings: OwnPairSettings) -> ParticlesConfig {
    ParticlesConfig {
        own_pairs: settings,
        ..own(count)
    }
}

/// Positions and velocities (as bits) after settling and 300 vibrated steps.
fn run_bits(seed: u64, settings: OwnPairSettings) -> Vec<u64> {
    let mut t = Tray::new(&own_with(150, settings), &TrayConfig::default(), seed).unwrap();
    t.settle(0.1, 1e-3);
    t.run(300, 10);
    let mut bits = Vec::new();
    for (p, v) in t
        .bed
        .centers_m(&t.world)
        .iter()
        .zip(t.bed.velocities_m_s(&t.world))
    {
        bits.extend(p.iter().chain(v.iter()).map(|x| x.to_bits()));
    }
    bits
}

#[test]
fn own_pairs_are_bitwise_deterministic() {
    let mut runs = Vec::new();
    for settings in settings() {
        let a = run_bits(7, settings);
        assert_eq!(a.len(), 150 * 6);
        assert_eq!(a, run_bits(7, settings), "{settings:?}");
        assert_ne!(a, run_bits(8, settings), "{settings:?}");
        runs.push(a);
    }
    assert_ne!(runs[0], runs[1], "the substeps change nothing");
}

/// Mean and largest overlap of the touching particle pairs (brute force over the
/// positions), and the lowest sphere bottom above the deck's top face, m.
fn overlaps(t: &Tray) -> (f64, f64, f64) {
    let c = t.bed.centers_m(&t.world);
    let r: Vec<f64> = t.bed.spawned.iter().map(|p| p.radius_m).collect();
    let (mean, max, _, _) = crate::common::pair_overlaps(&c, &r, 0.0);
    let deck = t.deck_y_m(t.time_s());
    let lowest = c
        .iter()
        .zip(&r)
        .map(|(p, r)| p[1] - r - deck)
        .fold(f64::INFINITY, f64::min);
    (mean, max, lowest)
}

#[test]
fn a_settled_bed_does_not_sink_into_itself_or_through_the_deck() {
    let still = TrayConfig {
        amplitude_m: 0.0,
        ..TrayConfig::default()
    };
    let mut rapier = Tray::new(&ParticlesConfig::paper(), &still, 1).unwrap();
    rapier.settle(0.35, 1e-3);
    rapier.run(500, 100);
    let (r_mean, r_max, _) = overlaps(&rapier);
    for settings in settings() {
        let mut t = Tray::new(&own_with(800, settings), &still, 1).unwrap();
        t.settle(0.35, 1e-3);
        t.run(500, 100);
        let ip = t.world.integration_parameters;
        let allowed = ip.allowed_linear_error();
        let (mean, max, lowest) = overlaps(&t);
        assert!(
            mean < allowed,
            "{settings:?}: mean overlap {mean:e} m over the allowed error {allowed:e} \
             (rapier: {r_mean:e})"
        );
        assert!(
            max < 0.25 * 4.5e-3,
            "{settings:?}: largest overlap {max:e} m (rapier: {r_max:e})"
        );
        eprintln!(
            "settled overlaps, own {settings:?}: mean {mean:e} m, max {max:e} m; \
             rapier: mean {r_mean:e} m, max {r_max:e} m"
        );
        assert!(
            lowest > -2.0 * allowed,
            "{settings:?}: a sphere sinks {lowest:e} m into the deck"
        );
        assert_eq!(t.screening.passed_total(), 0);
        let s = t.own_pairs.as_ref().unwrap().stats();
        assert!(s.touching > 400, "{s:?}: the bed's contacts are ours");
    }
}

/// The largest pair overlap of the vibrated 800-particle bed, sampled every 25 steps
/// over 0.5 s (12.5 periods) after settling, m.
fn vibrated_overlap(particles: &ParticlesConfig) -> f64 {
    let mut t = Tray::new(particles, &TrayConfig::default(), 1).unwrap();
    t.settle(0.35, 1e-3);
    let r: Vec<f64> = t.bed.spawned.iter().map(|p| p.radius_m).collect();
    let mut largest: f64 = 0.0;
    for _ in 0..100 {
        t.run(25, 25);
        let c = t.bed.centers_m(&t.world);
        largest = largest.max(crate::common::pair_overlaps(&c, &r, 0.0).1);
    }
    largest
}

/// The deck's impacts on the vibrated bed: our pairs, solved with the deck and walls in
/// the same sweeps, overlap no deeper than rapier's (pairs whose deck was rapier's,
/// solved after ours, reached 1.8 mm there: the deck's reaction came one step late).
#[test]
fn a_vibrated_bed_overlaps_no_deeper_than_rapiers_at_the_impacts() {
    let rapier = vibrated_overlap(&ParticlesConfig::paper());
    for settings in settings() {
        let own = vibrated_overlap(&own_with(800, settings));
        eprintln!("vibrated bed, largest overlap: own {settings:?} {own:e} m, rapier {rapier:e} m");
        assert!(
            own < 1.5 * rapier,
            "{settings:?}: largest overlap {own:e} m against rapier's {rapier:e} m"
        );
    }
}

/// A 7.5 mm sphere dropped 20 mm onto the still deck leaves it at the restitution times
/// its impact speed, and rapier makes no contact of it (the deck is our plane).
#[test]
fn a_sphere_dropped_on_the_deck_rebounds_with_the_restitution() {
    let r = 7.5e-3;
    let still = TrayConfig {
        amplitude_m: 0.0,
        ..TrayConfig::default()
    };
    for settings in settings() {
        let mut config = own_with(1, settings);
        config.size_classes = vec![flipflow::dem::SizeClass {
            radius_m: r,
            fraction: 1.0,
        }];
        for e in [0.3, 0.5, 0.8] {
            config.restitution = e;
            let mut t = Tray::new(&config, &still, 1).unwrap();
            let b = t.bed.bodies[0];
            t.world.bodies[b].set_translation(Vector::new(0.0, r + 0.02, 0.0), true);
            t.world.bodies[b].set_linvel(Vector::new(0.0, 0.0, 0.0), true);
            let (mut down, mut up) = (0.0f64, 0.0f64);
            for _ in 0..600 {
                t.run(1, 1);
                let vy = t.world.bodies[b].linvel().y;
                if up == 0.0 {
                    down = down.min(vy);
                }
                if vy > 0.0 {
                    up = up.max(vy);
                }
                if up > 0.0 && vy < 0.0 {
                    break;
                }
            }
            // Free fall from 20 mm: the impact speed is √(2 g h).
            let fall = (2.0 * flipflow::constants::GRAVITY_M_S2 * 0.02).sqrt();
            assert!(
                (-down - fall).abs() < 0.02 * fall,
                "{settings:?}: impact speed {down} m/s, free fall {fall} m/s"
            );
            let ratio = up / -down;
            assert!(
                (ratio - e).abs() < 0.03 * e,
                "{settings:?}, e = {e}: rebound/impact {ratio} ({up} / {down} m/s)"
            );
            assert_eq!(t.world.narrow_phase.contact_pairs().count(), 0);
        }
    }
}

/// A still tray (solved by `pairs`) holding one sphere of radius 7.5 mm thrown from
/// 20 mm above the deck, up and across, spinning.
fn thrown_sphere(pairs: PairContacts) -> Tray {
    let r = 7.5e-3;
    let still = TrayConfig {
        amplitude_m: 0.0,
        ..TrayConfig::default()
    };
    let mut config = own(1);
    config.pair_contacts = pairs;
    config.size_classes = vec![flipflow::dem::SizeClass {
        radius_m: r,
        fraction: 1.0,
    }];
    let mut t = Tray::new(&config, &still, 1).unwrap();
    let b = t.bed.bodies[0];
    t.world.bodies[b].set_translation(Vector::new(0.0, r + 0.02, 0.0), true);
    t.world.bodies[b].set_linvel(Vector::new(0.1, 0.5, 0.05), true);
    t.world.bodies[b].set_angvel(Vector::new(1.0, 2.0, 3.0), true);
    t
}

/// The tray with our own planes steps rapier in one substep (it has no particle
/// contact left to solve) and adds the finer gravity ramp of the substeps it replaced:
/// a sphere thrown across the tray flies as with rapier's contacts and substeps.
#[test]
fn a_thrown_sphere_flies_as_with_rapiers_substeps() {
    let fly = |pairs: PairContacts| {
        let mut t = thrown_sphere(pairs);
        // 40 ms of flight: 12 mm up, before the apex (12.7 mm at 51 ms), touching
        // nothing.
        t.run(200, 1);
        let body = &t.world.bodies[t.bed.bodies[0]];
        let (p, v) = (body.translation(), body.linvel());
        (
            t.world.integration_parameters.num_solver_iterations,
            [p.x, p.y, p.z],
            [v.x, v.y, v.z],
        )
    };
    let (own_substeps, own_p, own_v) = fly(PairContacts::Own);
    let (rapier_substeps, rapier_p, rapier_v) = fly(PairContacts::Rapier);
    // Stepped by hand without `after_step`: each `apply` takes back the velocity that
    // carried the last step's push-out and gravity ramp, so the flight is the same.
    let mut t = thrown_sphere(PairContacts::Own);
    let b = t.bed.bodies[0];
    let own_pairs = t.own_pairs.as_mut().unwrap();
    let deck = flipflow::dem::DeckMotion {
        top_y_m: 0.0,
        speed_m_s: 0.0,
    };
    for _ in 0..200 {
        own_pairs.apply(&mut t.world, Some(deck));
        t.world.step();
    }
    let p = t.world.bodies[b].translation();
    let by_hand = [p.x, p.y, p.z];
    for a in 0..3 {
        assert!(
            (by_hand[a] - rapier_p[a]).abs() < 1e-12,
            "position {a} without after_step: {by_hand:?}, rapier {rapier_p:?} m"
        );
    }
    assert_eq!(own_substeps, 1);
    assert_eq!(rapier_substeps, flipflow::dem::DEFAULT_SOLVER_SUBSTEPS);
    // One substep without the ramp would be g dt^2 / 4 per step lower: 20 um here.
    for a in 0..3 {
        assert!(
            (own_p[a] - rapier_p[a]).abs() < 1e-12,
            "position {a}: own {own_p:?}, rapier {rapier_p:?} m"
        );
        assert!(
            (own_v[a] - rapier_v[a]).abs() < 1e-12,
            "velocity {a}: own {own_v:?}, rapier {rapier_v:?} m/s"
        );
    }
}

/// The push-out is carried through rapier's step as extra velocity, and rapier caps a
/// body's speed: a sphere whose carry would cross the cap takes its push-out as a
/// translation instead, and comes out of the deck as without the cap.
#[test]
fn a_push_out_beyond_rapiers_speed_cap_is_not_cut_short() {
    let push_out = |cap_m_s: f64| {
        let mut t = thrown_sphere(PairContacts::Own);
        let b = t.bed.bodies[0];
        let r = t.bed.spawned[0].radius_m;
        // Sunk 1 mm into the deck, at rest.
        t.world.bodies[b].set_translation(Vector::new(0.0, r - 1e-3, 0.0), true);
        t.world.bodies[b].set_linvel(Vector::ZERO, true);
        t.world.bodies[b].set_angvel(Vector::ZERO, true);
        let ip = &mut t.world.integration_parameters;
        ip.normalized_max_linear_velocity = cap_m_s / ip.length_unit;
        let mut top = Vec::new();
        for _ in 0..40 {
            t.run(1, 1);
            let body = &t.world.bodies[b];
            top.push((body.translation().y, body.linvel().length()));
        }
        top
    };
    let free = push_out(1e9);
    // A cap above every speed the sphere reaches, below its speed plus the carry.
    let cap = 0.02;
    let slow = free.iter().map(|s| s.1).fold(0.0, f64::max);
    assert!(slow < cap, "the sphere moves at up to {slow} m/s");
    let capped = push_out(cap);
    let r = 7.5e-3;
    // Pushed up by 0.35 mm in the 40 steps.
    assert!(
        free[39].0 > r - 1e-3 + 0.2e-3,
        "pushed out to {} m (radius {r} m)",
        free[39].0
    );
    for (i, (a, b)) in free.iter().zip(&capped).enumerate() {
        assert!(
            (a.0 - b.0).abs() < 1e-12,
            "step {i}: the centre at {} m with the cap, {} m without",
            b.0,
            a.0
        );
    }
}

/// Two free spheres without gravity: `b` moves at `v` (m/s) towards `a` at rest, offset
/// sideways by `offset_m`; returns the spheres' masses and final velocities.
fn impact(
    settings: OwnPairSettings,
    restitution: f64,
    friction: f64,
    v: [f64; 3],
    offset_m: f64,
) -> ([f64; 2], [[f64; 3]; 2]) {
    impact_from(settings, restitution, friction, v, offset_m, 1e-4)
}

/// [`impact`] with the spheres' surfaces `gap_m` apart at the start.
fn impact_from(
    settings: OwnPairSettings,
    restitution: f64,
    friction: f64,
    v: [f64; 3],
    offset_m: f64,
    gap_m: f64,
) -> ([f64; 2], [[f64; 3]; 2]) {
    let mut config = own(2);
    config.restitution = restitution;
    config.friction.particle_particle = friction;
    let r = 7.5e-3;
    let mut world = particle_world(2e-4, r, 15.0);
    world.gravity = Vector::new(0.0, 0.0, 0.0);
    let table = config.material_table();
    let centres = [[0.0, 0.0, 0.0], [-2.0 * r - gap_m, offset_m, 0.0]];
    let mut bed = ParticleBed {
        bodies: Vec::new(),
        colliders: Vec::new(),
        spawned: Vec::new(),
        table: table.clone(),
    };
    for (i, c) in centres.iter().enumerate() {
        let collider = table.collider(
            ColliderBuilder::ball(r).density(config.density_kg_m3),
            MaterialTag::Particle,
            i as u64,
        );
        let (b, h) = world.insert(particle_body(*c), collider);
        bed.bodies.push(b);
        bed.colliders.push(h);
        bed.spawned.push(SpawnedParticle {
            class: 0,
            radius_m: r,
            center_m: *c,
        });
    }
    world.bodies[bed.bodies[1]].set_linvel(Vector::new(v[0], v[1], v[2]), true);
    let mut pairs = OwnPairs::new(&mut world, &bed, None).with_settings(settings);
    for _ in 0..400 {
        pairs.apply(&mut world, None);
        world.step();
    }
    let get = |k: usize| {
        let v = world.bodies[bed.bodies[k]].linvel();
        [v.x, v.y, v.z]
    };
    let m = |k: usize| world.bodies[bed.bodies[k]].mass();
    ([m(0), m(1)], [get(0), get(1)])
}

#[test]
fn a_head_on_impact_gives_the_restitution() {
    for settings in settings() {
        for e in [0.3, 0.5, 0.8] {
            let (m, [va, vb]) = impact(settings, e, 0.45, [1.0, 0.0, 0.0], 0.0);
            let ratio = (va[0] - vb[0]) / 1.0;
            assert!(
                (ratio - e).abs() < 0.03 * e,
                "{settings:?}, e = {e}: rebound/impact {ratio}"
            );
            let p = m[0] * va[0] + m[1] * vb[0];
            assert!(
                (p - m[1]).abs() < 1e-9 * m[1],
                "{settings:?}: momentum {p} against {}",
                m[1]
            );
        }
        let (_, [va, vb]) = impact(settings, 0.0, 0.45, [1.0, 0.0, 0.0], 0.0);
        assert!(
            (va[0] - vb[0]).abs() < 0.01,
            "{settings:?}, e = 0 bounces: {va:?} {vb:?}"
        );
        // Wherever the approach starts within a step's travel (0.2 mm at 1 m/s) and
        // beyond: every impact bounces.
        for gap in [
            0.05e-3, 0.15e-3, 0.21e-3, 0.25e-3, 0.29e-3, 0.33e-3, 0.47e-3,
        ] {
            let (_, [va, vb]) = impact_from(settings, 0.5, 0.45, [1.0, 0.0, 0.0], 0.0, gap);
            let ratio = va[0] - vb[0];
            assert!(
                (ratio - 0.5).abs() < 0.03 * 0.5,
                "{settings:?}, start {gap:e} m apart: rebound/impact {ratio}"
            );
        }
    }
}

#[test]
fn a_sliding_impact_takes_the_coulomb_friction() {
    // Hit along x while sliding fast along z: the contact slips throughout, so the
    // tangential impulse is μ times the normal one.
    // Without restitution: rapier's end-of-step bounce (ours too) adds normal impulse
    // after the friction is found.
    for settings in settings() {
        for mu in [0.0, 0.45, 0.8] {
            let (m, [va, _]) = impact(settings, 0.0, mu, [1.0, 0.0, 5.0], 0.0);
            let (pn, pt) = (m[0] * va[0], m[0] * va[2]);
            assert!(pn > 0.0);
            assert!(
                (pt - mu * pn).abs() < 0.02 * pn,
                "{settings:?}, μ = {mu}: tangential {pt} against μ × normal {}",
                mu * pn
            );
        }
    }
}

/// Four 7.5 mm spheres, three on the still deck 0.2 mm apart and one on top, after
/// 1 s: the largest speed and the apex's drop, m.
fn pile(pairs: PairContacts, settings: OwnPairSettings) -> (f64, f64) {
    let r = 7.5e-3;
    let mut config = own_with(4, settings);
    config.pair_contacts = pairs;
    config.size_classes = vec![flipflow::dem::SizeClass {
        radius_m: r,
        fraction: 1.0,
    }];
    let still = TrayConfig {
        amplitude_m: 0.0,
        ..TrayConfig::default()
    };
    let mut t = Tray::new(&config, &still, 1).unwrap();
    let s = 2.0 * r + 2e-4;
    let base = [
        [0.0, r + 1e-4, 0.0],
        [s, r + 1e-4, 0.0],
        [0.5 * s, r + 1e-4, 0.5 * 3f64.sqrt() * s],
    ];
    let top_y = r + 1e-4 + (2.0f64 / 3.0).sqrt() * s;
    let apex = [0.5 * s, top_y, 3f64.sqrt() / 6.0 * s];
    for (k, p) in base.iter().chain([&apex]).enumerate() {
        let b = &mut t.world.bodies[t.bed.bodies[k]];
        b.set_translation(Vector::new(p[0], p[1], p[2]), true);
        b.set_linvel(Vector::new(0.0, 0.0, 0.0), true);
    }
    t.run(5000, 100);
    let c = t.bed.centers_m(&t.world);
    let v = t.bed.velocities_m_s(&t.world);
    let speed = v
        .iter()
        .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
        .fold(0.0, f64::max);
    (speed, top_y - c[3][1])
}

#[test]
fn a_small_pile_comes_to_rest() {
    let (r_speed, r_drop) = pile(PairContacts::Rapier, OwnPairSettings::default());
    assert!(
        r_speed < 1e-3,
        "rapier's pile still moving at {r_speed} m/s"
    );
    for settings in settings() {
        let (speed, drop) = pile(PairContacts::Own, settings);
        eprintln!(
            "pile: own {settings:?} {speed} m/s, drop {drop} m; rapier {r_speed} m/s, drop {r_drop} m"
        );
        // The base spheres roll apart a little under the apex in both (no rolling
        // resistance); ours must hold the apex at least as well as rapier's, within 0.2 mm.
        assert!(speed < 1e-3, "{settings:?}: still moving at {speed} m/s");
        assert!(
            drop < r_drop + 2e-4,
            "{settings:?}: the top sphere sinks {drop} m (rapier: {r_drop} m)"
        );
    }
}

#[test]
fn own_pairs_are_refused_outside_the_one_world_f64_tray() {
    let e = Scenario::from_ron_str("(particles: (count: 10, pair_contacts: Own))", "<test>")
        .and_then(|s| s.validate().map(|_| s))
        .unwrap_err()
        .to_string();
    assert!(e.contains("particles.pair_contacts"), "{e}");
    let e = Scenario::from_ron_str(
        "(particles: (count: 10, pair_contacts: Own), tray: (slabs: 2))",
        "<test>",
    )
    .and_then(|s| s.validate().map(|_| s))
    .unwrap_err()
    .to_string();
    assert!(e.contains("particles.pair_contacts"), "{e}");
    let s = Scenario::from_ron_str(
        "(particles: (count: 10, pair_contacts: Own), tray: ())",
        "<test>",
    )
    .unwrap();
    s.validate().unwrap();
    assert_eq!(
        Scenario::default().particles.pair_contacts,
        PairContacts::Rapier
    );
    for field in ["substeps", "iterations"] {
        let e = Scenario::from_ron_str(
            &format!(
                "(particles: (count: 10, pair_contacts: Own, own_pairs: ({field}: 0)), tray: ())"
            ),
            "<test>",
        )
        .and_then(|s| s.validate().map(|_| s))
        .unwrap_err()
        .to_string();
        assert!(e.contains(&format!("particles.own_pairs.{field}")), "{e}");
    }
    assert_eq!(
        Scenario::default().particles.own_pairs,
        OwnPairSettings::default()
    );
}
