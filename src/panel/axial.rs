//! [`AxialSolve`]: the chain's axial tensions for the coming step, solved implicitly
//! (backward Euler) by us instead of by rapier's iterative joint solver.
//!
//! The links are far stiffer along the panel than anything else in the deck: a 20 mm
//! link of the taut panel has k ≈ 5e5 N/m on a 15 g segment, so the chain's highest
//! axial mode is ω ≈ 1.1e4 rad/s, ω·dt ≈ 2.3 at dt = 2e-4 s. Rapier's projected
//! Gauss–Seidel passes a change of tension one or two links per pass, so with joint
//! motors the chain's stiffness seen by the clamps depended on the deck's solver
//! substeps (2 substeps: x1 +8 %, 4: +0.3 %, docs/machine.md). Here the axial problem
//! of the whole chain is one tridiagonal system, solved exactly every step:
//!
//! ```text
//! T_j' = T_j + κ_j (u_j' − u_{j−1}'),       κ_j = k_j·dt + c_j
//! m_i (u_i' − u_i) = dt (T_{i+1}' − T_i')
//! ```
//!
//! with T_j, k_j the link law's tension and tangent at the step's start (Prony
//! included), c_j the numerical damping, u_i the segments' x velocities and
//! u_{−1}', u_N' the clamps' (prescribed). `PanelChain` has each link's axial motor
//! apply its T_j' during the step; contacts and the locked joint axes act on top of
//! them inside rapier.
//!
//! Stability: for one segment of mass m on a link of stiffness k, whose true inertia
//! is M ≥ m (particles resting on it add to it), the scheme is
//! M (u' − u) = −dt·k·m/(m + k dt²)·(x + dt u), with amplification determinant
//! 1 − b, b = (m/M)·k dt²/(m + k dt²) ∈ [0, 1): stable and damped for any k and dt.
//! The quasi-static tension (equilibrium) is the law's, exactly.
//!
//! ## References
//! - Press, W.H. et al., *Numerical Recipes*, 3rd ed., §2.4 (tridiagonal systems).
//! - Hairer, E., Wanner, G., *Solving Ordinary Differential Equations II*, 1996, §IV.3
//!   (linearly implicit Euler on stiff systems).

/// The chain's state at the start of a step, as the axial solve needs it.
#[derive(Debug, Clone, Copy)]
pub struct AxialStep<'a> {
    /// Time step, s.
    pub dt_s: f64,
    /// Mass of each of the N segments, kg.
    pub mass_kg: &'a [f64],
    /// x velocity of each segment, m/s.
    pub velocity_m_s: &'a [f64],
    /// Tension of each of the N + 1 links at the step's start, N.
    pub tension_n: &'a [f64],
    /// Implicit stiffness κ = k·dt + c of each link, N·s/m.
    pub kappa_n_s_per_m: &'a [f64],
    /// x velocities of clamp A and clamp B over the step, m/s.
    pub clamp_velocity_m_s: (f64, f64),
}

/// Workspace of the tridiagonal solve (reused every step).
#[derive(Debug, Clone, Default)]
pub struct AxialSolve {
    diag: Vec<f64>,
    upper: Vec<f64>,
    rhs: Vec<f64>,
    velocity: Vec<f64>,
    tension: Vec<f64>,
}

impl AxialSolve {
    /// The end-of-step tensions T_j' of the N + 1 links, N.
    pub fn tensions(&mut self, step: &AxialStep) -> &[f64] {
        let AxialStep {
            dt_s,
            mass_kg,
            velocity_m_s,
            tension_n,
            kappa_n_s_per_m,
            clamp_velocity_m_s,
        } = *step;
        let n = mass_kg.len();
        assert_eq!(velocity_m_s.len(), n);
        assert_eq!(tension_n.len(), n + 1);
        assert_eq!(kappa_n_s_per_m.len(), n + 1);
        let (ua, ub) = clamp_velocity_m_s;
        // Row i: (m_i + dt κ_i + dt κ_{i+1}) u_i − dt κ_i u_{i−1} − dt κ_{i+1} u_{i+1}
        //        = m_i u_i⁰ + dt (T_{i+1} − T_i), clamp terms on the right.
        self.diag.clear();
        self.upper.clear();
        self.rhs.clear();
        for i in 0..n {
            let (kl, kr) = (dt_s * kappa_n_s_per_m[i], dt_s * kappa_n_s_per_m[i + 1]);
            let mut r = mass_kg[i] * velocity_m_s[i] + dt_s * (tension_n[i + 1] - tension_n[i]);
            if i == 0 {
                r += kl * ua;
            }
            if i == n - 1 {
                r += kr * ub;
            }
            self.diag.push(mass_kg[i] + kl + kr);
            self.upper.push(-kr);
            self.rhs.push(r);
        }
        // Thomas algorithm: the matrix is symmetric and strictly diagonally dominant
        // (m_i > 0), so no pivoting is needed.
        for i in 1..n {
            let w = self.upper[i - 1] / self.diag[i - 1];
            self.diag[i] -= w * self.upper[i - 1];
            self.rhs[i] -= w * self.rhs[i - 1];
        }
        let u = &mut self.velocity;
        u.clear();
        u.resize(n, 0.0);
        for i in (0..n).rev() {
            let next = if i + 1 < n { u[i + 1] } else { 0.0 };
            u[i] = (self.rhs[i] - self.upper[i] * next) / self.diag[i];
        }
        self.tension.clear();
        for j in 0..=n {
            let left = if j == 0 { ua } else { u[j - 1] };
            let right = if j == n { ub } else { u[j] };
            self.tension
                .push(tension_n[j] + kappa_n_s_per_m[j] * (right - left));
        }
        &self.tension
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tensions satisfy every segment's implicit momentum balance and the links'
    /// linearised law (checked by substituting the velocities they imply).
    #[test]
    fn tensions_solve_the_implicit_step() {
        let n = 6;
        let dt = 2e-4;
        let m: Vec<f64> = (0..n).map(|i| 0.01 + 0.002 * i as f64).collect();
        let u: Vec<f64> = (0..n).map(|i| 0.1 * (i as f64 - 2.5)).collect();
        let t: Vec<f64> = (0..=n).map(|j| 400.0 + 10.0 * j as f64).collect();
        let kappa: Vec<f64> = (0..=n).map(|j| 5e5 * dt + 3.0 + j as f64).collect();
        let (ua, ub) = (0.2, -0.3);
        let mut solve = AxialSolve::default();
        let out = solve.tensions(&AxialStep {
            dt_s: dt,
            mass_kg: &m,
            velocity_m_s: &u,
            tension_n: &t,
            kappa_n_s_per_m: &kappa,
            clamp_velocity_m_s: (ua, ub),
        });
        let new_u: Vec<f64> = (0..n)
            .map(|i| u[i] + dt / m[i] * (out[i + 1] - out[i]))
            .collect();
        for j in 0..=n {
            let left = if j == 0 { ua } else { new_u[j - 1] };
            let right = if j == n { ub } else { new_u[j] };
            let want = t[j] + kappa[j] * (right - left);
            assert!((out[j] - want).abs() < 1e-9 * want.abs(), "{j}");
        }
    }

    /// At rest with equal tensions and still clamps nothing changes: the static
    /// tension passes through unchanged.
    #[test]
    fn uniform_tension_at_rest_is_kept() {
        let n = 16;
        let mut solve = AxialSolve::default();
        let out = solve.tensions(&AxialStep {
            dt_s: 1e-4,
            mass_kg: &vec![0.015; n],
            velocity_m_s: &vec![0.0; n],
            tension_n: &vec![450.0; n + 1],
            kappa_n_s_per_m: &vec![60.0; n + 1],
            clamp_velocity_m_s: (0.0, 0.0),
        });
        assert!(out.iter().all(|t| (t - 450.0).abs() < 1e-9));
    }
}
