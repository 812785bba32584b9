//! `flipflow run WORLD [--duration S] [--out recordings/NAME.mcap] [--set PATH=VALUE]`:
//! a headless testbed run recorded to MCAP, with a progress bar (simulated time and
//! real-time factor) and a summary (amplitudes, wall time).
//!
//! Ctrl-C (SIGINT) stops the run between two steps; the recording is finished and
//! renamed into place, complete up to the last step, and the command exits with 130.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;

use crate::analysis::SteadySettings;
use crate::cli::common::{ScenarioArgs, print_json};
use crate::engine::{RunEnd, RunOptions};
use crate::record::Metadata;
use crate::testbed::{self, Testbed};

/// Exit status after an interrupted run (128 + SIGINT), as shells report it.
pub const EXIT_INTERRUPTED: i32 = 130;

/// Arguments of `flipflow run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scenario and its overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Simulated duration in s (default: the scenario's solver.duration_s).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Output MCAP file (default: recordings/<scenario name>.mcap).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Run without writing a recording.
    #[arg(long, conflicts_with = "out")]
    pub no_record: bool,
    /// Print the summary as one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The end-of-run summary.
#[derive(Debug, serde::Serialize)]
struct Summary {
    scenario: String,
    completed: bool,
    steps: u64,
    dt_s: f64,
    simulated_s: f64,
    wall_s: f64,
    real_time_factor: f64,
    steps_per_s: f64,
    steady: Option<crate::analysis::SteadyState>,
    recording: Option<PathBuf>,
    recorded_messages: Option<u64>,
    /// With a panel chain: particles screened per class, undersize recovery.
    screening: Option<crate::dem::ScreeningSummary>,
    /// With a panel chain: particles still on the deck, and lost over an end or baffle.
    particles_on_deck: Option<usize>,
    particles_lost: Option<usize>,
}

/// Run `flipflow run`.
pub fn run(args: RunArgs) -> anyhow::Result<()> {
    let scenario = args.scenario.load()?;
    let duration = args.duration.unwrap_or(scenario.solver.duration_s);
    if !(duration.is_finite() && duration > 0.0) {
        bail!("--duration {duration}: the simulated duration must be a positive number of seconds");
    }
    let mut tb = Testbed::new(&scenario)
        .with_context(|| format!("building the testbed of {}", scenario.origin()))?;
    crate::machine::install(&mut tb, &scenario)
        .with_context(|| format!("building the panel deck of {}", scenario.origin()))?;
    let dt = tb.dt_s();
    let steps = testbed::steps_for(duration, dt);
    // Installed before the recording opens: a Ctrl-C from then on finishes it.
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        ctrlc::set_handler(move || stop.store(true, Ordering::Relaxed))
            .context("installing the Ctrl-C handler")?;
    }
    let out = (!args.no_record).then(|| {
        args.out
            .clone()
            .unwrap_or_else(|| PathBuf::from("recordings").join(format!("{}.mcap", scenario.name)))
    });
    if let Some(path) = &out {
        let mut meta = Metadata::new("testbed", &scenario.to_ron(), scenario.seed, dt);
        meta.extra
            .insert("world".into(), args.scenario.world.display().to_string());
        meta.extra.insert(
            "command".into(),
            std::env::args().collect::<Vec<_>>().join(" "),
        );
        tb.start_recording(path, &meta)
            .with_context(|| format!("opening the recording {}", path.display()))?;
    }

    let pb = indicatif::ProgressBar::new(steps);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{spinner} [{bar:40}] {percent:>3}% {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let started = Instant::now();
    let mut observe = |p: &crate::engine::Progress| {
        let sim = p.simulated_s();
        let rtf = sim / started.elapsed().as_secs_f64().max(1e-9);
        pb.set_position(p.step);
        pb.set_message(format!(
            "t = {sim:.3} / {duration:.3} s  {rtf:.2}× real time"
        ));
    };
    let mut options = RunOptions::for_duration(duration)
        .with_stop(&stop)
        .with_observer(&mut observe);
    let end = tb.run(&mut options);
    pb.finish_and_clear();
    let end = end.context("running the testbed")?;
    let wall = started.elapsed().as_secs_f64();
    let recorded = tb.finish_recording().context("finishing the recording")?;
    let done = tb.step_count();
    let deck = tb.world().get_resource::<crate::machine::DeckState>();
    let screening = deck.map(|d| d.screening.summary());
    let particles_on_deck = deck.map(|d| d.on_deck());
    let particles_lost = deck.map(|d| d.lost);
    let trace = tb.take_trace();
    let steady = crate::analysis::steady_state(&SteadySettings::of(&scenario), &trace)
        .ok()
        .filter(|s| s.window.cycles > 0);
    let summary = Summary {
        scenario: scenario.name.clone(),
        completed: end == RunEnd::Completed,
        steps: done,
        dt_s: dt,
        simulated_s: done as f64 * dt,
        wall_s: wall,
        real_time_factor: done as f64 * dt / wall.max(1e-9),
        steps_per_s: done as f64 / wall.max(1e-9),
        steady,
        recording: recorded.as_ref().map(|r| r.path.clone()),
        recorded_messages: recorded.as_ref().map(|r| r.message_count),
        screening,
        particles_on_deck,
        particles_lost,
    };
    if args.json {
        print_json(&summary)?;
    } else {
        print_summary(&summary);
    }
    if end == RunEnd::Interrupted {
        eprintln!(
            "interrupted at t = {:.4} s; the recording is complete up to that step",
            summary.simulated_s
        );
        std::process::exit(EXIT_INTERRUPTED);
    }
    Ok(())
}

fn print_summary(s: &Summary) {
    let state = if s.completed {
        "completed"
    } else {
        "interrupted"
    };
    println!(
        "{}: {state}, {} steps of {:.3e} s = {:.3} s simulated in {:.2} s wall ({:.2}× real time, {:.0} steps/s)",
        s.scenario, s.steps, s.dt_s, s.simulated_s, s.wall_s, s.real_time_factor, s.steps_per_s
    );
    match &s.steady {
        Some(a) => {
            let note = if a.window.settled {
                ""
            } else {
                " (not settled: last half of the run)"
            };
            println!(
                "steady state over {} periods{note}: x1 = {:.4} mm (phase {:.2}°), x2 = {:.4} mm (phase {:.2}°)",
                a.window.cycles,
                a.x1.steady_mean * 1e3,
                a.x1.phase_lag_deg,
                a.x2.steady_mean * 1e3,
                a.x2.phase_lag_deg
            );
        }
        None => println!("steady state: too few excitation periods to measure amplitudes"),
    }
    if let Some(sc) = &s.screening {
        super::common::print_screening(sc, s.particles_on_deck, s.particles_lost, s.simulated_s);
    }
    if let (Some(p), Some(n)) = (&s.recording, s.recorded_messages) {
        println!("recording: {} ({n} messages)", p.display());
    }
}
