//! [`Study`]: a design study file (`worlds/optimize.ron`): which machine, the design
//! space of Table 4, and the NSGA-II settings (Table 5 by default).
//!
//! ```text
//! (
//!     scenario: "baseline.ron",            // relative to this file
//!     design: (upper_bounds: (a: 20.0, b: 2.0, c: 0.2)),
//!     nsga2: (population_size: 150, seed: 1),
//! )
//! ```
//!
//! ## References
//! - Paper Tables 4 (design variables and bounds) and 5 (NSGA-II settings).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::builder::Nsga2Builder;
use super::error::Nsga2Error;
use super::nsga2::Nsga2;
use super::spring_design::{BASE_STIFFNESS_N_PER_MM, SpringDesign};
use crate::scenario::{InputError, Scenario, ScenarioError, load_ron, parse_ron};

/// Errors reading a study file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// The study file could not be read or parsed, or a `--set` on it does not apply.
    #[error(transparent)]
    Input(#[from] InputError),
    /// The referenced scenario is wrong.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A design-space value is impossible.
    #[error("{file}: {field} = {value}: {reason}")]
    Invalid {
        /// File path.
        file: String,
        /// Dotted field path.
        field: String,
        /// The offending value.
        value: f64,
        /// Why, and what to do instead.
        reason: String,
    },
    /// The NSGA-II settings are invalid.
    #[error("{file}: nsga2: {error}")]
    Nsga2 {
        /// File path.
        file: String,
        /// The solver's complaint.
        error: Nsga2Error,
    },
}

/// Upper bounds of the design variables (lower bounds are 0, Table 4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UpperBounds {
    /// a, N/mm² (coefficient of x0).
    pub a: f64,
    /// b, N/mm³ (coefficient of x0²).
    pub b: f64,
    /// c, N/mm⁴ (coefficient of x0³).
    pub c: f64,
}

/// Default upper bounds: each term may add up to 200 N/mm (about the baseline
/// stiffness) at x0 = 10 mm, the order of the baseline's x2 amplitude (9.58 mm).
/// Table 4 gives only a, b, c ≥ 0.
pub const DEFAULT_UPPER_BOUNDS: UpperBounds = UpperBounds {
    a: 20.0,
    b: 2.0,
    c: 0.2,
};

/// The design space of Table 4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DesignSpace {
    /// Constant term of k'_e, N/mm (Table 4: 207.77).
    pub base_stiffness_n_per_mm: f64,
    /// Upper bounds of a, b, c.
    pub upper_bounds: UpperBounds,
    /// Optional working-stroke constraint: the nominal mean steady x2 amplitude must
    /// be at least this, mm (not in the paper).
    pub min_x2_mm: Option<f64>,
}

impl Default for DesignSpace {
    fn default() -> Self {
        Self {
            base_stiffness_n_per_mm: BASE_STIFFNESS_N_PER_MM,
            upper_bounds: DEFAULT_UPPER_BOUNDS,
            min_x2_mm: None,
        }
    }
}

/// A design study as written in its RON file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Name used for the output folder.
    #[serde(default = "default_name")]
    pub name: String,
    /// The machine scenario, relative to the study file.
    pub scenario: PathBuf,
    /// Design variables and their bounds.
    #[serde(default)]
    pub design: DesignSpace,
    /// NSGA-II settings (Table 5 by default).
    #[serde(default)]
    pub nsga2: Nsga2Builder,
}

fn default_name() -> String {
    "optimize".into()
}

/// A loaded study: the validated scenario (with overrides), the problem and the solver.
#[derive(Debug)]
pub struct LoadedStudy {
    /// The study as read.
    pub study: Study,
    /// Path of the study file.
    pub file: PathBuf,
    /// The design problem on the scenario.
    pub problem: SpringDesign,
    /// The solver.
    pub solver: Nsga2,
}

impl Study {
    /// Parse RON text; `origin` names the text in errors.
    pub fn from_ron_str(text: &str, origin: &str) -> Result<Self, StudyError> {
        Ok(parse_ron(text, origin)?)
    }

    /// Read a study file, load its scenario with `overrides` (`--set`, applied to the
    /// scenario), check everything, and build the problem and solver.
    pub fn load(path: &Path, overrides: &[String]) -> Result<LoadedStudy, StudyError> {
        Self::load_with(path, &[], overrides)
    }

    /// As [`Study::load`], first applying `study_overrides` (`PATH=VALUE` with paths
    /// into the study, e.g. `nsga2.population_size=40`) to the study itself.
    pub fn load_with(
        path: &Path,
        study_overrides: &[String],
        scenario_overrides: &[String],
    ) -> Result<LoadedStudy, StudyError> {
        let file = path.display().to_string();
        let study: Study = load_ron(path, study_overrides, "nsga2.population_size=40")?;
        let base = study.design.base_stiffness_n_per_mm;
        if !(base.is_finite() && base > 0.0) {
            return Err(StudyError::Invalid {
                file,
                field: "design.base_stiffness_n_per_mm".into(),
                value: base,
                reason: "must be a positive stiffness in N/mm (Table 4: 207.77)".into(),
            });
        }
        let u = study.design.upper_bounds;
        for (name, v) in [("a", u.a), ("b", u.b), ("c", u.c)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(StudyError::Invalid {
                    file,
                    field: format!("design.upper_bounds.{name}"),
                    value: v,
                    reason: "must be finite and >= 0 (the lower bound is 0, Table 4)".into(),
                });
            }
        }
        if let Some(m) = study.design.min_x2_mm
            && !(m.is_finite() && m > 0.0)
        {
            return Err(StudyError::Invalid {
                file,
                field: "design.min_x2_mm".into(),
                value: m,
                reason: "must be a positive amplitude in mm, or None".into(),
            });
        }
        let solver = study
            .nsga2
            .clone()
            .build()
            .map_err(|error| StudyError::Nsga2 {
                file: file.clone(),
                error,
            })?;
        let scenario_path = path
            .parent()
            .unwrap_or_else(|| Path::new("."))
            .join(&study.scenario);
        let scenario = Scenario::load_with(&scenario_path, scenario_overrides)?;
        let problem = SpringDesign::new(&scenario, base, [u.a, u.b, u.c])
            .with_min_x2(study.design.min_x2_mm.map(|mm| mm * 1e-3));
        Ok(LoadedStudy {
            study,
            file: path.to_path_buf(),
            problem,
            solver,
        })
    }
}
