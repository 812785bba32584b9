//! The slab decomposition of the vibrated tray (`dem::SlabTray`): one slab is the
//! plain tray bit for bit; more slabs are deterministic and independent of the thread
//! count, keep their ghosts exact and in the right slabs while particles migrate, and
//! a collision across a cut gives both spheres what one world gives them (dynamic
//! ghosts carry the right masses).

use flipflow::dem::{
    ParticlesConfig, SlabTray, SpawnedParticle, Tray, TrayConfig, VibratedBed, default_halo_m,
};

fn paper(count: usize) -> ParticlesConfig {
    ParticlesConfig {
        count,
        ..ParticlesConfig::paper()
    }
}

/// Owned states as bits.
fn bits(t: &SlabTray) -> Vec<u64> {
    t.owned_states()
        .iter()
        .flat_map(|(m, p, v, w)| {
            std::iter::once(*m)
                .chain(p.iter().copied())
                .chain(v.iter().copied())
                .chain(w.iter().copied())
        })
        .map(f64::to_bits)
        .collect()
}

#[test]
fn one_slab_is_the_plain_tray_bit_for_bit() {
    let p = paper(120);
    let cfg = TrayConfig::for_count(120);
    let mut a = Tray::new(&p, &cfg, 5).unwrap();
    let mut b = SlabTray::new(&p, &cfg, 5, 1, default_halo_m(&p)).unwrap();
    a.settle(0.05, 1e-3);
    b.settle(0.05, 1e-3);
    for _ in 0..150 {
        a.step();
        b.step();
    }
    let pa: Vec<u64> = a
        .bed
        .centers_m(&a.world)
        .iter()
        .flatten()
        .map(|x| x.to_bits())
        .collect();
    let pb: Vec<u64> = b
        .owned_states()
        .iter()
        .flat_map(|s| s.1)
        .map(f64::to_bits)
        .collect();
    assert_eq!(pa, pb);
    assert_eq!(VibratedBed::sample(&a), VibratedBed::sample(&b));
}

/// 400 particles in 3 slabs, settled and vibrated on a pool of `threads` threads.
fn run_on(threads: usize) -> (Vec<u64>, Vec<usize>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let p = paper(400);
        let mut t =
            SlabTray::new(&p, &TrayConfig::for_count(400), 3, 3, default_halo_m(&p)).unwrap();
        t.settle(0.1, 1e-3);
        t.check_copies().unwrap();
        for k in 0..300 {
            t.step();
            if k % 50 == 0 {
                t.check_copies().unwrap();
            }
        }
        assert!(t.divergence().is_none());
        (bits(&t), (0..t.len()).map(|i| t.owner_of(i)).collect())
    })
}

#[test]
fn slabs_are_deterministic_on_any_thread_count_and_keep_exact_ghosts() {
    let (a, owners) = run_on(1);
    let (b, _) = run_on(2);
    let (c, _) = run_on(2);
    assert_eq!(a, b, "one and two threads");
    assert_eq!(b, c, "two runs on two threads");
    // Every slab owns particles.
    for s in 0..3 {
        assert!(owners.iter().filter(|&&o| o == s).count() > 50, "slab {s}");
    }
}

/// Two spheres (4.5 and 12.5 mm, 21× the mass) in flight above the deck, moving
/// towards each other along x, meeting at the cut between 2 slabs (x = 0); their x
/// velocities after the impact, in one world and in 2 slabs.
fn collide(slabs: usize) -> ([f64; 2], [usize; 2]) {
    let p = paper(2);
    let cfg = TrayConfig {
        amplitude_m: 0.0,
        ..TrayConfig::default()
    };
    let y = 0.1;
    let spawned = vec![
        SpawnedParticle {
            class: 0,
            radius_m: 4.5e-3,
            center_m: [-0.02, y, 0.0],
        },
        SpawnedParticle {
            class: 2,
            radius_m: 12.5e-3,
            center_m: [0.02, y, 0.0],
        },
    ];
    let mut t = SlabTray::with_spawned(&p, &cfg, spawned, slabs, default_halo_m(&p)).unwrap();
    t.set_linvel(0, [1.0, 0.0, 0.0]);
    t.set_linvel(1, [-1.0, 0.0, 0.0]);
    // The gap of 23 mm closes at 2 m/s in ~12 ms; run 40 ms.
    for _ in 0..200 {
        t.step();
    }
    t.check_copies().unwrap();
    let s = t.owned_states();
    ([s[0].2[0], s[1].2[0]], [t.owner_of(0), t.owner_of(1)])
}

#[test]
fn a_collision_across_a_cut_gives_what_one_world_gives() {
    let (one, _) = collide(1);
    let (two, owners) = collide(2);
    // They did collide: both bounced back.
    assert!(one[0] < -0.5 && one[1] > -1.0 && one[1] < 0.0, "{one:?}");
    // The impact is at x = ±8.5 mm (centres); the heavy sphere goes on at ~0.87 m/s
    // and has crossed into slab 0 by the end: it migrated after the impact.
    assert_eq!(owners, [0, 0]);
    for k in 0..2 {
        assert!(
            (two[k] - one[k]).abs() < 0.02 * one[k].abs().max(0.1),
            "sphere {k}: {} in 2 slabs, {} in one world",
            two[k],
            one[k]
        );
    }
    // Momentum along x, as in one world (masses ∝ r³).
    let m = [4.5f64.powi(3), 12.5f64.powi(3)];
    let p1 = m[0] * one[0] + m[1] * one[1];
    let p2 = m[0] * two[0] + m[1] * two[1];
    assert!((p2 - p1).abs() < 0.01 * m[1], "{p1} vs {p2}");
}

#[test]
fn a_sliding_sphere_migrates_and_follows_the_one_world_path() {
    let run = |slabs: usize| {
        let p = paper(1);
        let cfg = TrayConfig {
            amplitude_m: 0.0,
            ..TrayConfig::default()
        };
        let spawned = vec![SpawnedParticle {
            class: 1,
            radius_m: 7.5e-3,
            center_m: [-0.03, 7.5e-3, 0.0],
        }];
        let mut t = SlabTray::with_spawned(&p, &cfg, spawned, slabs, default_halo_m(&p)).unwrap();
        t.set_linvel(0, [1.0, 0.0, 0.0]);
        for _ in 0..500 {
            t.step();
        }
        t.check_copies().unwrap();
        (t.owned_states()[0].1, t.owner_of(0))
    };
    let (x1, _) = run(1);
    let (x2, owner) = run(2);
    assert!(x1[0] > 0.03, "it crossed x = 0: {x1:?}");
    assert_eq!(owner, 1);
    for k in 0..3 {
        assert!((x1[k] - x2[k]).abs() < 1e-5, "{x1:?} vs {x2:?}");
    }
}
