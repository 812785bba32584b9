//! The screen's figures from a run's ledger and sampled trace: the time bins of hold-up
//! and product rates, the steady window (`screen::steady_from`), and over that window
//! the throughput, the partition curve with d50 and Ep, recovery and contamination,
//! the mean residence time, the hold-up, and per panel the undersize passed, the mean
//! particle count and the bed depth.

use serde::Serialize;

use crate::screen::{ClassProducts, Ledger, Separation, SizeClass, separation, steady_from};
use crate::trace::Trace;

/// The window the figures are taken over.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyWindow {
    /// Whether hold-up and both product rates stayed within the tolerance of their
    /// means over the window (false: the figures are over the run's last window and
    /// the run never settled).
    pub settled: bool,
    /// Whether the run had at least a window's bins.
    pub long_enough: bool,
    /// Start of the window, s.
    pub from_s: f64,
    /// End of the window, s.
    pub to_s: f64,
    /// Bins in the window.
    pub bins: usize,
    /// The tolerance (fraction of each series' mean).
    pub tolerance: f64,
}

/// One panel over the window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PanelFigures {
    /// Panel index from the feed end.
    pub panel: usize,
    /// Start of its span along the deck from the first clamp A, m.
    pub x_from_m: f64,
    /// End of its span, m.
    pub x_to_m: f64,
    /// Undersize passed through it per class (finest first), kg.
    pub undersize_kg: Vec<f64>,
    /// Undersize passed through it, kg/s.
    pub undersize_kg_s: f64,
    /// Share of the window's whole undersize that passed it.
    pub undersize_share: f64,
    /// Mean number of particles on it.
    pub mean_count: f64,
    /// Mean bed depth (solid volume over panel area and a packing fraction of 0.6), m.
    pub mean_depth_m: f64,
}

/// A run's screening figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScreenReport {
    /// The window.
    pub window: SteadyWindow,
    /// The feed's classes (finest first).
    pub classes: Vec<SizeClass>,
    /// Feed rate set, t/h.
    pub feed_rate_t_h: f64,
    /// Mass fed over the window, t/h: below the rate set when the feed box had no room
    /// for every particle owed (`feed_blocked_s`).
    pub fed_t_h: f64,
    /// Mass fraction finer than the cut of what was fed over the window (the box
    /// places small spheres where large ones find no room, so a short feed is finer).
    pub fed_fine_fraction: Option<f64>,
    /// Mass fraction finer than the cut of the feed set.
    pub feed_fine_fraction: f64,
    /// Time the feed box had no room for a particle owed, over the whole run, s.
    pub feed_blocked_s: f64,
    /// Products' mass rate over the window, t/h (the throughput).
    pub throughput_t_h: f64,
    /// Throughput per metre of deck width, t/(h·m).
    pub throughput_t_h_per_m: f64,
    /// Oversize and undersize rates over the window, t/h.
    pub oversize_t_h: f64,
    /// See `oversize_t_h`.
    pub undersize_t_h: f64,
    /// The classes' products over the window.
    pub products: Vec<ClassProducts>,
    /// Partition curve, d50, Ep, recovery, contamination (against `particles.cut_size_m`).
    pub separation: Separation,
    /// Mean hold-up over the window, kg.
    pub holdup_kg: f64,
    /// Mean particle count on the deck over the window.
    pub holdup_count: f64,
    /// Mean time on the deck of the particles that left within the window, s.
    pub mean_residence_s: Option<f64>,
    /// Per panel, from the feed end.
    pub panels: Vec<PanelFigures>,
    /// Time bins: start, s.
    pub bin_start_s: Vec<f64>,
    /// Mean hold-up in each bin, kg.
    pub bin_holdup_kg: Vec<f64>,
    /// Oversize rate in each bin, kg/s.
    pub bin_oversize_kg_s: Vec<f64>,
    /// Undersize rate in each bin, kg/s.
    pub bin_undersize_kg_s: Vec<f64>,
}

/// Settings of [`ScreenReport::new`].
#[derive(Debug, Clone, Copy)]
pub struct ReportSettings {
    /// Bin width, s.
    pub bin_s: f64,
    /// Bins in the steady window.
    pub window_bins: usize,
    /// Steady-state tolerance.
    pub tolerance: f64,
    /// Cut size for recovery and contamination, m.
    pub cut_m: f64,
    /// Deck width, m.
    pub width_m: f64,
    /// Feed rate, kg/s.
    pub feed_rate_kg_s: f64,
    /// Panel span and pitch, m.
    pub span_m: f64,
    /// See `span_m`.
    pub pitch_m: f64,
    /// Simulated time reached, s.
    pub end_s: f64,
    /// Time the feed box had no room for a particle owed, s.
    pub feed_blocked_s: f64,
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

impl ScreenReport {
    /// The figures of `ledger` (classes `classes`) and the sampled `trace` (the
    /// deck's: `holdup_kg`, `holdup_count` and the per-panel channels) for `panels`
    /// panels.
    pub fn new(
        ledger: &Ledger,
        trace: &Trace,
        classes: &[SizeClass],
        panels: usize,
        s: &ReportSettings,
    ) -> Self {
        let bins = (s.end_s / s.bin_s + 1e-9).floor() as usize;
        let diam: Vec<f64> = classes.iter().map(|c| c.diameter_m).collect();
        let holdup = trace.channel("holdup_kg").unwrap_or(&[]);
        let in_bin = |v: &[f64], a: f64, b: f64| -> Vec<f64> {
            trace
                .time_s
                .iter()
                .zip(v)
                .filter(|(t, _)| **t > a + 1e-12 && **t <= b + 1e-12)
                .map(|(_, x)| *x)
                .collect()
        };
        let mut bin_start_s = Vec::with_capacity(bins);
        let mut bin_holdup_kg = Vec::with_capacity(bins);
        let mut bin_over = Vec::with_capacity(bins);
        let mut bin_under = Vec::with_capacity(bins);
        for b in 0..bins {
            let (a, e) = (b as f64 * s.bin_s, (b + 1) as f64 * s.bin_s);
            bin_start_s.push(a);
            bin_holdup_kg.push(mean(&in_bin(holdup, a, e)));
            let p = ledger.products(&diam, a, e);
            bin_over.push(p.iter().map(|c| c.oversize_kg).sum::<f64>() / s.bin_s);
            bin_under.push(p.iter().map(|c| c.undersize_kg).sum::<f64>() / s.bin_s);
        }
        let steady = steady_from(
            &[&bin_holdup_kg, &bin_over, &bin_under],
            s.window_bins,
            s.tolerance,
        );
        let (settled, long_enough, first) = match steady {
            Some(Some(k)) => (true, true, k),
            Some(None) => (false, true, bins - s.window_bins),
            None => (false, false, 0),
        };
        // A run shorter than one window: the figures are over the whole run.
        let to_s = if long_enough {
            bins as f64 * s.bin_s
        } else {
            s.end_s
        };
        let from_s = first as f64 * s.bin_s;
        let window_s = (to_s - from_s).max(f64::MIN_POSITIVE);
        let products = ledger.products(&diam, from_s, to_s);
        let over: f64 = products.iter().map(|c| c.oversize_kg).sum();
        let under: f64 = products.iter().map(|c| c.undersize_kg).sum();
        let sep = separation(&products, s.cut_m);
        let along = ledger.passing_along_deck(panels, from_s, to_s);
        let window_mean =
            |name: &str| mean(&in_bin(trace.channel(name).unwrap_or(&[]), from_s, to_s));
        let panels_fig = (0..panels)
            .map(|i| {
                let u: f64 = along[i].iter().sum();
                PanelFigures {
                    panel: i,
                    x_from_m: i as f64 * s.pitch_m,
                    x_to_m: i as f64 * s.pitch_m + s.span_m,
                    undersize_kg: along[i].clone(),
                    undersize_kg_s: u / window_s,
                    undersize_share: if under > 0.0 { u / under } else { 0.0 },
                    mean_count: window_mean(&format!("panel{i}_count")),
                    mean_depth_m: window_mean(&format!("panel{i}_depth_m")),
                }
            })
            .collect();
        let t_h = |kg: f64| kg / window_s * 3.6;
        // What was fed over the window, per class.
        let (fed_to, fed_from) = (ledger.balance(to_s), ledger.balance(from_s));
        let fed: Vec<f64> = fed_to
            .iter()
            .zip(&fed_from)
            .map(|(b, a)| b.fed_kg - a.fed_kg)
            .collect();
        let fed_kg: f64 = fed.iter().sum();
        let fine = |m: &[f64]| -> f64 {
            classes
                .iter()
                .zip(m)
                .filter(|(c, _)| c.diameter_m < s.cut_m)
                .map(|(_, m)| m)
                .sum()
        };
        let set: Vec<f64> = classes.iter().map(|c| c.mass_fraction).collect();
        let set_total: f64 = set.iter().sum();
        Self {
            window: SteadyWindow {
                settled,
                long_enough,
                from_s,
                to_s,
                bins: bins - first,
                tolerance: s.tolerance,
            },
            classes: classes.to_vec(),
            feed_rate_t_h: s.feed_rate_kg_s * 3.6,
            fed_t_h: t_h(fed_kg),
            fed_fine_fraction: (fed_kg > 0.0).then(|| fine(&fed) / fed_kg),
            feed_fine_fraction: if set_total > 0.0 {
                fine(&set) / set_total
            } else {
                0.0
            },
            feed_blocked_s: s.feed_blocked_s,
            throughput_t_h: t_h(over + under),
            throughput_t_h_per_m: t_h(over + under) / s.width_m,
            oversize_t_h: t_h(over),
            undersize_t_h: t_h(under),
            products,
            separation: sep,
            holdup_kg: window_mean("holdup_kg"),
            holdup_count: window_mean("holdup_count"),
            mean_residence_s: ledger.mean_residence_s(from_s, to_s),
            panels: panels_fig,
            bin_start_s,
            bin_holdup_kg,
            bin_oversize_kg_s: bin_over,
            bin_undersize_kg_s: bin_under,
        }
    }
}
