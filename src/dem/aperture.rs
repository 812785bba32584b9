//! [`AperturePlate`]: a plate with a rectangular grid of rectangular apertures, as a
//! compound of cuboids with real gaps, and the side baffles beside a deck.
//!
//! The plate lies in x–z (x along the deck, z across it), thickness along y, centred on
//! its local origin. Holes sit on a grid of pitch `pitch_m` centred on the plate. The
//! solid is cut into full-width strips between the rows of holes and, within each
//! row, pieces between the holes: `(n_x + 1) + n_x (n_z + 1)` cuboids for `n_x × n_z`
//! holes, none overlapping, so the compound's volume is exactly the plate's minus the
//! holes' (tested).

use rapier3d_f64::prelude::{ColliderBuilder, Pose, SharedShape, Vector};

use super::DemError;
use crate::scenario::{PAPER_PANEL_SPAN_M, PAPER_PANEL_WIDTH_M};

/// Panel thickness, m (§3.2: 150 × 328 × 4 mm).
pub const PAPER_PANEL_THICKNESS_M: f64 = 4.0e-3;
/// Aperture size along x and z, m (§3.2: 8 × 25 mm; the paper gives no orientation:
/// here the 8 mm side runs along the deck, so one row fits each 20.5 mm segment).
pub const PAPER_APERTURE_M: [f64; 2] = [8.0e-3, 25.0e-3];
/// Default number of panel segments (at least 16: one aperture row each).
pub const DEFAULT_SEGMENTS: usize = 16;
/// Default hole pitch across the deck, m. Not given by the paper: five apertures across
/// the 150 mm width.
pub const DEFAULT_PITCH_Z_M: f64 = 0.030;

/// A plate with apertures.
#[derive(Debug, Clone, PartialEq)]
pub struct AperturePlate {
    /// Length along x, m.
    pub length_m: f64,
    /// Width along z, m.
    pub width_m: f64,
    /// Thickness along y, m.
    pub thickness_m: f64,
    /// Aperture size along x and z, m.
    pub aperture_m: [f64; 2],
    /// Hole pitch along x and z, m.
    pub pitch_m: [f64; 2],
}

impl AperturePlate {
    /// One segment of the paper's panel cut into `segments` along its 328 mm span: one
    /// row of 8 × 25 mm apertures, five across the 150 mm width.
    pub fn paper_segment(segments: usize) -> Self {
        let length_m = PAPER_PANEL_SPAN_M / segments.max(1) as f64;
        Self {
            length_m,
            width_m: PAPER_PANEL_WIDTH_M,
            thickness_m: PAPER_PANEL_THICKNESS_M,
            aperture_m: PAPER_APERTURE_M,
            pitch_m: [length_m, DEFAULT_PITCH_Z_M],
        }
    }

    /// The whole paper panel as one plate (the hole grid of [`DEFAULT_SEGMENTS`]
    /// segments).
    pub fn paper_panel() -> Self {
        Self {
            length_m: PAPER_PANEL_SPAN_M,
            ..Self::paper_segment(DEFAULT_SEGMENTS)
        }
    }

    /// Number of holes along x and z.
    pub fn hole_counts(&self) -> [usize; 2] {
        let n = |extent: f64, pitch: f64| {
            // A relative tolerance keeps `length = k · pitch` at k holes despite rounding.
            (extent / pitch * (1.0 + 1e-9)).floor().max(0.0) as usize
        };
        [
            n(self.length_m, self.pitch_m[0]),
            n(self.width_m, self.pitch_m[1]),
        ]
    }

    /// Hole centres `(x, z)` in the plate's frame, m.
    pub fn hole_centers(&self) -> Vec<[f64; 2]> {
        let [nx, nz] = self.hole_counts();
        let xs = centres(nx, self.pitch_m[0]);
        let zs = centres(nz, self.pitch_m[1]);
        xs.iter()
            .flat_map(|&x| zs.iter().map(move |&z| [x, z]))
            .collect()
    }

    /// Open area over plate area.
    pub fn open_area_fraction(&self) -> f64 {
        let [nx, nz] = self.hole_counts();
        (nx * nz) as f64 * self.aperture_m[0] * self.aperture_m[1] / (self.length_m * self.width_m)
    }

    /// Check that the apertures fit with solid webs between and around them.
    pub fn validate(&self) -> Result<(), DemError> {
        for (field, x) in [
            ("length_m", self.length_m),
            ("width_m", self.width_m),
            ("thickness_m", self.thickness_m),
            ("aperture_m[0]", self.aperture_m[0]),
            ("aperture_m[1]", self.aperture_m[1]),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(DemError::invalid(
                    &format!("aperture_plate.{field}"),
                    x,
                    "must be positive",
                ));
            }
        }
        let [nx, nz] = self.hole_counts();
        if nx == 0
            || nz == 0
            || self.aperture_m[0] >= self.pitch_m[0]
            || self.aperture_m[1] >= self.pitch_m[1]
        {
            return Err(DemError::ApertureDoesNotFit {
                aperture_m: self.aperture_m,
                pitch_m: self.pitch_m,
                length_m: self.length_m,
                width_m: self.width_m,
            });
        }
        Ok(())
    }

    /// The cuboids `(centre (x, z), half extents (x, z))` that make the solid part.
    pub fn pieces(&self) -> Vec<([f64; 2], [f64; 2])> {
        let [nx, nz] = self.hole_counts();
        let x_edges = edges(
            self.length_m,
            &centres(nx, self.pitch_m[0]),
            self.aperture_m[0],
        );
        let z_edges = edges(
            self.width_m,
            &centres(nz, self.pitch_m[1]),
            self.aperture_m[1],
        );
        let mut out = Vec::new();
        // Even intervals of the edge list are solid, odd ones are rows of holes.
        for (i, w) in x_edges.windows(2).enumerate() {
            let (cx, hx) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
            if i % 2 == 0 {
                out.push(([cx, 0.0], [hx, 0.5 * self.width_m]));
            } else {
                for v in z_edges.windows(2).step_by(2) {
                    out.push(([cx, 0.5 * (v[0] + v[1])], [hx, 0.5 * (v[1] - v[0])]));
                }
            }
        }
        out
    }

    /// The plate as a compound shape (local frame: centred, top face at `+thickness/2`).
    pub fn shape(&self) -> Result<SharedShape, DemError> {
        self.validate()?;
        let hy = 0.5 * self.thickness_m;
        let parts = self
            .pieces()
            .into_iter()
            .map(|([cx, cz], [hx, hz])| {
                (
                    Pose::translation(cx, 0.0, cz),
                    SharedShape::cuboid(hx, hy, hz),
                )
            })
            .collect();
        Ok(SharedShape::compound(parts))
    }
}

/// A collider builder of `plate` (no material yet: tag it with
/// [`MaterialTable::collider`](super::MaterialTable::collider) and [`MaterialTag::Panel`](super::MaterialTag::Panel)).
pub fn aperture_plate(plate: &AperturePlate) -> Result<ColliderBuilder, DemError> {
    Ok(ColliderBuilder::new(plate.shape()?))
}

/// Two side baffles (cuboids) standing on a deck of `length_m` along x whose inner faces
/// are at z = ±`inner_half_width_m`, spanning y from `y_bottom_m` up by `height_m`.
/// Untagged: give them [`MaterialTag::Baffle`](super::MaterialTag::Baffle).
pub fn side_baffles(
    length_m: f64,
    inner_half_width_m: f64,
    y_bottom_m: f64,
    height_m: f64,
    thickness_m: f64,
) -> [ColliderBuilder; 2] {
    let (hx, hy, hz) = (0.5 * length_m, 0.5 * height_m, 0.5 * thickness_m);
    let yc = y_bottom_m + hy;
    [-1.0, 1.0].map(|side: f64| {
        ColliderBuilder::cuboid(hx, hy, hz).translation(Vector::new(
            0.0,
            yc,
            side * (inner_half_width_m + hz),
        ))
    })
}

fn centres(n: usize, pitch: f64) -> Vec<f64> {
    (0..n)
        .map(|i| (i as f64 - 0.5 * (n as f64 - 1.0)) * pitch)
        .collect()
}

/// Plate edge, then each hole's two edges, then the other plate edge.
fn edges(extent: f64, centres: &[f64], hole: f64) -> Vec<f64> {
    let mut e = vec![-0.5 * extent];
    for c in centres {
        e.push(c - 0.5 * hole);
        e.push(c + 0.5 * hole);
    }
    e.push(0.5 * extent);
    e
}
