//! `flipflow optimize STUDY`: the shear-spring design of the paper's §4 with NSGA-II:
//! a progress bar per generation, the Pareto set as CSV, and PNGs like Figs. 16–19;
//! prints every Pareto spring as the `--set` override that hands it to other commands.
//!
//! After every generation the run's state is written to `OUT/optimize.checkpoint.ron`
//! (atomically; `crate::optimize::checkpoint`). SIGINT or SIGTERM (a scheduler's time
//! limit) stops the run after the generation in progress, with that checkpoint
//! written, and exits with 130 / 143; `--resume` continues from the checkpoint and
//! ends with the files of the uninterrupted run. A checkpoint of a finished run makes
//! `--resume` write the outputs without running a generation.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;

use super::common::{check_budget, print_json};
use super::ending::Stopped;
use super::progress::Reporter;
use super::{shard, signals};
use crate::lumped;
use crate::numeric::linspace;
use crate::optimize::checkpoint::{self, Checkpoint};
use crate::optimize::dynamic_stiffness::dynamic_stiffness_curve;
use crate::optimize::spring_design::{
    PAPER_BASELINE_GAMMA_PCT, PAPER_PARETO_GAMMA_PCT, SpringAssessment, SpringDesign,
};
use crate::optimize::study::{LoadedStudy, Study};
use crate::optimize::{Nsga2Result, Outcome, StopReason};
use crate::output::write_csv;
use crate::plot::{Chart, Series, save_png, save_png_grid};

/// Amplitudes of the dynamic-stiffness curves (Fig. 19), mm.
const STIFFNESS_AMPLITUDES_MM: (f64, f64, usize) = (1.5, 20.0, 38);
/// Most phase portraits drawn (Fig. 17).
const MAX_PORTRAITS: usize = 12;

/// Arguments of `flipflow optimize`.
#[derive(Debug, Args)]
pub struct OptimizeArgs {
    /// Study file (RON), e.g. worlds/optimize.ron.
    pub study: PathBuf,
    /// Override a field: PATH=VALUE. Paths starting with `nsga2.` or `design.` change
    /// the study (e.g. --set nsga2.population_size=40); all others change its
    /// scenario (e.g. --set machine.exciter.omega_rad_s=65). Repeatable.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Output folder (default recordings/<study name>/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write no files, only print (and no checkpoint).
    #[arg(long)]
    pub no_files: bool,
    /// Continue the run saved in OUT/optimize.checkpoint.ron (from a run stopped by a
    /// signal); without a checkpoint the run starts from the beginning.
    #[arg(long)]
    pub resume: bool,
    /// Run even beyond the run-count, step and CPU-time limits (not the memory and
    /// disk ones).
    #[arg(long)]
    pub force: bool,
}

/// One spring in the report.
#[derive(Debug, serde::Serialize)]
struct SpringReport {
    label: String,
    /// a, b, c (N/mm², N/mm³, N/mm⁴); the baseline's own c1..c3.
    abc: Vec<f64>,
    elastic_poly_n_per_mm: Vec<f64>,
    gamma_pct: f64,
    complexity: usize,
    motion: String,
    x2_mm: f64,
    x2_changed_mm: f64,
    changed_motion: String,
    /// Whether both runs met the steady-state criterion (if not, the analysis used the
    /// last half of the run and γ, N are less certain).
    settled: bool,
    set: String,
}

#[derive(Debug, serde::Serialize)]
struct Summary {
    study: String,
    scenario: String,
    omega_rad_s: f64,
    changed_overrides: Vec<String>,
    population_size: usize,
    generations: usize,
    evaluations: usize,
    distinct_evaluations: usize,
    stop: StopReason,
    wall_s: f64,
    baseline: SpringReport,
    pareto: Vec<SpringReport>,
    paper_baseline_gamma_pct: f64,
    paper_pareto_gamma_pct: Vec<f64>,
    files: Vec<String>,
}

/// Run the command.
pub fn run(args: OptimizeArgs) -> anyhow::Result<()> {
    let (study_sets, scenario_sets): (Vec<String>, Vec<String>) = args
        .set
        .iter()
        .cloned()
        .partition(|s| s.starts_with("nsga2.") || s.starts_with("design."));
    let loaded = Study::load_with(&args.study, &study_sets, &scenario_sets)?;
    let LoadedStudy {
        study,
        problem,
        solver,
        ..
    } = &loaded;
    let max_generations = solver.settings().max_generations_for(3);
    // Every evaluation is two lumped runs (nominal and changed); the initial population
    // and each generation's children are evaluated, at most max_generations times.
    let population = solver.settings().population() as u64;
    let evaluations = population.saturating_mul(max_generations as u64 + 1);
    let mut estimate = crate::budget::lumped_runs(
        problem.scenario(),
        evaluations.saturating_mul(2),
        rayon::current_num_threads() as u64,
        crate::engine::Detail::Motion,
        crate::budget::Knob::new("nsga2.population_size", population as f64)
            .integer()
            .or("or nsga2.max_generations"),
    );
    estimate.what = args.study.display().to_string();
    // Parents and children with their evaluations, and the evaluation cache.
    estimate.memory_bytes = estimate.memory_bytes.saturating_add(
        evaluations
            .saturating_add(2 * population)
            .saturating_mul(512),
    );
    estimate.memory_knob = estimate.runs_knob.clone();
    check_budget(&estimate, args.force, None)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("recordings").join(&study.name));
    let checkpoint_path = dir.join("optimize.checkpoint.ron");
    // The study a checkpoint belongs to: its settings, design space and scenario.
    let study_id = shard::study_id(
        "optimize",
        &[
            serde_json::to_string(study).context("serialising the study")?,
            serde_json::to_string(solver.settings()).context("serialising the settings")?,
            problem.scenario().to_ron(),
        ],
    );
    let resume = if args.resume {
        if args.no_files {
            bail!(
                "--resume reads OUT/optimize.checkpoint.ron, which --no-files never writes; drop --no-files"
            );
        }
        if checkpoint_path.exists() {
            let c = Checkpoint::load(&checkpoint_path)?;
            if c.study != study_id {
                bail!(
                    "{}: a checkpoint of another study or other settings than {} with these --set; remove it, or give the --out of that run",
                    checkpoint_path.display(),
                    args.study.display()
                );
            }
            eprintln!(
                "flipflow optimize: resuming {} after generation {}",
                checkpoint_path.display(),
                c.state.generation
            );
            Some(c.state)
        } else {
            eprintln!(
                "flipflow optimize: no checkpoint at {}; starting from the beginning",
                checkpoint_path.display()
            );
            None
        }
    } else {
        None
    };
    // Without files there is no checkpoint to finish: signals keep their default.
    let stop = if args.no_files {
        None
    } else {
        Some(signals::install()?)
    };
    let started = Instant::now();
    let progress = Reporter::count("optimize", max_generations as u64, "generations");
    progress.announce(&estimate);
    let mut save_error = None;
    let outcome = solver.run_resumable(problem, resume, |g, state| {
        let change = g
            .mean_spread_change
            .map(|c| format!("{c:.1e}"))
            .unwrap_or_else(|| "-".into());
        progress.set_message(format!("front {} Δspread {change}", g.front_size));
        progress.set(g.generation as u64);
        if stop.is_some() {
            let c = Checkpoint {
                format: checkpoint::FORMAT.into(),
                study: study_id.clone(),
                state: state.clone(),
            };
            if let Err(e) = c.save(&checkpoint_path) {
                save_error = Some(e);
                return false;
            }
        }
        !stop.is_some_and(|s| s.load(std::sync::atomic::Ordering::SeqCst))
    });
    progress.finish();
    if let Some(e) = save_error {
        return Err(e.into());
    }
    let outcome = outcome.with_context(|| format!("{}: NSGA-II run", args.study.display()))?;
    let result = match outcome {
        Outcome::Finished(r) => r,
        Outcome::Paused(state) => {
            let sig = signals::received().unwrap_or(signals::Signal::Interrupt);
            return Err(Stopped {
                code: sig.exit_code(),
                message: format!(
                    "flipflow optimize {}: stopped by {} after generation {} of at most {max_generations}; {} holds the run: continue it with --resume",
                    args.study.display(),
                    sig.name(),
                    state.generation,
                    checkpoint_path.display()
                ),
            }
            .into());
        }
    };
    let wall_s = started.elapsed().as_secs_f64();

    let s = problem.scenario();
    let baseline_poly = s.machine.shear_springs.elastic_poly.clone();
    let baseline = problem
        .assess(&baseline_poly)
        .with_context(|| format!("{}: baseline spring", s.origin()))?;
    let mut points = Vec::new();
    for ind in result.pareto.iter().filter(|i| i.is_feasible()) {
        let a = problem
            .assess(&problem.elastic_poly(&ind.x))
            .context("re-running a Pareto spring")?;
        points.push(a);
    }
    let files = if args.no_files {
        Vec::new()
    } else {
        write_outputs(problem, &result, &baseline, &points, &dir)?
    };
    let report = |label: String, a: &SpringAssessment| SpringReport {
        label,
        abc: a.elastic_poly[1..].to_vec(),
        elastic_poly_n_per_mm: a.elastic_poly.clone(),
        gamma_pct: a.gamma_pct,
        complexity: a.complexity,
        motion: a.class.to_string(),
        x2_mm: a.nominal.x2.steady_mean * 1e3,
        x2_changed_mm: a.changed.x2.steady_mean * 1e3,
        changed_motion: a.changed.motion.class.to_string(),
        settled: a.nominal.window.settled && a.changed.window.settled,
        set: SpringDesign::set_override(&a.elastic_poly),
    };
    let summary = Summary {
        study: args.study.display().to_string(),
        scenario: s.origin(),
        omega_rad_s: s.machine.exciter.omega_rad_s,
        changed_overrides: problem.changed_overrides().to_vec(),
        population_size: solver.settings().population_size,
        generations: result.generations,
        evaluations: result.evaluations,
        distinct_evaluations: problem.distinct_evaluations(),
        stop: result.stop,
        wall_s,
        baseline: report("baseline".into(), &baseline),
        pareto: points
            .iter()
            .enumerate()
            .map(|(i, a)| report(point_label(i), a))
            .collect(),
        paper_baseline_gamma_pct: PAPER_BASELINE_GAMMA_PCT,
        paper_pareto_gamma_pct: PAPER_PARETO_GAMMA_PCT.to_vec(),
        files,
    };
    if args.json {
        return print_json(&summary);
    }
    print_summary(&summary);
    Ok(())
}

/// P1, P2, … in the solver's order of the Pareto set: increasing γ.
fn point_label(i: usize) -> String {
    format!("P{}", i + 1)
}

fn yes_no(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

fn print_summary(s: &Summary) {
    println!(
        "{}: NSGA-II, population {}, {} generations, {} evaluations ({} distinct designs), stopped on {:?}, {:.1} s",
        s.study,
        s.population_size,
        s.generations,
        s.evaluations,
        s.distinct_evaluations,
        s.stop,
        s.wall_s
    );
    println!(
        "γ = change of mean steady x2 amplitude at ω = {} rad/s under: {}",
        s.omega_rad_s,
        s.changed_overrides.join(", ")
    );
    println!(
        "{:<9} {:>10} {:>10} {:>10} {:>9} {:>3}  {:<23} {:<8} paper γ (%)",
        "spring", "a", "b", "c", "γ (%)", "N", "motion", "settled"
    );
    let b = &s.baseline;
    println!(
        "{:<9} {:>10.4} {:>10.4} {:>10.5} {:>9.3} {:>3}  {:<23} {:<8} {:.3}",
        b.label,
        b.abc[0],
        b.abc[1],
        b.abc[2],
        b.gamma_pct,
        b.complexity,
        b.motion,
        yes_no(b.settled),
        s.paper_baseline_gamma_pct
    );
    for (i, p) in s.pareto.iter().enumerate() {
        let paper = s
            .paper_pareto_gamma_pct
            .get(i)
            .map(|g| format!("{g:.3} ({})", ["A", "B", "C", "D"][i]))
            .unwrap_or_default();
        println!(
            "{:<9} {:>10.4} {:>10.4} {:>10.5} {:>9.3} {:>3}  {:<23} {:<8} {paper}",
            p.label,
            p.abc[0],
            p.abc[1],
            p.abc[2],
            p.gamma_pct,
            p.complexity,
            p.motion,
            yes_no(p.settled)
        );
    }
    if s.pareto.is_empty() {
        println!(
            "no feasible spring: every candidate's simulation failed or fell below design.min_x2_mm"
        );
    } else {
        println!(
            "hand a Pareto spring to any command (e.g. flipflow lumped {}) with:",
            s.scenario
        );
        for p in &s.pareto {
            println!("  {:<4} --set {}", p.label, p.set);
        }
    }
    for f in &s.files {
        println!("wrote {f}");
    }
}

/// One row of `pareto.csv`: a design on the front, with the `--set` that applies it.
#[derive(serde::Serialize)]
struct ParetoRow {
    label: String,
    a_n_per_mm2: f64,
    b_n_per_mm3: f64,
    c_n_per_mm4: f64,
    gamma_pct: f64,
    complexity: usize,
    motion: String,
    x2_mm: f64,
    x2_changed_mm: f64,
    settled: bool,
    set: String,
}

/// One row of `population.csv`: an individual of the final population.
#[derive(serde::Serialize)]
struct PopulationRow {
    a_n_per_mm2: f64,
    b_n_per_mm3: f64,
    c_n_per_mm4: f64,
    gamma_pct: f64,
    complexity: f64,
    rank: usize,
    feasible: bool,
}

fn write_outputs(
    problem: &SpringDesign,
    result: &Nsga2Result,
    baseline: &SpringAssessment,
    points: &[SpringAssessment],
    dir: &Path,
) -> anyhow::Result<Vec<String>> {
    let mut files = Vec::new();
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let pareto = points.iter().enumerate().map(|(i, p)| {
        let e = &p.elastic_poly;
        ParetoRow {
            label: point_label(i),
            a_n_per_mm2: e[1],
            b_n_per_mm3: e[2],
            c_n_per_mm4: e[3],
            gamma_pct: p.gamma_pct,
            complexity: p.complexity,
            motion: p.class.to_string(),
            x2_mm: p.nominal.x2.steady_mean * 1e3,
            x2_changed_mm: p.changed.x2.steady_mean * 1e3,
            settled: p.nominal.window.settled && p.changed.window.settled,
            set: format!("--set {}", SpringDesign::set_override(e)),
        }
    });
    let path = dir.join("pareto.csv");
    write_csv(&path, pareto).with_context(|| format!("writing {}", path.display()))?;
    files.push(path.display().to_string());

    let population = result.population.iter().map(|ind| {
        let o = ind.objectives();
        PopulationRow {
            a_n_per_mm2: ind.x[0],
            b_n_per_mm3: ind.x[1],
            c_n_per_mm4: ind.x[2],
            gamma_pct: o[0],
            complexity: o[1],
            rank: ind.rank,
            feasible: ind.is_feasible(),
        }
    });
    let path = dir.join("population.csv");
    write_csv(&path, population).with_context(|| format!("writing {}", path.display()))?;
    files.push(path.display().to_string());

    // Fig. 16: the Pareto front, γ against N, over the final population.
    let population: Vec<(f64, f64)> = result
        .population
        .iter()
        .filter(|i| i.is_feasible())
        .map(|i| (i.objectives()[1], i.objectives()[0]))
        .collect();
    let front: Vec<(f64, f64)> = points
        .iter()
        .map(|p| (p.complexity as f64, p.gamma_pct))
        .collect();
    let path = dir.join("pareto_front.png");
    save_png(
        &Chart::new("Pareto front (Fig. 16)", "motion complexity N", "γ (%)")
            .with(Series::points("final population", population))
            .with(Series::points("Pareto set", front))
            .with(Series::points(
                "baseline spring",
                vec![(baseline.complexity as f64, baseline.gamma_pct)],
            )),
        &path,
        (800, 600),
    )?;
    files.push(path.display().to_string());

    // Fig. 17: x2 phase portraits of the Pareto springs.
    let s = problem.scenario();
    let mut portraits = Vec::new();
    for (i, p) in points.iter().take(MAX_PORTRAITS).enumerate() {
        let run = lumped::simulate(
            &problem.with_spring(&p.elastic_poly),
            crate::engine::RunOptions::motion(),
        )?
        .completed()?;
        let (phase, poincare) = super::common::steady_phase_portrait(
            &run,
            s.solver.output_decimation(s.machine.exciter.omega_rad_s),
        );
        portraits.push(
            Chart::new(
                format!("{}: N = {}, {}", point_label(i), p.complexity, p.class),
                "x2 (mm)",
                "dx2/dt (m/s)",
            )
            .with_padded_x()
            .with(Series::line("", phase))
            .with(Series::points("Poincaré", poincare)),
        );
    }
    if !portraits.is_empty() {
        let path = dir.join("phase_portraits.png");
        save_png_grid(&portraits, 2.min(portraits.len()), &path, (600, 480))?;
        files.push(path.display().to_string());
    }

    // Fig. 18: γ of the baseline against each Pareto spring, as stems.
    let mut chart = Chart::new(
        "γ of the baseline (x = 0) and Pareto springs P1, P2, … (Fig. 18)",
        "spring",
        "γ (%)",
    );
    for (i, g) in std::iter::once(baseline.gamma_pct)
        .chain(points.iter().map(|p| p.gamma_pct))
        .enumerate()
    {
        chart = chart.with(Series::line("", vec![(i as f64, 0.0), (i as f64, g)]));
    }
    let tops: Vec<(f64, f64)> = std::iter::once(baseline.gamma_pct)
        .chain(points.iter().map(|p| p.gamma_pct))
        .enumerate()
        .map(|(i, g)| (i as f64, g))
        .collect();
    chart = chart.with(Series::points("γ", tops));
    let path = dir.join("gamma_comparison.png");
    save_png(&chart, &path, (800, 500))?;
    files.push(path.display().to_string());

    // Fig. 19: dynamic stiffness of one spring against amplitude at the scenario's ω.
    let (lo, hi, n) = STIFFNESS_AMPLITUDES_MM;
    let amplitudes: Vec<f64> = linspace(lo, hi, n).iter().map(|mm| mm * 1e-3).collect();
    let omega = s.machine.exciter.omega_rad_s;
    let curve = |poly: &[f64]| -> anyhow::Result<Vec<(f64, f64)>> {
        let mut springs = s.machine.shear_springs.clone();
        springs.elastic_poly = poly.to_vec();
        Ok(dynamic_stiffness_curve(&springs, omega, &amplitudes)?
            .into_iter()
            .map(|p| (p.amplitude_m * 1e3, p.stiffness_n_per_m * 1e-3))
            .collect())
    };
    let mut chart = Chart::new(
        format!("Dynamic stiffness of one RSS at {omega} rad/s (Eq. 10, Fig. 19)"),
        "amplitude (mm)",
        "K (N/mm)",
    )
    .with(Series::line("baseline", curve(&baseline.elastic_poly)?));
    for (i, p) in points.iter().enumerate() {
        chart = chart.with(Series::line(point_label(i), curve(&p.elastic_poly)?));
    }
    let path = dir.join("dynamic_stiffness.png");
    save_png(&chart, &path, (800, 600))?;
    files.push(path.display().to_string());
    Ok(files)
}
