//! The rubber shear spring (RSS) of §3.5, one implementation for every engine.
//!
//! One spring's force on a relative displacement x (x2 in Eq. 18) is
//!
//! ```text
//! F = F_e + F_f + F_v,   F_e = k_e(x0)·x,   F_f = Berg friction (Eqs. 19–21),
//! F_v = b·D^α x (Eqs. 22–23)
//! ```
//!
//! where x0 is the amplitude of the current hysteresis loop. [`ShearSpring`] is an
//! object with state: [`ShearSpring::trial`] gives force and tangent at a trial
//! displacement without changing anything (Newton iterations of an implicit solver,
//! or the explicit force of the testbed), [`ShearSpring::commit`] accepts the step.
//! The time step is fixed at construction (the fractional memory is sampled on it).
//!
//! The spring takes its own parameter type, [`SpringParams`]; the engines build it from
//! a scenario's `machine.shear_springs` with [`crate::engine::spring_params`].
//!
//! ## x0 policy
//! [`X0Rule::PreviousPeriod`]: x0 is half the peak-to-peak of x over the previous
//! excitation period, held constant within a period and clamped to a range where the
//! Table 3 polynomials stay physical. [`X0Rule::Fixed`]: a constant x0.

pub mod berg;
pub mod fractional;
pub mod polynomial;

pub use berg::BergFriction;
pub use fractional::FractionalDerivative;

/// How x0, the loop amplitude the polynomials are evaluated at, is found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum X0Rule {
    /// Half the peak-to-peak deflection over the previous excitation period, held within
    /// a period and clamped to `[min_mm, max_mm]`; `initial_mm` in the first period.
    PreviousPeriod {
        /// Lower clamp, mm.
        min_mm: f64,
        /// Upper clamp, mm.
        max_mm: f64,
        /// x0 during the first period, mm.
        initial_mm: f64,
    },
    /// A constant x0, mm.
    Fixed {
        /// The loop amplitude, mm.
        x0_mm: f64,
    },
}

/// How D^α is evaluated (see [`FractionalDerivative`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FractionalScheme {
    /// Grünwald–Letnikov with the full memory.
    GrunwaldLetnikov,
    /// A short exact window plus a sum-of-exponentials tail.
    SumOfExponentials,
}

/// Berg friction's amplitude-dependent parameters (Eqs. 19–21), in the paper's units.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionParams {
    /// F_fmax(x0) in N, x0 in mm: polynomial coefficients, constant term first.
    pub max_force_poly_n: Vec<f64>,
    /// a2(x0) in mm, x0 in mm: polynomial coefficients, constant term first.
    pub a2_poly_mm: Vec<f64>,
}

/// The fractional viscoelastic force F_v = b·D^α x (Eq. 22).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViscousParams {
    /// α, 0 < α < 1.
    pub alpha: f64,
    /// b in N·s^α/mm (the paper's unit; converted to SI inside).
    pub coefficient_n_s_alpha_per_mm: f64,
    /// The evaluation scheme.
    pub scheme: FractionalScheme,
}

/// One spring's parameters, the spring's own type: the Table 3 polynomials in the
/// paper's millimetre/newton form (converted to SI inside, by [`polynomial`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SpringParams {
    /// k_e(x0) in N/mm, x0 in mm: polynomial coefficients, constant term first.
    pub elastic_poly: Vec<f64>,
    /// Factor on k_e.
    pub stiffness_scale: f64,
    /// Berg friction, if applied.
    pub friction: Option<FrictionParams>,
    /// The fractional viscoelastic force, if applied.
    pub viscous: Option<ViscousParams>,
    /// The x0 rule.
    pub x0: X0Rule,
}

/// Errors constructing a spring from scenario values.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SpringError {
    /// A Table 3 polynomial gives a non-physical value inside the x0 range.
    #[error(
        "machine.shear_springs.{field} is {value:.4} at x0 = {x0_mm:.3} mm; it must be positive over the x0 range (raise x0_policy min_mm or fix the polynomial)"
    )]
    NonPhysical {
        /// Field of the polynomial.
        field: &'static str,
        /// The value there.
        value: f64,
        /// The x0 in mm.
        x0_mm: f64,
    },
}

/// The force of one spring at a displacement, by component.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SpringForce {
    /// Elastic force k_e·x, N.
    pub elastic_n: f64,
    /// Friction force, N.
    pub friction_n: f64,
    /// Viscoelastic force b·D^α x, N.
    pub viscous_n: f64,
    /// ∂F/∂x of the total, N/m.
    pub tangent_n_per_m: f64,
}

impl SpringForce {
    /// Total force, N.
    pub fn total_n(&self) -> f64 {
        self.elastic_n + self.friction_n + self.viscous_n
    }
}

#[derive(Debug, Clone)]
struct AmplitudeTracker {
    period_s: f64,
    dt_s: f64,
    step: u64,
    window: u64,
    /// First step of the next excitation period.
    next_boundary: u64,
    min_x: f64,
    max_x: f64,
    clamp_m: (f64, f64),
}

/// The first step at or after the start of excitation period `k`.
fn boundary_step(k: u64, period_s: f64, dt_s: f64) -> u64 {
    ((k as f64 * period_s) / dt_s - 1e-9).ceil() as u64
}

/// One rubber shear spring with its friction memory and fractional history.
#[derive(Debug, Clone)]
pub struct ShearSpring {
    elastic_poly: Vec<f64>,
    stiffness_scale: f64,
    friction_polys: Option<(Vec<f64>, Vec<f64>)>,
    friction: Option<BergFriction>,
    viscous: Option<(f64, FractionalDerivative)>,
    tracker: Option<AmplitudeTracker>,
    x0_m: f64,
    k_e_n_per_m: f64,
}

impl ShearSpring {
    /// A spring at rest with parameters `cfg`, stepped with `dt_s`; `period_s` is the
    /// excitation period the x0 rule measures loops over.
    pub fn new(cfg: &SpringParams, dt_s: f64, period_s: f64) -> Result<Self, SpringError> {
        let mm = polynomial::MM_PER_M;
        let (x0_m, tracker) = match cfg.x0 {
            X0Rule::Fixed { x0_mm } => (x0_mm / mm, None),
            X0Rule::PreviousPeriod {
                min_mm,
                max_mm,
                initial_mm,
            } => (
                initial_mm / mm,
                Some(AmplitudeTracker {
                    period_s,
                    dt_s,
                    step: 0,
                    window: 0,
                    next_boundary: boundary_step(1, period_s, dt_s),
                    min_x: f64::INFINITY,
                    max_x: f64::NEG_INFINITY,
                    clamp_m: (min_mm / mm, max_mm / mm),
                }),
            ),
        };
        let range = match cfg.x0 {
            X0Rule::Fixed { x0_mm } => (x0_mm, x0_mm),
            X0Rule::PreviousPeriod { min_mm, max_mm, .. } => (min_mm, max_mm),
        };
        let check = |field: &'static str, f: &dyn Fn(f64) -> f64| -> Result<(), SpringError> {
            for i in 0..=64 {
                let x0_mm = range.0 + (range.1 - range.0) * i as f64 / 64.0;
                let value = f(x0_mm / mm);
                if value.is_nan() || value <= 0.0 {
                    return Err(SpringError::NonPhysical {
                        field,
                        value,
                        x0_mm,
                    });
                }
            }
            Ok(())
        };
        check("elastic_poly", &|x| {
            polynomial::stiffness_n_per_m(&cfg.elastic_poly, x) / mm
        })?;
        let (friction_polys, friction) = if let Some(fc) = &cfg.friction {
            let fp = fc.max_force_poly_n.clone();
            let ap = fc.a2_poly_mm.clone();
            check("friction.max_force_poly_n", &|x| {
                polynomial::max_friction_n(&fp, x)
            })?;
            check("friction.a2_poly_mm", &|x| polynomial::a2_m(&ap, x) * mm)?;
            let fr = BergFriction::new(
                polynomial::max_friction_n(&fp, x0_m),
                polynomial::a2_m(&ap, x0_m),
            );
            (Some((fp, ap)), Some(fr))
        } else {
            (None, None)
        };
        let viscous = cfg.viscous.map(|v| {
            let a = v.alpha;
            let d = match v.scheme {
                FractionalScheme::GrunwaldLetnikov => {
                    FractionalDerivative::grunwald_letnikov(a, dt_s)
                }
                FractionalScheme::SumOfExponentials => {
                    FractionalDerivative::sum_of_exponentials(a, dt_s)
                }
            };
            (
                polynomial::viscous_coefficient_si(v.coefficient_n_s_alpha_per_mm),
                d,
            )
        });
        let mut s = Self {
            elastic_poly: cfg.elastic_poly.clone(),
            stiffness_scale: cfg.stiffness_scale,
            friction_polys,
            friction,
            viscous,
            tracker,
            x0_m,
            k_e_n_per_m: 0.0,
        };
        s.set_x0(x0_m);
        Ok(s)
    }

    fn set_x0(&mut self, x0_m: f64) {
        self.x0_m = x0_m;
        self.k_e_n_per_m =
            self.stiffness_scale * polynomial::stiffness_n_per_m(&self.elastic_poly, x0_m);
        if let (Some((fp, ap)), Some(fr)) = (&self.friction_polys, &mut self.friction) {
            fr.set_parameters(
                polynomial::max_friction_n(fp, x0_m),
                polynomial::a2_m(ap, x0_m),
            );
        }
    }

    /// The loop amplitude x0 in use, m.
    pub fn x0_m(&self) -> f64 {
        self.x0_m
    }

    /// k_e(x0)·scale in N/m.
    pub fn elastic_stiffness_n_per_m(&self) -> f64 {
        self.k_e_n_per_m
    }

    /// Force and tangent at trial displacement `x_m`; the state is unchanged.
    pub fn trial(&self, x_m: f64) -> SpringForce {
        let mut f = SpringForce {
            elastic_n: self.k_e_n_per_m * x_m,
            tangent_n_per_m: self.k_e_n_per_m,
            ..Default::default()
        };
        if let Some(fr) = &self.friction {
            let t = fr.trial(x_m);
            f.friction_n = t.force_n;
            f.tangent_n_per_m += t.tangent_n_per_m;
        }
        if let Some((b, d)) = &self.viscous {
            f.viscous_n = b * d.value(x_m);
            f.tangent_n_per_m += b * d.tangent();
        }
        f
    }

    /// Accept displacement `x_m` for the current step and advance one step; returns
    /// the accepted force.
    pub fn commit(&mut self, x_m: f64) -> SpringForce {
        let mut f = self.trial(x_m);
        if let Some(fr) = &mut self.friction {
            f.friction_n = fr.commit(x_m).force_n;
        }
        if let Some((_, d)) = &mut self.viscous {
            d.commit(x_m);
        }
        let mut new_x0 = None;
        if let Some(t) = &mut self.tracker {
            t.min_x = t.min_x.min(x_m);
            t.max_x = t.max_x.max(x_m);
            t.step += 1;
            if t.step >= t.next_boundary {
                let x0 = (0.5 * (t.max_x - t.min_x)).clamp(t.clamp_m.0, t.clamp_m.1);
                new_x0 = Some(x0);
                t.window += 1;
                t.next_boundary = boundary_step(t.window + 1, t.period_s, t.dt_s);
                t.min_x = x_m;
                t.max_x = x_m;
            }
        }
        if let Some(x0) = new_x0 {
            self.set_x0(x0);
        }
        f
    }
}
