//! Least-squares fit of a [`HyperelasticModel`] to all supplied modes together.
//!
//! Residuals: r_mk = (P_model(λ_k) − P_k)/‖P‖_m for every point k of every mode m, so
//! the objective Σ r² = Σ_m e_m² (see [`super::mode_data`] for the error measure).
//!
//! Every model's stress is linear in its moduli, so the fit is separable and solved by
//! [`super::least_squares`]: for given non-linear parameters (Ogden α_i, Arruda–Boyce
//! λ_m) the moduli solve a linear least-squares problem exactly (SVD), and
//! Levenberg–Marquardt searches the non-linear parameters only, on that projected
//! residual (variable projection).
//! Starts: the non-linear parameters are drawn [`FitOptions::draws_per_parameter`]
//! times per parameter from a seeded ChaCha8 generator (|α| in [0.3, 16], ln λ_m
//! uniform over [1.05, 30]); the [`FitOptions::polish`] draws of lowest cost are
//! refined and the best result kept. Models with moduli only (MR, NH, Yeoh) need the
//! linear solve alone. Moduli are scaled by the data's RMS stress, λ_m is searched as
//! ln λ_m (stays positive), α_i as they are.
//!
//! ## References
//! - Golub, G., Pereyra, V., Separable nonlinear least squares: the variable projection
//!   method and its applications, Inverse Problems 19 (2003) R1.
//! - Moré, J.J., The Levenberg–Marquardt algorithm: implementation and theory, Lecture
//!   Notes in Mathematics 630 (1978) 105.

use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::error::FitError;
use super::kind::ModelKind;
use super::least_squares::{LmOptions, Separable, fit_separable, project};
use super::mode_data::{ModeData, Stability, drucker_check};
use super::model::{HyperelasticModel, Mode, ParamKind};

/// Range of Ogden exponents drawn for starts: |α| in [`EXPONENT_MIN_ABS`, this].
pub const EXPONENT_MAX_ABS: f64 = 16.0;
/// Smallest |α| drawn for starts (near 0 an Ogden term degenerates).
pub const EXPONENT_MIN_ABS: f64 = 0.3;
/// Range of Arruda–Boyce locking stretches drawn for starts.
pub const LOCKING_STRETCH_RANGE: (f64, f64) = (1.05, 30.0);
/// Largest Arruda–Boyce λ_m a fit returns. Beyond it the series' corrections to
/// neo-Hooke (relative size 3/(5λ_m²) and smaller) are below 1e-6: a fit at this cap
/// means the data want no locking, and Arruda–Boyce has reduced to neo-Hooke.
pub const LOCKING_STRETCH_MAX: f64 = 1000.0;

/// Settings of a fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Seed of the start generator.
    pub seed: u64,
    /// Draws of the non-linear parameters per non-linear parameter.
    pub draws_per_parameter: usize,
    /// How many of the best draws Levenberg–Marquardt refines.
    pub polish: usize,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            seed: 20_240_601,
            draws_per_parameter: 128,
            polish: 8,
        }
    }
}

/// Error of a fitted model in one mode.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ModeError {
    /// The mode.
    pub mode: Mode,
    /// Relative RMS error e_m.
    pub relative_rms: f64,
    /// Points in the mode.
    pub points: usize,
}

/// A fitted model with its errors and stability.
#[derive(Debug, Clone)]
pub struct FitResult {
    /// The model with fitted parameters.
    pub model: Box<dyn HyperelasticModel>,
    /// Error per supplied mode.
    pub errors: Vec<ModeError>,
    /// Mean of the per-mode errors (the ranking key).
    pub mean_error: f64,
    /// Drucker check over the data range.
    pub stability: Stability,
    /// Levenberg–Marquardt runs made.
    pub starts: usize,
}

/// The hyperelastic fit as a separable problem: θ are the non-linear parameters
/// (α_i as they are, ln λ_m), the linear ones the moduli divided by the data's RMS
/// stress, and A(θ)'s column j the normalised stresses with modulus j at that scale.
struct Problem<'a> {
    template: Box<dyn HyperelasticModel>,
    data: &'a [ModeData],
    norms: Vec<f64>,
    kinds: Vec<ParamKind>,
    scale_pa: f64,
    targets: DVector<f64>,
    rows: usize,
    /// Indices of the moduli in the parameter vector.
    linear: Vec<usize>,
    /// Indices of the non-linear parameters.
    nonlinear: Vec<usize>,
}

impl<'a> Problem<'a> {
    fn new(template: &dyn HyperelasticModel, data: &'a [ModeData]) -> Self {
        let rows = data.iter().map(ModeData::len).sum();
        let all: Vec<f64> = data
            .iter()
            .flat_map(|d| d.stress_pa.iter().copied())
            .collect();
        let rms = (all.iter().map(|s| s * s).sum::<f64>() / all.len().max(1) as f64).sqrt();
        let kinds = template.parameter_kinds();
        let norms: Vec<f64> = data.iter().map(ModeData::stress_norm_pa).collect();
        let targets = DVector::from_iterator(
            rows,
            data.iter()
                .zip(&norms)
                .flat_map(|(d, n)| d.stress_pa.iter().map(move |s| s / n)),
        );
        let (linear, nonlinear) = (0..kinds.len()).partition(|&i| kinds[i] == ParamKind::ModulusPa);
        Self {
            template: template.clone_box(),
            data,
            norms,
            kinds,
            scale_pa: if rms > 0.0 { rms } else { 1.0 },
            targets,
            rows,
            linear,
            nonlinear,
        }
    }

    /// The model's parameters (SI) for non-linear `theta` and scaled moduli `moduli`.
    fn parameters(&self, theta: &[f64], moduli: &[f64]) -> Vec<f64> {
        let mut p = vec![0.0; self.kinds.len()];
        for (&i, &m) in self.linear.iter().zip(moduli) {
            p[i] = m * self.scale_pa;
        }
        for (&i, &v) in self.nonlinear.iter().zip(theta) {
            p[i] = match self.kinds[i] {
                ParamKind::LockingStretch => v.min(LOCKING_STRETCH_MAX.ln()).exp(),
                _ => v,
            };
        }
        p
    }

    /// Normalised model stresses at all points into column `col` of `a`.
    fn stresses_into(&self, model: &mut dyn HyperelasticModel, a: &mut DMatrix<f64>, col: usize) {
        let mut r = 0;
        for (d, n) in self.data.iter().zip(&self.norms) {
            for &l in &d.stretch {
                a[(r, col)] = model.nominal_stress_pa(d.mode, l) / n;
                r += 1;
            }
        }
    }
}

impl Separable for Problem<'_> {
    fn targets(&self) -> &DVector<f64> {
        &self.targets
    }
    fn basis(&self, theta: &[f64]) -> DMatrix<f64> {
        let mut model = self.template.clone_box();
        let mut a = DMatrix::zeros(self.rows, self.linear.len());
        let mut unit = vec![0.0; self.linear.len()];
        for c in 0..self.linear.len() {
            unit.iter_mut().for_each(|u| *u = 0.0);
            unit[c] = 1.0;
            model.set_parameters(&self.parameters(theta, &unit));
            self.stresses_into(model.as_mut(), &mut a, c);
        }
        a
    }
}

/// Draw the non-linear parameters θ of a start, in parameter order.
fn draw_nonlinear(kinds: &[ParamKind], rng: &mut ChaCha8Rng) -> Vec<f64> {
    kinds
        .iter()
        .filter_map(|k| match k {
            ParamKind::ModulusPa => None,
            ParamKind::Exponent => {
                let mag = rng.random_range(EXPONENT_MIN_ABS..EXPONENT_MAX_ABS);
                Some(if rng.random::<bool>() { mag } else { -mag })
            }
            ParamKind::LockingStretch => {
                let (a, b) = LOCKING_STRETCH_RANGE;
                Some(rng.random_range(a.ln()..b.ln()))
            }
        })
        .collect()
}

/// Fit one model (starting from `template`'s family) to `data`.
pub fn fit_model(
    template: &dyn HyperelasticModel,
    data: &[ModeData],
    opts: &FitOptions,
) -> Result<FitResult, FitError> {
    let points: usize = data.iter().map(ModeData::len).sum();
    if points == 0 {
        return Err(FitError::NoData);
    }
    let n_params = template.parameter_kinds().len();
    if points < n_params {
        return Err(FitError::TooFewPoints {
            files: data
                .iter()
                .map(|d| d.source.clone())
                .collect::<Vec<_>>()
                .join(", "),
            points,
            model: template.name(),
            parameters: n_params,
        });
    }
    let problem = Problem::new(template, data);
    let n_nonlinear = problem.nonlinear.len();
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let draws = if n_nonlinear == 0 {
        1
    } else {
        opts.draws_per_parameter * n_nonlinear
    };
    let mut candidates: Vec<(f64, Vec<f64>)> = (0..draws)
        .map(|_| {
            let theta = draw_nonlinear(&problem.kinds, &mut rng);
            (project(&problem, &theta).cost, theta)
        })
        .collect();
    candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
    let polish = if n_nonlinear == 0 {
        0
    } else {
        opts.polish.max(1)
    };
    let mut best: Option<(f64, Vec<f64>)> = None;
    if n_nonlinear == 0 {
        best = candidates.into_iter().next().filter(|c| c.0.is_finite());
    } else {
        for (_, theta0) in candidates.into_iter().take(polish) {
            let fit = fit_separable(&problem, &theta0, &LmOptions::default());
            let cost = fit.projection.cost;
            if cost.is_finite() && best.as_ref().is_none_or(|b| cost < b.0) {
                best = Some((cost, fit.nonlinear.as_slice().to_vec()));
            }
        }
    }
    let starts = polish.min(draws);
    let (_, theta) = best.ok_or_else(|| FitError::NoConvergence {
        model: template.name(),
    })?;
    let moduli = project(&problem, &theta).linear;
    let mut model = template.clone_box();
    model.set_parameters(&problem.parameters(&theta, moduli.as_slice()));
    let errors: Vec<ModeError> = data
        .iter()
        .map(|d| ModeError {
            mode: d.mode,
            relative_rms: d.relative_rms_error(model.as_ref()),
            points: d.len(),
        })
        .collect();
    let mean_error = errors.iter().map(|e| e.relative_rms).sum::<f64>() / errors.len() as f64;
    Ok(FitResult {
        stability: drucker_check(model.as_ref(), data),
        model,
        errors,
        mean_error,
        starts,
    })
}

/// Fit each of `kinds` to `data` and rank them by mean error (best first).
pub fn fit_models(
    kinds: &[ModelKind],
    data: &[ModeData],
    opts: &FitOptions,
) -> Result<Vec<FitResult>, FitError> {
    let mut out = kinds
        .iter()
        .map(|k| fit_model(k.template().as_ref(), data, opts))
        .collect::<Result<Vec<_>, _>>()?;
    out.sort_by(|a, b| a.mean_error.total_cmp(&b.mean_error));
    Ok(out)
}
