//! `flipflow compare WORLD [--tolerance-pct P] [--tolerance-deg D]`: the lumped model
//! and the testbed on the same scenario, x1/x2 amplitude and phase differences; exits
//! non-zero when a difference is beyond the tolerance.

use anyhow::{Context, bail};
use clap::Args;

use crate::cli::common::{ScenarioArgs, check_budget, print_json};
use crate::cli::{ending, signals};
use crate::compare::{self, Comparison, SignalComparison};
use crate::engine::{Detail, RunEnd, RunOptions};
use crate::testbed::{self, TestbedError};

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
    /// With a panel chain: folder for the figures and traces (default
    /// recordings/<scenario name>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Run even beyond the step and CPU-time limits (not the memory and disk ones).
    #[arg(long)]
    pub force: bool,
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
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| std::path::PathBuf::from("recordings").join(&scenario.name));
    let loaded = scenario.panel_chain.is_some();
    // Both engines' runs, one after the other.
    let duration = scenario.solver.duration_s;
    let mut estimate = crate::budget::testbed_run(&scenario, duration, false);
    let lumped = crate::budget::lumped_run(&scenario, duration, Detail::Full, false);
    estimate.memory_bytes += lumped.memory_bytes - crate::budget::BASE_BYTES;
    estimate.cpu_s += lumped.cpu_s;
    estimate.steps_total += lumped.steps_total;
    estimate.steps_per_run = estimate.steps_per_run.max(lumped.steps_per_run);
    check_budget(&estimate, args.force, loaded.then_some(dir.as_path()))?;
    let what = format!("flipflow compare {}", scenario.origin());
    let c = if loaded {
        compare_loaded(&scenario, args.json, &dir, &what)?
    } else {
        match compare::compare(&scenario) {
            Err(TestbedError::Diverged(d)) => {
                return Err(ending::without_outputs(&RunEnd::Diverged(d), &what));
            }
            r => r.with_context(|| format!("comparing engines on {}", scenario.origin()))?,
        }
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
        if let Some(line) = &c.along_excitation {
            println!(
                "3D machine: x1, x2 above are the frames' box centres along the deck; along the \
                 excitation line (β = {}°), centres of mass:",
                line.angle_deg
            );
            row("x1", &line.x1);
            row("x2", &line.x2);
        }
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
    dir: &std::path::Path,
    what: &str,
) -> anyhow::Result<Comparison> {
    let stop = signals::install()?;
    let dt = scenario.testbed.dt_s(scenario.machine.exciter.omega_rad_s);
    let progress = crate::cli::progress::Reporter::steps(
        "compare",
        testbed::steps_for(scenario.solver.duration_s, dt),
        dt,
    );
    let mut observe = |p: &crate::engine::Progress| {
        progress.set_total(p.steps);
        progress.set(p.step);
    };
    let run = crate::machine::simulate(
        scenario,
        RunOptions::default()
            .with_stop(stop)
            .with_observer(&mut observe),
    );
    progress.finish();
    let crate::machine::MachineRun {
        trace,
        deck_trace: deck,
        screening,
        end,
    } = run.with_context(|| format!("running the loaded testbed of {}", scenario.origin()))?;
    if end != RunEnd::Completed {
        return Err(ending::without_outputs(&end, what));
    }
    if !quiet {
        crate::cli::common::print_screening(&screening, None, None, scenario.solver.duration_s);
    }
    let lumped = crate::lumped::simulate(scenario, RunOptions::default().with_stop(stop))
        .with_context(|| format!("running the lumped model of {}", scenario.origin()))?;
    if lumped.end != RunEnd::Completed {
        return Err(ending::without_outputs(&lumped.end, what));
    }
    let lumped = lumped.trace;
    let c = compare::compare_traces(scenario, &lumped, &trace)?;
    let files = write_loaded_outputs(dir, &trace, &lumped, &deck)
        .with_context(|| format!("writing the comparison's files to {}", dir.display()))?;
    if !quiet {
        for f in files {
            println!("wrote {f}");
        }
    }
    Ok(c)
}

/// Traces as CSV and a figure: x1 and x2 of both engines over the last second, the
/// deck's forces on the frames, and the particles passed over time.
fn write_loaded_outputs(
    dir: &std::path::Path,
    testbed: &crate::trace::Trace,
    lumped: &crate::trace::Trace,
    deck: &crate::trace::Trace,
) -> anyhow::Result<Vec<String>> {
    use crate::plot::{Chart, Series, save_png_grid};
    std::fs::create_dir_all(dir)?;
    let mut files = Vec::new();
    for (name, tr) in [("testbed.csv", testbed), ("deck.csv", deck)] {
        let p = dir.join(name);
        tr.write_csv(&p)?;
        files.push(p.display().to_string());
    }
    let t_end = testbed.time_s.last().copied().unwrap_or(0.0);
    let window = |tr: &crate::trace::Trace, ch: &str, scale: f64, from: f64| -> Vec<(f64, f64)> {
        let v = tr.channel(ch).unwrap_or(&[]);
        tr.time_s
            .iter()
            .zip(v)
            .filter(|(t, _)| **t >= from)
            .map(|(t, x)| (*t, x * scale))
            .collect()
    };
    let last = t_end - 1.0;
    // One frame coordinate over the last second, both engines.
    let both = |title: &str, y_label: &str, ch: &str| {
        Chart::new(title, "t (s)", y_label)
            .with(Series::line(
                "lumped (k_ez, c_dz)",
                window(lumped, ch, 1e3, last),
            ))
            .with(Series::line(
                "testbed (panel chain + particles)",
                window(testbed, ch, 1e3, last),
            ))
    };
    let charts = [
        both("x1: main frame, last second", "x1 (mm)", "x1_m"),
        both(
            "x2: floating relative to main, last second",
            "x2 (mm)",
            "x2_m",
        ),
        Chart::new(
            "deck forces on the frames, last second",
            "t (s)",
            "force (N)",
        )
        .with(Series::line(
            "on main frame",
            window(deck, "deck_force_main_n", 1.0, last),
        ))
        .with(Series::line(
            "on floating frame",
            window(deck, "deck_force_floating_n", 1.0, last),
        )),
        Chart::new("screening: particles passed", "t (s)", "particles")
            .with(Series::line(
                "passed",
                window(deck, "particles_passed", 1.0, 0.0),
            ))
            .with(Series::line(
                "on the deck",
                window(deck, "particles_on_deck", 1.0, 0.0),
            )),
    ];
    let png = dir.join("compare_loaded.png");
    save_png_grid(&charts, 2, &png, (700, 360))?;
    files.push(png.display().to_string());
    Ok(files)
}
