//! What a screen is judged by: the partition (Tromp) curve, the cut size d50 and the
//! sharpness Ep, undersize recovery and oversize contamination, and the geometric
//! passage probability of a single aperture.
//!
//! The partition number of a size class is the fraction of its mass that reports to
//! the oversize product: T = O / (O + U), from the two products' masses (at steady
//! state the feed of a class equals its two products). d25, d50 and d75 are the sizes
//! where T = 0.25, 0.5, 0.75, interpolated linearly in T against log size between the
//! classes on either side of the first crossing; Ep = (d75 − d25) / 2 (the écart
//! probable). Recovery and contamination are taken against a cut size: undersize
//! recovery is the mass of the feed finer than the cut that reports to the undersize,
//! over the feed's mass finer than the cut; oversize contamination is the mass in the
//! oversize product finer than the cut over the oversize product's mass.

use serde::Serialize;

/// One size class's products.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClassProducts {
    /// Sphere diameter representing the class, m.
    pub diameter_m: f64,
    /// Mass of the class reporting to the oversize product, kg.
    pub oversize_kg: f64,
    /// Mass of the class reporting to the undersize product, kg.
    pub undersize_kg: f64,
}

impl ClassProducts {
    /// The class's partition number T (fraction to the oversize); `None` when neither
    /// product holds any of it.
    pub fn partition(&self) -> Option<f64> {
        let total = self.oversize_kg + self.undersize_kg;
        (total > 0.0).then(|| self.oversize_kg / total)
    }
}

/// The screen's figures from its products.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Separation {
    /// Per class: diameter (m) and partition number (classes with no product left out).
    pub curve: Vec<(f64, f64)>,
    /// Size with T = 0.25, m (`None` when the curve does not cross it).
    pub d25_m: Option<f64>,
    /// Cut size, T = 0.5, m.
    pub d50_m: Option<f64>,
    /// Size with T = 0.75, m.
    pub d75_m: Option<f64>,
    /// Ep = (d75 − d25) / 2, m.
    pub ep_m: Option<f64>,
    /// Undersize recovery against `cut_m` (`None` without feed finer than the cut).
    pub undersize_recovery: Option<f64>,
    /// Oversize contamination against `cut_m` (`None` without oversize product).
    pub oversize_contamination: Option<f64>,
    /// The cut size recovery and contamination are taken against, m.
    pub cut_m: f64,
}

/// The size where the partition curve first reaches `level`, interpolated in T
/// against ln d; `None` if it never does (or starts above it).
pub fn size_at(curve: &[(f64, f64)], level: f64) -> Option<f64> {
    if curve.first().is_none_or(|&(_, t)| t >= level) {
        return None;
    }
    curve.windows(2).find_map(|w| {
        let ((d0, t0), (d1, t1)) = (w[0], w[1]);
        (t0 < level && t1 >= level).then(|| {
            let f = (level - t0) / (t1 - t0);
            (d0.ln() + f * (d1.ln() - d0.ln())).exp()
        })
    })
}

/// The separation figures of `classes` (any order) against the cut size `cut_m`.
pub fn separation(classes: &[ClassProducts], cut_m: f64) -> Separation {
    let mut sorted = classes.to_vec();
    sorted.sort_by(|a, b| a.diameter_m.total_cmp(&b.diameter_m));
    let curve: Vec<(f64, f64)> = sorted
        .iter()
        .filter_map(|c| c.partition().map(|t| (c.diameter_m, t)))
        .collect();
    let (d25, d50, d75) = (
        size_at(&curve, 0.25),
        size_at(&curve, 0.5),
        size_at(&curve, 0.75),
    );
    let fine = |c: &&ClassProducts| c.diameter_m < cut_m;
    let fine_feed: f64 = sorted
        .iter()
        .filter(fine)
        .map(|c| c.oversize_kg + c.undersize_kg)
        .sum();
    let fine_under: f64 = sorted.iter().filter(fine).map(|c| c.undersize_kg).sum();
    let fine_over: f64 = sorted.iter().filter(fine).map(|c| c.oversize_kg).sum();
    let oversize: f64 = sorted.iter().map(|c| c.oversize_kg).sum();
    Separation {
        curve,
        d25_m: d25,
        d50_m: d50,
        d75_m: d75,
        ep_m: d25.zip(d75).map(|(a, b)| (b - a) / 2.0),
        undersize_recovery: (fine_feed > 0.0).then(|| fine_under / fine_feed),
        oversize_contamination: (oversize > 0.0).then(|| fine_over / oversize),
        cut_m,
    }
}

/// Gaudin's probability that a sphere of diameter `d_m`, presented once at a random
/// position over a rectangular aperture `aperture_m` = a × b on a grid of pitch
/// `pitch_m` (aperture plus bar width w in each direction), passes without touching
/// the bars: p = (a − d)(b − d) / ((a + w_a)(b + w_b)), zero when the sphere does not
/// fit. With equal bars this is the textbook (a − d)(b − d) / ((a + w)(b + w)).
pub fn gaudin_passage(aperture_m: [f64; 2], pitch_m: [f64; 2], d_m: f64) -> f64 {
    let [a, b] = aperture_m;
    if d_m >= a || d_m >= b {
        return 0.0;
    }
    (a - d_m) * (b - d_m) / (pitch_m[0] * pitch_m[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn class(d_mm: f64, t: f64) -> ClassProducts {
        ClassProducts {
            diameter_m: d_mm * 1e-3,
            oversize_kg: t,
            undersize_kg: 1.0 - t,
        }
    }

    #[test]
    fn cut_size_and_ep_interpolate_in_log_size() {
        // A logistic curve in ln d centred on 8 mm: T = 1 / (1 + (8/d)^k). Between
        // class sizes the log-linear interpolation is close to the curve, and on a
        // class size it is exact.
        let k = 4.0;
        let t = |d: f64| 1.0 / (1.0 + (8.0f64 / d).powf(k));
        let classes: Vec<_> = [2.0, 4.0, 8.0, 16.0, 32.0]
            .iter()
            .map(|&d| class(d, t(d)))
            .collect();
        let s = separation(&classes, 0.008);
        assert!((s.d50_m.unwrap() - 0.008).abs() < 1e-12);
        // d25, d75 fall between 4–8 and 8–16 mm, symmetric in ln d about 8 mm.
        let (d25, d75) = (s.d25_m.unwrap(), s.d75_m.unwrap());
        assert!(d25 > 0.004 && d25 < 0.008 && d75 > 0.008 && d75 < 0.016);
        assert!((d25 * d75 - 0.008f64 * 0.008).abs() < 1e-12);
        assert!((s.ep_m.unwrap() - (d75 - d25) / 2.0).abs() < 1e-15);
    }

    #[test]
    fn recovery_and_contamination_weigh_the_masses() {
        let classes = [
            ClassProducts {
                diameter_m: 0.003,
                oversize_kg: 1.0,
                undersize_kg: 3.0,
            },
            ClassProducts {
                diameter_m: 0.012,
                oversize_kg: 5.0,
                undersize_kg: 0.0,
            },
        ];
        let s = separation(&classes, 0.008);
        assert_eq!(s.undersize_recovery, Some(0.75));
        assert_eq!(s.oversize_contamination, Some(1.0 / 6.0));
        // The curve goes 0.25 → 1: d25 is the fine class itself.
        assert_eq!(s.d25_m, None, "T starts at 0.25, it does not cross it");
        assert!(s.d50_m.is_some());
    }

    #[test]
    fn a_screen_that_passes_nothing_has_no_cut() {
        let classes = [class(3.0, 1.0), class(12.0, 1.0)];
        let s = separation(&classes, 0.008);
        assert_eq!(s.d50_m, None);
        assert_eq!(s.undersize_recovery, Some(0.0));
        assert_eq!(s.oversize_contamination, Some(0.5));
    }

    #[test]
    fn gaudin_limits() {
        // A point passes with the open-area fraction; a sphere as wide as the short
        // side never passes.
        let (hole, pitch) = ([8.0, 25.0], [20.5, 37.5]);
        let open = 8.0 * 25.0 / (20.5 * 37.5);
        assert!((gaudin_passage(hole, pitch, 0.0) - open).abs() < 1e-15);
        assert_eq!(gaudin_passage(hole, pitch, 8.0), 0.0);
        let p = |d| gaudin_passage(hole, [13.0, 30.0], d);
        assert!(p(2.0) > p(4.0) && p(4.0) > p(6.0) && p(6.0) > 0.0);
        // Equal bars w: the textbook form.
        let w = 3.0;
        let textbook = (8.0 - 2.0) * (25.0 - 2.0) / ((8.0 + w) * (25.0 + w));
        assert!((gaudin_passage(hole, [8.0 + w, 25.0 + w], 2.0) - textbook).abs() < 1e-15);
    }
}
