//! Seeded, non-overlapping placement of particles above a surface.
//!
//! Random sequential addition: the class of each particle is fixed first (counts by
//! largest remainder of `fraction × count`, order shuffled so sizes are mixed), then
//! each sphere gets uniformly random centres inside the spawn region until one keeps
//! a gap of at least `gap_m` to every sphere already placed. A hash grid of cells
//! `2 r_max + gap` wide makes each check look at 27 cells only, so placing `n`
//! particles costs O(n). The region's height starts at `V / (A φ)` (particle volume
//! over footprint area and packing fraction φ) and grows by one largest radius
//! whenever a sphere finds no place in [`MAX_TRIES`] draws, so any count fits.

use std::collections::HashMap;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{DemError, ParticlesConfig};

/// Random draws per sphere before the region grows.
pub const MAX_TRIES: usize = 200;

/// One particle as spawned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpawnedParticle {
    /// Index of its size class in [`ParticlesConfig::size_classes`].
    pub class: usize,
    /// Sphere radius, m.
    pub radius_m: f64,
    /// Centre, m.
    pub center_m: [f64; 3],
}

/// Number of particles in each class: largest remainder of `fraction × count`.
pub fn class_counts(config: &ParticlesConfig) -> Vec<usize> {
    let n = config.count;
    let exact: Vec<f64> = config.fractions().iter().map(|f| f * n as f64).collect();
    let mut counts: Vec<usize> = exact.iter().map(|x| x.floor() as usize).collect();
    let mut order: Vec<usize> = (0..exact.len()).collect();
    order.sort_by(|&a, &b| {
        let (ra, rb) = (exact[a] - exact[a].floor(), exact[b] - exact[b].floor());
        rb.total_cmp(&ra).then(a.cmp(&b))
    });
    let missing = n - counts.iter().sum::<usize>();
    for &i in order.iter().take(missing) {
        counts[i] += 1;
    }
    counts
}

/// Place `config.count` particles with the random stream of `seed`.
pub fn spawn_particles(
    config: &ParticlesConfig,
    seed: u64,
) -> Result<Vec<SpawnedParticle>, DemError> {
    config.validate(&DemError::invalid)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut classes: Vec<usize> = class_counts(config)
        .iter()
        .enumerate()
        .flat_map(|(c, &k)| std::iter::repeat_n(c, k))
        .collect();
    for i in (1..classes.len()).rev() {
        let j = rng.random_range(0..=i);
        classes.swap(i, j);
    }

    let s = &config.spawn;
    let r_max = config.max_radius_m();
    let area = (s.x_m[1] - s.x_m[0]) * (s.z_m[1] - s.z_m[0]);
    let volume: f64 = classes
        .iter()
        .map(|&c| sphere_volume(config.size_classes[c].radius_m))
        .sum();
    let mut height = (volume / (area * s.packing_fraction)).max(2.0 * r_max);
    let cell = 2.0 * r_max + s.gap_m;
    let mut grid = Grid {
        cell,
        origin: [s.x_m[0], s.y_bottom_m, s.z_m[0]],
        cells: HashMap::new(),
    };
    let mut placed: Vec<SpawnedParticle> = Vec::with_capacity(classes.len());
    for &class in &classes {
        let r = config.size_classes[class].radius_m;
        loop {
            let found = (0..MAX_TRIES).find_map(|_| {
                let p = [
                    rng.random_range(s.x_m[0] + r..=s.x_m[1] - r),
                    // `max`: at height = 2 r the range is one point, and rounding
                    // (e.g. far from y = 0) could make it empty.
                    rng.random_range(
                        s.y_bottom_m + r..=(s.y_bottom_m + height - r).max(s.y_bottom_m + r),
                    ),
                    rng.random_range(s.z_m[0] + r..=s.z_m[1] - r),
                ];
                grid.is_free(&placed, p, r, s.gap_m).then_some(p)
            });
            match found {
                Some(center_m) => {
                    grid.insert(center_m, placed.len());
                    placed.push(SpawnedParticle {
                        class,
                        radius_m: r,
                        center_m,
                    });
                    break;
                }
                None => height += r_max,
            }
        }
    }
    // Number particles along a Morton (Z-order) curve of their grid cells: rapier
    // stores bodies and contacts in insertion order, so spatial neighbours then sit
    // close in memory (measured: 2× cheaper steps at 3200 particles, docs/dem.md).
    placed.sort_by_key(|p| morton(grid.key(p.center_m)));
    Ok(placed)
}

/// Interleave the low 21 bits of three non-negative cell indices.
fn morton(k: [i64; 3]) -> u64 {
    let spread = |v: i64| {
        let mut x = (v.max(0) as u64) & 0x1f_ffff;
        x = (x | (x << 32)) & 0x1f_0000_0000_ffff;
        x = (x | (x << 16)) & 0x1f_0000_ff00_00ff;
        x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
        x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
        x = (x | (x << 2)) & 0x1249_2492_4924_9249;
        x
    };
    spread(k[0]) | (spread(k[1]) << 1) | (spread(k[2]) << 2)
}

/// Volume of a sphere of radius `r`, m³.
pub fn sphere_volume(r: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

struct Grid {
    cell: f64,
    origin: [f64; 3],
    cells: HashMap<[i64; 3], Vec<usize>>,
}

impl Grid {
    fn key(&self, p: [f64; 3]) -> [i64; 3] {
        std::array::from_fn(|k| ((p[k] - self.origin[k]) / self.cell).floor() as i64)
    }

    fn insert(&mut self, p: [f64; 3], index: usize) {
        let k = self.key(p);
        self.cells.entry(k).or_default().push(index);
    }

    fn is_free(&self, placed: &[SpawnedParticle], p: [f64; 3], r: f64, gap: f64) -> bool {
        let k = self.key(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = self.cells.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) else {
                        continue;
                    };
                    for &j in list {
                        let q = &placed[j];
                        let d2: f64 = (0..3).map(|i| (p[i] - q.center_m[i]).powi(2)).sum();
                        let min = r + q.radius_m + gap;
                        if d2 < min * min {
                            return false;
                        }
                    }
                }
            }
        }
        true
    }
}
