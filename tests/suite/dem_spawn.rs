//! Spawning: seeded, non-overlapping, inside the region, class counts by fraction.

use flipflow::dem::{ParticlesConfig, SizeClass, class_counts, spawn_particles};

/// Brute-force O(n²) overlap check, independent of the spawner's grid.
fn min_gap(p: &[flipflow::dem::SpawnedParticle]) -> f64 {
    let mut min = f64::INFINITY;
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let d: f64 = (0..3)
                .map(|k| (p[i].center_m[k] - p[j].center_m[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            min = min.min(d - p[i].radius_m - p[j].radius_m);
        }
    }
    min
}

fn check(count: usize, footprint_scale: f64) {
    let mut c = ParticlesConfig::paper();
    c.count = count;
    c.spawn.x_m = c.spawn.x_m.map(|x| x * footprint_scale);
    c.spawn.z_m = c.spawn.z_m.map(|z| z * footprint_scale);
    let p = spawn_particles(&c, 7).unwrap();
    assert_eq!(p.len(), count);
    let gap = min_gap(&p);
    assert!(
        gap >= c.spawn.gap_m,
        "{count} particles: smallest gap {gap} m < {}",
        c.spawn.gap_m
    );
    for q in &p {
        let r = q.radius_m;
        assert!(q.center_m[0] - r >= c.spawn.x_m[0] && q.center_m[0] + r <= c.spawn.x_m[1]);
        assert!(q.center_m[2] - r >= c.spawn.z_m[0] && q.center_m[2] + r <= c.spawn.z_m[1]);
        assert!(q.center_m[1] - r >= c.spawn.y_bottom_m);
        assert_eq!(r, c.size_classes[q.class].radius_m);
    }
    let counts = class_counts(&c);
    for (k, &n) in counts.iter().enumerate() {
        assert_eq!(p.iter().filter(|q| q.class == k).count(), n);
    }
}

#[test]
fn eight_hundred_on_the_paper_panel_do_not_overlap() {
    check(800, 1.0);
}

#[test]
fn twelve_thousand_eight_hundred_on_a_wide_deck_do_not_overlap() {
    // 16× the count on a 4× wider and longer deck: the bed of 800 on the panel.
    check(12_800, 4.0);
}

#[test]
fn more_than_fit_the_first_guess_still_fit() {
    // 3000 particles on the small panel: the region must grow upward.
    check(3000, 1.0);
}

#[test]
fn same_seed_same_positions_other_seed_other_positions() {
    let c = ParticlesConfig::paper();
    let a = spawn_particles(&c, 3).unwrap();
    let b = spawn_particles(&c, 3).unwrap();
    let d = spawn_particles(&c, 4).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, d);
}

#[test]
fn class_counts_follow_fractions_and_sum_to_count() {
    let mut c = ParticlesConfig::paper();
    c.count = 10;
    c.size_classes = vec![
        SizeClass {
            radius_m: 1e-3,
            fraction: 0.5,
        },
        SizeClass {
            radius_m: 2e-3,
            fraction: 0.3,
        },
        SizeClass {
            radius_m: 3e-3,
            fraction: 0.2,
        },
    ];
    assert_eq!(class_counts(&c), vec![5, 3, 2]);
    c.count = 800; // thirds of 800: 266.67 each, remainders go to the first two
    c.size_classes.iter_mut().for_each(|s| s.fraction = 1.0);
    let n = class_counts(&c);
    assert_eq!(n.iter().sum::<usize>(), 800);
    assert!(n.iter().all(|&k| k == 266 || k == 267));
}

#[test]
fn bad_config_is_rejected_with_the_field() {
    let mut c = ParticlesConfig::paper();
    c.density_kg_m3 = -1.0;
    let e = spawn_particles(&c, 0).unwrap_err().to_string();
    assert!(e.contains("particles.density_kg_m3"), "{e}");
    let mut c = ParticlesConfig::paper();
    c.size_classes[1].radius_m = 0.0;
    let e = spawn_particles(&c, 0).unwrap_err().to_string();
    assert!(e.contains("particles.size_classes[1].radius_m"), "{e}");
}
