//! Feed size distributions and their discretisation into size classes.
//!
//! A screen's feed is described the way mineral processing describes it: by the mass
//! fraction of each size class, or by a two-parameter cumulative passing curve
//! discretised into classes:
//!
//! - Gates–Gaudin–Schuhmann (GGS): mass fraction passing size d is
//!   P(d) = (d / d_max)^m for d ≤ d_max;
//! - Rosin–Rammler (RRSB): P(d) = 1 − exp(−(d / d63)^n), where d63 is the size 63.2 %
//!   of the mass passes.
//!
//! Both are truncated to `[d_min, d_max]` and renormalised. The classes have
//! geometrically spaced bounds (a sieve series), each represented by the geometric
//! mean of its bounds; a class's mass fraction is the curve's increase across it.

use serde::{Deserialize, Serialize};

/// One size class of a feed: a representative sphere diameter and its share of the
/// feed's mass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SizeClass {
    /// Sphere diameter representing the class, m.
    pub diameter_m: f64,
    /// Share of the feed's mass in this class (the classes' shares sum to 1).
    pub mass_fraction: f64,
}

/// A feed's size distribution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum FeedDistribution {
    /// Explicit classes (mass fractions are normalised to sum to 1).
    Classes(Vec<SizeClass>),
    /// Gates–Gaudin–Schuhmann P(d) = (d/d_max)^m on `[d_min_m, d_max_m]`.
    GatesGaudinSchuhmann {
        /// Top size, m (everything passes it).
        d_max_m: f64,
        /// Distribution modulus m (> 0; 1 is uniform in mass over size).
        modulus: f64,
        /// Smallest size kept, m.
        d_min_m: f64,
        /// Number of classes.
        classes: usize,
    },
    /// Rosin–Rammler P(d) = 1 − exp(−(d/d63)^n) on `[d_min_m, d_max_m]`.
    RosinRammler {
        /// Characteristic size d63, m (63.2 % of the mass passes).
        d63_m: f64,
        /// Uniformity index n (> 0; larger is narrower).
        uniformity: f64,
        /// Smallest size kept, m.
        d_min_m: f64,
        /// Largest size kept, m.
        d_max_m: f64,
        /// Number of classes.
        classes: usize,
    },
}

/// Why a feed distribution cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FeedError {
    /// A size, parameter or fraction is out of range.
    #[error("{field} = {value}: {reason}")]
    Invalid {
        /// The offending field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
}

fn positive(field: &'static str, value: f64) -> Result<(), FeedError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(FeedError::Invalid {
            field,
            value,
            reason: "must be positive and finite",
        })
    }
}

impl FeedDistribution {
    /// The distribution as size classes, finest first, mass fractions summing to 1.
    pub fn classes(&self) -> Result<Vec<SizeClass>, FeedError> {
        match self {
            FeedDistribution::Classes(c) => normalised(c),
            FeedDistribution::GatesGaudinSchuhmann {
                d_max_m,
                modulus,
                d_min_m,
                classes,
            } => {
                positive("modulus", *modulus)?;
                let m = *modulus;
                let d_max = *d_max_m;
                discretise(*d_min_m, *d_max_m, *classes, |d| (d / d_max).powf(m))
            }
            FeedDistribution::RosinRammler {
                d63_m,
                uniformity,
                d_min_m,
                d_max_m,
                classes,
            } => {
                positive("d63_m", *d63_m)?;
                positive("uniformity", *uniformity)?;
                let (d63, n) = (*d63_m, *uniformity);
                discretise(*d_min_m, *d_max_m, *classes, |d| {
                    1.0 - (-(d / d63).powf(n)).exp()
                })
            }
        }
    }
}

fn normalised(c: &[SizeClass]) -> Result<Vec<SizeClass>, FeedError> {
    if c.is_empty() {
        return Err(FeedError::Invalid {
            field: "classes",
            value: 0.0,
            reason: "at least one size class is needed",
        });
    }
    for k in c {
        positive("diameter_m", k.diameter_m)?;
        if !(k.mass_fraction.is_finite() && k.mass_fraction >= 0.0) {
            return Err(FeedError::Invalid {
                field: "mass_fraction",
                value: k.mass_fraction,
                reason: "must be zero or positive",
            });
        }
    }
    let total: f64 = c.iter().map(|k| k.mass_fraction).sum();
    positive("sum of mass_fraction", total)?;
    let mut out: Vec<SizeClass> = c
        .iter()
        .map(|k| SizeClass {
            diameter_m: k.diameter_m,
            mass_fraction: k.mass_fraction / total,
        })
        .collect();
    out.sort_by(|a, b| a.diameter_m.total_cmp(&b.diameter_m));
    Ok(out)
}

/// Classes between geometrically spaced bounds d_min·r^k, r = (d_max/d_min)^(1/n),
/// each at the geometric mean of its bounds with the increase of `passing` across it.
fn discretise(
    d_min: f64,
    d_max: f64,
    n: usize,
    passing: impl Fn(f64) -> f64,
) -> Result<Vec<SizeClass>, FeedError> {
    positive("d_min_m", d_min)?;
    positive("d_max_m", d_max)?;
    if d_max <= d_min {
        return Err(FeedError::Invalid {
            field: "d_max_m",
            value: d_max,
            reason: "must be larger than d_min_m",
        });
    }
    if n == 0 {
        return Err(FeedError::Invalid {
            field: "classes",
            value: 0.0,
            reason: "at least one class is needed",
        });
    }
    let ratio = (d_max / d_min).powf(1.0 / n as f64);
    let bound = |k: usize| {
        if k == n {
            d_max
        } else {
            d_min * ratio.powi(k as i32)
        }
    };
    let classes: Vec<SizeClass> = (0..n)
        .map(|k| {
            let (lo, hi) = (bound(k), bound(k + 1));
            SizeClass {
                diameter_m: (lo * hi).sqrt(),
                mass_fraction: passing(hi) - passing(lo),
            }
        })
        .collect();
    normalised(&classes)
}

/// Number fractions of `classes` (equal density spheres: count ∝ mass / d³).
pub fn count_fractions(classes: &[SizeClass]) -> Vec<f64> {
    let per: Vec<f64> = classes
        .iter()
        .map(|c| c.mass_fraction / c.diameter_m.powi(3))
        .collect();
    let total: f64 = per.iter().sum();
    per.iter().map(|p| p / total).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ggs_classes_follow_the_passing_curve() {
        let feed = FeedDistribution::GatesGaudinSchuhmann {
            d_max_m: 0.016,
            modulus: 0.8,
            d_min_m: 0.002,
            classes: 6,
        };
        let c = feed.classes().unwrap();
        assert_eq!(c.len(), 6);
        let sum: f64 = c.iter().map(|k| k.mass_fraction).sum();
        assert!((sum - 1.0).abs() < 1e-12);
        // Truncated at d_min: P(d) renormalised over [d_min, d_max]. The mass passing
        // the k-th bound is the sum of the classes below it.
        let p = |d: f64| (d / 0.016f64).powf(0.8);
        let ratio = 8f64.powf(1.0 / 6.0);
        let mut below = 0.0;
        for (k, class) in c.iter().enumerate() {
            below += class.mass_fraction;
            let hi = 0.002 * ratio.powi(k as i32 + 1);
            let want = (p(hi) - p(0.002)) / (1.0 - p(0.002));
            assert!((below - want).abs() < 1e-12, "class {k}: {below} vs {want}");
        }
        assert!(c.windows(2).all(|w| w[0].diameter_m < w[1].diameter_m));
    }

    #[test]
    fn rosin_rammler_puts_63_percent_below_d63() {
        // With nearly the whole range kept, 63.2 % of the mass is finer than d63: the
        // classes below d63 (on a class bound) sum to the truncated curve's value.
        let feed = FeedDistribution::RosinRammler {
            d63_m: 0.008,
            uniformity: 1.5,
            d_min_m: 0.008 / 1024.0,
            d_max_m: 0.008 * 1024.0,
            classes: 20,
        };
        let c = feed.classes().unwrap();
        let below: f64 = c
            .iter()
            .filter(|k| k.diameter_m < 0.008)
            .map(|k| k.mass_fraction)
            .sum();
        let p = |d: f64| 1.0 - (-(d / 0.008f64).powf(1.5)).exp();
        let (lo, hi) = (0.008 / 1024.0, 0.008 * 1024.0);
        let want = (p(0.008) - p(lo)) / (p(hi) - p(lo));
        assert!((below - want).abs() < 1e-12, "{below} vs {want}");
        assert!((want - (1.0 - (-1.0f64).exp())).abs() < 1e-4);
    }

    #[test]
    fn count_fractions_weigh_fine_classes_up() {
        let c = [
            SizeClass {
                diameter_m: 0.004,
                mass_fraction: 0.5,
            },
            SizeClass {
                diameter_m: 0.008,
                mass_fraction: 0.5,
            },
        ];
        let n = count_fractions(&c);
        assert!((n[0] / n[1] - 8.0).abs() < 1e-12);
    }

    #[test]
    fn bad_distributions_name_the_field() {
        let e = FeedDistribution::RosinRammler {
            d63_m: 0.008,
            uniformity: 0.0,
            d_min_m: 0.001,
            d_max_m: 0.02,
            classes: 5,
        }
        .classes()
        .unwrap_err();
        assert!(e.to_string().starts_with("uniformity = 0"), "{e}");
        let e = FeedDistribution::Classes(vec![]).classes().unwrap_err();
        assert!(e.to_string().contains("at least one"), "{e}");
        let e = FeedDistribution::GatesGaudinSchuhmann {
            d_max_m: 0.001,
            modulus: 1.0,
            d_min_m: 0.002,
            classes: 3,
        }
        .classes()
        .unwrap_err();
        assert!(e.to_string().contains("larger than d_min_m"), "{e}");
    }
}
