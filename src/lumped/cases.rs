//! The paper's §4.1 robustness cases: external conditions change the springs'
//! stiffness (temperature, k_e +5 %) and the frames' masses (material load, m1 +5 %,
//! m2 +15 %), and γ (Table 4) measures the relative change of the mean steady x2
//! amplitude: γ = |A_a − A_b| / A_a.

use crate::scenario::Scenario;

use super::{LumpedError, SteadyState, simulate};

/// k_e factor of the temperature case (35 °C → 10 °C, §4.1).
pub const STIFFNESS_FACTOR: f64 = 1.05;
/// m1 factor of the material-load case.
pub const MAIN_MASS_FACTOR: f64 = 1.05;
/// m2 factor of the material-load case.
pub const FLOATING_MASS_FACTOR: f64 = 1.15;

/// One changed condition, computed and from the paper.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PaperCase {
    /// Short name.
    pub name: String,
    /// The `--set` overrides that reproduce the case with `flipflow lumped`.
    pub overrides: Vec<String>,
    /// Computed steady state.
    pub steady: SteadyState,
    /// Computed γ against the baseline, %.
    pub change_pct: f64,
    /// The paper's x2 amplitude, mm, where it gives one.
    pub paper_x2_mm: Option<f64>,
    /// The paper's change rate, %.
    pub paper_change_pct: f64,
}

/// The baseline and the three changed conditions.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PaperCases {
    /// Baseline steady state.
    pub baseline: SteadyState,
    /// The paper's baseline x2 amplitude (9.58 mm).
    pub paper_baseline_x2_mm: f64,
    /// k_e +5 %; m1 +5 % with m2 +15 %; all three.
    pub cases: Vec<PaperCase>,
}

/// Paper values of §4.1 and Fig. 18: baseline x2 (mm).
pub const PAPER_BASELINE_X2_MM: f64 = 9.58;

/// The overrides of each case, relative to the scenario `s`.
pub fn case_overrides(s: &Scenario) -> Vec<(String, Vec<String>, Option<f64>, f64)> {
    let m = &s.machine;
    let k = format!(
        "machine.shear_springs.stiffness_scale={}",
        m.shear_springs.stiffness_scale * STIFFNESS_FACTOR
    );
    let m1 = format!(
        "machine.main_frame.mass_kg={}",
        m.main_frame.mass_kg * MAIN_MASS_FACTOR
    );
    let m2 = format!(
        "machine.floating_frame.mass_kg={}",
        m.floating_frame.mass_kg * FLOATING_MASS_FACTOR
    );
    vec![
        ("k_e +5 %".into(), vec![k.clone()], Some(7.31), 23.70),
        (
            "m1 +5 %, m2 +15 %".into(),
            vec![m1.clone(), m2.clone()],
            Some(14.72),
            53.65,
        ),
        ("all three".into(), vec![k, m1, m2], None, 51.84),
    ]
}

/// γ in % between two mean amplitudes.
pub fn gamma_pct(a_a: f64, a_b: f64) -> f64 {
    (a_a - a_b).abs() / a_a * 100.0
}

/// Run the baseline and the three cases of §4.1.
pub fn paper_cases(s: &Scenario) -> Result<PaperCases, LumpedError> {
    let baseline = simulate(s, crate::engine::RunOptions::motion())?
        .completed()?
        .steady;
    let mut cases = Vec::new();
    for (name, overrides, paper_x2_mm, paper_change_pct) in case_overrides(s) {
        let mut c = s.clone();
        c.apply_overrides(&overrides)
            .map_err(|e| LumpedError::Search(e.to_string()))?;
        let steady = simulate(&c, crate::engine::RunOptions::motion())?
            .completed()?
            .steady;
        cases.push(PaperCase {
            change_pct: gamma_pct(baseline.x2.steady_mean, steady.x2.steady_mean),
            name,
            overrides,
            steady,
            paper_x2_mm,
            paper_change_pct,
        });
    }
    Ok(PaperCases {
        baseline,
        paper_baseline_x2_mm: PAPER_BASELINE_X2_MM,
        cases,
    })
}
