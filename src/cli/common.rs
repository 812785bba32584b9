//! Arguments shared by the scenario commands.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use crate::channels;
use crate::scenario::Scenario;

/// A scenario file plus `--set` overrides.
#[derive(Debug, Clone, Args)]
pub struct ScenarioArgs {
    /// Scenario file (RON), e.g. worlds/baseline.ron.
    pub world: PathBuf,
    /// Override a scenario field: PATH=VALUE with the RON field names, e.g.
    /// --set machine.floating_frame.mass_kg=1505.35 (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
}

impl ScenarioArgs {
    /// Load, override and validate the scenario.
    pub fn load(&self) -> anyhow::Result<Scenario> {
        Ok(Scenario::load_with(&self.world, &self.set)?)
    }
}

/// The output folder: `--out` if given, else `recordings/<scenario name>/`.
pub fn out_dir(out: &Option<PathBuf>, s: &Scenario) -> PathBuf {
    out.clone()
        .unwrap_or_else(|| PathBuf::from("recordings").join(&s.name))
}

/// A `--duration` checked: a positive, finite number of seconds.
pub fn checked_duration(duration_s: f64) -> anyhow::Result<f64> {
    if !(duration_s.is_finite() && duration_s > 0.0) {
        anyhow::bail!(
            "--duration {duration_s}: the simulated duration must be a positive number of seconds"
        );
    }
    Ok(duration_s)
}

/// Where `run` records: `--out`, or `recordings/<scenario name>.mcap`; `None` with
/// `--no-record`.
pub fn recording_path(no_record: bool, out: &Option<PathBuf>, s: &Scenario) -> Option<PathBuf> {
    (!no_record).then(|| {
        out.clone()
            .unwrap_or_else(|| PathBuf::from("recordings").join(format!("{}.mcap", s.name)))
    })
}

/// The folder a file is written in (`.` for a bare file name).
pub fn folder_of(file: &std::path::Path) -> PathBuf {
    file.parent()
        .filter(|d| !d.as_os_str().is_empty())
        .map(|d| d.to_path_buf())
        .unwrap_or_else(|| PathBuf::from("."))
}

/// Print `value` as pretty JSON on stdout.
pub fn print_json<T: serde::Serialize>(value: &T) -> anyhow::Result<()> {
    println!(
        "{}",
        serde_json::to_string_pretty(value).context("serialising JSON")?
    );
    Ok(())
}

/// Points of a curve in a chart, (x, y).
pub type Curve = Vec<(f64, f64)>;

/// The steady part of a lumped run's x2 phase portrait, (x2 in mm, ẋ2 in m/s), and its
/// Poincaré section (one point per excitation period). The trajectory takes every
/// `every`-th step from the window's start (and the last); the section is the
/// analysis's own samples.
pub fn steady_phase_portrait(run: &crate::lumped::LumpedRun, every: usize) -> (Curve, Curve) {
    let x2 = run.trace.channel(channels::X2).expect("x2 channel");
    let v2 = run.trace.channel(channels::V2).expect("v2 channel");
    let start = run
        .trace
        .time_s
        .iter()
        .position(|&t| t >= run.steady.window.start_s)
        .unwrap_or(0);
    let point = |i: usize| (x2[i] * 1e3, v2[i]);
    let every = every.max(1);
    let mut phase: Vec<(f64, f64)> = (start..x2.len()).step_by(every).map(point).collect();
    if x2.len() > start && !(x2.len() - 1 - start).is_multiple_of(every) {
        phase.push(point(x2.len() - 1));
    }
    // The section the motion class was judged on (analysis::steady).
    let poincare = run
        .steady
        .poincare_samples
        .iter()
        .map(|&i| point(i))
        .collect();
    (phase, poincare)
}

/// The screening part of a loaded run's summary.
pub fn print_screening(
    sc: &crate::dem::ScreeningSummary,
    on_deck: Option<usize>,
    lost: Option<usize>,
    simulated_s: f64,
) {
    let total: usize = sc.classes.iter().map(|c| c.total).sum();
    let where_ = match (on_deck, lost) {
        (Some(d), Some(l)) => format!("; {d} on the deck, {l} lost over an end or baffle"),
        _ => String::new(),
    };
    println!(
        "screening (cut size {:.1} mm): {} of {total} particles passed ({:.1} per s on average){where_}",
        sc.cut_size_m * 1e3,
        sc.passed_total,
        sc.passed_total as f64 / simulated_s.max(1e-9),
    );
    for c in &sc.classes {
        println!(
            "  r = {:>5.1} mm  {:<9} {:>5} of {:>5} passed",
            c.radius_m * 1e3,
            if c.undersize { "undersize" } else { "oversize" },
            c.passed,
            c.total
        );
    }
    match sc.undersize_recovery {
        Some(e) => println!(
            "  screening efficiency (undersize recovery): {:.1} %",
            100.0 * e
        ),
        None => println!(
            "  screening efficiency: undefined (no class is finer than the cut size; add one to particles.size_classes)"
        ),
    }
}

/// Check `estimate` against this machine's limits (`crate::budget`); `out` is the
/// folder the command writes to (its free space is checked).
pub fn check_budget(
    estimate: &crate::budget::Estimate,
    force: bool,
    out: Option<&std::path::Path>,
) -> anyhow::Result<()> {
    estimate
        .check(&crate::budget::Limits::of_this_machine(), force, out)
        .map_err(anyhow::Error::from)
}
