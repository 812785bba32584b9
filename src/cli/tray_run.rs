//! `flipflow run` of a world with a `tray` section (`worlds/dem_tray.ron`): the bare
//! vibrated tray, its trace recorded to MCAP, a summary with the bed's steady-vibration
//! observables and the CPU time per particle-step.

use std::path::PathBuf;

use anyhow::Context;

use crate::cli::common::{check_budget, print_json};
use crate::cli::ending;
use crate::cli::progress::Reporter;
use crate::cli::run::RunArgs;
use crate::cli::signals;
use crate::dem::{BedObservables, SteadyTiming, TRAY_CHANNELS, TraySection};
use crate::engine::{Divergence, RunEnd};
use crate::record::{Metadata, RUN_END_RECORD_NAME, write_trace_mcap_with_end};
use crate::scenario::Scenario;

/// The end-of-run summary of a tray run.
#[derive(Debug, serde::Serialize)]
struct Summary {
    scenario: String,
    completed: bool,
    end: &'static str,
    reason: Option<String>,
    divergence: Option<Divergence>,
    particles: usize,
    steps: u64,
    dt_s: f64,
    simulated_s: f64,
    setup_wall_s: f64,
    wall_s: f64,
    steady: Option<BedObservables>,
    steady_timing: Option<SteadyTiming>,
    recording: Option<PathBuf>,
    recorded_messages: Option<u64>,
}

/// The size of a tray run: steps, particles, trace and recording, and its CPU time at
/// the loaded deck's per-particle cost.
fn estimate(
    s: &Scenario,
    tray: &TraySection,
    duration_s: f64,
    recording: bool,
) -> crate::budget::Estimate {
    use crate::budget::{self, Knob};
    let steps = (duration_s / tray.dt_s).round() as u64;
    let n = s.particles.count as u64;
    let rows = steps / tray.sample_every() + 1;
    let values = TRAY_CHANNELS.len() as u64 + 1;
    let mut e = budget::Estimate::new(&s.origin());
    e.steps_per_run = steps;
    e.steps_total = steps;
    e.particles = n;
    e.trace_rows = rows;
    e.memory_bytes = budget::BASE_BYTES
        .saturating_add(budget::trace_bytes(rows, values).saturating_mul(2))
        .saturating_add(n.saturating_mul(budget::PARTICLE_BYTES));
    if recording {
        e.output_bytes = rows.saturating_mul(2 * values * budget::RECORDED_FIELD_BYTES);
    }
    let settle = (tray.settle_s / tray.settle_dt_s).ceil();
    e.cpu_s = (steps as f64 + settle) * n as f64 * budget::DECK_PARTICLE_STEP_S;
    e.steps_knob =
        Knob::new("--duration", duration_s).or("(or solver.duration_s), or raise tray.dt_s");
    e.memory_knob = Knob::new("particles.count", n as f64).integer();
    e
}

/// Run the tray world `scenario` for `flipflow run`.
pub fn run(args: &RunArgs, scenario: Scenario) -> anyhow::Result<()> {
    let tray = scenario.tray.clone().expect("called for a tray world");
    let duration = args.duration.unwrap_or(scenario.solver.duration_s);
    let (duration, out) = (
        crate::cli::common::checked_duration(duration)?,
        crate::cli::common::recording_path(args.no_record, &args.out, &scenario),
    );
    let est = estimate(&scenario, &tray, duration, out.is_some());
    let out_dir = out.as_deref().map(crate::cli::common::folder_of);
    check_budget(&est, args.force, out_dir.as_deref())?;
    let stop = signals::install()?;
    let what = format!("flipflow run {}", scenario.origin());
    let progress = Reporter::steps("run", est.steps_per_run, tray.dt_s);
    progress.announce(&est);
    let started = std::time::Instant::now();
    let mut observe = |done: u64| progress.set(done);
    let run = crate::dem::run_tray(
        &tray,
        &scenario.particles,
        scenario.seed,
        duration,
        Some(stop),
        &mut observe,
    );
    progress.finish();
    let run = run.with_context(|| format!("building the tray of {}", scenario.origin()))?;
    let wall = started.elapsed().as_secs_f64();
    let simulated_s = run.steps as f64 * tray.dt_s;
    let mut recorded = None;
    if let Some(path) = &out {
        let mut meta = Metadata::new("tray", &scenario.to_ron(), scenario.seed, tray.dt_s);
        meta.extra
            .insert("world".into(), args.scenario.world.display().to_string());
        meta.extra.insert(
            "command".into(),
            std::env::args().collect::<Vec<_>>().join(" "),
        );
        let end = (
            RUN_END_RECORD_NAME,
            ending::run_end_metadata(&run.end, run.steps, simulated_s),
        );
        recorded = Some(
            write_trace_mcap_with_end(&run.trace, path, &meta, Some(end))
                .with_context(|| format!("writing the recording {}", path.display()))?,
        );
    }
    let summary = Summary {
        scenario: scenario.name.clone(),
        completed: run.end == RunEnd::Completed,
        end: run.end.label(),
        reason: ending::reason(&run.end),
        divergence: run.end.divergence().cloned(),
        particles: run.particles,
        steps: run.steps,
        dt_s: tray.dt_s,
        simulated_s,
        setup_wall_s: run.setup_wall_s,
        wall_s: wall,
        steady: run.steady,
        steady_timing: run.timing,
        recording: recorded.as_ref().map(|r| r.path.clone()),
        recorded_messages: recorded.as_ref().map(|r| r.message_count),
    };
    if args.json {
        print_json(&summary)?;
    } else {
        print_summary(&summary, &tray);
    }
    ending::conclude(&run.end, &what, simulated_s)
}

fn print_summary(s: &Summary, tray: &TraySection) {
    println!(
        "{}: {}, {} particles, {} steps of {:.3e} s = {:.3} s vibrated in {:.2} s wall (+{:.2} s to build and settle)",
        s.scenario,
        s.end,
        s.particles,
        s.steps,
        s.dt_s,
        s.simulated_s,
        s.wall_s - s.setup_wall_s,
        s.setup_wall_s
    );
    match &s.steady {
        Some(o) => println!(
            "steady vibration from t = {:.2} s ({} samples): COM {:.2} mm above the deck, KE {:.4} mJ per particle, \
             throw (half peak-to-peak) {:.2} mm, ω/2 {:.2} mm, ω {:.2} mm lagging {:.1}°",
            o.from_s,
            o.samples,
            o.com_height_above_deck_m * 1e3,
            o.ke_per_particle_j * 1e3,
            o.com_half_peak_to_peak_m * 1e3,
            o.com_half_omega_amp_m * 1e3,
            o.com_omega_amp_m * 1e3,
            o.com_phase_lag_deg
        ),
        None => println!(
            "steady vibration: not reached (tray.steady_from_s = {} s; run longer)",
            tray.steady_from_s
        ),
    }
    if let Some(t) = &s.steady_timing {
        println!(
            "steady vibration cost: {:.3} µs CPU per particle-step over {} steps ({:.2} CPU s and {:.2} wall s per simulated s)",
            t.cpu_per_particle_step_us, t.steps, t.cpu_per_sim_s, t.wall_per_sim_s
        );
    }
    if let (Some(p), Some(n)) = (&s.recording, s.recorded_messages) {
        println!("recording: {} ({n} messages)", p.display());
    }
}
