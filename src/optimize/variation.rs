//! Variation operators: how children are made from parents. All keep children inside
//! the bounds, and draw every random number from the one generator they are given.
//!
//! Crossover:
//! - [`Crossover::Intermediate`] (MATLAB `crossoverintermediate`, the paper's Table 5):
//!   `c_i = p1_i + u_i·ratio·(p2_i − p1_i)`, `u_i ~ U[0, 1)` per variable, so with
//!   `ratio ≤ 1` the child lies in the box spanned by the parents.
//! - [`Crossover::Sbx`]: simulated binary crossover (Deb & Agrawal 1995) with
//!   distribution index η_c, each variable crossed with probability 1/2 and its two
//!   values handed to the children in random order (as in Deb's reference code).
//!
//! Mutation:
//! - [`Mutation::AdaptiveFeasible`] (after MATLAB `mutationadaptfeasible`, Table 5): a
//!   random direction `d` (uniform on the unit sphere, in variables scaled by their
//!   range) and a step `s`: `x' = P(x + s·d⊙(u − l))`, P the projection onto the
//!   bounds. The step adapts to success by Rechenberg's 1/5 rule: after each generation
//!   it grows by [`STEP_FACTOR`] if more than 1/5 of the mutants survived into the
//!   next population, and shrinks by it otherwise. (Counting only mutants that reach
//!   the first front was tried: on ZDT1/ZDT2 it kept the step too large and lowered
//!   the hypervolume.)
//! - [`Mutation::Polynomial`]: polynomial mutation (Deb & Goyal 1996, the bounded form
//!   of Deb & Deb 2014) with distribution index η_m, each variable mutated with a
//!   probability (1/n by default).
//!
//! ## References
//! - K. Deb, R. B. Agrawal, "Simulated binary crossover for continuous search space",
//!   Complex Systems 9, 115–148, 1995.
//! - K. Deb, M. Goyal, "A combined genetic adaptive search (GeneAS) for engineering
//!   design", Computer Science and Informatics 26(4), 30–45, 1996.
//! - K. Deb, D. Deb, "Analysing mutation schemes for real-parameter genetic
//!   algorithms", Int. J. Artificial Intelligence and Soft Computing 4(1), 2014.
//! - I. Rechenberg, "Evolutionsstrategie", Frommann-Holzboog, 1973 (1/5 success rule).
//! - MathWorks, "Genetic Algorithm Options" (intermediate crossover, adaptive feasible
//!   mutation), Global Optimization Toolbox documentation.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::numeric::standard_normal;

/// Target success rate of the adaptive step (Rechenberg's 1/5 rule).
pub const TARGET_SUCCESS_RATE: f64 = 0.2;
/// Factor by which the adaptive step grows or shrinks per generation.
pub const STEP_FACTOR: f64 = 1.5;
/// Smallest adaptive step, as a fraction of each variable's range.
pub const MIN_STEP: f64 = 1e-8;
/// Largest adaptive step, as a fraction of each variable's range.
pub const MAX_STEP: f64 = 1.0;

/// How crossover children are made from two parents.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Crossover {
    /// MATLAB's intermediate crossover: `c = p1 + u⊙ratio·(p2 − p1)`.
    Intermediate {
        /// The ratio (MATLAB default 1.0); must be in (0, 2].
        ratio: f64,
    },
    /// Simulated binary crossover with distribution index `eta` (> 0; 15–20 usual).
    Sbx {
        /// Distribution index η_c.
        eta: f64,
    },
}

/// How mutation children are made from one parent.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Mutation {
    /// Random direction, success-adapted step, projected onto the bounds.
    AdaptiveFeasible {
        /// Initial step, as a fraction of each variable's range, in (0, 1].
        initial_step: f64,
    },
    /// Polynomial mutation.
    Polynomial {
        /// Distribution index η_m (> 0; 20 usual).
        eta: f64,
        /// Per-variable mutation probability; `None` means 1/n_vars.
        probability: Option<f64>,
    },
}

/// Intermediate crossover child of `p1` and `p2`.
pub fn intermediate(
    p1: &[f64],
    p2: &[f64],
    ratio: f64,
    bounds: &[(f64, f64)],
    rng: &mut ChaCha8Rng,
) -> Vec<f64> {
    p1.iter()
        .zip(p2)
        .zip(bounds)
        .map(|((&a, &b), &(lo, hi))| {
            let u: f64 = rng.random();
            (a + u * ratio * (b - a)).clamp(lo, hi)
        })
        .collect()
}

/// Two SBX children of `p1` and `p2`.
pub fn sbx(
    p1: &[f64],
    p2: &[f64],
    eta: f64,
    bounds: &[(f64, f64)],
    rng: &mut ChaCha8Rng,
) -> (Vec<f64>, Vec<f64>) {
    let mut c1 = p1.to_vec();
    let mut c2 = p2.to_vec();
    for i in 0..p1.len() {
        // Both draws are made for every variable so the random stream does not depend
        // on the parents' values.
        let cross: f64 = rng.random();
        let u: f64 = rng.random();
        let swap: f64 = rng.random();
        if cross >= 0.5 || (p1[i] - p2[i]).abs() < f64::EPSILON {
            continue;
        }
        let beta = if u <= 0.5 {
            (2.0 * u).powf(1.0 / (eta + 1.0))
        } else {
            (1.0 / (2.0 * (1.0 - u))).powf(1.0 / (eta + 1.0))
        };
        let (lo, hi) = bounds[i];
        let a = (0.5 * ((1.0 + beta) * p1[i] + (1.0 - beta) * p2[i])).clamp(lo, hi);
        let b = (0.5 * ((1.0 - beta) * p1[i] + (1.0 + beta) * p2[i])).clamp(lo, hi);
        (c1[i], c2[i]) = if swap < 0.5 { (a, b) } else { (b, a) };
    }
    (c1, c2)
}

/// Polynomial mutation of `x` in place.
pub fn polynomial(
    x: &mut [f64],
    eta: f64,
    probability: f64,
    bounds: &[(f64, f64)],
    rng: &mut ChaCha8Rng,
) {
    let power = 1.0 / (eta + 1.0);
    for (xi, &(lo, hi)) in x.iter_mut().zip(bounds) {
        let mutate: f64 = rng.random();
        let u: f64 = rng.random();
        let range = hi - lo;
        if mutate >= probability || range <= 0.0 {
            continue;
        }
        let d1 = (*xi - lo) / range;
        let d2 = (hi - *xi) / range;
        let dq = if u < 0.5 {
            let v = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1).powf(eta + 1.0);
            v.powf(power) - 1.0
        } else {
            let v = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2).powf(eta + 1.0);
            1.0 - v.powf(power)
        };
        *xi = (*xi + dq * range).clamp(lo, hi);
    }
}

/// Adaptive-feasible mutation of `x` with step `step` (fraction of each range).
pub fn adaptive_feasible(
    x: &[f64],
    step: f64,
    bounds: &[(f64, f64)],
    rng: &mut ChaCha8Rng,
) -> Vec<f64> {
    let direction: Vec<f64> = (0..x.len()).map(|_| standard_normal(rng)).collect();
    let norm = direction.iter().map(|d| d * d).sum::<f64>().sqrt();
    let norm = if norm > 0.0 { norm } else { 1.0 };
    x.iter()
        .zip(&direction)
        .zip(bounds)
        .map(|((&xi, &di), &(lo, hi))| (xi + step * di / norm * (hi - lo)).clamp(lo, hi))
        .collect()
}

/// Next adaptive step after a generation in which `success_rate` of the mutants
/// survived (1/5 rule, clamped to [[`MIN_STEP`], [`MAX_STEP`]]).
pub fn adapt_step(step: f64, success_rate: f64) -> f64 {
    let next = if success_rate > TARGET_SUCCESS_RATE {
        step * STEP_FACTOR
    } else {
        step / STEP_FACTOR
    };
    next.clamp(MIN_STEP, MAX_STEP)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn intermediate_child_lies_between_its_parents() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let bounds = vec![(-10.0, 10.0); 3];
        let (p1, p2) = ([0.0, 1.0, -2.0], [1.0, -1.0, -2.0]);
        for _ in 0..100 {
            let c = intermediate(&p1, &p2, 1.0, &bounds, &mut rng);
            for i in 0..3 {
                let (lo, hi) = (p1[i].min(p2[i]), p1[i].max(p2[i]));
                assert!(c[i] >= lo && c[i] <= hi, "child {c:?}");
            }
        }
    }

    #[test]
    fn sbx_children_keep_the_parents_mean() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let bounds = vec![(-100.0, 100.0); 4];
        let (p1, p2) = ([0.0, 1.0, 2.0, 3.0], [1.0, -1.0, 5.0, 3.5]);
        let (c1, c2) = sbx(&p1, &p2, 15.0, &bounds, &mut rng);
        for i in 0..4 {
            assert!((c1[i] + c2[i] - p1[i] - p2[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn mutations_stay_inside_bounds() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let bounds = vec![(0.0, 1.0), (-2.0, 0.0)];
        for _ in 0..200 {
            let mut x = vec![1.0, -2.0];
            polynomial(&mut x, 20.0, 1.0, &bounds, &mut rng);
            let y = adaptive_feasible(&[0.0, 0.0], 1.0, &bounds, &mut rng);
            for (v, &(lo, hi)) in x.iter().chain(&y).zip(bounds.iter().cycle()) {
                assert!(*v >= lo && *v <= hi);
            }
        }
    }

    #[test]
    fn adaptive_step_has_the_requested_length_away_from_bounds() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let bounds = vec![(-10.0, 10.0); 5];
        let x = vec![0.0; 5];
        let y = adaptive_feasible(&x, 0.05, &bounds, &mut rng);
        let len = y.iter().map(|v| (v / 20.0).powi(2)).sum::<f64>().sqrt();
        assert!((len - 0.05).abs() < 1e-12, "scaled length {len}");
    }

    #[test]
    fn step_grows_on_success_and_shrinks_on_failure() {
        assert!(adapt_step(0.1, 0.5) > 0.1);
        assert!(adapt_step(0.1, 0.1) < 0.1);
        assert_eq!(adapt_step(MAX_STEP, 1.0), MAX_STEP);
    }
}
