//! `flipflow modes WORLD [--json] [--out FILE.png | --no-plot]`: the natural
//! frequencies and mode shapes of the world's 3D machine, linearised at its static
//! equilibrium with the RSS tangent at the working amplitude (`crate::modes`), the
//! excitation frequency beside them, a warning for every mode within ±15 % of it, and
//! a picture of the shapes.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use super::common::{ScenarioArgs, print_json};

/// Arguments of `flipflow modes`.
#[derive(Debug, Args)]
pub struct ModesArgs {
    /// The scenario and its overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Print the report as one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
    /// The mode-shape picture (default: recordings/<scenario name>_modes.png).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Do not draw the picture.
    #[arg(long, conflicts_with = "out")]
    pub no_plot: bool,
}

#[derive(serde::Serialize)]
struct Output<'a> {
    #[serde(flatten)]
    report: &'a crate::modes::ModesReport,
    plot: Option<PathBuf>,
}

/// Run `flipflow modes`.
pub fn run(args: ModesArgs) -> anyhow::Result<()> {
    let s = args.scenario.load()?;
    let report = crate::modes::analyse(&s)
        .with_context(|| format!("finding the modes of {}", s.origin()))?;
    let plot = (!args.no_plot).then(|| {
        args.out
            .clone()
            .unwrap_or_else(|| PathBuf::from("recordings").join(format!("{}_modes.png", s.name)))
    });
    if let Some(p) = &plot {
        if let Some(d) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(d)
                .with_context(|| format!("creating the folder {}", d.display()))?;
        }
        let arm = 0.5 * s.testbed.main_frame_size_m[0];
        crate::modes::plot_shapes(&report, arm, p)
            .with_context(|| format!("drawing {}", p.display()))?;
    }
    if args.json {
        return print_json(&Output {
            report: &report,
            plot,
        });
    }
    if s.testbed.x_only {
        println!(
            "note: {} runs the testbed x-only; these are the modes of its 3D machine (testbed.x_only=false)",
            s.origin()
        );
    }
    println!(
        "{}: modes at the static equilibrium, RSS tangent {:.4e} N/m per spring at x0 = {:.3} mm ({})",
        s.origin(),
        report.rss_tangent_n_per_m,
        report.x0_working_m * 1e3,
        report.x0_source
    );
    println!("  mode   f (Hz)    ω (rad/s)   mostly (share of kinetic energy)");
    for (i, m) in report.modes.iter().enumerate() {
        println!(
            "  {:>4} {:>9.4} {:>11.3}   {} ({:.0} %)",
            i + 1,
            m.frequency_hz,
            m.omega_rad_s,
            m.dominant,
            m.dominant_share * 100.0
        );
    }
    println!(
        "  excitation: {:.4} Hz ({:.3} rad/s)",
        report.excitation_hz, s.machine.exciter.omega_rad_s
    );
    for w in &report.warnings {
        println!("warning: {w}");
    }
    if let Some(p) = &plot {
        println!("mode shapes: {}", p.display());
    }
    Ok(())
}
