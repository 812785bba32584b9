//! The feed box: particles of a size distribution delivered at a mass rate, seeded and
//! non-overlapping.
//!
//! Each class keeps its own account: by time t it is owed rate · fraction · t of mass,
//! and a particle of the class is placed whenever the owed mass covers one more
//! particle. So every class's fed mass follows its share of the feed rate to within one
//! particle at every time, whatever the sizes, and the feed is deterministic for a seed.
//! A particle goes to a random point of the box that the caller says is free (no
//! overlap with anything in the world); after `attempts` tries it waits for the next
//! step, and the time the box has been blocked is reported.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::feed::SizeClass;

/// Where and how fast the feed arrives.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedBox {
    /// Box extent along x, y, z: (min, max) of the particle centres, m.
    pub range_m: [(f64, f64); 3],
    /// Feed rate, kg/s.
    pub rate_kg_s: f64,
    /// Particle density, kg/m³.
    pub density_kg_m3: f64,
    /// Placement tries per particle and step.
    pub attempts: u32,
}

/// A particle to insert: its class, centre and radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Size class index.
    pub class: usize,
    /// Centre, m.
    pub center_m: [f64; 3],
    /// Radius, m.
    pub radius_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
}

/// The feed's state.
#[derive(Debug, Clone)]
pub struct Feeder {
    feed: FeedBox,
    classes: Vec<SizeClass>,
    fed_kg: Vec<f64>,
    rng: ChaCha8Rng,
    blocked_s: f64,
}

impl Feeder {
    /// A feeder of `classes` (mass fractions summing to 1) through `feed`, seeded.
    pub fn new(feed: FeedBox, classes: Vec<SizeClass>, seed: u64) -> Self {
        Self {
            fed_kg: vec![0.0; classes.len()],
            feed,
            classes,
            rng: ChaCha8Rng::seed_from_u64(seed),
            blocked_s: 0.0,
        }
    }

    /// Mass of one particle of class `k`, kg.
    pub fn particle_mass_kg(&self, k: usize) -> f64 {
        let r = 0.5 * self.classes[k].diameter_m;
        self.feed.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
    }

    /// Mass fed so far per class, kg.
    pub fn fed_kg(&self) -> &[f64] {
        &self.fed_kg
    }

    /// Total time the box had no room for an owed particle, s.
    pub fn blocked_s(&self) -> f64 {
        self.blocked_s
    }

    /// The particles to insert at time `t_s` (the step ending then, `dt_s` long).
    /// `is_free(centre, radius)` says whether a sphere there overlaps nothing; the
    /// placements of this call are checked against each other here.
    pub fn step(
        &mut self,
        t_s: f64,
        dt_s: f64,
        mut is_free: impl FnMut([f64; 3], f64) -> bool,
    ) -> Vec<Placement> {
        let mut out: Vec<Placement> = Vec::new();
        let mut blocked = false;
        // Largest classes first: they are the hardest to place.
        let mut order: Vec<usize> = (0..self.classes.len()).collect();
        order.sort_by(|&a, &b| {
            self.classes[b]
                .diameter_m
                .total_cmp(&self.classes[a].diameter_m)
        });
        for k in order {
            let owed = self.feed.rate_kg_s * self.classes[k].mass_fraction * t_s;
            let m = self.particle_mass_kg(k);
            let r = 0.5 * self.classes[k].diameter_m;
            'particles: while self.fed_kg[k] + m <= owed + 1e-15 {
                for _ in 0..self.feed.attempts.max(1) {
                    let c = self.feed.range_m.map(|(lo, hi)| {
                        if hi > lo {
                            self.rng.random_range(lo..hi)
                        } else {
                            lo
                        }
                    });
                    let clear_of_new = out.iter().all(|p| {
                        let d2: f64 = (0..3).map(|i| (p.center_m[i] - c[i]).powi(2)).sum();
                        d2 > (p.radius_m + r).powi(2)
                    });
                    if clear_of_new && is_free(c, r) {
                        out.push(Placement {
                            class: k,
                            center_m: c,
                            radius_m: r,
                            mass_kg: m,
                        });
                        self.fed_kg[k] += m;
                        continue 'particles;
                    }
                }
                blocked = true;
                break;
            }
        }
        if blocked {
            self.blocked_s += dt_s;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feeder(seed: u64) -> Feeder {
        Feeder::new(
            FeedBox {
                range_m: [(0.0, 0.1), (0.05, 0.15), (-0.07, 0.07)],
                rate_kg_s: 0.5,
                density_kg_m3: 2860.0,
                attempts: 20,
            },
            vec![
                SizeClass {
                    diameter_m: 0.004,
                    mass_fraction: 0.3,
                },
                SizeClass {
                    diameter_m: 0.012,
                    mass_fraction: 0.7,
                },
            ],
            seed,
        )
    }

    #[test]
    fn each_class_follows_its_share_of_the_rate_within_one_particle() {
        let mut f = feeder(3);
        let dt = 1e-3;
        let mut placed: Vec<Placement> = Vec::new();
        for k in 1..=500 {
            let t = k as f64 * dt;
            // Free means clear of everything placed so far (nothing moves here).
            let new = f.step(t, dt, |c, r| {
                placed.iter().all(|p| {
                    let d2: f64 = (0..3).map(|i| (p.center_m[i] - c[i]).powi(2)).sum();
                    d2 > (p.radius_m + r).powi(2)
                })
            });
            placed.extend(new);
            for (k, share) in [(0, 0.3), (1, 0.7)] {
                let owed = 0.5 * share * t;
                let fed = f.fed_kg()[k];
                assert!(fed <= owed + 1e-12 && owed - fed < f.particle_mass_kg(k) + 1e-12);
            }
        }
        assert_eq!(f.blocked_s(), 0.0);
        // No two placed spheres overlap, and all lie in the box.
        for (i, a) in placed.iter().enumerate() {
            for b in &placed[i + 1..] {
                let d2: f64 = (0..3)
                    .map(|j| (a.center_m[j] - b.center_m[j]).powi(2))
                    .sum();
                assert!(d2 > (a.radius_m + b.radius_m).powi(2));
            }
            assert!(a.center_m[0] >= 0.0 && a.center_m[0] < 0.1);
        }
    }

    #[test]
    fn the_feed_is_seeded_and_a_full_box_waits() {
        let run = |seed| {
            let mut f = feeder(seed);
            (1..=50)
                .flat_map(|k| f.step(k as f64 * 1e-3, 1e-3, |_, _| true))
                .map(|p| p.center_m)
                .collect::<Vec<_>>()
        };
        assert_eq!(run(1), run(1));
        assert_ne!(run(1), run(2));
        let mut f = feeder(1);
        assert!(f.step(0.01, 1e-3, |_, _| false).is_empty());
        assert!((f.blocked_s() - 1e-3).abs() < 1e-15);
    }
}
