//! Reference problems with known Pareto fronts, for tests and benchmarks.
//!
//! - ZDT1, ZDT2 (Zitzler, Deb & Thiele 2000): n variables in [0, 1],
//!   `f1 = x1`, `g = 1 + 9·Σ_{i≥2} x_i/(n − 1)`, `f2 = g·h(f1, g)` with
//!   `h = 1 − √(f1/g)` (ZDT1, convex front `f2 = 1 − √f1`) or `h = 1 − (f1/g)²`
//!   (ZDT2, concave front `f2 = 1 − f1²`); the front has `x_i = 0` for `i ≥ 2`.
//!   Hypervolumes against (1, 1): 2/3 and 1/3.
//! - SRN (Srinivas & Deb 1994): `x ∈ [−20, 20]²`,
//!   `f1 = 2 + (x1 − 2)² + (x2 − 1)²`, `f2 = 9·x1 − (x2 − 1)²`,
//!   `x1² + x2² ≤ 225`, `x1 − 3·x2 + 10 ≤ 0`. Front: mostly `x1 = −2.5`,
//!   `x2 ∈ [2.5, √218.75]` (the line `f1 + f2 = −1/4`, since
//!   `f1 + f2 = x1² + 5·x1 + 6 ≥ −1/4`), extended at its ends along the two
//!   constraint boundaries (see `tests/suite/nsga2_constrained.rs`).
//! - TNK (Tanaka et al. 1995): `x ∈ [0, π]²` (lower bound 1e-12 to keep atan
//!   defined), `f = x`, `g1 = 1 + 0.1·cos(16·atan(x1/x2)) − x1² − x2² ≤ 0`,
//!   `g2 = (x1 − 0.5)² + (x2 − 0.5)² − 0.5 ≤ 0`. The front lies on `g1 = 0`.
//!
//! ## References
//! - E. Zitzler, K. Deb, L. Thiele, "Comparison of multiobjective evolutionary
//!   algorithms: empirical results", Evolutionary Computation 8(2), 173–195, 2000.
//! - N. Srinivas, K. Deb, "Multiobjective optimization using nondominated sorting in
//!   genetic algorithms", Evolutionary Computation 2(3), 221–248, 1994.
//! - M. Tanaka et al., "GA-based decision support system for multicriteria
//!   optimization", IEEE SMC 1995.

use super::problem::{Evaluation, Problem};

/// Which ZDT function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ZdtKind {
    /// Convex front `f2 = 1 − √f1`.
    Zdt1,
    /// Concave front `f2 = 1 − f1²`.
    Zdt2,
}

/// ZDT1 or ZDT2 with `n_vars` variables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Zdt {
    /// Which function.
    pub kind: ZdtKind,
    /// Number of variables (≥ 2; 30 in the original suite).
    pub n_vars: usize,
}

impl Zdt {
    /// The front `f2(f1)` of this function.
    pub fn front(&self, f1: f64) -> f64 {
        match self.kind {
            ZdtKind::Zdt1 => 1.0 - f1.sqrt(),
            ZdtKind::Zdt2 => 1.0 - f1 * f1,
        }
    }
}

impl Problem for Zdt {
    fn n_vars(&self) -> usize {
        self.n_vars
    }
    fn n_objectives(&self) -> usize {
        2
    }
    fn bounds(&self) -> Vec<(f64, f64)> {
        vec![(0.0, 1.0); self.n_vars]
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let f1 = x[0];
        let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (self.n_vars - 1) as f64;
        let r = f1 / g;
        let h = match self.kind {
            ZdtKind::Zdt1 => 1.0 - r.sqrt(),
            ZdtKind::Zdt2 => 1.0 - r * r,
        };
        Evaluation::unconstrained(vec![f1, g * h])
    }
}

/// The SRN problem (two constraints).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Srn;

impl Problem for Srn {
    fn n_vars(&self) -> usize {
        2
    }
    fn n_objectives(&self) -> usize {
        2
    }
    fn n_constraints(&self) -> usize {
        2
    }
    fn bounds(&self) -> Vec<(f64, f64)> {
        vec![(-20.0, 20.0); 2]
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let (x1, x2) = (x[0], x[1]);
        Evaluation::constrained(
            vec![
                2.0 + (x1 - 2.0).powi(2) + (x2 - 1.0).powi(2),
                9.0 * x1 - (x2 - 1.0).powi(2),
            ],
            vec![x1 * x1 + x2 * x2 - 225.0, x1 - 3.0 * x2 + 10.0],
        )
    }
}

/// The TNK problem (two constraints, front on a constraint boundary).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Tnk;

impl Tnk {
    /// Constraint g1, whose zero set carries the front.
    pub fn g1(x1: f64, x2: f64) -> f64 {
        1.0 + 0.1 * (16.0 * (x1 / x2).atan()).cos() - x1 * x1 - x2 * x2
    }
}

impl Problem for Tnk {
    fn n_vars(&self) -> usize {
        2
    }
    fn n_objectives(&self) -> usize {
        2
    }
    fn n_constraints(&self) -> usize {
        2
    }
    fn bounds(&self) -> Vec<(f64, f64)> {
        vec![(1e-12, std::f64::consts::PI); 2]
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let (x1, x2) = (x[0], x[1]);
        Evaluation::constrained(
            vec![x1, x2],
            vec![
                Self::g1(x1, x2),
                (x1 - 0.5).powi(2) + (x2 - 0.5).powi(2) - 0.5,
            ],
        )
    }
}
