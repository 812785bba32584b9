//! `flipflow compare WORLD [--tolerance-pct P] [--tolerance-deg D]`: the lumped model
//! and the testbed on the same scenario, x1/x2 amplitude and phase differences; exits
//! non-zero when a difference is beyond the tolerance.

use anyhow::{Context, bail};
use clap::Args;

use crate::cli::common::{ScenarioArgs, print_json};
use crate::testbed::{self, SignalComparison};

/// Arguments of `flipflow compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The scenario and its overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Largest accepted amplitude difference, percent of the lumped amplitude.
    #[arg(long, default_value_t = 1.0, value_name = "P")]
    pub tolerance_pct: f64,
    /// Largest accepted phase difference, degrees.
    #[arg(long, default_value_t = 2.0, value_name = "D")]
    pub tolerance_deg: f64,
    /// Print the comparison as one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
}

fn row(name: &str, s: &SignalComparison) {
    println!(
        "{name}  amplitude  {:>10.5} mm  {:>10.5} mm  {:>+8.3} %",
        s.lumped_amplitude_m * 1e3,
        s.testbed_amplitude_m * 1e3,
        s.amplitude_diff_pct()
    );
    println!(
        "{name}  phase      {:>10.3} °   {:>10.3} °   {:>+8.3} °",
        s.lumped_phase_deg,
        s.testbed_phase_deg,
        s.phase_diff_deg()
    );
}

/// Run `flipflow compare`.
pub fn run(args: CompareArgs) -> anyhow::Result<()> {
    for (flag, v) in [
        ("--tolerance-pct", args.tolerance_pct),
        ("--tolerance-deg", args.tolerance_deg),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            bail!("{flag} {v}: a tolerance must be a non-negative number");
        }
    }
    let scenario = args.scenario.load()?;
    let c = if scenario.panel_chain.is_some() {
        compare_loaded(&scenario, args.json)?
    } else {
        testbed::compare(&scenario)
            .with_context(|| format!("comparing engines on {}", scenario.origin()))?
    };
    if args.json {
        print_json(&c)?;
    } else {
        println!(
            "{} at ω = {} rad/s, steady periods {}..{}{}",
            scenario.name,
            c.omega_rad_s,
            c.first_steady_cycle,
            c.first_steady_cycle + c.steady_cycles,
            if c.settled { "" } else { " (not settled)" }
        );
        if scenario.panel_chain.is_some() {
            println!(
                "lumped: panel element k_ez = {:.0} N/m, c_dz = {:.1} N·s/m; testbed: the panel chain with {} particles",
                scenario.machine.panel.stiffness_n_per_m,
                scenario.machine.panel.damping_n_s_per_m,
                scenario.particles.count
            );
        }
        println!("                    lumped        testbed       difference");
        row("x1", &c.x1);
        row("x2", &c.x2);
    }
    for (name, s) in [("x1", &c.x1), ("x2", &c.x2)] {
        if s.amplitude_diff_pct().abs() > args.tolerance_pct {
            bail!(
                "{name} amplitude differs by {:.3} %, beyond --tolerance-pct {}",
                s.amplitude_diff_pct(),
                args.tolerance_pct
            );
        }
        if s.phase_diff_deg().abs() > args.tolerance_deg {
            bail!(
                "{name} phase differs by {:.3}°, beyond --tolerance-deg {}",
                s.phase_diff_deg(),
                args.tolerance_deg
            );
        }
    }
    Ok(())
}

/// The loaded machine (panel chain + particles) against the lumped model with the
/// scenario's panel element (k_ez, c_dz), with a progress bar for the long testbed run.
fn compare_loaded(
    scenario: &crate::scenario::Scenario,
    quiet: bool,
) -> anyhow::Result<testbed::Comparison> {
    let pb = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(1)
    };
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} loaded testbed [{bar:40}] {percent:>3}% {elapsed} (eta {eta})",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    let (trace, _deck, screening) = crate::machine::simulate(scenario, None, |done, all| {
        pb.set_length(all);
        pb.set_position(done);
    })
    .with_context(|| format!("running the loaded testbed of {}", scenario.origin()))?;
    pb.finish_and_clear();
    if !quiet {
        crate::cli::run::print_screening(&screening, None, None, scenario.solver.duration_s);
    }
    let lumped = crate::lumped::simulate(scenario)
        .with_context(|| format!("running the lumped model of {}", scenario.origin()))?
        .trace;
    Ok(testbed::compare_traces(scenario, &lumped, &trace)?)
}
