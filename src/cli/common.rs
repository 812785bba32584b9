//! Arguments shared by the scenario commands.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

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

/// Print `value` as pretty JSON on stdout.
pub fn print_json<T: serde::Serialize>(value: &T) -> anyhow::Result<()> {
    println!(
        "{}",
        serde_json::to_string_pretty(value).context("serialising JSON")?
    );
    Ok(())
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::new(len);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg:12} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}

/// Points of a curve in a chart, (x, y).
pub type Curve = Vec<(f64, f64)>;

/// The steady part of a lumped run's x2 phase portrait, (x2 in mm, ẋ2 in m/s), and its
/// Poincaré section (one point per excitation period).
pub fn steady_phase_portrait(run: &crate::lumped::LumpedRun, s: &Scenario) -> (Curve, Curve) {
    let x2 = run.trace.channel("x2_m").expect("x2 channel");
    let v2 = run.trace.channel("v2_m_s").expect("v2 channel");
    let start = run
        .trace
        .time_s
        .iter()
        .position(|&t| t >= run.steady.window.start_s)
        .unwrap_or(0);
    let phase: Vec<(f64, f64)> = x2[start..]
        .iter()
        .zip(&v2[start..])
        .map(|(x, v)| (x * 1e3, *v))
        .collect();
    let per = (s.period_s() / s.dt_s()).round().max(1.0) as usize;
    let poincare = phase.iter().step_by(per).copied().collect();
    (phase, poincare)
}
