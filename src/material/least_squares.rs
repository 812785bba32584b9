//! The least-squares solver of both material fits: variable projection over
//! Levenberg–Marquardt.
//!
//! Both fits are *separable*: the model is linear in some parameters c (the
//! hyperelastic moduli; the Prony level and weights) and non-linear in the others θ
//! (Ogden exponents, the Arruda–Boyce locking stretch; the relaxation times), so the
//! residuals have the form
//!
//! ```text
//! r(θ, c) = A(θ)·c − b          (A: rows × linear parameters, b: the data)
//! ```
//!
//! **Variable projection** ([`project`]): for fixed θ the best c solves a linear
//! least-squares problem exactly, c(θ) = A(θ)⁺·b (SVD), which leaves the projected
//! residual r(θ) = A(θ)·c(θ) − b in the non-linear parameters only — fewer unknowns,
//! and no search along the directions a linear solve settles exactly (Golub & Pereyra
//! 1973, 2003). [`fit_separable`] minimises ‖r(θ)‖² over θ with
//! [`levenberg_marquardt`], whose Jacobian is the central difference of the projected
//! residual (c re-solved at every evaluation: the Jacobian variable projection needs).
//!
//! **Levenberg–Marquardt** ([`levenberg_marquardt`]): each step h solves the damped
//! linear least-squares problem
//!
//! ```text
//! min ‖J·h + r‖² + μ‖D·h‖²,   i.e.  [J; √μ·D]·h = [−r; 0]   (by QR, not normal equations)
//! ```
//!
//! with D = diag of the Jacobian's column norms, kept at their running maximum
//! (Marquardt's scaling as in Moré's MINPACK implementation; a zero column counts as 1),
//! which makes the step independent of how the parameters are scaled. A step is taken
//! when it lowers the cost; the damping μ follows the gain ratio
//! ρ = (actual reduction)/(reduction predicted by the linear model): after a taken step
//! μ ← μ·max(1/3, 1 − (2ρ − 1)³), after a refused one μ ← μ·ν, ν ← 2ν (Nielsen 1999).
//! It stops when the scaled gradient (the cosine between r and each column of J) falls
//! below [`LmOptions::gradient_tol`], the step below [`LmOptions::step_tol`] relative to
//! x, a taken step lowers the cost by less than [`LmOptions::cost_tol`] relatively, no
//! damping finds a lower cost, or after [`LmOptions::max_iterations`] steps tried.
//! Non-finite residuals count as an infinite cost, so such a step is refused.
//!
//! ## References
//! - Golub, G.H., Pereyra, V., The differentiation of pseudo-inverses and nonlinear least
//!   squares problems whose variables separate, SIAM J. Numer. Anal. 10 (1973) 413.
//! - Golub, G., Pereyra, V., Separable nonlinear least squares: the variable projection
//!   method and its applications, Inverse Problems 19 (2003) R1.
//! - Moré, J.J., The Levenberg–Marquardt algorithm: implementation and theory, Lecture
//!   Notes in Mathematics 630 (1978) 105.
//! - Nielsen, H.B., Damping parameter in Marquardt's method, IMM-REP-1999-05, Technical
//!   University of Denmark (1999); Madsen, K., Nielsen, H.B., Tingleff, O., Methods for
//!   non-linear least squares problems, 2nd ed., DTU (2004), §3.2.

use nalgebra::{DMatrix, DVector};

/// Singular values of A(θ) below this are treated as zero in the linear solve (the
/// columns of both fits' A are normalised to order 1).
pub const SVD_EPS: f64 = 1e-12;
/// Relative step of the central-difference Jacobian: h_k = this · max(|θ_k|, 1).
pub const FD_STEP_REL: f64 = 1e-6;
/// Initial damping μ, relative to the scaled problem (D as above).
const INITIAL_DAMPING: f64 = 1e-3;
/// Damping beyond which no step can lower the cost any more.
const MAX_DAMPING: f64 = 1e30;

/// Stopping rules of [`levenberg_marquardt`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LmOptions {
    /// Steps tried (taken or refused) before giving up.
    pub max_iterations: usize,
    /// Stop when max_k |J_kᵀ r| / (‖J_k‖·‖r‖) is at most this.
    pub gradient_tol: f64,
    /// Stop when ‖h‖ ≤ this · (‖x‖ + this).
    pub step_tol: f64,
    /// Stop when a taken step lowers the cost by at most this fraction.
    pub cost_tol: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            gradient_tol: 1e-12,
            step_tol: 1e-10,
            cost_tol: 1e-14,
        }
    }
}

/// Why [`levenberg_marquardt`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The scaled gradient is below [`LmOptions::gradient_tol`] (or the cost is 0).
    Gradient,
    /// The step is below [`LmOptions::step_tol`].
    Step,
    /// A taken step lowered the cost by less than [`LmOptions::cost_tol`].
    Cost,
    /// No damping found a lower cost.
    Damping,
    /// [`LmOptions::max_iterations`] steps were tried.
    Iterations,
    /// The starting point has a non-finite cost.
    NonFiniteStart,
}

/// Result of [`levenberg_marquardt`].
#[derive(Debug, Clone, PartialEq)]
pub struct LmResult {
    /// The best point found.
    pub x: DVector<f64>,
    /// Its cost ‖r(x)‖² (infinite when the start was not finite).
    pub cost: f64,
    /// Steps tried.
    pub iterations: usize,
    /// Why it stopped.
    pub termination: Termination,
}

/// ‖r‖², or infinity when any residual is not finite.
fn cost_of(r: &DVector<f64>) -> f64 {
    let c = r.norm_squared();
    if c.is_finite() { c } else { f64::INFINITY }
}

/// The Jacobian of `f` at `x` by central differences (step [`FD_STEP_REL`]).
pub fn central_difference_jacobian(
    f: &mut impl FnMut(&DVector<f64>) -> DVector<f64>,
    x: &DVector<f64>,
    rows: usize,
) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(rows, x.len());
    let mut xp = x.clone();
    for k in 0..x.len() {
        let h = FD_STEP_REL * x[k].abs().max(1.0);
        xp[k] = x[k] + h;
        let plus = f(&xp);
        xp[k] = x[k] - h;
        let minus = f(&xp);
        xp[k] = x[k];
        j.set_column(k, &((plus - minus) / (2.0 * h)));
    }
    j
}

/// The solution h of the damped problem [J; √μ·D]·h = [−r; 0] (least squares, by QR).
fn damped_step(j: &DMatrix<f64>, r: &DVector<f64>, d: &DVector<f64>, mu: f64) -> DVector<f64> {
    let (m, n) = j.shape();
    let mut aug = DMatrix::zeros(m + n, n);
    aug.view_mut((0, 0), (m, n)).copy_from(j);
    for k in 0..n {
        aug[(m + k, k)] = mu.sqrt() * d[k];
    }
    let mut rhs = DVector::zeros(m + n);
    rhs.rows_mut(0, m).copy_from(&(-r));
    let qr = aug.qr();
    let qtb = qr.q().transpose() * rhs;
    qr.r()
        .solve_upper_triangular(&qtb)
        .unwrap_or_else(|| DVector::from_element(n, f64::NAN))
}

/// Minimise ‖f(x)‖² from `x0` (see the module doc). `f` returns the residuals (any
/// non-finite entry makes the point unacceptable), `jacobian` their Jacobian at x.
pub fn levenberg_marquardt(
    x0: DVector<f64>,
    mut f: impl FnMut(&DVector<f64>) -> DVector<f64>,
    mut jacobian: impl FnMut(&DVector<f64>) -> DMatrix<f64>,
    opts: &LmOptions,
) -> LmResult {
    let mut x = x0;
    let mut r = f(&x);
    let mut cost = cost_of(&r);
    let done = |x, cost, iterations, termination| LmResult {
        x,
        cost,
        iterations,
        termination,
    };
    if !cost.is_finite() {
        return done(x, cost, 0, Termination::NonFiniteStart);
    }
    if x.is_empty() {
        return done(x, cost, 0, Termination::Gradient);
    }
    let mut j = jacobian(&x);
    let mut d = DVector::from_fn(x.len(), |k, _| {
        let n = j.column(k).norm();
        if n > 0.0 && n.is_finite() { n } else { 1.0 }
    });
    let (mut mu, mut nu) = (INITIAL_DAMPING, 2.0);
    for iteration in 0..opts.max_iterations {
        let g = j.tr_mul(&r);
        let r_norm = cost.sqrt();
        let cosine = (0..x.len())
            .map(|k| g[k].abs() / (d[k] * r_norm))
            .fold(0.0, f64::max);
        if cost == 0.0 || cosine <= opts.gradient_tol {
            return done(x, cost, iteration, Termination::Gradient);
        }
        let h = damped_step(&j, &r, &d, mu);
        if h.iter().all(|v| v.is_finite()) {
            if h.norm() <= opts.step_tol * (x.norm() + opts.step_tol) {
                return done(x, cost, iteration, Termination::Step);
            }
            let x_new = &x + &h;
            let r_new = f(&x_new);
            let cost_new = cost_of(&r_new);
            let predicted = cost - (&r + &j * &h).norm_squared();
            let rho = (cost - cost_new) / predicted;
            if predicted > 0.0 && cost_new < cost && rho > 0.0 {
                let relative_drop = (cost - cost_new) / cost;
                (x, r, cost) = (x_new, r_new, cost_new);
                mu *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                nu = 2.0;
                if relative_drop <= opts.cost_tol {
                    return done(x, cost, iteration + 1, Termination::Cost);
                }
                j = jacobian(&x);
                for k in 0..x.len() {
                    let n = j.column(k).norm();
                    if n.is_finite() {
                        d[k] = d[k].max(n);
                    }
                }
                continue;
            }
        }
        mu *= nu;
        nu *= 2.0;
        if mu > MAX_DAMPING {
            return done(x, cost, iteration + 1, Termination::Damping);
        }
    }
    done(x, cost, opts.max_iterations, Termination::Iterations)
}

/// A separable least-squares problem r(θ, c) = A(θ)·c − b (see the module doc).
pub trait Separable {
    /// The data b, one entry per residual.
    fn targets(&self) -> &DVector<f64>;
    /// The basis A(θ): one row per residual, one column per linear parameter.
    fn basis(&self, theta: &[f64]) -> DMatrix<f64>;
}

/// The linear parameters and residuals at fixed non-linear parameters θ.
#[derive(Debug, Clone, PartialEq)]
pub struct Projection {
    /// The best linear parameters c(θ) = A(θ)⁺·b.
    pub linear: DVector<f64>,
    /// The projected residuals A(θ)·c(θ) − b.
    pub residuals: DVector<f64>,
    /// ‖residuals‖², or infinity when A(θ) or the solve is not finite.
    pub cost: f64,
}

/// Solve the linear parameters of `problem` at `theta` (variable projection).
pub fn project(problem: &impl Separable, theta: &[f64]) -> Projection {
    let a = problem.basis(theta);
    let b = problem.targets();
    let failed = || Projection {
        linear: DVector::from_element(a.ncols(), f64::NAN),
        residuals: DVector::from_element(b.len(), f64::NAN),
        cost: f64::INFINITY,
    };
    if a.iter().any(|v| !v.is_finite()) {
        return failed();
    }
    let Ok(c) = a.clone().svd(true, true).solve(b, SVD_EPS) else {
        return failed();
    };
    let residuals = &a * &c - b;
    Projection {
        cost: cost_of(&residuals),
        linear: c,
        residuals,
    }
}

/// A minimised separable problem: the non-linear parameters and their projection.
#[derive(Debug, Clone, PartialEq)]
pub struct SeparableFit {
    /// The non-linear parameters θ.
    pub nonlinear: DVector<f64>,
    /// The linear parameters, residuals and cost at θ.
    pub projection: Projection,
    /// Levenberg–Marquardt's report on θ.
    pub report: LmResult,
}

/// Minimise the projected cost of `problem` over θ from `theta0` (see the module doc).
pub fn fit_separable(problem: &impl Separable, theta0: &[f64], opts: &LmOptions) -> SeparableFit {
    let rows = problem.targets().len();
    let mut residuals = |theta: &DVector<f64>| project(problem, theta.as_slice()).residuals;
    let report = levenberg_marquardt(
        DVector::from_column_slice(theta0),
        |theta| project(problem, theta.as_slice()).residuals,
        |theta| central_difference_jacobian(&mut residuals, theta, rows),
        opts,
    );
    SeparableFit {
        projection: project(problem, report.x.as_slice()),
        nonlinear: report.x.clone(),
        report,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y = c0 + c1·e^(−t/τ): linear in (c0, c1), non-linear in θ = ln τ.
    struct Decay {
        t: Vec<f64>,
        y: DVector<f64>,
    }

    impl Decay {
        fn new(c0: f64, c1: f64, tau: f64, noise: &[f64]) -> Self {
            let t: Vec<f64> = (0..noise.len()).map(|i| 0.25 * i as f64).collect();
            let y = DVector::from_iterator(
                t.len(),
                t.iter()
                    .zip(noise)
                    .map(|(&t, e)| c0 + c1 * (-t / tau).exp() + e),
            );
            Self { t, y }
        }
    }

    impl Separable for Decay {
        fn targets(&self) -> &DVector<f64> {
            &self.y
        }
        fn basis(&self, theta: &[f64]) -> DMatrix<f64> {
            let tau = theta[0].exp();
            DMatrix::from_fn(self.t.len(), 2, |r, c| {
                if c == 0 {
                    1.0
                } else {
                    (-self.t[r] / tau).exp()
                }
            })
        }
    }

    #[test]
    fn variable_projection_recovers_an_exact_decay() {
        let p = Decay::new(0.5, 2.0, 1.7, &[0.0; 40]);
        let fit = fit_separable(&p, &[0.0], &LmOptions::default());
        assert!((fit.nonlinear[0].exp() - 1.7).abs() < 1e-8, "{fit:?}");
        assert!((fit.projection.linear[0] - 0.5).abs() < 1e-9);
        assert!((fit.projection.linear[1] - 2.0).abs() < 1e-9);
        assert!(fit.projection.cost < 1e-20);
    }

    #[test]
    fn noisy_fit_is_stationary_in_every_parameter() {
        // With noise the minimum has a residual; at the minimum the cost cannot be
        // lowered by moving τ either way, and the linear part is the exact LS solution.
        let noise: Vec<f64> = (0..40)
            .map(|i| 0.01 * ((i * 7919) % 13) as f64 - 0.06)
            .collect();
        let p = Decay::new(0.5, 2.0, 1.7, &noise);
        let fit = fit_separable(&p, &[1.0], &LmOptions::default());
        let c = fit.projection.cost;
        assert!(c > 1e-4, "the noise cannot be fitted away: {c}");
        for dt in [1e-4, -1e-4] {
            let moved = project(&p, &[fit.nonlinear[0] + dt]).cost;
            assert!(moved > c, "cost {c} lowered to {moved} by d ln τ = {dt}");
        }
    }

    #[test]
    fn rosenbrock_is_minimised_from_the_classic_start() {
        // r = (10 (y − x²), 1 − x): the minimum is (1, 1) at zero cost.
        let f = |x: &DVector<f64>| DVector::from_vec(vec![10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]]);
        let jac =
            |x: &DVector<f64>| DMatrix::from_row_slice(2, 2, &[-20.0 * x[0], 10.0, -1.0, 0.0]);
        let r = levenberg_marquardt(
            DVector::from_vec(vec![-1.2, 1.0]),
            f,
            jac,
            &LmOptions::default(),
        );
        assert!(
            (r.x[0] - 1.0).abs() < 1e-9 && (r.x[1] - 1.0).abs() < 1e-9,
            "{r:?}"
        );
        assert!(r.cost < 1e-20);
    }

    #[test]
    fn a_non_finite_start_is_reported_not_searched() {
        let r = levenberg_marquardt(
            DVector::from_vec(vec![0.0]),
            |_| DVector::from_vec(vec![f64::NAN]),
            |_| DMatrix::zeros(1, 1),
            &LmOptions::default(),
        );
        assert_eq!(r.termination, Termination::NonFiniteStart);
        assert_eq!(r.iterations, 0);
    }

    #[test]
    fn steps_into_non_finite_residuals_are_refused() {
        // The residual is NaN for x > 2; the minimum of (x − 3)² restricted to x ≤ 2 is
        // at the wall, and every point the solver accepts is finite.
        let f = |x: &DVector<f64>| {
            DVector::from_vec(vec![if x[0] > 2.0 { f64::NAN } else { x[0] - 3.0 }])
        };
        let r = levenberg_marquardt(
            DVector::from_vec(vec![0.0]),
            f,
            |_| DMatrix::from_element(1, 1, 1.0),
            &LmOptions::default(),
        );
        assert!(r.cost.is_finite() && r.x[0] <= 2.0 && r.x[0] > 1.9, "{r:?}");
    }

    #[test]
    fn central_differences_match_an_analytic_jacobian() {
        let mut f = |x: &DVector<f64>| DVector::from_vec(vec![x[0].sin() * x[1], x[1].exp()]);
        let x = DVector::from_vec(vec![0.7, -0.3]);
        let j = central_difference_jacobian(&mut f, &x, 2);
        let exact =
            DMatrix::from_row_slice(2, 2, &[x[0].cos() * x[1], x[0].sin(), 0.0, x[1].exp()]);
        assert!((j - exact).amax() < 1e-9);
    }
}
