//! The machine's trace channels, listed once: names and units of the lumped model's and
//! the testbed's traces (the same names, units and order in both), the columns of their
//! CSV files and the fields of the `/trace` topic in recordings, which the Foxglove
//! layouts in `assets/foxglove/` name. x1 and x2 follow Eq. 18: x1 the main frame's
//! displacement, x2 the floating frame's displacement *relative to* the main frame.

/// Main frame displacement x1, m.
pub const X1: &str = "x1_m";
/// Floating frame displacement relative to the main frame, x2, m.
pub const X2: &str = "x2_m";
/// Main frame velocity, m/s.
pub const V1: &str = "v1_m_s";
/// Relative velocity of the floating frame, m/s.
pub const V2: &str = "v2_m_s";
/// Exciter force F0·cos(ωt) on the main frame, N.
pub const EXCITER_FORCE: &str = "exciter_force_n";
/// Support spring force k1·x1 + c1·ẋ1 (resisting), N.
pub const SUPPORT_FORCE: &str = "support_force_n";
/// Elastic force of the shear-spring bank F_E = 24·k_e·x2, N.
pub const RSS_ELASTIC_FORCE: &str = "rss_elastic_force_n";
/// Friction force of the bank F_F (Eqs. 19–21), N.
pub const RSS_FRICTION_FORCE: &str = "rss_friction_force_n";
/// Viscoelastic force of the bank F_V = 24·b·D^α x2 (Eq. 22), N.
pub const RSS_VISCOUS_FORCE: &str = "rss_viscous_force_n";
/// Force of the panel element F_ez + F_vz (resisting x2), N.
pub const PANEL_FORCE: &str = "panel_force_n";
/// The loop amplitude x0 the shear-spring polynomials use, m.
pub const RSS_X0: &str = "rss_x0_m";

/// Every channel, in trace order, with its unit: the lumped model's full trace and the
/// testbed's trace both have exactly these, so one Foxglove layout and one analysis
/// serve both.
pub const ALL: [(&str, &str); 11] = [
    (X1, "m"),
    (X2, "m"),
    (V1, "m/s"),
    (V2, "m/s"),
    (EXCITER_FORCE, "N"),
    (RSS_ELASTIC_FORCE, "N"),
    (RSS_FRICTION_FORCE, "N"),
    (RSS_VISCOUS_FORCE, "N"),
    (PANEL_FORCE, "N"),
    (SUPPORT_FORCE, "N"),
    (RSS_X0, "m"),
];

/// The motion channels (x1, x2 and their velocities): the first four of [`ALL`], what
/// a run with [`Detail::Motion`](crate::engine::Detail::Motion) keeps.
pub const MOTION: &[(&str, &str)] = ALL.split_at(4).0;

/// The 3D machine's (`testbed.x_only: false`) channels after [`ALL`]: each frame's
/// centre-of-mass displacement from the static equilibrium and its rotation vector
/// from the equilibrium orientation (machine axes: x along the deck, y normal, z
/// across). Its traced points follow, [`POINT_SUFFIXES`] each. A 3D run's force
/// channels in [`ALL`] are about the static equilibrium (the preloads left out), and
/// its x1, x2 are the frames' box-centre displacements along x, as in the x-only world.
pub const FRAMES_3D: [(&str, &str); 12] = [
    ("main_x_m", "m"),
    ("main_y_m", "m"),
    ("main_z_m", "m"),
    ("main_rx_rad", "rad"),
    ("main_ry_rad", "rad"),
    ("main_rz_rad", "rad"),
    ("floating_x_m", "m"),
    ("floating_y_m", "m"),
    ("floating_z_m", "m"),
    ("floating_rx_rad", "rad"),
    ("floating_ry_rad", "rad"),
    ("floating_rz_rad", "rad"),
];

/// Suffixes of a traced point's channels `{point}{suffix}`: its displacement from the
/// static equilibrium along x, y, z, m.
pub const POINT_SUFFIXES: [&str; 3] = ["_x_m", "_y_m", "_z_m"];

/// Every channel of a 3D run with traced points `points`, in trace order: [`ALL`],
/// [`FRAMES_3D`], then each point's three.
pub fn frames_3d(points: &[&str]) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = ALL
        .iter()
        .chain(FRAMES_3D.iter())
        .map(|(n, u)| (n.to_string(), u.to_string()))
        .collect();
    for p in points {
        for s in POINT_SUFFIXES {
            out.push((format!("{p}{s}"), "m".to_string()));
        }
    }
    out
}
