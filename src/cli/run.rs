//! `flipflow run WORLD [--duration S] [--out recordings/NAME.mcap] [--set PATH=VALUE]`:
//! a headless testbed run recorded to MCAP, with progress (a bar on a terminal, plain
//! lines in a job log: simulated time and real-time factor) and a summary (amplitudes,
//! wall time).
//!
//! The run's size is estimated first (steps, particles, trace, recording) and refused
//! beyond this machine's limits (`crate::budget`; `--force` for a long run that is
//! meant). SIGINT and SIGTERM stop the run between two steps; the recording is
//! finished and renamed into place, complete up to the last step, its run-end
//! metadata record says `complete: false`, and the command exits with 130 / 143. The
//! divergence watchdog ends a run the same way, with exit status 3.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;

use crate::analysis::SteadySettings;
use crate::cli::common::{ScenarioArgs, check_budget, print_json};
use crate::cli::ending;
use crate::cli::progress::Reporter;
use crate::cli::signals;
use crate::engine::{Divergence, RunEnd, RunOptions};
use crate::record::{Metadata, RUN_END_RECORD_NAME};
use crate::testbed::{self, Testbed};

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
    /// Run even beyond the step and CPU-time limits (not the memory and disk ones).
    #[arg(long)]
    pub force: bool,
}

/// The end-of-run summary.
#[derive(Debug, serde::Serialize)]
struct Summary {
    scenario: String,
    completed: bool,
    /// `completed`, `interrupted` or `diverged`.
    end: &'static str,
    /// For an incomplete run: the signal, or the divergence.
    reason: Option<String>,
    divergence: Option<Divergence>,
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
    /// With the 3D frames (`testbed.x_only: false`): each traced point's steady
    /// amplitude and phase lag in x, y, z.
    points: Option<Vec<crate::testbed::machine3d::PointHarmonic>>,
}

/// Run `flipflow run`.
pub fn run(args: RunArgs) -> anyhow::Result<()> {
    let scenario = args.scenario.load()?;
    if scenario.tray.is_some() {
        return crate::cli::tray_run::run(&args, scenario);
    }
    if scenario.screen.is_some() {
        bail!(
            "{}: screen: the world is a deck of panels under a feed; run it with `flipflow screen {}`",
            scenario.origin(),
            args.scenario.world.display()
        );
    }
    let duration = args.duration.unwrap_or(scenario.solver.duration_s);
    let (duration, out) = (
        crate::cli::common::checked_duration(duration)?,
        crate::cli::common::recording_path(args.no_record, &args.out, &scenario),
    );
    let estimate = crate::budget::testbed_run(&scenario, duration, out.is_some());
    let out_dir = out.as_deref().map(crate::cli::common::folder_of);
    check_budget(&estimate, args.force, out_dir.as_deref())?;
    // Installed before the world is built and the recording opens: a signal from now
    // on finishes the recording.
    let stop = signals::install()?;
    let mut tb = Testbed::new(&scenario)
        .with_context(|| format!("building the testbed of {}", scenario.origin()))?;
    crate::machine::install(&mut tb, &scenario)
        .with_context(|| format!("building the panel deck of {}", scenario.origin()))?;
    let dt = tb.dt_s();
    let steps = testbed::steps_for(duration, dt);
    let what = format!("flipflow run {}", scenario.origin());
    if signals::received().is_some() {
        return Err(ending::stopped_before_output(&what));
    }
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

    let progress = Reporter::steps("run", steps, dt);
    progress.announce(&estimate);
    let started = Instant::now();
    let mut observe = |p: &crate::engine::Progress| progress.set(p.step);
    let mut options = RunOptions::for_duration(duration)
        .with_stop(stop)
        .with_observer(&mut observe);
    let end = tb.run(&mut options);
    progress.finish();
    let end = end.context("running the testbed")?;
    let wall = started.elapsed().as_secs_f64();
    let done = tb.step_count();
    let recorded = tb
        .finish_recording_with(Some((
            RUN_END_RECORD_NAME,
            ending::run_end_metadata(&end, done, done as f64 * dt),
        )))
        .context("finishing the recording")?;
    let deck = tb.world().get_resource::<crate::machine::DeckState>();
    let screening = deck.map(|d| d.screening.summary());
    let particles_on_deck = deck.map(|d| d.on_deck());
    let particles_lost = deck.map(|d| d.lost);
    let trace = tb.take_trace();
    let steady = crate::analysis::steady_state(&SteadySettings::of(&scenario), &trace)
        .ok()
        .filter(|s| s.window.cycles > 0);
    let points = tb
        .world()
        .get_resource::<crate::testbed::resources::Frames3dState>()
        .map(|f3| {
            let names: Vec<&str> = f3.machine.points.iter().map(|p| p.name.as_str()).collect();
            let start = steady
                .as_ref()
                .map(|s| s.window.start_s)
                .unwrap_or(0.5 * duration);
            crate::testbed::machine3d::point_harmonics(
                &trace,
                &names,
                scenario.machine.exciter.omega_rad_s,
                start,
            )
        });
    let summary = Summary {
        scenario: scenario.name.clone(),
        completed: end == RunEnd::Completed,
        end: end.label(),
        reason: ending::reason(&end),
        divergence: end.divergence().cloned(),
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
        points,
    };
    if args.json {
        print_json(&summary)?;
    } else {
        print_summary(&summary);
    }
    ending::conclude(&end, &what, summary.simulated_s)
}

fn print_summary(s: &Summary) {
    let state = s.end;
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
    if let Some(points) = s.points.as_ref().filter(|p| !p.is_empty()) {
        println!("steady motion of the traced points (amplitude, phase lag behind the exciter):");
        let mut last = "";
        for h in points {
            if h.point != last {
                print!("  {:<16}", h.point);
                last = &h.point;
            }
            print!(
                "  {} {:>9.4} mm {:>7.2}°",
                h.direction,
                h.amplitude_m * 1e3,
                h.phase_lag_deg
            );
            if h.direction == "z" {
                println!();
            }
        }
    }
    if let Some(sc) = &s.screening {
        super::common::print_screening(sc, s.particles_on_deck, s.particles_lost, s.simulated_s);
    }
    if let (Some(p), Some(n)) = (&s.recording, s.recorded_messages) {
        println!("recording: {} ({n} messages)", p.display());
    }
}
