//! [`ScreenConfig`]: the `screen` section of a scenario — a deck of flip-flow panels in
//! series under a continuous feed (`flipflow screen`, docs/screen.md).
//!
//! Plain data with SI defaults. The panels themselves are the scenario's
//! `panel_chain` (each panel a copy of it), the particles' material (density,
//! friction, restitution) and the cut size are the `particles` section's; this section
//! says how many panels, how they are stepped and inclined, and what is fed how fast.

use serde::{Deserialize, Serialize};

use crate::screen::feed::{FeedDistribution, SizeClass};

/// Most size classes a feed may have.
pub const MAX_FEED_CLASSES: usize = 64;

/// The default feed: six classes from 5 to 12 mm (mass fractions), half of the mass
/// finer than the paper's 8 mm aperture short side.
pub fn default_feed() -> FeedDistribution {
    let c = |d_mm: f64, f: f64| SizeClass {
        diameter_m: d_mm * 1e-3,
        mass_fraction: f,
    };
    FeedDistribution::Classes(vec![
        c(5.0, 0.15),
        c(6.0, 0.15),
        c(7.0, 0.2),
        c(9.0, 0.2),
        c(10.0, 0.15),
        c(12.0, 0.15),
    ])
}

/// A deck of `panels` flip-flow panels under a feed (the `screen` section).
///
/// Geometry (docs/screen.md): x along the deck from the feed end, y normal to it, z
/// across. Panel i is the scenario's `panel_chain`, clamp A (upstream) on a crossbeam
/// of the main frame, clamp B (downstream) on a crossbeam of the floating frame, so
/// every panel stretches when x2 > 0 and slackens when x2 < 0: all panels slacken and
/// snap together. Panel i + 1 starts `overlap_m` upstream of panel i's end and
/// `step_m` below it (a cascade: the crossbeams of the two frames alternate along the
/// deck and material drops from one panel onto the next); the pitch along the deck is
/// `panel_chain.length_m · mount_stretch − overlap_m`. Gravity in the deck's world is
/// tilted by `inclination_deg`, so the deck falls towards the discharge end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScreenConfig {
    /// Number of panels in series.
    pub panels: u32,
    /// Deck inclination α, degrees (the discharge end lower).
    pub inclination_deg: f64,
    /// How far panel i + 1 starts upstream of panel i's downstream clamp, m (more than
    /// the relative stroke x2, so no gap opens between them).
    pub overlap_m: f64,
    /// How far panel i + 1 lies below panel i, m (room for the largest particle to
    /// pass under panel i's end onto panel i + 1).
    pub step_m: f64,
    /// The feed's size distribution.
    pub feed: FeedDistribution,
    /// Feed rate per metre of deck width, t/(h·m), used unless `feed_rate_t_h` is set.
    pub feed_rate_t_h_per_m: f64,
    /// Feed rate of the whole deck, t/h (overrides `feed_rate_t_h_per_m`).
    pub feed_rate_t_h: Option<f64>,
    /// Length of the feed box along the deck from the back wall, m.
    pub feed_box_length_m: f64,
    /// Height of the feed box's floor above panel 0's upper face, m.
    pub feed_box_drop_m: f64,
    /// Height of the feed box, m.
    pub feed_box_height_m: f64,
    /// Speed along the deck the fed particles start with, m/s.
    pub feed_speed_m_s: f64,
    /// Placement tries per particle and step in the feed box.
    pub feed_attempts: u32,
    /// Width of the time bins of the steady-state test and the rate traces, s.
    pub bin_s: f64,
    /// Length of the window over which hold-up and product rates must stay within
    /// `steady_tolerance` of their means, s (whole bins).
    pub steady_window_s: f64,
    /// Tolerance of the steady-state test, a fraction of each series' mean.
    pub steady_tolerance: f64,
}

impl Default for ScreenConfig {
    fn default() -> Self {
        Self {
            panels: 6,
            inclination_deg: 8.0,
            overlap_m: 0.02,
            step_m: 0.02,
            feed: default_feed(),
            feed_rate_t_h_per_m: 20.0,
            feed_rate_t_h: None,
            feed_box_length_m: 0.08,
            feed_box_drop_m: 0.01,
            feed_box_height_m: 0.04,
            feed_speed_m_s: 0.2,
            feed_attempts: 20,
            bin_s: 1.0,
            steady_window_s: 3.0,
            steady_tolerance: 0.25,
        }
    }
}

impl ScreenConfig {
    /// The feed rate of a deck `width_m` wide, kg/s.
    pub fn feed_rate_kg_s(&self, width_m: f64) -> f64 {
        let t_h = self
            .feed_rate_t_h
            .unwrap_or(self.feed_rate_t_h_per_m * width_m);
        t_h * 1000.0 / 3600.0
    }

    /// Bins in the steady-state window (at least one).
    pub fn window_bins(&self) -> usize {
        ((self.steady_window_s / self.bin_s).round() as usize).max(1)
    }

    /// Check every field; `v(field, value, reason)` builds the error.
    pub fn validate<E>(&self, v: &dyn Fn(&str, f64, &str) -> E) -> Result<(), E> {
        if self.panels == 0 {
            return Err(v("screen.panels", 0.0, "needs at least one panel"));
        }
        if !(self.inclination_deg.is_finite() && (-45.0..=45.0).contains(&self.inclination_deg)) {
            return Err(v(
                "screen.inclination_deg",
                self.inclination_deg,
                "must be within [−45, 45] degrees",
            ));
        }
        let positive = [
            ("screen.overlap_m", self.overlap_m),
            ("screen.step_m", self.step_m),
            ("screen.feed_box_length_m", self.feed_box_length_m),
            ("screen.feed_box_height_m", self.feed_box_height_m),
            ("screen.bin_s", self.bin_s),
            ("screen.steady_window_s", self.steady_window_s),
            ("screen.steady_tolerance", self.steady_tolerance),
        ];
        for (field, x) in positive {
            if !(x.is_finite() && x > 0.0) {
                return Err(v(field, x, "must be positive"));
            }
        }
        for (field, x) in [
            ("screen.feed_box_drop_m", self.feed_box_drop_m),
            ("screen.feed_rate_t_h_per_m", self.feed_rate_t_h_per_m),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(v(field, x, "must be zero or positive"));
            }
        }
        if let Some(r) = self.feed_rate_t_h
            && !(r.is_finite() && r >= 0.0)
        {
            return Err(v("screen.feed_rate_t_h", r, "must be zero or positive"));
        }
        if !self.feed_speed_m_s.is_finite() {
            return Err(v(
                "screen.feed_speed_m_s",
                self.feed_speed_m_s,
                "must be finite",
            ));
        }
        if self.feed_attempts == 0 {
            return Err(v("screen.feed_attempts", 0.0, "must be at least 1"));
        }
        let classes = match &self.feed {
            FeedDistribution::Classes(c) => c.len(),
            FeedDistribution::GatesGaudinSchuhmann { classes, .. }
            | FeedDistribution::RosinRammler { classes, .. } => *classes,
        };
        if classes > MAX_FEED_CLASSES {
            return Err(v(
                "screen.feed.classes",
                classes as f64,
                "at most 64 size classes",
            ));
        }
        if let Err(e) = self.feed.classes() {
            let crate::screen::FeedError::Invalid {
                field,
                value,
                reason,
            } = e;
            return Err(v(&format!("screen.feed.{field}"), value, reason));
        }
        Ok(())
    }

    /// Check the section against the panel it copies: the overlap must exceed the
    /// panel's relative stroke allowance and leave most of the panel, the step must let
    /// the largest fed particle under the upstream panel's end, and the feed box must
    /// fit the largest particle.
    pub fn validate_with_panel<E>(
        &self,
        panel: &super::PanelChainConfig,
        v: &dyn Fn(&str, f64, &str) -> E,
    ) -> Result<(), E> {
        let span = panel.length_m * panel.mount_stretch;
        if self.overlap_m <= panel.end_wall_stroke_m || self.overlap_m >= 0.5 * span {
            return Err(v(
                "screen.overlap_m",
                self.overlap_m,
                "must exceed panel_chain.end_wall_stroke_m (so no gap opens between two \
                 panels) and be less than half a panel's span",
            ));
        }
        let d_max = self
            .feed
            .classes()
            .map(|c| c.iter().map(|k| k.diameter_m).fold(0.0, f64::max))
            .unwrap_or(0.0);
        if self.step_m < d_max + panel.thickness_m {
            return Err(v(
                "screen.step_m",
                self.step_m,
                "must be at least the largest feed diameter plus the panel thickness",
            ));
        }
        if self.feed_box_height_m < d_max || self.feed_box_length_m < d_max {
            return Err(v(
                "screen.feed_box_height_m",
                self.feed_box_height_m,
                "the feed box (feed_box_length_m × feed_box_height_m) must hold the largest \
                 feed particle",
            ));
        }
        if self.feed_box_length_m > span - self.overlap_m {
            return Err(v(
                "screen.feed_box_length_m",
                self.feed_box_length_m,
                "must lie over the first panel (shorter than its span less the overlap)",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(c: &ScreenConfig) -> Option<String> {
        c.validate(&|f: &str, x: f64, r: &str| format!("{f} = {x}: {r}"))
            .err()
            .or_else(|| {
                c.validate_with_panel(
                    &super::super::PanelChainConfig::taut(),
                    &|f: &str, x: f64, r: &str| format!("{f} = {x}: {r}"),
                )
                .err()
            })
    }

    #[test]
    fn defaults_are_valid_and_bad_fields_are_named() {
        assert_eq!(err(&ScreenConfig::default()), None);
        let bad = |f: fn(&mut ScreenConfig), field: &str| {
            let mut c = ScreenConfig::default();
            f(&mut c);
            let e = err(&c).expect("invalid");
            assert!(e.starts_with(field), "{e}");
        };
        bad(|c| c.panels = 0, "screen.panels");
        bad(|c| c.inclination_deg = 60.0, "screen.inclination_deg");
        bad(|c| c.overlap_m = 0.005, "screen.overlap_m");
        bad(|c| c.step_m = 0.01, "screen.step_m");
        bad(|c| c.feed_rate_t_h = Some(-1.0), "screen.feed_rate_t_h");
        bad(|c| c.bin_s = 0.0, "screen.bin_s");
        bad(
            |c| c.feed = FeedDistribution::Classes(vec![]),
            "screen.feed.classes",
        );
    }

    #[test]
    fn feed_rate_per_metre_or_whole() {
        let mut c = ScreenConfig::default();
        assert!((c.feed_rate_kg_s(0.15) - 20.0 * 0.15 / 3.6).abs() < 1e-12);
        c.feed_rate_t_h = Some(3.6);
        assert!((c.feed_rate_kg_s(0.15) - 1.0).abs() < 1e-12);
        assert_eq!(c.window_bins(), 3);
    }
}
