//! [`Frames3d`]: the three-dimensional machine of the testbed (`testbed.frames_3d`, used
//! when `testbed.x_only` is false): deck inclination, the frames' centres of mass and
//! inertia, every element at its mount points, the exciter's kind, direction and point,
//! and the named points whose motion is traced.
//!
//! Coordinates are the machine's: x along the deck (towards the discharge end), y normal
//! to the deck, z across it; the origin is the main frame's box centre in the unloaded
//! geometry (before gravity). Every field has a documented default built from the box
//! sizes and the paper's Table 3 (docs/machine_3d.md).

use serde::{Deserialize, Serialize};

/// Which frame a point belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrameName {
    /// The main frame (m1).
    Main,
    /// The floating frame (m2).
    Floating,
}

/// The kind of exciter (the usual exciters of vibrating screens).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum ExciterKind {
    /// Two counter-rotating unbalances: F0·cos(ωt) along one direction.
    #[default]
    Linear,
    /// One unbalance: a force of constant magnitude F0 rotating at ω in the plane of
    /// the deck's x and y axes, F0·(cos(β+ωt), sin(β+ωt), 0).
    Circular,
}

/// The exciter of the 3D machine (its force amplitude F0 = m·r·ω² and ω are
/// `machine.exciter`'s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Exciter3d {
    /// Linear or circular.
    pub kind: ExciterKind,
    /// β, the angle of the linear force's line to the deck, degrees, from +x towards +y
    /// (0: along the deck, the line of Eq. 18). For a circular exciter, the force's
    /// direction at t = 0.
    pub angle_deg: f64,
    /// The point of the main frame the force acts through, m (default: the main frame's
    /// centre of mass).
    pub point_m: Option<[f64; 3]>,
}

impl Default for Exciter3d {
    fn default() -> Self {
        Self {
            kind: ExciterKind::Linear,
            angle_deg: 0.0,
            point_m: None,
        }
    }
}

/// One support spring between the ground and the main frame: linear stiffness and
/// damping along its axis and (the same in every direction) across it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupportMount {
    /// Mount point on the main frame, m.
    pub position_m: [f64; 3],
    /// The spring's axis (normalised; default normal to the deck).
    #[serde(default = "normal_axis")]
    pub axis: [f64; 3],
    /// Stiffness along the axis, N/m.
    pub stiffness_along_n_per_m: f64,
    /// Stiffness across the axis, N/m.
    pub stiffness_across_n_per_m: f64,
    /// Damping along the axis, N·s/m.
    #[serde(default)]
    pub damping_along_n_s_per_m: f64,
    /// Damping across the axis, N·s/m.
    #[serde(default)]
    pub damping_across_n_s_per_m: f64,
}

fn normal_axis() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

fn along_deck() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}

fn across_deck() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

/// A row of `count` rubber shear springs between the main and the floating frame,
/// evenly spaced from `from_m` to `to_m` (one spring: at `from_m`). Each spring is the
/// RSS model (`machine.shear_springs`) along `shear_direction`, and linear across it
/// (the third axis) and in compression (along `compression_axis`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearRow {
    /// First spring's mount point, m.
    pub from_m: [f64; 3],
    /// Last spring's mount point, m.
    pub to_m: [f64; 3],
    /// Springs in the row.
    pub count: u32,
    /// The shear direction of the RSS model (normalised; default along the deck).
    #[serde(default = "along_deck")]
    pub shear_direction: [f64; 3],
    /// The compression axis (normalised, perpendicular to the shear direction; default
    /// across the deck: the block sits between a side plate and a crossbeam end).
    #[serde(default = "across_deck")]
    pub compression_axis: [f64; 3],
    /// Stiffness across the shear direction (the third axis), N/m per spring (default:
    /// `frames_3d.rss_across_ratio` × k_e at the x0 policy's initial or fixed x0).
    #[serde(default)]
    pub stiffness_across_n_per_m: Option<f64>,
    /// Stiffness in compression, N/m per spring (default:
    /// `frames_3d.rss_compression_ratio` × the same k_e).
    #[serde(default)]
    pub stiffness_compression_n_per_m: Option<f64>,
    /// Damping across the shear direction, N·s/m per spring.
    #[serde(default)]
    pub damping_across_n_s_per_m: f64,
    /// Damping in compression, N·s/m per spring.
    #[serde(default)]
    pub damping_compression_n_s_per_m: f64,
}

/// A point whose motion is traced in three directions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NamedPoint {
    /// Its name in channel names (lower case letters, digits and `_`).
    pub name: String,
    /// The frame it is fixed to.
    pub frame: FrameName,
    /// Its position, m.
    pub position_m: [f64; 3],
}

/// The three-dimensional machine: see the module docs. Every field has a default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Frames3d {
    /// α, the deck's inclination, degrees: the discharge end (+x) lower by α, so that
    /// gravity is g·(sin α, −cos α, 0) in the machine's coordinates.
    pub deck_inclination_deg: f64,
    /// The main frame's centre of mass relative to its box centre, m.
    pub main_frame_com_m: [f64; 3],
    /// The floating frame's centre of mass relative to its box centre, m.
    pub floating_frame_com_m: [f64; 3],
    /// The main frame's principal moments of inertia about its centre of mass along x,
    /// y, z, kg·m² (default: the solid box's).
    pub main_frame_inertia_kg_m2: Option<[f64; 3]>,
    /// The floating frame's, kg·m² (default: the solid box's).
    pub floating_frame_inertia_kg_m2: Option<[f64; 3]>,
    /// The support springs (default: four at the main frame's corners, in the plane of
    /// its centre of mass, axis normal to the deck, stiffness across the axis such that
    /// their sum along the excitation line is k1, and c1 likewise).
    pub supports: Option<Vec<SupportMount>>,
    /// For the default supports: stiffness (and damping) along the axis over across it.
    pub support_axial_ratio: f64,
    /// The shear-spring rows (default: two rows along the floating frame's sides at the
    /// height of its centre of mass, half of `machine.shear_springs.count` each, over
    /// 90 % of its length). Their counts must add up to `machine.shear_springs.count`.
    pub shear_rows: Option<Vec<ShearRow>>,
    /// Default RSS stiffness across the shear direction over k_e.
    pub rss_across_ratio: f64,
    /// Default RSS stiffness in compression over k_e.
    pub rss_compression_ratio: f64,
    /// Default rows' damping across the shear direction, N·s/m per spring.
    pub rss_across_damping_n_s_per_m: f64,
    /// Default rows' damping in compression, N·s/m per spring.
    pub rss_compression_damping_n_s_per_m: f64,
    /// The exciter's kind, direction and point.
    pub exciter: Exciter3d,
    /// Where the panel element (k_ez, c_dz, along the deck) acts (default: the
    /// floating frame's centre of mass).
    pub panel_mount_m: Option<[f64; 3]>,
    /// Points traced in three directions (default: `feed_end` and `discharge_end`,
    /// the main frame's end centres, and `exciter`, the exciter's point).
    pub points: Option<Vec<NamedPoint>>,
}

impl Default for Frames3d {
    fn default() -> Self {
        Self {
            deck_inclination_deg: 0.0,
            main_frame_com_m: [0.0; 3],
            floating_frame_com_m: [0.0; 3],
            main_frame_inertia_kg_m2: None,
            floating_frame_inertia_kg_m2: None,
            supports: None,
            support_axial_ratio: 3.0,
            shear_rows: None,
            rss_across_ratio: 1.0,
            rss_compression_ratio: 6.0,
            rss_across_damping_n_s_per_m: 0.0,
            rss_compression_damping_n_s_per_m: 0.0,
            exciter: Exciter3d::default(),
            panel_mount_m: None,
            points: None,
        }
    }
}

fn finite3(x: &[f64; 3]) -> Option<f64> {
    x.iter().copied().find(|v| !v.is_finite())
}

fn unit_ok(x: &[f64; 3]) -> bool {
    finite3(x).is_none() && x.iter().map(|v| v * v).sum::<f64>() > 1e-24
}

impl Frames3d {
    /// Check the settings; `v(field, value, reason)` builds the error.
    pub fn validate<E>(&self, v: &dyn Fn(&str, f64, &str) -> E) -> Result<(), E> {
        let p = "testbed.frames_3d";
        let a = self.deck_inclination_deg;
        if !(a.is_finite() && a.abs() < 45.0) {
            return Err(v(
                &format!("{p}.deck_inclination_deg"),
                a,
                "the deck inclination must lie within (-45, 45) degrees",
            ));
        }
        let b = self.exciter.angle_deg;
        if !(b.is_finite() && b.abs() <= 180.0) {
            return Err(v(
                &format!("{p}.exciter.angle_deg"),
                b,
                "the exciter angle must lie within [-180, 180] degrees",
            ));
        }
        for (field, x) in [
            ("main_frame_com_m", Some(self.main_frame_com_m)),
            ("floating_frame_com_m", Some(self.floating_frame_com_m)),
            ("exciter.point_m", self.exciter.point_m),
            ("panel_mount_m", self.panel_mount_m),
        ] {
            if let Some(bad) = x.as_ref().and_then(finite3) {
                return Err(v(
                    &format!("{p}.{field}"),
                    bad,
                    "coordinates must be finite",
                ));
            }
        }
        for (field, x) in [
            ("main_frame_inertia_kg_m2", self.main_frame_inertia_kg_m2),
            (
                "floating_frame_inertia_kg_m2",
                self.floating_frame_inertia_kg_m2,
            ),
        ] {
            if let Some(i) = x {
                if let Some(&bad) = i.iter().find(|m| !(m.is_finite() && **m > 0.0)) {
                    return Err(v(
                        &format!("{p}.{field}"),
                        bad,
                        "principal moments of inertia must be positive",
                    ));
                }
                let [a, b, c] = i;
                if a + b < c || b + c < a || a + c < b {
                    return Err(v(
                        &format!("{p}.{field}"),
                        a.max(b).max(c),
                        "no rigid body has these moments (each must be at most the sum of the other two)",
                    ));
                }
            }
        }
        for (field, x) in [
            ("support_axial_ratio", self.support_axial_ratio),
            ("rss_across_ratio", self.rss_across_ratio),
            ("rss_compression_ratio", self.rss_compression_ratio),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(v(&format!("{p}.{field}"), x, "must be positive"));
            }
        }
        for (field, x) in [
            (
                "rss_across_damping_n_s_per_m",
                self.rss_across_damping_n_s_per_m,
            ),
            (
                "rss_compression_damping_n_s_per_m",
                self.rss_compression_damping_n_s_per_m,
            ),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(v(&format!("{p}.{field}"), x, "must be zero or positive"));
            }
        }
        if let Some(s) = &self.supports {
            if s.is_empty() {
                return Err(v(
                    &format!("{p}.supports"),
                    0.0,
                    "needs at least one support spring (or leave it out for the default four)",
                ));
            }
            for (i, m) in s.iter().enumerate() {
                let f = format!("{p}.supports[{i}]");
                if let Some(bad) = finite3(&m.position_m) {
                    return Err(v(
                        &format!("{f}.position_m"),
                        bad,
                        "coordinates must be finite",
                    ));
                }
                if !unit_ok(&m.axis) {
                    return Err(v(
                        &format!("{f}.axis"),
                        0.0,
                        "the axis must be a non-zero vector",
                    ));
                }
                for (name, x) in [
                    ("stiffness_along_n_per_m", m.stiffness_along_n_per_m),
                    ("stiffness_across_n_per_m", m.stiffness_across_n_per_m),
                    ("damping_along_n_s_per_m", m.damping_along_n_s_per_m),
                    ("damping_across_n_s_per_m", m.damping_across_n_s_per_m),
                ] {
                    if !(x.is_finite() && x >= 0.0) {
                        return Err(v(&format!("{f}.{name}"), x, "must be zero or positive"));
                    }
                }
            }
        }
        if let Some(rows) = &self.shear_rows {
            if rows.is_empty() {
                return Err(v(
                    &format!("{p}.shear_rows"),
                    0.0,
                    "needs at least one row (or leave it out for the default two)",
                ));
            }
            for (i, r) in rows.iter().enumerate() {
                let f = format!("{p}.shear_rows[{i}]");
                for (name, x) in [("from_m", r.from_m), ("to_m", r.to_m)] {
                    if let Some(bad) = finite3(&x) {
                        return Err(v(&format!("{f}.{name}"), bad, "coordinates must be finite"));
                    }
                }
                if r.count == 0 {
                    return Err(v(
                        &format!("{f}.count"),
                        0.0,
                        "a row needs at least one spring",
                    ));
                }
                for (name, x) in [
                    ("shear_direction", r.shear_direction),
                    ("compression_axis", r.compression_axis),
                ] {
                    if !unit_ok(&x) {
                        return Err(v(&format!("{f}.{name}"), 0.0, "must be a non-zero vector"));
                    }
                }
                let n = |x: [f64; 3]| {
                    let l = x.iter().map(|c| c * c).sum::<f64>().sqrt();
                    x.map(|c| c / l)
                };
                let (s, c) = (n(r.shear_direction), n(r.compression_axis));
                let dot: f64 = (0..3).map(|k| s[k] * c[k]).sum();
                if dot.abs() > 1e-6 {
                    return Err(v(
                        &format!("{f}.compression_axis"),
                        dot,
                        "must be perpendicular to shear_direction (this is the cosine between them)",
                    ));
                }
                for (name, x) in [
                    (
                        "stiffness_across_n_per_m",
                        r.stiffness_across_n_per_m.unwrap_or(0.0),
                    ),
                    (
                        "stiffness_compression_n_per_m",
                        r.stiffness_compression_n_per_m.unwrap_or(0.0),
                    ),
                    ("damping_across_n_s_per_m", r.damping_across_n_s_per_m),
                    (
                        "damping_compression_n_s_per_m",
                        r.damping_compression_n_s_per_m,
                    ),
                ] {
                    if !(x.is_finite() && x >= 0.0) {
                        return Err(v(&format!("{f}.{name}"), x, "must be zero or positive"));
                    }
                }
            }
        }
        if let Some(points) = &self.points {
            for (i, pt) in points.iter().enumerate() {
                let f = format!("{p}.points[{i}]");
                let ok = !pt.name.is_empty()
                    && pt
                        .name
                        .chars()
                        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
                if !ok {
                    return Err(v(
                        &format!("{f}.name"),
                        0.0,
                        "a point name must be non-empty lower-case letters, digits and _",
                    ));
                }
                if points[..i].iter().any(|q| q.name == pt.name) {
                    return Err(v(&format!("{f}.name"), 0.0, "point names must be unique"));
                }
                if let Some(bad) = finite3(&pt.position_m) {
                    return Err(v(
                        &format!("{f}.position_m"),
                        bad,
                        "coordinates must be finite",
                    ));
                }
            }
        }
        Ok(())
    }
}
