//! Errors of the NSGA-II solver: invalid settings (from the builder) and invalid
//! problem output (from a run). Each carries the offending value.
//!
//! ## References
//! - argmin's `#[non_exhaustive]` error enums: errors carry data.

/// What can go wrong configuring or running [`crate::optimize::Nsga2`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Nsga2Error {
    /// A numeric setting is outside its allowed range.
    #[error("NSGA-II setting `{field}` = {value} is invalid: must be {allowed}")]
    InvalidSetting {
        /// Name of the builder setting, e.g. `crossover_fraction`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The allowed range, as text, e.g. `in [0, 1]`.
        allowed: &'static str,
    },
    /// The problem declares no variables or no objectives.
    #[error(
        "problem has {n_vars} variables and {n_objectives} objectives: need at least one of each"
    )]
    EmptyProblem {
        /// Declared number of variables.
        n_vars: usize,
        /// Declared number of objectives.
        n_objectives: usize,
    },
    /// `bounds()` returned the wrong number of pairs.
    #[error("problem declares {n_vars} variables but bounds() returned {n_bounds} pairs")]
    BoundsLength {
        /// Declared number of variables.
        n_vars: usize,
        /// Number of `(lower, upper)` pairs returned.
        n_bounds: usize,
    },
    /// A bound is not finite or lower > upper.
    #[error("bounds of variable {index} are [{lower}, {upper}]: need finite lower <= upper")]
    InvalidBounds {
        /// Index of the variable.
        index: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// `evaluate` returned the wrong number of objectives or constraints.
    #[error(
        "evaluate() returned {objectives} objectives and {constraints} constraints; \
         the problem declares {expected_objectives} and {expected_constraints}"
    )]
    EvaluationShape {
        /// Objectives returned.
        objectives: usize,
        /// Constraint values returned.
        constraints: usize,
        /// Objectives declared by `n_objectives()`.
        expected_objectives: usize,
        /// Constraints declared by `n_constraints()`.
        expected_constraints: usize,
    },
    /// `evaluate` returned NaN or an infinite value.
    #[error("evaluate({x:?}) returned a non-finite value at generation {generation}: {values:?}")]
    NonFinite {
        /// Generation in which it happened (0 = initial population).
        generation: usize,
        /// The candidate.
        x: Vec<f64>,
        /// The objectives followed by the constraint values returned.
        values: Vec<f64>,
    },
    /// A saved state does not fit the solver it was handed to.
    #[error("the saved NSGA-II state does not fit these settings: {reason}")]
    ResumeMismatch {
        /// What does not fit.
        reason: String,
    },
}
