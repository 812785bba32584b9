//! Eq. 18 as a two-degree-of-freedom system and its implicit Newmark integration.
//!
//! With X = [x1, x2] (x2 is the floating frame *relative* to the main frame):
//!
//! ```text
//! M = [[m1 + m2, m2], [m2, m2]]   C = diag(c1, c_dz)   K = diag(k1, k_ez)
//! M Ẍ + C Ẋ + K X + [0, n·F_rss(x2)] = [F0 cos ωt, 0]
//! ```
//!
//! Integration is the standard implicit Newmark scheme with average acceleration
//! (β = 1/4, γ = 1/2: unconditionally stable, no algorithmic damping) and Newton
//! iterations on the nonlinear spring force, whose tangent comes from
//! [`crate::spring::ShearSpring::trial`]. The paper's Eqs. 25–26 are a non-standard
//! explicit variant; we use the standard scheme and check convergence in dt instead.
//!
//! ## References
//! - N. M. Newmark, "A method of computation for structural dynamics", J. Eng. Mech.
//!   Div. ASCE 85 (1959) 67–94.
//! - T. J. R. Hughes, *The Finite Element Method*, Dover 2000, §9.1.

use crate::scenario::Scenario;
use crate::spring::{ShearSpring, SpringForce};

use super::LumpedError;

/// Newmark β (average acceleration).
const BETA: f64 = 0.25;
/// Newmark γ (average acceleration).
const GAMMA: f64 = 0.5;

/// State of the 2-DOF machine at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct State {
    /// Time, s.
    pub t_s: f64,
    /// Displacements [x1, x2], m.
    pub x: [f64; 2],
    /// Velocities, m/s.
    pub v: [f64; 2],
    /// Accelerations, m/s².
    pub a: [f64; 2],
}

/// The forces acting at the last committed step, N.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Forces {
    /// Exciter force F0 cos ωt on the main frame.
    pub exciter_n: f64,
    /// All shear springs together, by component.
    pub springs: SpringForce,
    /// Panel element k_ez·x2 + c_dz·ẋ2.
    pub panel_n: f64,
    /// Support springs k1·x1 + c1·ẋ1.
    pub support_n: f64,
}

/// The machine of Eq. 18 with its spring bank, ready to step.
#[derive(Debug, Clone)]
pub struct LumpedModel {
    m: [[f64; 2]; 2],
    c: [f64; 2],
    k: [f64; 2],
    n_springs: f64,
    spring: ShearSpring,
    f0_n: f64,
    omega_rad_s: f64,
    dt_s: f64,
    newton_tol_m: f64,
    max_iter: u32,
    state: State,
    forces: Forces,
    step: u64,
    /// The watchdog's bound on |x1| and |x2|, m
    /// ([`crate::watchdog::frame_displacement_bound_m`]).
    bound_m: f64,
    /// (cos ωt, sin ωt) at the current step, advanced by rotation.
    phase: (f64, f64),
    /// (cos ωh, sin ωh).
    rotation: (f64, f64),
}

/// The excitation phase is recomputed exactly every this many steps, bounding the
/// rounding drift of the rotation recurrence to about 1e-13.
const PHASE_RESYNC_STEPS: u64 = 1024;

impl LumpedModel {
    /// Build the model of a validated scenario, at rest.
    pub fn new(s: &Scenario) -> Result<Self, LumpedError> {
        let mc = &s.machine;
        let (m1, m2) = (mc.main_frame.mass_kg, mc.floating_frame.mass_kg);
        let (kz, cz) = if mc.panel.enabled {
            (mc.panel.stiffness_n_per_m, mc.panel.damping_n_s_per_m)
        } else {
            (0.0, 0.0)
        };
        let dt = s.dt_s();
        let spring = ShearSpring::new(
            &crate::engine::spring_params(&mc.shear_springs),
            dt,
            s.period_s(),
        )?;
        let mut model = Self {
            m: [[m1 + m2, m2], [m2, m2]],
            c: [mc.support.damping_n_s_per_m, cz],
            k: [mc.support.stiffness_n_per_m, kz],
            n_springs: mc.shear_springs.count as f64,
            spring,
            f0_n: mc.exciter.force_amplitude_n(),
            omega_rad_s: mc.exciter.omega_rad_s,
            dt_s: dt,
            newton_tol_m: s.solver.newton_tol_m,
            max_iter: s.solver.max_newton_iterations,
            state: State::default(),
            forces: Forces::default(),
            step: 0,
            bound_m: crate::watchdog::frame_displacement_bound_m(s.testbed.main_frame_size_m),
            phase: (1.0, 0.0),
            rotation: (
                (mc.exciter.omega_rad_s * dt).cos(),
                (mc.exciter.omega_rad_s * dt).sin(),
            ),
        };
        // Initial acceleration from M a = F(0) at rest.
        let f = [model.f0_n, 0.0];
        model.state.a = solve2(model.m, f);
        model.forces.exciter_n = model.f0_n;
        Ok(model)
    }

    /// The current state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The forces at the current state.
    pub fn forces(&self) -> &Forces {
        &self.forces
    }

    /// The shear spring (one of the bank).
    pub fn spring(&self) -> &ShearSpring {
        &self.spring
    }

    /// The time step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Advance one time step.
    pub fn step(&mut self) -> Result<(), LumpedError> {
        let h = self.dt_s;
        let s0 = self.state;
        let t = (self.step + 1) as f64 * h;
        let (c, s) = self.phase;
        let (rc, rs) = self.rotation;
        let phase = if (self.step + 1).is_multiple_of(PHASE_RESYNC_STEPS) {
            let (s, c) = (self.omega_rad_s * t).sin_cos();
            (c, s)
        } else {
            (c * rc - s * rs, s * rc + c * rs)
        };
        let fext = [self.f0_n * phase.0, 0.0];
        let a0 = 1.0 / (BETA * h * h);
        let a1 = GAMMA / (BETA * h);
        // a(x) = a0 (x − x_n) − p_i,  v(x) = a1 (x − x_n) − q_i
        let mut p = [0.0; 2];
        let mut q = [0.0; 2];
        for i in 0..2 {
            p[i] = s0.v[i] / (BETA * h) + (0.5 / BETA - 1.0) * s0.a[i];
            q[i] = (GAMMA / BETA - 1.0) * s0.v[i] + h * (GAMMA / (2.0 * BETA) - 1.0) * s0.a[i];
            q[i] = -q[i];
        }
        // Predictor: constant acceleration guess x = x_n + h v_n + h²/2 a_n.
        let mut x = [0.0; 2];
        for i in 0..2 {
            x[i] = s0.x[i] + h * s0.v[i] + 0.5 * h * h * s0.a[i];
        }
        let accel = |x: &[f64; 2], i: usize| a0 * (x[i] - s0.x[i]) - p[i];
        let veloc = |x: &[f64; 2], i: usize| a1 * (x[i] - s0.x[i]) + q[i];
        let mut converged = false;
        let mut last_dx = f64::INFINITY;
        for _ in 0..self.max_iter {
            let fs = self.spring.trial(x[1]);
            let a = [accel(&x, 0), accel(&x, 1)];
            let v = [veloc(&x, 0), veloc(&x, 1)];
            let mut r = [0.0; 2];
            for i in 0..2 {
                r[i] =
                    self.m[i][0] * a[0] + self.m[i][1] * a[1] + self.c[i] * v[i] + self.k[i] * x[i]
                        - fext[i];
            }
            r[1] += self.n_springs * fs.total_n();
            let mut j = [[0.0; 2]; 2];
            for i in 0..2 {
                for c in 0..2 {
                    j[i][c] = a0 * self.m[i][c];
                }
                j[i][i] += a1 * self.c[i] + self.k[i];
            }
            j[1][1] += self.n_springs * fs.tangent_n_per_m;
            let dx = solve2(j, [-r[0], -r[1]]);
            x[0] += dx[0];
            x[1] += dx[1];
            last_dx = dx[0].abs().max(dx[1].abs());
            if last_dx <= self.newton_tol_m * (1.0 + x[0].abs().max(x[1].abs()) / 1e-3) {
                converged = true;
                break;
            }
        }
        let bodies = [
            (x[0], "main frame", "x1 displacement (m)"),
            (
                x[1],
                "floating frame",
                "x2 displacement relative to the main frame (m)",
            ),
        ];
        for (value, body, quantity) in bodies {
            if let Some(d) = crate::watchdog::check_value(
                value,
                Some(self.bound_m),
                body,
                quantity,
                t,
                self.step + 1,
            ) {
                return Err(LumpedError::Diverged(d.with_hint(
                    "check masses, stiffnesses and the excitation, or reduce the time step \
                     (solver.steps_per_period)",
                )));
            }
        }
        if !converged {
            return Err(LumpedError::NewtonFailed {
                time_s: t,
                iterations: self.max_iter,
                correction_m: last_dx,
            });
        }
        let springs = self.spring.commit(x[1]);
        let a = [accel(&x, 0), accel(&x, 1)];
        let v = [veloc(&x, 0), veloc(&x, 1)];
        self.state = State { t_s: t, x, v, a };
        let n = self.n_springs;
        self.forces = Forces {
            exciter_n: fext[0],
            springs: SpringForce {
                elastic_n: n * springs.elastic_n,
                friction_n: n * springs.friction_n,
                viscous_n: n * springs.viscous_n,
                tangent_n_per_m: n * springs.tangent_n_per_m,
            },
            panel_n: self.k[1] * x[1] + self.c[1] * v[1],
            support_n: self.k[0] * x[0] + self.c[0] * v[0],
        };
        self.step += 1;
        self.phase = phase;
        Ok(())
    }
}

/// Solve the 2×2 system A·y = b.
fn solve2(a: [[f64; 2]; 2], b: [f64; 2]) -> [f64; 2] {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    [
        (b[0] * a[1][1] - a[0][1] * b[1]) / det,
        (a[0][0] * b[1] - a[1][0] * b[0]) / det,
    ]
}
