//! The shear-spring design problem of the paper's Table 4, as an NSGA-II [`Problem`].
//!
//! Variables `a, b, c ≥ 0` of the optimised elastic stiffness (Table 4)
//!
//! `k'_e(x0) = 207.77 + a·x0 + b·x0² + c·x0³`   (N/mm, x0 in mm)
//!
//! replacing the baseline `k_e = 207.77 − 4.504·x0 + 0.192·x0² − 0.0031·x0³` (§4.2).
//! Objectives, both minimised:
//! - γ = |A_a − A_b| / A_a · 100 % (Table 4): A_a is the mean steady x2 amplitude of
//!   the machine with this spring, A_b the same with all external changes of §4.1 at
//!   once (k_e +5 %, m1 +5 %, m2 +15 %), at the scenario's ω (70 rad/s);
//! - N, the motion complexity of the nominal run (Table 4's number of resonance
//!   frequencies; 1 for period-1), from [`crate::analysis::complexity`].
//!
//! Both runs and γ come from [`crate::lumped`] (its `simulate`, case overrides
//! and `gamma_pct`), so `flipflow lumped` runs of the same cases reproduce γ exactly.
//! Constraints (feasible when ≤ 0): `g1 = 1` for a spring whose simulation fails
//! (Newton, divergence, no steady amplitude), else 0, so the search avoids it; and,
//! optionally, a working stroke `g2 = (x2_min − A_a)/x2_min`, which keeps the
//! screen's nominal amplitude A_a at or above `x2_min` (the paper has no such
//! constraint; without it robust springs can be found by detuning the machine).
//!
//! ## References
//! - Paper §4.2–4.3, Tables 4–5, Figs. 16–19.

use std::collections::HashMap;
use std::sync::Mutex;

use crate::analysis::MotionClass;
use crate::lumped::{self, LumpedError, SteadyState};
use crate::scenario::Scenario;

use super::problem::{Evaluation, Problem};

/// Constant term of k'_e in N/mm (Table 4; the baseline's c0, Table 3).
pub const BASE_STIFFNESS_N_PER_MM: f64 = 207.77;

/// The paper's γ of the baseline spring (Fig. 18), %.
pub const PAPER_BASELINE_GAMMA_PCT: f64 = 51.84;
/// The paper's γ of RSS (A)–(D), the four Pareto points of Fig. 16 (Fig. 18), %.
pub const PAPER_PARETO_GAMMA_PCT: [f64; 4] = [7.54, 6.92, 6.72, 0.061];

/// Objective values given to a spring whose simulation failed (it is also marked
/// infeasible, which alone decides its rank; these only keep the values finite).
pub const FAILED_OBJECTIVE: f64 = 1e9;

/// γ, N and the runs behind them for one spring polynomial.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SpringAssessment {
    /// `[c0, c1, c2, c3]` of k_e in N/mm (x0 in mm).
    pub elastic_poly: Vec<f64>,
    /// γ in %.
    pub gamma_pct: f64,
    /// Motion complexity N of the nominal run.
    pub complexity: usize,
    /// Motion class of the nominal run.
    pub class: MotionClass,
    /// Steady state with this spring.
    pub nominal: SteadyState,
    /// Steady state with this spring and the §4.1 changes.
    pub changed: SteadyState,
}

/// The Table 4 design problem on a scenario.
#[derive(Debug)]
pub struct SpringDesign {
    nominal: Scenario,
    changed_overrides: Vec<String>,
    base_n_per_mm: f64,
    upper: [f64; 3],
    min_x2_m: Option<f64>,
    cache: Mutex<HashMap<[u64; 3], Evaluation>>,
}

impl SpringDesign {
    /// The problem on the validated scenario `s` with k'_e's constant term
    /// `base_n_per_mm` and upper bounds `[a, b, c]` (N/mm², N/mm³, N/mm⁴); lower bounds
    /// are 0 (Table 4).
    pub fn new(s: &Scenario, base_n_per_mm: f64, upper: [f64; 3]) -> Self {
        Self {
            nominal: s.clone(),
            changed_overrides: changed_overrides(s),
            base_n_per_mm,
            upper,
            min_x2_m: None,
            cache: Mutex::new(HashMap::new()),
        }
    }

    /// Require the nominal mean steady x2 amplitude to be at least `min_x2_m`.
    pub fn with_min_x2(mut self, min_x2_m: Option<f64>) -> Self {
        self.min_x2_m = min_x2_m;
        self
    }

    /// Constraint values `[g1, g2]` of an assessment (feasible when ≤ 0).
    pub fn constraints(&self, a: &SpringAssessment) -> Vec<f64> {
        let stroke = match self.min_x2_m {
            Some(min) => (min - a.nominal.x2.steady_mean) / min,
            None => 0.0,
        };
        vec![0.0, stroke]
    }

    /// Distinct designs simulated so far (each costs two lumped runs); repeated
    /// designs are answered from a cache.
    pub fn distinct_evaluations(&self) -> usize {
        self.cache.lock().expect("cache lock").len()
    }

    /// The scenario the problem runs.
    pub fn scenario(&self) -> &Scenario {
        &self.nominal
    }

    /// The `--set` overrides of the changed condition (all §4.1 changes at once).
    pub fn changed_overrides(&self) -> &[String] {
        &self.changed_overrides
    }

    /// `[c0, a, b, c]` for design variables `x = [a, b, c]`.
    pub fn elastic_poly(&self, x: &[f64]) -> Vec<f64> {
        let mut p = vec![self.base_n_per_mm];
        p.extend_from_slice(x);
        p
    }

    /// The `--set` assignment that puts `poly` into any scenario.
    pub fn set_override(poly: &[f64]) -> String {
        let items: Vec<String> = poly.iter().map(|c| format!("{c}")).collect();
        format!("machine.shear_springs.elastic_poly=[{}]", items.join(", "))
    }

    /// The scenario with its spring polynomial replaced.
    pub fn with_spring(&self, poly: &[f64]) -> Scenario {
        let mut s = self.nominal.clone();
        s.machine.shear_springs.elastic_poly = poly.to_vec();
        s
    }

    /// Simulate the spring `poly` nominally and under the §4.1 changes.
    pub fn assess(&self, poly: &[f64]) -> Result<SpringAssessment, LumpedError> {
        let nominal_s = self.with_spring(poly);
        let mut changed_s = nominal_s.clone();
        changed_s
            .apply_overrides(&self.changed_overrides)
            .map_err(|e| LumpedError::Search(e.to_string()))?;
        let nominal = lumped::simulate(&nominal_s, crate::engine::RunOptions::motion())?
            .completed()?
            .steady;
        let changed = lumped::simulate(&changed_s, crate::engine::RunOptions::motion())?
            .completed()?
            .steady;
        Ok(SpringAssessment {
            elastic_poly: poly.to_vec(),
            gamma_pct: lumped::cases::gamma_pct(nominal.x2.steady_mean, changed.x2.steady_mean),
            complexity: nominal.motion.complexity,
            class: nominal.motion.class,
            nominal,
            changed,
        })
    }
}

/// All §4.1 changes at once: the union of the overrides of every case of
/// [`lumped::cases::case_overrides`] (k_e +5 %, m1 +5 %, m2 +15 %).
pub fn changed_overrides(s: &Scenario) -> Vec<String> {
    let mut all: Vec<String> = Vec::new();
    for (_, overrides, _, _) in lumped::cases::case_overrides(s) {
        for o in overrides {
            if !all.contains(&o) {
                all.push(o);
            }
        }
    }
    all
}

impl Problem for SpringDesign {
    fn n_vars(&self) -> usize {
        3
    }

    fn n_objectives(&self) -> usize {
        2
    }

    fn n_constraints(&self) -> usize {
        2
    }

    fn bounds(&self) -> Vec<(f64, f64)> {
        self.upper.iter().map(|&u| (0.0, u)).collect()
    }

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let key = [x[0].to_bits(), x[1].to_bits(), x[2].to_bits()];
        if let Some(e) = self.cache.lock().expect("cache lock").get(&key) {
            return e.clone();
        }
        let e = match self.assess(&self.elastic_poly(x)) {
            Ok(a) if a.gamma_pct.is_finite() => Evaluation::constrained(
                vec![a.gamma_pct, a.complexity as f64],
                self.constraints(&a),
            ),
            _ => Evaluation::constrained(vec![FAILED_OBJECTIVE; 2], vec![1.0, 0.0]),
        };
        self.cache
            .lock()
            .expect("cache lock")
            .insert(key, e.clone());
        e
    }
}
