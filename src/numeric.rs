//! Small numerical helpers shared across the crate: evenly spaced grids and the
//! standard normal deviate of the seeded generators.

use rand::{Rng, RngExt};

/// `n` evenly spaced values from `from` to `to`, both included: empty for n = 0,
/// `[from]` for n = 1. Value i is `from + (to − from)·i/(n − 1)`; the last is `to`
/// exactly (the formula can miss it by an ulp).
pub fn linspace(from: f64, to: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![from],
        _ => (0..n)
            .map(|i| {
                if i + 1 == n {
                    to
                } else {
                    from + (to - from) * i as f64 / (n - 1) as f64
                }
            })
            .collect(),
    }
}

/// One standard normal deviate (Box–Muller, cosine branch: two uniform draws per
/// deviate, so a seeded generator gives the same sequence on every platform).
pub fn standard_normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    // 1 − u lies in (0, 1], so the logarithm is finite.
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn linspace_of_zero_one_and_two_points() {
        assert!(linspace(1.0, 2.0, 0).is_empty());
        assert_eq!(linspace(1.0, 2.0, 1), vec![1.0]);
        assert_eq!(linspace(1.0, 2.0, 2), vec![1.0, 2.0]);
        assert!(linspace(3.0, 5.0, 1).iter().all(|v| v.is_finite()));
    }

    #[test]
    fn linspace_endpoints_are_exact_and_steps_even() {
        // 0.2 + (0.9 − 0.2) is 0.8999999999999999 in binary: the end is still 0.9.
        assert_ne!(0.2 + (0.9 - 0.2), 0.9);
        for (a, b, n) in [
            (0.2, 0.9, 8),
            (40.0, 130.0, 91),
            (-1.3, 2.9, 13),
            (5.0, 5.0, 4),
        ] {
            let v = linspace(a, b, n);
            assert_eq!(v.len(), n);
            assert_eq!((v[0], v[n - 1]), (a, b));
            let step = (b - a) / (n - 1) as f64;
            for w in v.windows(2) {
                assert!((w[1] - w[0] - step).abs() <= 1e-12 * (1.0 + a.abs() + b.abs()));
            }
        }
        // Decreasing grids too.
        assert_eq!(linspace(2.0, -2.0, 5), vec![2.0, 1.0, 0.0, -1.0, -2.0]);
    }

    #[test]
    fn standard_normal_has_zero_mean_and_unit_variance() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 200_000;
        let x: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng)).collect();
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // Standard errors: 1/√n ≈ 0.0022 for the mean, √(2/n) ≈ 0.0032 for the variance.
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.015, "variance {var}");
        assert!(x.iter().all(|v| v.is_finite()));
        let within_1 = x.iter().filter(|v| v.abs() < 1.0).count() as f64 / n as f64;
        assert!(
            (within_1 - 0.682_689).abs() < 0.005,
            "P(|x|<1) = {within_1}"
        );
    }

    #[test]
    fn standard_normal_is_deterministic_for_a_seed() {
        let draw = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..5)
                .map(|_| standard_normal(&mut rng))
                .collect::<Vec<_>>()
        };
        assert_eq!(draw(3), draw(3));
        assert_ne!(draw(3), draw(4));
    }
}
