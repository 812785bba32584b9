//! `flipflow lumped WORLD`: steady-state amplitudes of the 2-DOF model, the trace as
//! CSV and MCAP, the time response (Fig. 12) and the x2 phase portrait as PNG.
//!
//! The run's size is estimated first (steps, trace rows, memory, files) and refused
//! beyond this machine's limits (`crate::budget`). SIGINT and SIGTERM stop the run
//! between two steps: the files are written from the steps that ran (the MCAP's
//! run-end record and the summary say `complete: false`) and the command exits with
//! 130 / 143; a run the divergence watchdog stops is written the same way and exits
//! with 3.
//!
//! The trace CSV and MCAP are written on a second thread while the run steps
//! ([`crate::trace_files`]); the two PNGs are drawn after it, on two threads, while
//! that thread finishes. A failed run leaves none of the four files.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use super::common::{ScenarioArgs, check_budget, out_dir, print_json};
use super::ending;
use super::progress::Reporter;
use super::signals;
use crate::engine::{Detail, Divergence, RunEnd, RunOptions};
use crate::lumped::{self, LumpedRun};
use crate::plot::{Chart, Series, save_png, save_png_grid};
use crate::record::{Metadata, RUN_END_RECORD_NAME};
use crate::trace::Trace;
use crate::trace_files::TraceFiles;

/// Arguments of `flipflow lumped`.
#[derive(Debug, Args)]
pub struct LumpedArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Output folder (default recordings/<scenario name>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write no files, only print.
    #[arg(long)]
    no_files: bool,
    /// Run even beyond the step and CPU-time limits (not the memory and disk ones).
    #[arg(long)]
    force: bool,
    /// Write every step to the trace files and plots, not the scenario's
    /// `solver.output_samples_per_period` (default 64 per period).
    #[arg(long)]
    every_step: bool,
    /// Also print the wall time of the simulation and of writing the files (the JSON
    /// summary always has them: `simulation_s`, `outputs_s`).
    #[arg(long)]
    timing: bool,
}

#[derive(serde::Serialize)]
struct Summary<'a> {
    scenario: &'a str,
    /// `completed`, `interrupted` or `diverged`.
    end: &'static str,
    complete: bool,
    /// For an incomplete run: the signal, or the divergence.
    reason: Option<String>,
    divergence: Option<Divergence>,
    simulated_s: f64,
    omega_rad_s: f64,
    f0_n: f64,
    dt_s: f64,
    amplitude_convention: String,
    x1_mm: f64,
    x2_mm: f64,
    x1_phase_lag_deg: f64,
    x2_phase_lag_deg: f64,
    steady_from_s: f64,
    steady_cycles: usize,
    settled: bool,
    motion: String,
    poincare_points: usize,
    complexity: usize,
    files: Vec<String>,
    /// Steps between two samples of the trace files (1: every step); the last step is
    /// always written.
    file_every_steps: usize,
    /// Samples in the trace files.
    file_samples: usize,
    /// Wall time of the simulation (with its steady-state analysis), s.
    simulation_s: f64,
    /// Wall time spent on the files outside the simulation, s: opening them before the
    /// run, and from its end until every file is in place (0 with `--no-files`; the
    /// trace CSV and MCAP are written on other threads while the run steps).
    outputs_s: f64,
}

/// Run the command.
pub fn run(args: LumpedArgs) -> anyhow::Result<()> {
    let mut s = args.scenario.load()?;
    if args.every_step {
        let period_steps = std::f64::consts::TAU / s.machine.exciter.omega_rad_s / s.dt_s();
        s.solver.output_samples_per_period = period_steps.ceil().min(u32::MAX as f64) as u32;
    }
    let every = s.solver.output_decimation(s.machine.exciter.omega_rad_s);
    let dir = out_dir(&args.out, &s);
    let estimate = crate::budget::lumped_run(&s, s.solver.duration_s, Detail::Full, !args.no_files);
    check_budget(
        &estimate,
        args.force,
        (!args.no_files).then_some(dir.as_path()),
    )?;
    let stop = signals::install()?;
    let dt = s.dt_s();
    let progress = Reporter::steps("lumped", estimate.steps_per_run, dt);
    progress.announce(&estimate);
    let mut observe = |p: &crate::engine::Progress| progress.set(p.step);
    let paths = OutputPaths::in_dir(&dir);
    // The trace files are written on other threads while the run steps.
    let files_started = Instant::now();
    let mut trace_files = if args.no_files {
        None
    } else {
        let meta = Metadata::new("lumped", &s.to_ron(), s.seed, s.dt_s());
        Some(TraceFiles::start(
            &paths.csv,
            &paths.mcap,
            &meta,
            &crate::channels::ALL,
            every,
        )?)
    };
    let files_setup_s = files_started.elapsed().as_secs_f64();
    let mut on_row = |t: f64, row: &[f64]| {
        if let Some(f) = trace_files.as_mut() {
            f.row(t, row);
        }
    };
    let started = Instant::now();
    let run = lumped::simulate_with_rows(
        &s,
        RunOptions::default()
            .with_stop(stop)
            .with_observer(&mut observe),
        &mut on_row,
    );
    progress.finish();
    let run = run.with_context(|| format!("{}: lumped simulation", s.origin()))?;
    let simulated_s = run.trace.time_s.last().copied().unwrap_or(0.0);
    let simulation_s = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let mut files = Vec::new();
    let mut file_samples = 0;
    if let Some(trace_files) = trace_files {
        file_samples = write_outputs(&run, every, &paths, trace_files)?;
        files = paths
            .all()
            .iter()
            .map(|p| p.display().to_string())
            .collect();
    }
    let outputs_s = files_setup_s + started.elapsed().as_secs_f64();
    let st = &run.steady;
    let summary = Summary {
        scenario: &s.name,
        end: run.end.label(),
        complete: run.end.is_complete(),
        reason: ending::reason(&run.end),
        divergence: run.end.divergence().cloned(),
        simulated_s,
        omega_rad_s: st.omega_rad_s,
        f0_n: s.machine.exciter.force_amplitude_n(),
        dt_s: s.dt_s(),
        amplitude_convention: format!("{:?}", s.analysis.amplitude),
        x1_mm: st.x1.steady_mean * 1e3,
        x2_mm: st.x2.steady_mean * 1e3,
        x1_phase_lag_deg: st.x1.phase_lag_deg,
        x2_phase_lag_deg: st.x2.phase_lag_deg,
        steady_from_s: st.window.start_s,
        steady_cycles: st.window.cycles,
        settled: st.window.settled,
        motion: st.motion.class.to_string(),
        poincare_points: st.motion.poincare_points,
        complexity: st.motion.complexity,
        files,
        file_every_steps: every,
        file_samples,
        simulation_s,
        outputs_s,
    };
    let what = format!("flipflow lumped {}", s.origin());
    if args.json {
        print_json(&summary)?;
        return ending::conclude(&run.end, &what, simulated_s);
    }
    println!(
        "{}: ω = {} rad/s, F0 = {:.1} N, dt = {:.3e} s, {:.3} s simulated{}",
        s.origin(),
        summary.omega_rad_s,
        summary.f0_n,
        summary.dt_s,
        summary.simulated_s,
        if run.end == RunEnd::Completed {
            String::new()
        } else {
            format!(" ({}: incomplete)", summary.end)
        }
    );
    println!(
        "steady state from t = {:.2} s over {} cycles{}",
        summary.steady_from_s,
        summary.steady_cycles,
        if summary.settled {
            ""
        } else {
            " (NOT settled: last half of the run used)"
        }
    );
    let conv = match s.analysis.amplitude {
        crate::scenario::AmplitudeConvention::ZeroToPeak => "zero-to-peak",
        crate::scenario::AmplitudeConvention::PeakToPeak => "peak-to-peak",
    };
    println!(
        "  x1 (main frame)          {:8.3} mm {conv}, phase lag {:7.2}°",
        summary.x1_mm, summary.x1_phase_lag_deg
    );
    println!(
        "  x2 (floating, relative)  {:8.3} mm {conv}, phase lag {:7.2}°",
        summary.x2_mm, summary.x2_phase_lag_deg
    );
    println!(
        "  motion: {} (Poincaré points {}, spectral complexity N = {})",
        summary.motion, summary.poincare_points, summary.complexity
    );
    for f in &summary.files {
        println!("wrote {f}");
    }
    if !summary.files.is_empty() && every > 1 {
        println!(
            "  (trace files: every {every}th step, {} samples; --every-step writes all {})",
            summary.file_samples,
            run.trace.len()
        );
    }
    if args.timing {
        println!(
            "time: simulation {:.1} ms, outputs {:.1} ms",
            summary.simulation_s * 1e3,
            summary.outputs_s * 1e3
        );
    }
    ending::conclude(&run.end, &what, simulated_s)
}

/// The four files of a run.
struct OutputPaths {
    csv: PathBuf,
    mcap: PathBuf,
    response: PathBuf,
    phase: PathBuf,
}

impl OutputPaths {
    fn in_dir(dir: &Path) -> Self {
        Self {
            csv: dir.join("lumped.csv"),
            mcap: dir.join("lumped.mcap"),
            response: dir.join("time_response.png"),
            phase: dir.join("phase_x2.png"),
        }
    }

    fn all(&self) -> [&Path; 4] {
        [&self.csv, &self.mcap, &self.response, &self.phase]
    }
}

/// Finish the trace CSV and MCAP (topic `/trace`, one field per channel; written
/// while the run stepped, every `every`-th step and the last) and draw the time
/// response and phase portrait PNGs from the same steps (the Poincaré section is the
/// analysis's own, from every step). The two figures are drawn on parallel threads
/// while the trace files are finished; each file goes through its own temporary
/// file, and the first error is returned. Returns the samples in the trace files.
fn write_outputs(
    run: &LumpedRun,
    every: usize,
    paths: &OutputPaths,
    trace_files: TraceFiles,
) -> anyhow::Result<usize> {
    let steps = run.trace.len().saturating_sub(1) as u64;
    let simulated_s = run.trace.time_s.last().copied().unwrap_or(0.0);
    let end = (
        RUN_END_RECORD_NAME,
        ending::run_end_metadata(&run.end, steps, simulated_s),
    );
    let write_response = || -> anyhow::Result<()> {
        let t = Trace::decimated_values(&run.trace.time_s, every);
        let mm = |name: &str| -> Vec<(f64, f64)> {
            let c = Trace::decimated_values(run.trace.channel(name).expect("channel"), every);
            t.iter().zip(c).map(|(t, x)| (*t, x * 1e3)).collect()
        };
        save_png_grid(
            &[
                Chart::new("x1: main frame (Fig. 12a)", "t (s)", "x1 (mm)")
                    .with(Series::line("", mm("x1_m"))),
                Chart::new(
                    "x2: floating frame relative to main (Fig. 12b)",
                    "t (s)",
                    "x2 (mm)",
                )
                .with(Series::line("", mm("x2_m"))),
            ],
            1,
            &paths.response,
            (1000, 360),
        )
        .with_context(|| format!("writing {}", paths.response.display()))
    };
    let write_phase = || -> anyhow::Result<()> {
        let (points, poincare) = super::common::steady_phase_portrait(run, every);
        save_png(
            &Chart::new(
                format!(
                    "x2 phase portrait, steady state ({})",
                    run.steady.motion.class
                ),
                "x2 (mm)",
                "dx2/dt (m/s)",
            )
            .with_padded_x()
            .with(Series::line("trajectory", points))
            .with(Series::points("Poincaré section", poincare)),
            &paths.phase,
            (700, 600),
        )
        .with_context(|| format!("writing {}", paths.phase.display()))
    };
    let (samples, response, phase) = std::thread::scope(|scope| {
        let named = |name: &str| std::thread::Builder::new().name(name.into());
        let response = named("png-response").spawn_scoped(scope, write_response);
        let phase = named("png-phase").spawn_scoped(scope, write_phase);
        let last = run.trace.len().checked_sub(1).map(|i| {
            let values: Vec<f64> = run.trace.channels.iter().map(|c| c.values[i]).collect();
            (run.trace.time_s[i], values)
        });
        let last = last.as_ref().map(|(t, v)| (*t, v.as_slice()));
        let samples = trace_files.finish(last, Some(end));
        let join = |h: std::io::Result<std::thread::ScopedJoinHandle<'_, anyhow::Result<()>>>| {
            h.context("starting an output thread")?
                .join()
                .unwrap_or_else(|_| Err(anyhow::anyhow!("an output thread panicked")))
        };
        (samples, join(response), join(phase))
    });
    response.and(phase)?;
    samples
}

/// `flipflow bench`'s figures of this command as a whole process: `flipflow lumped`
/// on the baseline world (`worlds/baseline.ron` if the working directory has it, else
/// the built-in default, which is the same machine), writing its four files into a
/// temporary folder, 21 runs after one warm-up, each followed by the same run with
/// `--no-files`; the medians of the process's wall time, of the simulation time it
/// reports and of the `--no-files` runs' simulation time (no writer threads beside the
/// stepping one), and the whole process over each of the two.
pub fn process_figures() -> anyhow::Result<Vec<crate::bench::Figure>> {
    use crate::bench::Figure;
    let exe = std::env::current_exe().context("locating the flipflow executable")?;
    let dir = std::env::temp_dir().join(format!("flipflow-bench-lumped-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let world = Path::new("worlds/baseline.ron");
    let world = if world.is_file() {
        world.to_path_buf()
    } else {
        let w = dir.join("baseline.ron");
        crate::output::write_atomic(&w, crate::scenario::Scenario::default().to_ron().as_bytes())?;
        w
    };
    let out = dir.join("out");
    // One process: its wall time and the simulation_s of its summary.
    let run = |files: bool| -> anyhow::Result<(f64, f64)> {
        let mut cmd = std::process::Command::new(&exe);
        cmd.arg("lumped").arg(&world).arg("--json");
        if files {
            cmd.arg("--out").arg(&out);
        } else {
            cmd.arg("--no-files");
        }
        let t = Instant::now();
        let o = cmd
            .stderr(std::process::Stdio::null())
            .output()
            .with_context(|| format!("running {}", exe.display()))?;
        let wall = t.elapsed().as_secs_f64();
        anyhow::ensure!(
            o.status.success(),
            "flipflow lumped {} failed",
            world.display()
        );
        let j: serde_json::Value =
            serde_json::from_slice(&o.stdout).context("reading its JSON summary")?;
        Ok((wall, j["simulation_s"].as_f64().unwrap_or(f64::NAN)))
    };
    let (mut whole, mut sim, mut bare) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..22 {
        let (wall, s) = run(true)?;
        let (_, b) = run(false)?;
        if k > 0 {
            whole.push(wall);
            sim.push(s);
            bare.push(b);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (w, s, b) = (median(&mut whole), median(&mut sim), median(&mut bare));
    Ok(vec![
        Figure::new(
            "lumped: `flipflow lumped` baseline, whole process",
            w * 1e3,
            "ms",
            "",
        ),
        Figure::new("lumped: same, its simulation_s", s * 1e3, "ms", ""),
        Figure::new(
            "lumped: same, whole process / simulation",
            w / s,
            "×",
            "<= 2",
        ),
        Figure::new(
            "lumped: same run with --no-files, its simulation_s",
            b * 1e3,
            "ms",
            "",
        ),
        Figure::new(
            "lumped: whole process / the --no-files simulation",
            w / b,
            "×",
            "<= 2",
        ),
    ])
}
