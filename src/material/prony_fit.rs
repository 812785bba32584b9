//! Least-squares fit of a Prony series (Eq. 7) to a relaxation curve g_R(t).
//!
//! Model of the data: g_R,data(t) ≈ c·g_R(t) with g_R from Eq. 7 and a free factor c
//! (≈ 1). Eq. 9 divides the record by F(0), a single reading that carries the full
//! noise of one sample (and in a real test the short loading ramp); letting the fit
//! estimate that level from all points stops a spurious fast term from absorbing the
//! error of F(0). c is reported. Residuals are c·g_R(t_k) − g_R,data(t_k); the error
//! reported is their RMS, in units of g_R.
//!
//! Given the relaxation times the model is linear in (c, c·g_i), so the fit is separable
//! and solved by [`super::least_squares`]: starts draw ln τ_i uniformly over
//! [t_min/2, 2·t_max] (seeded ChaCha8; t_min is the first positive time), the linear
//! part is solved exactly by least squares for any τ_i, and Levenberg–Marquardt refines
//! the ln τ_i of the best few starts on that projected residual (variable projection).
//! The terms are returned sorted by τ.
//!
//! ## References
//! - The paper, §2.2, Eqs. 7–9 and Table 2.
//! - Golub, G., Pereyra, V., Separable nonlinear least squares: the variable projection
//!   method and its applications, Inverse Problems 19 (2003) R1.
//! - Park, S.W., Schapery, R.A., Methods of interconversion between linear viscoelastic
//!   material functions, Int. J. Solids Struct. 36 (1999) 1653.

use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::data::RelaxationCurve;
use super::error::FitError;
use super::fit::FitOptions;
use super::least_squares::{LmOptions, Separable, SeparableFit, fit_separable, project};
use super::prony::PronySeries;
use super::spec::PronyTerm;

/// A fitted Prony series with its error.
#[derive(Debug, Clone, PartialEq)]
pub struct PronyFit {
    /// The series, terms sorted by τ.
    pub series: PronySeries,
    /// RMS of c·g_R(model) − g_R(data).
    pub rms_error: f64,
    /// Largest |c·g_R(model) − g_R(data)|.
    pub max_abs_error: f64,
    /// Fitted level c of the data relative to its t = 0 reading (see the module doc).
    pub amplitude: f64,
}

/// The Prony fit as a separable problem: θ_i = ln τ_i; linear parameters (c, c·g_i)
/// with A(θ) = [1, −(1 − e^(−t/τ_i))…], since c·g_R(t) = c − Σ (c·g_i)(1 − e^(−t/τ_i)).
struct Problem<'a> {
    t: &'a [f64],
    g: DVector<f64>,
}

impl Problem<'_> {
    /// The series and level c for relaxation times ln τ = `theta` and linear
    /// parameters `linear` = (c, c·g_i).
    fn series(theta: &[f64], linear: &[f64]) -> (PronySeries, f64) {
        let c = linear[0];
        let terms = theta
            .iter()
            .zip(&linear[1..])
            .map(|(&ln_tau, &cg)| PronyTerm {
                g: cg / c,
                tau_s: ln_tau.exp(),
            })
            .collect();
        (PronySeries::new(terms), c)
    }
    /// c·g_R(t_k) − g_R,data(t_k).
    fn residuals(&self, series: &PronySeries, c: f64) -> DVector<f64> {
        DVector::from_iterator(
            self.t.len(),
            self.t
                .iter()
                .zip(self.g.iter())
                .map(|(&t, &g)| c * series.g_r(t) - g),
        )
    }
}

impl Separable for Problem<'_> {
    fn targets(&self) -> &DVector<f64> {
        &self.g
    }
    fn basis(&self, theta: &[f64]) -> DMatrix<f64> {
        DMatrix::from_fn(self.t.len(), theta.len() + 1, |r, c| {
            if c == 0 {
                1.0
            } else {
                -(1.0 - (-self.t[r] / theta[c - 1].exp()).exp())
            }
        })
    }
}

/// Fit a `terms`-term Prony series to `curve`.
pub fn fit_prony(
    curve: &RelaxationCurve,
    terms: usize,
    opts: &FitOptions,
) -> Result<PronyFit, FitError> {
    let n = curve.time_s.len();
    if n < 2 * terms + 1 {
        return Err(FitError::TooFewPoints {
            files: curve.file.display().to_string(),
            points: n,
            model: format!("prony{terms}"),
            parameters: 2 * terms + 1,
        });
    }
    let p = Problem {
        t: &curve.time_s,
        g: DVector::from_column_slice(&curve.g_r),
    };
    let t_max = curve
        .time_s
        .last()
        .copied()
        .unwrap_or(1.0)
        .max(f64::MIN_POSITIVE);
    let t_min = curve
        .time_s
        .iter()
        .copied()
        .find(|&t| t > 0.0)
        .unwrap_or(t_max);
    let (lo, hi) = ((0.5 * t_min).ln(), (2.0 * t_max).ln());
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let mut cands: Vec<(f64, Vec<f64>)> = (0..opts.draws_per_parameter * terms)
        .map(|_| {
            let theta: Vec<f64> = (0..terms).map(|_| rng.random_range(lo..hi)).collect();
            (project(&p, &theta).cost, theta)
        })
        .collect();
    cands.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best: Option<(f64, SeparableFit)> = None;
    for (_, theta0) in cands.into_iter().take(opts.polish.max(1)) {
        let fit = fit_separable(&p, &theta0, &LmOptions::default());
        let cost = fit.projection.cost;
        if cost.is_finite() && best.as_ref().is_none_or(|b| cost < b.0) {
            best = Some((cost, fit));
        }
    }
    let (_, fit) = best.ok_or_else(|| FitError::NoConvergence {
        model: format!("prony{terms}"),
    })?;
    let (series, amplitude) =
        Problem::series(fit.nonlinear.as_slice(), fit.projection.linear.as_slice());
    let r = p.residuals(&series, amplitude);
    Ok(PronyFit {
        series: series.sorted(),
        rms_error: (r.norm_squared() / n as f64).sqrt(),
        max_abs_error: r.amax(),
        amplitude,
    })
}

/// Fit each order in `orders` and pick the recommended one: the lowest order whose RMS
/// error is within [`ORDER_TOLERANCE`] of the best (more terms that do not improve the
/// fit are not worth their cost, as the paper argues for N = 2).
pub fn fit_prony_orders(
    curve: &RelaxationCurve,
    orders: std::ops::RangeInclusive<usize>,
    opts: &FitOptions,
) -> Result<(Vec<PronyFit>, usize), FitError> {
    let fits = orders
        .map(|n| fit_prony(curve, n, opts))
        .collect::<Result<Vec<_>, _>>()?;
    let best = fits
        .iter()
        .map(|f| f.rms_error)
        .fold(f64::INFINITY, f64::min);
    let pick = fits
        .iter()
        .position(|f| f.rms_error <= ORDER_TOLERANCE * best)
        .unwrap_or(0);
    Ok((fits, pick))
}

/// The recommended Prony order is the lowest whose RMS error is at most this factor
/// times the best error over the fitted orders (see [`fit_prony_orders`]).
pub const ORDER_TOLERANCE: f64 = 1.05;
