//! [`ScreeningCounter`]: particles that passed through the deck, per size class.
//!
//! A particle has *passed* once its centre is more than its radius below the deck's
//! lower face (it is wholly under the deck) while within the deck's x range, so
//! particles leaving over the discharge end are not counted. Each particle counts
//! once. Screening efficiency is reported as undersize recovery:
//!
//! `E_u = passed undersize / total undersize`,
//!
//! undersize being the classes whose diameter is below the cut size. The passing rate
//! over time is a [`Trace`]: cumulative passed per class and in total, and the rate
//! (particles/s) between consecutive samples.

use serde::Serialize;

use crate::trace::Trace;

/// Tally of one size class.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassTally {
    /// Radius of the class, m.
    pub radius_m: f64,
    /// True when its diameter is below the cut size.
    pub undersize: bool,
    /// Particles of the class.
    pub total: usize,
    /// Particles of the class that passed.
    pub passed: usize,
}

/// What a run reports about screening.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScreeningSummary {
    /// Cut size, m.
    pub cut_size_m: f64,
    /// Per class tallies.
    pub classes: Vec<ClassTally>,
    /// Particles that passed, all classes.
    pub passed_total: usize,
    /// Passed undersize over total undersize; `None` without undersize particles (the
    /// paper's 9 mm smallest spheres are all oversize for its 8 mm apertures).
    pub undersize_recovery: Option<f64>,
    /// Oversize particles that passed (misplaced material; should be 0 for rigid
    /// apertures).
    pub oversize_passed: usize,
}

/// Counts particles passing through a deck.
#[derive(Debug, Clone)]
pub struct ScreeningCounter {
    cut_size_m: f64,
    x_range_m: [f64; 2],
    classes: Vec<ClassTally>,
    class_of: Vec<usize>,
    passed: Vec<bool>,
    trace: Trace,
    last: Option<(f64, usize)>,
}

impl ScreeningCounter {
    /// A counter for particles whose class indices are `class_of` (one per particle)
    /// among classes of radii `radii_m`, with `cut_size_m` and a deck spanning
    /// `x_range_m`.
    pub fn new(
        radii_m: &[f64],
        class_of: Vec<usize>,
        cut_size_m: f64,
        x_range_m: [f64; 2],
    ) -> Self {
        let mut classes: Vec<ClassTally> = radii_m
            .iter()
            .map(|&radius_m| ClassTally {
                radius_m,
                undersize: 2.0 * radius_m < cut_size_m,
                total: 0,
                passed: 0,
            })
            .collect();
        for &c in &class_of {
            classes[c].total += 1;
        }
        let mut names: Vec<(String, String)> = vec![
            ("passed_total".into(), "1".into()),
            ("passing_rate_per_s".into(), "1/s".into()),
        ];
        for (i, c) in classes.iter().enumerate() {
            names.push((
                format!("passed_class{i}_r{:.1}mm", c.radius_m * 1e3),
                "1".into(),
            ));
        }
        let refs: Vec<(&str, &str)> = names
            .iter()
            .map(|(a, b)| (a.as_str(), b.as_str()))
            .collect();
        Self {
            cut_size_m,
            x_range_m,
            passed: vec![false; class_of.len()],
            class_of,
            classes,
            trace: Trace::new(&refs),
            last: None,
        }
    }

    /// Check particle `index` at `center_m` against a deck whose lower face is at
    /// `deck_bottom_y_m`; returns true when it passed just now.
    pub fn observe(&mut self, index: usize, center_m: [f64; 3], deck_bottom_y_m: f64) -> bool {
        if self.passed[index] {
            return false;
        }
        let c = self.class_of[index];
        let r = self.classes[c].radius_m;
        let under = center_m[1] < deck_bottom_y_m - r;
        let within = (self.x_range_m[0]..=self.x_range_m[1]).contains(&center_m[0]);
        if under && within {
            self.passed[index] = true;
            self.classes[c].passed += 1;
            true
        } else {
            false
        }
    }

    /// Whether particle `index` has passed.
    pub fn has_passed(&self, index: usize) -> bool {
        self.passed[index]
    }

    /// Particles that passed, all classes.
    pub fn passed_total(&self) -> usize {
        self.classes.iter().map(|c| c.passed).sum()
    }

    /// Append one sample at `t_s` to the passing trace.
    pub fn sample(&mut self, t_s: f64) {
        let total = self.passed_total();
        let rate = match self.last {
            Some((t0, n0)) if t_s > t0 => (total - n0) as f64 / (t_s - t0),
            _ => 0.0,
        };
        let mut row = vec![total as f64, rate];
        row.extend(self.classes.iter().map(|c| c.passed as f64));
        self.trace.push(t_s, &row);
        self.last = Some((t_s, total));
    }

    /// The passing trace sampled so far.
    pub fn trace(&self) -> &Trace {
        &self.trace
    }

    /// Tallies and undersize recovery.
    pub fn summary(&self) -> ScreeningSummary {
        let (under_total, under_passed) = self
            .classes
            .iter()
            .filter(|c| c.undersize)
            .fold((0, 0), |(t, p), c| (t + c.total, p + c.passed));
        ScreeningSummary {
            cut_size_m: self.cut_size_m,
            classes: self.classes.clone(),
            passed_total: self.passed_total(),
            undersize_recovery: (under_total > 0).then(|| under_passed as f64 / under_total as f64),
            oversize_passed: self
                .classes
                .iter()
                .filter(|c| !c.undersize)
                .map(|c| c.passed)
                .sum(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_each_particle_once_and_only_under_the_deck_within_its_span() {
        // Two classes, 4 mm and 6 mm radius; cut size 10 mm: class 0 undersize.
        let mut c = ScreeningCounter::new(&[4e-3, 6e-3], vec![0, 0, 1, 0], 10e-3, [-0.1, 0.1]);
        let deck = 0.0;
        assert!(!c.observe(0, [0.0, -3e-3, 0.0], deck)); // partly inside the deck
        assert!(c.observe(0, [0.0, -5e-3, 0.0], deck)); // wholly below
        assert!(!c.observe(0, [0.0, -1.0, 0.0], deck)); // already counted
        assert!(!c.observe(1, [0.2, -1.0, 0.0], deck)); // off the discharge end
        assert!(c.observe(2, [0.05, -7e-3, 0.0], deck));
        c.sample(1.0);
        c.sample(2.0);
        let s = c.summary();
        assert_eq!(s.passed_total, 2);
        assert_eq!(s.classes[0].total, 3);
        assert_eq!(s.undersize_recovery, Some(1.0 / 3.0));
        assert_eq!(s.oversize_passed, 1);
        let rate = c.trace().channel("passing_rate_per_s").unwrap();
        assert_eq!(rate, &[0.0, 0.0]);
    }

    #[test]
    fn no_undersize_gives_no_recovery() {
        let c = ScreeningCounter::new(&[4.5e-3], vec![0; 3], 8e-3, [-1.0, 1.0]);
        assert_eq!(c.summary().undersize_recovery, None);
    }
}
