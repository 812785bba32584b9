//! The natural frequencies and mode shapes of the 3D machine (`flipflow modes`).
//!
//! The machine of the scenario's `testbed.frames_3d` ([`Machine3d`]) is linearised about
//! its static equilibrium under gravity ([`Machine3d::linearise`]: M, K by central
//! differences of the testbed's own element forces, so the preloads' geometric
//! stiffness is included). Along each shear spring's shear direction the stiffness is
//! the RSS tangent at the working amplitude x0: the spring module's tangent of a spring
//! held at that x0 with its elastic term only (friction and the fractional term
//! dissipate; they are left out of the undamped modes). The working amplitude is the
//! x0 policy's fixed x0, or else the lumped model's steady x2 amplitude (Eq. 18, the
//! same scenario), clamped to the policy's range.
//!
//! The undamped modes solve K φ = ω² M φ (Cholesky of M, symmetric eigenproblem); the
//! shapes are mass-normalised (φᵀMφ = 1). A mode within ±15 % of the excitation
//! frequency gets a warning.

use std::path::Path;

use nalgebra::DMatrix;
use serde::Serialize;

use crate::engine::RunOptions;
use crate::scenario::{Scenario, X0Policy};
use crate::spring::{ShearSpring, X0Rule};
use crate::testbed::machine3d::{DOF, DOF_NAMES, Linear12, Machine3d, Machine3dError};

/// The band around the excitation frequency in which a mode is warned about.
pub const RESONANCE_BAND: f64 = 0.15;

/// Why the modes cannot be found.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModesError {
    /// The 3D machine could not be built.
    #[error("{file}: {0}", file = .1)]
    Machine(Machine3dError, String),
    /// The lumped run for the working amplitude failed.
    #[error(transparent)]
    Lumped(#[from] crate::lumped::LumpedError),
    /// The spring model rejected the scenario's polynomials.
    #[error(transparent)]
    Spring(#[from] crate::spring::SpringError),
    /// The mass matrix is not positive definite or the eigenproblem failed.
    #[error("{0}: the mass matrix is not positive definite (check the masses and inertia)")]
    Singular(String),
    /// Drawing the picture failed.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
}

/// One undamped mode.
#[derive(Debug, Clone, Serialize)]
pub struct Mode {
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Natural angular frequency, rad/s.
    pub omega_rad_s: f64,
    /// The shape, mass-normalised (m, rad per √kg), in the order of `dof_names`, its
    /// largest component (in kinetic energy) positive.
    pub shape: Vec<f64>,
    /// The degree of freedom with the largest share of the mode's kinetic energy.
    pub dominant: &'static str,
    /// That share, 0…1.
    pub dominant_share: f64,
}

/// The modes of a scenario's 3D machine.
#[derive(Debug, Clone, Serialize)]
pub struct ModesReport {
    /// Scenario name.
    pub scenario: String,
    /// The working amplitude x0 the RSS tangent is taken at, m.
    pub x0_working_m: f64,
    /// Where it came from: `fixed` (the x0 policy) or `lumped` (steady x2 amplitude).
    pub x0_source: &'static str,
    /// One RSS's stiffness along its shear direction at x0, N/m.
    pub rss_tangent_n_per_m: f64,
    /// The excitation frequency, Hz.
    pub excitation_hz: f64,
    /// Names of the 12 degrees of freedom.
    pub dof_names: Vec<&'static str>,
    /// The modes, lowest first.
    pub modes: Vec<Mode>,
    /// Warnings: modes within ±15 % of the excitation.
    pub warnings: Vec<String>,
}

/// The working amplitude x0 (m) and its source.
pub fn working_x0_m(scenario: &Scenario) -> Result<(f64, &'static str), ModesError> {
    match scenario.machine.shear_springs.x0_policy {
        X0Policy::Fixed { x0_mm } => Ok((x0_mm * 1e-3, "fixed")),
        X0Policy::PreviousPeriod { min_mm, max_mm, .. } => {
            let run = crate::lumped::simulate(scenario, RunOptions::motion())?.completed()?;
            let x2 = run.steady.x2.steady_mean;
            Ok(((x2 * 1e3).clamp(min_mm, max_mm) * 1e-3, "lumped"))
        }
    }
}

/// One RSS's tangent along its shear direction at x0 (m): the spring module's tangent
/// of a spring held at x0 with its elastic term only, N/m.
pub fn rss_tangent_n_per_m(scenario: &Scenario, x0_m: f64) -> Result<f64, ModesError> {
    let mut p = crate::engine::spring_params(&scenario.machine.shear_springs);
    p.friction = None;
    p.viscous = None;
    p.x0 = X0Rule::Fixed { x0_mm: x0_m * 1e3 };
    let s = ShearSpring::new(&p, scenario.period_s() / 64.0, scenario.period_s())?;
    Ok(s.trial(0.0).tangent_n_per_m)
}

/// The undamped modes of `lin`, lowest first: (ω rad/s, mass-normalised shape).
pub fn undamped_modes(lin: &Linear12) -> Option<Vec<(f64, Vec<f64>)>> {
    let l = lin.mass.clone().cholesky()?.l();
    let linv = l.clone().try_inverse()?;
    let a = &linv * &lin.stiffness * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let mut modes: Vec<(f64, Vec<f64>)> = (0..DOF)
        .map(|k| {
            let y = eig.eigenvectors.column(k).into_owned();
            let phi = linv.transpose() * y;
            (eig.eigenvalues[k].max(0.0).sqrt(), phi.as_slice().to_vec())
        })
        .collect();
    modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    Some(modes)
}

/// The linearised machine of `scenario` with the RSS at its working amplitude.
pub fn linear_machine(
    scenario: &Scenario,
) -> Result<(Machine3d, Linear12, f64, f64, &'static str), ModesError> {
    let m3 = Machine3d::new(scenario).map_err(|e| ModesError::Machine(e, scenario.origin()))?;
    let (x0, source) = working_x0_m(scenario)?;
    let k = rss_tangent_n_per_m(scenario, x0)?;
    let lin = m3.linearise(k);
    Ok((m3, lin, x0, k, source))
}

/// The modes of `scenario`'s 3D machine with the excitation frequency beside them.
pub fn analyse(scenario: &Scenario) -> Result<ModesReport, ModesError> {
    let (_, lin, x0, k, source) = linear_machine(scenario)?;
    let raw = undamped_modes(&lin).ok_or_else(|| ModesError::Singular(scenario.origin()))?;
    let excitation_hz = scenario.machine.exciter.omega_rad_s / std::f64::consts::TAU;
    let mut warnings = Vec::new();
    let modes: Vec<Mode> = raw
        .into_iter()
        .enumerate()
        .map(|(n, (w, mut phi))| {
            let energy: Vec<f64> = (0..DOF)
                .map(|i| phi[i] * (0..DOF).map(|j| lin.mass[(i, j)] * phi[j]).sum::<f64>())
                .collect();
            let (dom, share) = energy
                .iter()
                .enumerate()
                .fold((0, 0.0), |b, (i, e)| if e.abs() > b.1 { (i, e.abs()) } else { b });
            if phi[dom] < 0.0 {
                phi.iter_mut().for_each(|c| *c = -*c);
            }
            let f = w / std::f64::consts::TAU;
            if (f - excitation_hz).abs() <= RESONANCE_BAND * excitation_hz {
                warnings.push(format!(
                    "mode {} ({f:.3} Hz, mostly {}) lies within ±{:.0} % of the excitation ({excitation_hz:.3} Hz)",
                    n + 1,
                    DOF_NAMES[dom],
                    RESONANCE_BAND * 100.0
                ));
            }
            Mode {
                frequency_hz: f,
                omega_rad_s: w,
                shape: phi,
                dominant: DOF_NAMES[dom],
                dominant_share: share,
            }
        })
        .collect();
    Ok(ModesReport {
        scenario: scenario.name.clone(),
        x0_working_m: x0,
        x0_source: source,
        rss_tangent_n_per_m: k,
        excitation_hz,
        dof_names: DOF_NAMES.to_vec(),
        modes,
        warnings,
    })
}

/// Draw the mode shapes, one panel per mode: each degree of freedom's component
/// (rotations times `arm_m`, the main frame's half-length, so both are metres at the
/// frame's end), scaled to the largest 1.
pub fn plot_shapes(report: &ModesReport, arm_m: f64, path: &Path) -> Result<(), ModesError> {
    use crate::plot::{Chart, Series};
    let charts: Vec<Chart> = report
        .modes
        .iter()
        .enumerate()
        .map(|(n, m)| {
            let scaled: Vec<f64> = m
                .shape
                .iter()
                .enumerate()
                .map(|(i, c)| if i % 6 >= 3 { c * arm_m } else { *c })
                .collect();
            let big = scaled
                .iter()
                .fold(0.0f64, |b, c| b.max(c.abs()))
                .max(1e-300);
            let pts = |r: std::ops::Range<usize>| -> Vec<(f64, f64)> {
                r.map(|i| ((i + 1) as f64, scaled[i] / big)).collect()
            };
            Chart::new(
                format!("mode {}: {:.3} Hz ({})", n + 1, m.frequency_hz, m.dominant),
                "DOF: 1-3 main x,y,z; 4-6 main rx,ry,rz; 7-12 floating",
                "component (scaled)",
            )
            .with(Series::line("main", pts(0..6)))
            .with(Series::points("main", pts(0..6)))
            .with(Series::line("floating", pts(6..12)))
            .with(Series::points("floating", pts(6..12)))
        })
        .collect();
    crate::plot::save_png_grid(&charts, 4, path, (480, 300))?;
    Ok(())
}

/// The stiffness matrix as rows, for inspection.
pub fn matrix_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}
