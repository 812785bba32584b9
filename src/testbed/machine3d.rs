//! The three-dimensional machine as plain data and the element laws that act on it,
//! independent of rapier: the testbed's 3D force system, the static equilibrium and the
//! linearisation behind `flipflow modes` all call the same functions here.
//!
//! ## Elements
//! Every element (support spring, rubber shear spring, panel element) is a zero-length
//! spring–damper at a mount point P (unloaded geometry) between body `a` (the ground or
//! the main frame) and body `b`. Its deflection is d = u_b(P) − u_a(P), where u(P) is the
//! displacement of the body's material point that sits at P in the unloaded geometry:
//! p = c + R·(P − c₀) for a body with centre of mass c (c₀ unloaded) and rotation R
//! (from the unloaded orientation). The force on `b`, applied at its material point, is
//!
//! ```text
//! F_b = −(K·d + C·ḋ + s·F_s),   F_s = k_s0·d_s + F_RSS(s·d − d_s)   (shear springs)
//! ```
//!
//! and −F_b acts on `a` at its material point. K and C are the linear stiffness and
//! damping (3×3, in the machine's axes, which do not turn with the frames: rotations are
//! of the order of 1e-3 rad); for a shear spring K holds the across and compression
//! stiffness and the shear direction s carries the RSS model of `crate::spring`
//! about the static deflection d_s, which the static stiffness k_s0 (k_e at the x0
//! policy's initial or fixed x0) carries. With every RSS term linear the forces derive
//! from the potential V = Σ ½dᵀKd + k_s0·d_s·x + ½k(x − d_s)² (x = s·d) and gravity's
//! −Σ m g·c, so energy is conserved ([`Machine3d::potential_energy_j`]).
//!
//! ## Static equilibrium
//! [`Machine3d::new`] solves the equilibrium under gravity by Newton iterations on the
//! exact (geometrically nonlinear) forces with every RSS at k_s0, then records each
//! shear spring's static deflection d_s; the testbed starts there at rest.
//!
//! ## Linearisation
//! [`Machine3d::linearise`] gives M, K, C of the 12 degrees of freedom (each frame's
//! centre-of-mass displacement and rotation vector, world axes) about the equilibrium,
//! K and C by central differences of the same force functions (so the preloads'
//! geometric stiffness is in K), and the exciter's force phasor.

use nalgebra::{Complex, DMatrix, DVector, Matrix3, UnitQuaternion, Vector3};

use crate::scenario::{ExciterKind, FrameName, Frames3d, Scenario, X0Policy};
use crate::spring::polynomial;

/// Degrees of freedom of the two free frames.
pub const DOF: usize = 12;

/// Names of the 12 degrees of freedom, in the order of [`Machine3d::linearise`].
pub const DOF_NAMES: [&str; DOF] = [
    "main x",
    "main y",
    "main z",
    "main rx",
    "main ry",
    "main rz",
    "floating x",
    "floating y",
    "floating z",
    "floating rx",
    "floating ry",
    "floating rz",
];

/// A body an element connects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Body {
    /// The fixed ground.
    Ground,
    /// The main frame (index 0 of the states).
    Main,
    /// The floating frame (index 1).
    Floating,
}

impl Body {
    /// Index into the frames' states (`None` for the ground).
    pub fn index(self) -> Option<usize> {
        match self {
            Body::Ground => None,
            Body::Main => Some(0),
            Body::Floating => Some(1),
        }
    }
}

impl From<FrameName> for Body {
    fn from(f: FrameName) -> Self {
        match f {
            FrameName::Main => Body::Main,
            FrameName::Floating => Body::Floating,
        }
    }
}

/// One free frame's mass properties, in the unloaded geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidFrame {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Principal moments of inertia about the centre of mass along x, y, z, kg·m².
    pub inertia_kg_m2: [f64; 3],
    /// Box centre, m.
    pub box_centre_m: Vector3<f64>,
    /// Box size, m.
    pub size_m: [f64; 3],
    /// Centre of mass, m.
    pub com_m: Vector3<f64>,
}

/// A frame's pose and velocity: centre of mass, rotation from the unloaded orientation,
/// their rates (world axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// Centre of mass, m.
    pub com_m: Vector3<f64>,
    /// Rotation from the unloaded orientation.
    pub rotation: UnitQuaternion<f64>,
    /// Velocity of the centre of mass, m/s.
    pub velocity_m_s: Vector3<f64>,
    /// Angular velocity, rad/s.
    pub angvel_rad_s: Vector3<f64>,
}

/// What an element is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElementKind {
    /// A support spring (ground to main frame).
    Support,
    /// A rubber shear spring (main to floating frame), index into the springs.
    Shear(usize),
    /// The panel element (main to floating frame, along the deck).
    Panel,
}

/// The RSS direction of a shear spring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShearAxis {
    /// Shear direction s (unit).
    pub direction: Vector3<f64>,
    /// k_s0, the static stiffness along s, N/m.
    pub static_stiffness_n_per_m: f64,
    /// d_s, the static deflection along s at the equilibrium, m.
    pub static_deflection_m: f64,
}

/// One element at its mount point.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// What it is.
    pub kind: ElementKind,
    /// First body.
    pub a: Body,
    /// Second body.
    pub b: Body,
    /// Mount point in the unloaded geometry, m.
    pub point_m: Vector3<f64>,
    /// Linear stiffness (machine axes), N/m.
    pub stiffness: Matrix3<f64>,
    /// Linear damping, N·s/m.
    pub damping: Matrix3<f64>,
    /// The RSS direction, for a shear spring.
    pub shear: Option<ShearAxis>,
}

/// The exciter of the 3D machine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exciter3 {
    /// Linear or circular.
    pub kind: ExciterKind,
    /// The force's direction at t = 0 (unit, in the deck's x–y plane).
    pub direction: Vector3<f64>,
    /// Its point on the main frame (unloaded geometry), m.
    pub point_m: Vector3<f64>,
    /// F0, N.
    pub force_amplitude_n: f64,
    /// ω, rad/s.
    pub omega_rad_s: f64,
}

impl Exciter3 {
    /// The force at time `t_s`, N.
    pub fn force_n(&self, t_s: f64) -> Vector3<f64> {
        let w = self.omega_rad_s * t_s;
        match self.kind {
            ExciterKind::Linear => self.direction * (self.force_amplitude_n * w.cos()),
            ExciterKind::Circular => {
                let normal = Vector3::z().cross(&self.direction);
                (self.direction * w.cos() + normal * w.sin()) * self.force_amplitude_n
            }
        }
    }
}

/// A traced point.
#[derive(Debug, Clone, PartialEq)]
pub struct TracedPoint {
    /// Name.
    pub name: String,
    /// The frame it is fixed to.
    pub body: Body,
    /// Position in the unloaded geometry, m.
    pub position_m: Vector3<f64>,
}

/// The linearised machine about its static equilibrium: M q̈ + C q̇ + K q = Re(F e^{iωt}).
#[derive(Debug, Clone, PartialEq)]
pub struct Linear12 {
    /// Mass matrix, kg and kg·m².
    pub mass: DMatrix<f64>,
    /// Stiffness, N/m, N/rad, N·m/rad.
    pub stiffness: DMatrix<f64>,
    /// Damping.
    pub damping: DMatrix<f64>,
    /// The exciter's generalized force phasor (a linear exciter's F0·e and its moment;
    /// a circular one's F0·(e − i·n)).
    pub force: DVector<Complex<f64>>,
}

impl Linear12 {
    /// The steady response phasor X at ω: (K − ω²M + iωC) X = F.
    pub fn response(&self, omega_rad_s: f64) -> Option<DVector<Complex<f64>>> {
        let w = omega_rad_s;
        let a = DMatrix::from_fn(DOF, DOF, |i, j| {
            Complex::new(
                self.stiffness[(i, j)] - w * w * self.mass[(i, j)],
                w * self.damping[(i, j)],
            )
        });
        a.lu().solve(&self.force)
    }
}

/// The machine in three dimensions, resolved from a scenario, at its static
/// equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct Machine3d {
    /// Main frame (index 0), floating frame (index 1).
    pub frames: [RigidFrame; 2],
    /// Gravity in machine axes, m/s².
    pub gravity_m_s2: Vector3<f64>,
    /// Every element.
    pub elements: Vec<Element>,
    /// The exciter.
    pub exciter: Exciter3,
    /// Traced points.
    pub points: Vec<TracedPoint>,
    /// The equilibrium poses (at rest).
    pub equilibrium: [BodyState; 2],
    /// Newton iterations the equilibrium took.
    pub equilibrium_iterations: u32,
    /// Constant forces on the frames' material points that enter the static
    /// equilibrium only (a loaded deck's weight, [`Machine3d::with_point_loads`]); the
    /// dynamic forces of whatever they stand for are applied by its own system.
    pub point_loads: Vec<PointLoad>,
}

/// A constant force at a material point of a frame, in the static equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLoad {
    /// The frame it acts on.
    pub body: Body,
    /// Its point in the unloaded geometry, m.
    pub point_m: Vector3<f64>,
    /// The force (machine axes), N.
    pub force_n: Vector3<f64>,
}

/// The forces of one evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Forces3 {
    /// Force on each frame, N (elements and exciter, without gravity).
    pub force_n: [Vector3<f64>; 2],
    /// Torque about each frame's centre of mass, N·m.
    pub torque_n_m: [Vector3<f64>; 2],
    /// Each element's force on its body `b`, N.
    pub element_on_b_n: Vec<Vector3<f64>>,
    /// The exciter's force, N.
    pub exciter_n: Vector3<f64>,
}

fn v3(x: [f64; 3]) -> Vector3<f64> {
    Vector3::new(x[0], x[1], x[2])
}

fn box_inertia(m: f64, s: [f64; 3]) -> [f64; 3] {
    [
        m * (s[1] * s[1] + s[2] * s[2]) / 12.0,
        m * (s[0] * s[0] + s[2] * s[2]) / 12.0,
        m * (s[0] * s[0] + s[1] * s[1]) / 12.0,
    ]
}

/// Why a 3D machine cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {reason}")]
pub struct Machine3dError {
    /// The field path.
    pub field: String,
    /// The offending value.
    pub value: String,
    /// What is wrong and how to fix it.
    pub reason: String,
}

/// The x0 the RSS starts with (the policy's initial or fixed value), m.
pub fn initial_x0_m(policy: &X0Policy) -> f64 {
    match policy {
        X0Policy::PreviousPeriod { initial_mm, .. } => initial_mm / polynomial::MM_PER_M,
        X0Policy::Fixed { x0_mm } => x0_mm / polynomial::MM_PER_M,
    }
}

fn rotation_matrices(states: &[BodyState; 2]) -> [Matrix3<f64>; 2] {
    [0, 1].map(|i| *states[i].rotation.to_rotation_matrix().matrix())
}

/// A rotation matrix's rotation vector (axis × angle).
pub fn rotation_vector(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    q.scaled_axis()
}

impl Machine3d {
    /// Resolve `scenario`'s 3D machine (defaults from the box sizes and Table 3) and
    /// solve its static equilibrium.
    pub fn new(scenario: &Scenario) -> Result<Self, Machine3dError> {
        let tb = &scenario.testbed;
        let f3: &Frames3d = &tb.frames_3d;
        let m = &scenario.machine;
        let err = |field: &str, value: String, reason: String| Machine3dError {
            field: format!("testbed.frames_3d.{field}"),
            value,
            reason,
        };
        let frame = |mass: f64,
                     size: [f64; 3],
                     centre: Vector3<f64>,
                     com: [f64; 3],
                     i: Option<[f64; 3]>| {
            RigidFrame {
                mass_kg: mass,
                inertia_kg_m2: i.unwrap_or_else(|| box_inertia(mass, size)),
                box_centre_m: centre,
                size_m: size,
                com_m: centre + v3(com),
            }
        };
        let main = frame(
            m.main_frame.mass_kg,
            tb.main_frame_size_m,
            Vector3::zeros(),
            f3.main_frame_com_m,
            f3.main_frame_inertia_kg_m2,
        );
        let floating = frame(
            m.floating_frame.mass_kg,
            tb.floating_frame_size_m,
            v3(tb.floating_frame_offset_m),
            f3.floating_frame_com_m,
            f3.floating_frame_inertia_kg_m2,
        );
        let alpha = f3.deck_inclination_deg.to_radians();
        let g = crate::constants::GRAVITY_M_S2;
        let gravity = Vector3::new(alpha.sin(), -alpha.cos(), 0.0) * g;
        let beta = f3.exciter.angle_deg.to_radians();
        let e = Vector3::new(beta.cos(), beta.sin(), 0.0);

        let mut elements = Vec::new();
        // Supports.
        let supports = match &f3.supports {
            Some(list) => list
                .iter()
                .map(|s| {
                    (
                        v3(s.position_m),
                        v3(s.axis).normalize(),
                        s.stiffness_along_n_per_m,
                        s.stiffness_across_n_per_m,
                        s.damping_along_n_s_per_m,
                        s.damping_across_n_s_per_m,
                    )
                })
                .collect::<Vec<_>>(),
            None => {
                let r = f3.support_axial_ratio;
                let axis = Vector3::y();
                let along_e = e.dot(&axis).powi(2);
                // Across stiffness such that Σ eᵀKe = k1 over the four springs.
                let share = 1.0 / (4.0 * (1.0 + (r - 1.0) * along_e));
                let k = m.support.stiffness_n_per_m * share;
                let c = m.support.damping_n_s_per_m * share;
                let [l, _, w] = main.size_m;
                [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)]
                    .into_iter()
                    .map(|(sx, sz)| {
                        (
                            Vector3::new(sx * 0.5 * l, main.com_m.y, sz * 0.5 * w),
                            axis,
                            r * k,
                            k,
                            r * c,
                            c,
                        )
                    })
                    .collect()
            }
        };
        let axial = |axis: Vector3<f64>, along: f64, across: f64| {
            let aat = axis * axis.transpose();
            aat * along + (Matrix3::identity() - aat) * across
        };
        for (p, axis, ka, kc, ca, cc) in supports {
            elements.push(Element {
                kind: ElementKind::Support,
                a: Body::Ground,
                b: Body::Main,
                point_m: p,
                stiffness: axial(axis, ka, kc),
                damping: axial(axis, ca, cc),
                shear: None,
            });
        }
        // Shear springs.
        let ss = &m.shear_springs;
        let k_e0 = ss.stiffness_scale
            * polynomial::stiffness_n_per_m(&ss.elastic_poly, initial_x0_m(&ss.x0_policy));
        let rows = match &f3.shear_rows {
            Some(r) => r.clone(),
            None => {
                let fl = &floating;
                let half = ss.count / 2;
                let [l, _, w] = fl.size_m;
                [(-1.0, ss.count - half), (1.0, half)]
                    .into_iter()
                    .filter(|(_, n)| *n > 0)
                    .map(|(side, n)| crate::scenario::ShearRow {
                        from_m: [
                            fl.box_centre_m.x - 0.45 * l,
                            fl.com_m.y,
                            fl.com_m.z + side * 0.5 * w,
                        ],
                        to_m: [
                            fl.box_centre_m.x + 0.45 * l,
                            fl.com_m.y,
                            fl.com_m.z + side * 0.5 * w,
                        ],
                        count: n,
                        shear_direction: [1.0, 0.0, 0.0],
                        compression_axis: [0.0, 0.0, 1.0],
                        stiffness_across_n_per_m: None,
                        stiffness_compression_n_per_m: None,
                        damping_across_n_s_per_m: f3.rss_across_damping_n_s_per_m,
                        damping_compression_n_s_per_m: f3.rss_compression_damping_n_s_per_m,
                    })
                    .collect()
            }
        };
        let total: u32 = rows.iter().map(|r| r.count).sum();
        if total != ss.count {
            return Err(err(
                "shear_rows",
                format!("{total} springs"),
                format!(
                    "the rows hold {total} shear springs but machine.shear_springs.count is {}; make them agree",
                    ss.count
                ),
            ));
        }
        let mut n_shear = 0;
        for r in &rows {
            let s = v3(r.shear_direction).normalize();
            let c = v3(r.compression_axis).normalize();
            let t = s.cross(&c);
            let k_t = r
                .stiffness_across_n_per_m
                .unwrap_or(f3.rss_across_ratio * k_e0);
            let k_c = r
                .stiffness_compression_n_per_m
                .unwrap_or(f3.rss_compression_ratio * k_e0);
            let kmat = t * t.transpose() * k_t + c * c.transpose() * k_c;
            let cmat = t * t.transpose() * r.damping_across_n_s_per_m
                + c * c.transpose() * r.damping_compression_n_s_per_m;
            for i in 0..r.count {
                let f = if r.count == 1 {
                    0.0
                } else {
                    i as f64 / (r.count - 1) as f64
                };
                let p = v3(r.from_m) + (v3(r.to_m) - v3(r.from_m)) * f;
                elements.push(Element {
                    kind: ElementKind::Shear(n_shear),
                    a: Body::Main,
                    b: Body::Floating,
                    point_m: p,
                    stiffness: kmat,
                    damping: cmat,
                    shear: Some(ShearAxis {
                        direction: s,
                        static_stiffness_n_per_m: k_e0,
                        static_deflection_m: 0.0,
                    }),
                });
                n_shear += 1;
            }
        }
        if m.panel.enabled {
            let xx = Vector3::x() * Vector3::x().transpose();
            elements.push(Element {
                kind: ElementKind::Panel,
                a: Body::Main,
                b: Body::Floating,
                point_m: f3.panel_mount_m.map(v3).unwrap_or(floating.com_m),
                stiffness: xx * m.panel.stiffness_n_per_m,
                damping: xx * m.panel.damping_n_s_per_m,
                shear: None,
            });
        }
        let exciter_point = f3.exciter.point_m.map(v3).unwrap_or(main.com_m);
        let exciter = Exciter3 {
            kind: f3.exciter.kind,
            direction: e,
            point_m: exciter_point,
            force_amplitude_n: m.exciter.force_amplitude_n(),
            omega_rad_s: m.exciter.omega_rad_s,
        };
        let points = match &f3.points {
            Some(p) => p
                .iter()
                .map(|p| TracedPoint {
                    name: p.name.clone(),
                    body: p.frame.into(),
                    position_m: v3(p.position_m),
                })
                .collect(),
            None => {
                let l = main.size_m[0];
                let pt = |name: &str, p: Vector3<f64>| TracedPoint {
                    name: name.into(),
                    body: Body::Main,
                    position_m: p,
                };
                vec![
                    pt(
                        "feed_end",
                        Vector3::new(-0.5 * l, main.com_m.y, main.com_m.z),
                    ),
                    pt(
                        "discharge_end",
                        Vector3::new(0.5 * l, main.com_m.y, main.com_m.z),
                    ),
                    pt("exciter", exciter_point),
                ]
            }
        };
        let rest = |f: &RigidFrame| BodyState {
            com_m: f.com_m,
            rotation: UnitQuaternion::identity(),
            velocity_m_s: Vector3::zeros(),
            angvel_rad_s: Vector3::zeros(),
        };
        let equilibrium = [rest(&main), rest(&floating)];
        let mut machine = Self {
            frames: [main, floating],
            gravity_m_s2: gravity,
            elements,
            exciter,
            points,
            equilibrium,
            equilibrium_iterations: 0,
            point_loads: Vec::new(),
        };
        machine.solve_equilibrium()?;
        Ok(machine)
    }

    /// This machine with its panel element removed (a panel chain replaces it) and
    /// `loads` added to its static equilibrium, solved again (from the unloaded
    /// geometry, so the result does not depend on the equilibrium it had).
    pub fn with_point_loads(
        mut self,
        loads: Vec<PointLoad>,
        without_panel_element: bool,
    ) -> Result<Self, Machine3dError> {
        if without_panel_element {
            self.elements.retain(|e| e.kind != ElementKind::Panel);
        }
        self.point_loads = loads;
        for (s, f) in self.equilibrium.iter_mut().zip(&self.frames) {
            *s = BodyState {
                com_m: f.com_m,
                rotation: UnitQuaternion::identity(),
                velocity_m_s: Vector3::zeros(),
                angvel_rad_s: Vector3::zeros(),
            };
        }
        for e in &mut self.elements {
            if let Some(s) = e.shear.as_mut() {
                s.static_deflection_m = 0.0;
            }
        }
        self.solve_equilibrium()?;
        Ok(self)
    }

    /// The point of `body` in the unloaded geometry whose material point is at `p_m`
    /// in the state `states`.
    pub fn unloaded_point(
        &self,
        states: &[BodyState; 2],
        body: Body,
        p_m: &Vector3<f64>,
    ) -> Vector3<f64> {
        match body.index() {
            None => *p_m,
            Some(i) => {
                let s = &states[i];
                self.frames[i].com_m + s.rotation.inverse() * (p_m - s.com_m)
            }
        }
    }

    /// Number of shear springs.
    pub fn shear_count(&self) -> usize {
        self.elements.iter().filter(|e| e.shear.is_some()).count()
    }

    /// The current position and velocity of the material point of `body` that sits at
    /// `p` in the unloaded geometry.
    pub fn material_point(
        &self,
        states: &[BodyState; 2],
        body: Body,
        p: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        match body.index() {
            None => (*p, Vector3::zeros()),
            Some(i) => {
                let s = &states[i];
                let r = s.rotation * (p - self.frames[i].com_m);
                (s.com_m + r, s.velocity_m_s + s.angvel_rad_s.cross(&r))
            }
        }
    }

    /// An element's deflection d and its rate, and the two material points.
    pub fn deflection(
        &self,
        states: &[BodyState; 2],
        e: &Element,
    ) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        self.deflection_with(states, &rotation_matrices(states), e)
    }

    fn deflection_with(
        &self,
        states: &[BodyState; 2],
        rot: &[Matrix3<f64>; 2],
        e: &Element,
    ) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let point = |body: Body| match body.index() {
            None => (e.point_m, Vector3::zeros()),
            Some(i) => {
                let s = &states[i];
                let r = rot[i] * (e.point_m - self.frames[i].com_m);
                (s.com_m + r, s.velocity_m_s + s.angvel_rad_s.cross(&r))
            }
        };
        let (pa, va) = point(e.a);
        let (pb, vb) = point(e.b);
        (pb - pa, vb - va, pa, pb)
    }

    /// A shear spring's dynamic deflection along its shear direction (from the static
    /// equilibrium), m.
    pub fn shear_deflection(&self, e: &Element, d: &Vector3<f64>) -> f64 {
        e.shear
            .map(|s| s.direction.dot(d) - s.static_deflection_m)
            .unwrap_or(0.0)
    }

    /// Every element's and the exciter's forces at `states` and time `t_s`, with the
    /// RSS dynamic forces `rss_n[i]` (N, along the shear direction, resisting a
    /// positive dynamic deflection) of shear spring `i`.
    pub fn forces(&self, states: &[BodyState; 2], t_s: f64, rss_n: &[f64]) -> Forces3 {
        self.forces_with(states, t_s, rss_n, true)
    }

    fn forces_with(
        &self,
        states: &[BodyState; 2],
        t_s: f64,
        rss_n: &[f64],
        exciter: bool,
    ) -> Forces3 {
        let mut out = Forces3 {
            force_n: [Vector3::zeros(); 2],
            torque_n_m: [Vector3::zeros(); 2],
            element_on_b_n: Vec::with_capacity(self.elements.len()),
            exciter_n: Vector3::zeros(),
        };
        let apply = |out: &mut Forces3, body: Body, f: Vector3<f64>, at: Vector3<f64>| {
            if let Some(i) = body.index() {
                out.force_n[i] += f;
                out.torque_n_m[i] += (at - states[i].com_m).cross(&f);
            }
        };
        let rot = rotation_matrices(states);
        for e in &self.elements {
            let (d, dd, pa, pb) = self.deflection_with(states, &rot, e);
            let mut f = e.stiffness * d + e.damping * dd;
            if let (Some(s), ElementKind::Shear(i)) = (e.shear, e.kind) {
                f += s.direction * (s.static_stiffness_n_per_m * s.static_deflection_m + rss_n[i]);
            }
            let on_b = -f;
            apply(&mut out, e.b, on_b, pb);
            apply(&mut out, e.a, -on_b, pa);
            out.element_on_b_n.push(on_b);
        }
        if exciter && self.exciter.force_amplitude_n != 0.0 {
            let fe = self.exciter.force_n(t_s);
            let (p, _) = self.material_point(states, Body::Main, &self.exciter.point_m);
            apply(&mut out, Body::Main, fe, p);
            out.exciter_n = fe;
        }
        out
    }

    /// Dynamic deflections along the shear direction of every shear spring, m.
    pub fn shear_deflections(&self, states: &[BodyState; 2]) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.elements.len());
        self.shear_deflections_into(states, &mut out);
        out
    }

    /// [`shear_deflections`](Self::shear_deflections) into `out` (cleared first).
    pub fn shear_deflections_into(&self, states: &[BodyState; 2], out: &mut Vec<f64>) {
        let rot = rotation_matrices(states);
        out.clear();
        out.extend(
            self.elements
                .iter()
                .filter(|e| e.shear.is_some())
                .map(|e| self.shear_deflection(e, &self.deflection_with(states, &rot, e).0)),
        );
    }

    /// The 12 generalized forces (force, torque per frame) with the RSS linear at
    /// `k_dyn` about the static deflection, gravity included, no exciter.
    fn generalized(&self, states: &[BodyState; 2], k_dyn: f64) -> DVector<f64> {
        let rss: Vec<f64> = self
            .shear_deflections(states)
            .into_iter()
            .map(|x| k_dyn * x)
            .collect();
        let mut f = self.forces_with(states, 0.0, &rss, false);
        for l in &self.point_loads {
            if let Some(i) = l.body.index() {
                let (p, _) = self.material_point(states, l.body, &l.point_m);
                f.force_n[i] += l.force_n;
                f.torque_n_m[i] += (p - states[i].com_m).cross(&l.force_n);
            }
        }
        let mut q = DVector::zeros(DOF);
        for i in 0..2 {
            let g = self.gravity_m_s2 * self.frames[i].mass_kg;
            for k in 0..3 {
                q[6 * i + k] = f.force_n[i][k] + g[k];
                q[6 * i + 3 + k] = f.torque_n_m[i][k];
            }
        }
        q
    }

    /// `states` moved by the 12 displacements `dq` (translations added, rotations
    /// composed on the left: R ← exp(θ)·R) and with velocities `dv` added.
    pub fn perturbed(states: &[BodyState; 2], dq: &[f64], dv: &[f64]) -> [BodyState; 2] {
        let mut s = *states;
        for (i, b) in s.iter_mut().enumerate() {
            let o = 6 * i;
            b.com_m += Vector3::new(dq[o], dq[o + 1], dq[o + 2]);
            b.rotation =
                UnitQuaternion::from_scaled_axis(Vector3::new(dq[o + 3], dq[o + 4], dq[o + 5]))
                    * b.rotation;
            b.velocity_m_s += Vector3::new(dv[o], dv[o + 1], dv[o + 2]);
            b.angvel_rad_s += Vector3::new(dv[o + 3], dv[o + 4], dv[o + 5]);
        }
        s
    }

    /// −∂Q/∂q (stiffness) at `states` with the RSS at `k_dyn`, by central differences.
    fn stiffness_at(&self, states: &[BodyState; 2], k_dyn: f64) -> DMatrix<f64> {
        let h = 1e-6;
        let zero = [0.0; DOF];
        let mut k = DMatrix::zeros(DOF, DOF);
        for j in 0..DOF {
            let mut dq = [0.0; DOF];
            dq[j] = h;
            let fp = self.generalized(&Self::perturbed(states, &dq, &zero), k_dyn);
            dq[j] = -h;
            let fm = self.generalized(&Self::perturbed(states, &dq, &zero), k_dyn);
            k.set_column(j, &(-(fp - fm) / (2.0 * h)));
        }
        k
    }

    fn solve_equilibrium(&mut self) -> Result<(), Machine3dError> {
        let k0 = self
            .elements
            .iter()
            .find_map(|e| e.shear.map(|s| s.static_stiffness_n_per_m))
            .unwrap_or(0.0);
        let weight: f64 = self
            .frames
            .iter()
            .map(|f| f.mass_kg * self.gravity_m_s2.norm())
            .sum();
        let zero = [0.0; DOF];
        let mut states = self.equilibrium;
        for it in 1..=30 {
            let r = self.generalized(&states, k0);
            let k = self.stiffness_at(&states, k0);
            let step = k.lu().solve(&r).ok_or_else(|| Machine3dError {
                field: "testbed.frames_3d.supports".into(),
                value: "a singular stiffness".into(),
                reason: "the machine has no static equilibrium: its stiffness matrix is \
                         singular (give the supports stiffness in every direction)"
                    .into(),
            })?;
            states = Self::perturbed(&states, step.as_slice(), &zero);
            if r.norm() < 1e-10 * weight && step.norm() < 1e-13 {
                self.equilibrium_iterations = it;
                break;
            }
            self.equilibrium_iterations = it;
        }
        let residual = self.generalized(&states, k0).norm();
        if residual > 1e-8 * weight {
            return Err(Machine3dError {
                field: "testbed.frames_3d".into(),
                value: format!("residual {residual:.3e} N"),
                reason: format!(
                    "the static equilibrium did not converge (residual {residual:.3e} N against a weight of {weight:.3e} N); check the supports' stiffness"
                ),
            });
        }
        for i in 0..self.elements.len() {
            let d = self.deflection(&states, &self.elements[i]).0;
            if let Some(s) = self.elements[i].shear.as_mut() {
                s.static_deflection_m = s.direction.dot(&d);
            }
        }
        self.equilibrium = states;
        Ok(())
    }

    /// M, K, C and the exciter's force phasor about the equilibrium, with the RSS
    /// stiffness `k_shear_n_per_m` along the shear direction.
    pub fn linearise(&self, k_shear_n_per_m: f64) -> Linear12 {
        let s = &self.equilibrium;
        let stiffness = self.stiffness_at(s, k_shear_n_per_m);
        let stiffness = (&stiffness + stiffness.transpose()) * 0.5;
        let zero = [0.0; DOF];
        let mut damping = DMatrix::zeros(DOF, DOF);
        for j in 0..DOF {
            let mut dv = [0.0; DOF];
            dv[j] = 1.0;
            let fp = self.generalized(&Self::perturbed(s, &zero, &dv), k_shear_n_per_m);
            dv[j] = -1.0;
            let fm = self.generalized(&Self::perturbed(s, &zero, &dv), k_shear_n_per_m);
            damping.set_column(j, &(-(fp - fm) * 0.5));
        }
        let mut mass = DMatrix::zeros(DOF, DOF);
        for i in 0..2 {
            let f = &self.frames[i];
            let r = s[i].rotation.to_rotation_matrix();
            let ib = Matrix3::from_diagonal(&v3(f.inertia_kg_m2));
            let iw = r.matrix() * ib * r.matrix().transpose();
            for a in 0..3 {
                mass[(6 * i + a, 6 * i + a)] = f.mass_kg;
                for b in 0..3 {
                    mass[(6 * i + 3 + a, 6 * i + 3 + b)] = iw[(a, b)];
                }
            }
        }
        let ex = &self.exciter;
        let (p, _) = self.material_point(s, Body::Main, &ex.point_m);
        let arm = p - s[0].com_m;
        let dir = match ex.kind {
            ExciterKind::Linear => ex.direction.map(|c| Complex::new(c, 0.0)),
            ExciterKind::Circular => {
                let n = Vector3::z().cross(&ex.direction);
                Vector3::from_fn(|k, _| Complex::new(ex.direction[k], -n[k]))
            }
        } * Complex::new(ex.force_amplitude_n, 0.0);
        let arm_c = arm.map(|c| Complex::new(c, 0.0));
        let torque = arm_c.cross(&dir);
        let mut force = DVector::from_element(DOF, Complex::new(0.0, 0.0));
        for k in 0..3 {
            force[k] = dir[k];
            force[3 + k] = torque[k];
        }
        Linear12 {
            mass,
            stiffness,
            damping,
            force,
        }
    }

    /// The potential energy at `states` (elements with the RSS linear at `k_dyn` about
    /// the static deflection, and gravity), J, from the equilibrium's.
    pub fn potential_energy_j(&self, states: &[BodyState; 2], k_dyn: f64) -> f64 {
        let mut v = 0.0;
        for e in &self.elements {
            let d = self.deflection(states, e).0;
            v += 0.5 * d.dot(&(e.stiffness * d));
            if let Some(s) = e.shear {
                let x = s.direction.dot(&d);
                v += s.static_stiffness_n_per_m * s.static_deflection_m * x
                    + 0.5 * k_dyn * (x - s.static_deflection_m).powi(2);
            }
        }
        for i in 0..2 {
            v -= self.frames[i].mass_kg * self.gravity_m_s2.dot(&states[i].com_m);
        }
        v
    }

    /// The kinetic energy at `states`, J.
    pub fn kinetic_energy_j(&self, states: &[BodyState; 2]) -> f64 {
        let mut t = 0.0;
        for i in 0..2 {
            let f = &self.frames[i];
            let r = states[i].rotation.to_rotation_matrix();
            let iw =
                r.matrix() * Matrix3::from_diagonal(&v3(f.inertia_kg_m2)) * r.matrix().transpose();
            let w = states[i].angvel_rad_s;
            t += 0.5 * f.mass_kg * states[i].velocity_m_s.norm_squared() + 0.5 * w.dot(&(iw * w));
        }
        t
    }

    /// The 12 displacements of `states` from the equilibrium (centre-of-mass
    /// displacements and rotation vectors, world axes).
    pub fn displacements(&self, states: &[BodyState; 2]) -> [f64; DOF] {
        let mut q = [0.0; DOF];
        for i in 0..2 {
            let e = &self.equilibrium[i];
            let u = states[i].com_m - e.com_m;
            let th = rotation_vector(&(states[i].rotation * e.rotation.inverse()));
            for k in 0..3 {
                q[6 * i + k] = u[k];
                q[6 * i + 3 + k] = th[k];
            }
        }
        q
    }

    /// Displacement of traced point `p` from its equilibrium position, m.
    pub fn point_displacement(&self, states: &[BodyState; 2], p: &TracedPoint) -> Vector3<f64> {
        self.material_point(states, p.body, &p.position_m).0
            - self
                .material_point(&self.equilibrium, p.body, &p.position_m)
                .0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn symmetric() -> Scenario {
        let mut s = Scenario::default();
        s.testbed.x_only = false;
        s.testbed.floating_frame_offset_m = [0.0; 3];
        s
    }

    #[test]
    fn default_supports_sum_to_k1_and_c1_along_the_excitation_line() {
        for beta in [0.0, 30.0, 60.0, 90.0] {
            let mut s = symmetric();
            s.testbed.frames_3d.exciter.angle_deg = beta;
            let m = Machine3d::new(&s).unwrap();
            let e = m.exciter.direction;
            let (mut k, mut c) = (0.0, 0.0);
            for el in m.elements.iter().filter(|e| e.kind == ElementKind::Support) {
                k += e.dot(&(el.stiffness * e));
                c += e.dot(&(el.damping * e));
            }
            let want = &s.machine.support;
            assert!(
                (k / want.stiffness_n_per_m - 1.0).abs() < 1e-12,
                "β {beta}: {k}"
            );
            assert!(
                (c / want.damping_n_s_per_m - 1.0).abs() < 1e-12,
                "β {beta}: {c}"
            );
        }
    }

    #[test]
    fn the_linear_stiffness_is_symmetric_and_positive_definite() {
        let s = symmetric();
        let m = Machine3d::new(&s).unwrap();
        let lin = m.linearise(1.8e5);
        let k = &lin.stiffness;
        let asym = (k - k.transpose()).abs().max() / k.abs().max();
        assert!(asym < 1e-6, "asymmetry {asym}");
        let eig = k.clone().symmetric_eigen();
        assert!(eig.eigenvalues.min() > 0.0, "{:?}", eig.eigenvalues);
    }

    #[test]
    fn mismatched_row_counts_are_refused_naming_the_field() {
        let mut s = symmetric();
        s.machine.shear_springs.count = 23;
        s.testbed.frames_3d.shear_rows = Some(vec![crate::scenario::ShearRow {
            from_m: [0.0; 3],
            to_m: [1.0, 0.0, 0.0],
            count: 4,
            shear_direction: [1.0, 0.0, 0.0],
            compression_axis: [0.0, 0.0, 1.0],
            stiffness_across_n_per_m: None,
            stiffness_compression_n_per_m: None,
            damping_across_n_s_per_m: 0.0,
            damping_compression_n_s_per_m: 0.0,
        }]);
        let e = Machine3d::new(&s).unwrap_err();
        assert!(
            e.field.ends_with("shear_rows") && e.reason.contains("23"),
            "{e}"
        );
    }
}

/// The steady harmonic of a traced point's motion in one direction.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PointHarmonic {
    /// The point's name.
    pub point: String,
    /// `x`, `y` or `z` (machine axes).
    pub direction: &'static str,
    /// Amplitude of the component at the excitation frequency (zero-to-peak), m.
    pub amplitude_m: f64,
    /// Its phase lag behind cos(ωt), degrees in [0, 360).
    pub phase_lag_deg: f64,
}

/// Least-squares fit of c + a·cos(ωt) + b·sin(ωt) to `y(t)` over the samples at or
/// after `start_s`: (a, b), or `None` with fewer than three samples.
pub fn harmonic_fit(t: &[f64], y: &[f64], omega_rad_s: f64, start_s: f64) -> Option<(f64, f64)> {
    let mut n = nalgebra::Matrix3::<f64>::zeros();
    let mut r = Vector3::zeros();
    let mut count = 0;
    for (ti, yi) in t.iter().zip(y).filter(|(ti, _)| **ti >= start_s) {
        let w = omega_rad_s * ti;
        let basis = Vector3::new(1.0, w.cos(), w.sin());
        n += basis * basis.transpose();
        r += basis * *yi;
        count += 1;
    }
    if count < 3 {
        return None;
    }
    let x = n.lu().solve(&r)?;
    Some((x[1], x[2]))
}

/// Every traced point's steady harmonics in x, y, z from a 3D run's `trace` (the
/// samples at or after `start_s`, the steady window's start).
pub fn point_harmonics(
    trace: &crate::trace::Trace,
    points: &[&str],
    omega_rad_s: f64,
    start_s: f64,
) -> Vec<PointHarmonic> {
    let mut out = Vec::new();
    for p in points {
        for (dir, suffix) in ["x", "y", "z"]
            .into_iter()
            .zip(crate::channels::POINT_SUFFIXES)
        {
            let Some(c) = trace.channel(&format!("{p}{suffix}")) else {
                continue;
            };
            if let Some((a, b)) = harmonic_fit(&trace.time_s, c, omega_rad_s, start_s) {
                out.push(PointHarmonic {
                    point: p.to_string(),
                    direction: dir,
                    amplitude_m: a.hypot(b),
                    phase_lag_deg: b.atan2(a).to_degrees().rem_euclid(360.0),
                });
            }
        }
    }
    out
}
