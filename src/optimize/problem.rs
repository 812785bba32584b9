//! The [`Problem`] trait every NSGA-II problem implements, and the [`Evaluation`] it
//! returns for one candidate.
//!
//! The problem is the paper's Eq. 4 (§4.2): `min F(k)` over the domain Q described
//! by bounds and inequality constraints.
//!
//! ## References
//! - Paper §4.2, the multi-objective problem statement.

/// A bound-constrained multi-objective minimisation problem
/// `min F(x) = [f_1(x), …, f_k(x)]` subject to `lower_i ≤ x_i ≤ upper_i` and
/// `g_j(x) ≤ 0`.
///
/// The solver calls [`Problem::evaluate`] from several threads at once (rayon), so a
/// problem must be [`Sync`]; evaluation must not depend on call order for runs to stay
/// deterministic.
pub trait Problem: Sync {
    /// Number of decision variables.
    fn n_vars(&self) -> usize;

    /// Number of objectives (all minimised).
    fn n_objectives(&self) -> usize;

    /// Number of inequality constraints `g_j(x) ≤ 0` (0 by default).
    fn n_constraints(&self) -> usize {
        0
    }

    /// Lower and upper bound of each decision variable, `n_vars` pairs with
    /// `lower ≤ upper`, both finite.
    fn bounds(&self) -> Vec<(f64, f64)>;

    /// Objectives and constraint values of the candidate `x` (`x.len() == n_vars`,
    /// inside the bounds).
    fn evaluate(&self, x: &[f64]) -> Evaluation;
}

/// The objectives and constraint values of one candidate.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Evaluation {
    /// Objective values `f_i(x)`, to be minimised.
    pub objectives: Vec<f64>,
    /// Constraint values `g_j(x)`; the candidate is feasible when all are `≤ 0`.
    pub constraints: Vec<f64>,
}

impl Evaluation {
    /// An evaluation without constraints.
    pub fn unconstrained(objectives: Vec<f64>) -> Self {
        Self {
            objectives,
            constraints: Vec::new(),
        }
    }

    /// An evaluation with constraint values `g_j(x)` (feasible when `≤ 0`).
    pub fn constrained(objectives: Vec<f64>, constraints: Vec<f64>) -> Self {
        Self {
            objectives,
            constraints,
        }
    }

    /// Total constraint violation `Σ_j max(0, g_j(x))`; zero for a feasible candidate.
    pub fn violation(&self) -> f64 {
        self.constraints.iter().map(|g| g.max(0.0)).sum()
    }
}
