//! `flipflow identify WORLD --particles 0,100,400,600,800`: the panel identification
//! of §3.3–3.4. Runs the rig of `crate::panel` once per particle count (in parallel),
//! prints K (Eq. 10), D (Eq. 12), θ (Eq. 11) and the fits k_ez(n), D(n), c_dz(n)
//! (Eqs. 14–17), writes `identify.csv`, the fits as a file (`identify_fit.json`,
//! [`panel::FitFile`], which `flipflow screen --identification` reads), the loops
//! (`identify_loops.png`, Fig. 8) and K and θ against n (`identify_k_theta.png`, Fig. 9),
//! and prints the k_ez and c_dz a lumped scenario should use.
//!
//! The rig runs are estimated first (runs, steps, particles, memory) and refused beyond
//! this machine's limits (`crate::budget`). SIGINT and SIGTERM stop every rig run
//! between two steps: the outputs are written from the counts whose runs completed
//! (and the traces of every run that started, up to its last step), the summary says
//! `complete: false`, and the command exits with 130 / 143. A run the divergence
//! watchdog stops ends the identification the same way, with exit status 3.
//!
//! `--shard I/N` (or `--shard auto` in a job array, [`super::shard`]) runs every N-th
//! rig run (particle counts × replicates, in [`panel::identify::jobs`] order) into
//! `OUT/shard-I-of-N/`: the traces of the counts' first replicates it ran and
//! `shard.json` with every run's figures. `flipflow merge OUT` fits the runs of all
//! shards and writes the files of a single run ([`merge`]).

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;

use super::common::{ScenarioArgs, check_budget, out_dir, print_json};
use super::ending;
use super::progress::Reporter;
use super::shard::{self, Manifest};
use super::signals;
use crate::analysis::hysteresis::HysteresisSummary;
use crate::engine::RunEnd;
use crate::panel::rig::RigRun;
use crate::panel::{self, EndForce, Identification, IdentifyControl};
use crate::plot::{Chart, Series, save_png, save_png_grid};
use crate::scenario::Scenario;
use crate::trace::Trace;

/// Arguments of `flipflow identify`.
#[derive(Debug, Args)]
pub struct IdentifyArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Particle counts, comma separated; each overrides `particles.count` (default: the
    /// scenario's particles.count).
    #[arg(long, value_delimiter = ',')]
    particles: Vec<usize>,
    /// End force whose loops give K (Eq. 10) and D (Eq. 12) for the fits: the force
    /// transmitted to the fixed clamp (transfer) or the one the drive applies
    /// (driving-point). Both are printed and written either way.
    #[arg(long, value_enum, default_value_t = EndForce::DrivingPoint)]
    force: EndForce,
    /// Runs per particle count with different beds (default: the world's
    /// identify.replicates); K, D, θ are their means.
    #[arg(long)]
    replicates: Option<u32>,
    /// Degree of the polynomials k_ez(n), D(n).
    #[arg(long, default_value_t = 2)]
    degree: usize,
    /// The mass m of Eq. 16, kg (default: panel + particles of each count).
    #[arg(long)]
    connected_mass_kg: Option<f64>,
    /// Particle count whose fitted k_ez, c_dz are recommended (default: the largest).
    #[arg(long)]
    recommend_for: Option<usize>,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Output folder (default recordings/<scenario name>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run even beyond the run-count, step and CPU-time limits (not the memory and
    /// disk ones); `--force` is the end force here.
    #[arg(long)]
    force_run: bool,
    /// Run only shard I of N of the rig runs (counts × replicates; run k is shard
    /// k mod N's) into OUT/shard-I-of-N/, for job arrays; `auto` takes the
    /// scheduler's array index. `flipflow merge OUT` makes the identification.
    #[arg(long, value_name = "I/N|auto")]
    shard: Option<String>,
}

/// The loop figures of one run, as a shard keeps them.
#[derive(serde::Serialize, serde::Deserialize)]
struct LoopRecord {
    stiffness_n_per_m: f64,
    loss_factor: f64,
    loss_angle_deg: f64,
    loop_stiffness_n_per_m: Vec<f64>,
    loop_energy_j: Vec<f64>,
}

impl LoopRecord {
    fn of(h: &HysteresisSummary) -> Self {
        Self {
            stiffness_n_per_m: h.stiffness_n_per_m,
            loss_factor: h.loss_factor,
            loss_angle_deg: h.loss_angle_deg,
            loop_stiffness_n_per_m: h.loop_stiffness_n_per_m.clone(),
            loop_energy_j: h.loop_energy_j.clone(),
        }
    }

    fn summary(self) -> HysteresisSummary {
        HysteresisSummary {
            stiffness_n_per_m: self.stiffness_n_per_m,
            loss_factor: self.loss_factor,
            loss_angle_deg: self.loss_angle_deg,
            loop_stiffness_n_per_m: self.loop_stiffness_n_per_m,
            loop_energy_j: self.loop_energy_j,
        }
    }
}

/// One rig run of a shard (everything of [`RigRun`] but the trace, which a shard
/// writes as `identify_trace_N.csv` for the first replicate of a count).
#[derive(serde::Serialize, serde::Deserialize)]
struct RunRecord {
    /// Index of the run in the study's job list.
    job: usize,
    particles: usize,
    seed: u64,
    panel_mass_kg: f64,
    particle_mass_kg: f64,
    summary: LoopRecord,
    transfer_summary: LoopRecord,
    steady_range: (usize, usize),
    mean_tension_n: f64,
    particles_lost: usize,
    particles_below_panel: usize,
    steps: u64,
    wall_s: f64,
}

/// What an identification shard's manifest holds for [`merge`].
#[derive(serde::Serialize, serde::Deserialize)]
struct ShardData {
    /// The resolved scenario (RON), `identify.replicates` set.
    scenario_ron: String,
    origin: String,
    counts: Vec<usize>,
    degree: usize,
    force: EndForce,
    connected_mass_kg: Option<f64>,
    recommend_for: Option<usize>,
    /// This shard's runs that completed.
    runs: Vec<RunRecord>,
}

/// The job indices that start a count (its first replicate: the run whose trace is
/// kept).
fn first_jobs(counts: &[usize], replicates: u32) -> Vec<usize> {
    let mut k = 0;
    counts
        .iter()
        .map(|&n| {
            let first = k;
            k += if n == 0 {
                1
            } else {
                replicates.max(1) as usize
            };
            first
        })
        .collect()
}

#[derive(serde::Serialize)]
struct Summary<'a> {
    scenario: &'a str,
    /// `completed`, `interrupted` or `diverged`.
    end: &'static str,
    complete: bool,
    /// For an incomplete identification: the signal, or the divergence.
    reason: Option<String>,
    identification: &'a Identification,
    stiffness_fit: String,
    loss_factor_fit: String,
    recommended_particles: usize,
    recommended_stiffness_n_per_m: f64,
    recommended_damping_n_s_per_m: f64,
    files: Vec<String>,
}

/// Run the command.
pub fn run(args: IdentifyArgs) -> anyhow::Result<()> {
    let s = args.scenario.load()?;
    let origin = s.origin();
    let Some(mut cfg) = s.identify.clone() else {
        bail!("{origin}: no `identify: (...)` block; see worlds/panel_identify.ron");
    };
    if let Some(r) = args.replicates {
        if r == 0 {
            bail!("--replicates 0: at least one run per particle count");
        }
        cfg.replicates = r;
    }
    let pc = s.panel_chain.clone().unwrap_or_default();
    let counts = if args.particles.is_empty() {
        vec![s.particles.count]
    } else {
        args.particles.clone()
    };
    if let Some(m) = args.connected_mass_kg
        && !(m.is_finite() && m > 0.0)
    {
        bail!("--connected-mass-kg {m}: must be a positive mass in kg");
    }
    let m = args.connected_mass_kg;
    let dir = out_dir(&args.out, &s);
    // The rig's stepping for the largest count, before anything else is reported.
    panel::rig::check_stepping(
        &cfg,
        &crate::dem::ParticlesConfig {
            count: counts.iter().copied().max().unwrap_or(0),
            ..s.particles.clone()
        },
    )
    .with_context(|| format!("{origin}: the identification rig"))?;
    let threads = rayon::current_num_threads() as u64;
    let mut estimate = crate::budget::identify_runs(&s, &cfg, &counts, threads);
    estimate.force_flag = "--force-run";
    check_budget(&estimate, args.force_run, Some(dir.as_path()))?;
    if let Some(sh) = shard::resolve(args.shard.as_deref())? {
        let mut resolved = s.clone();
        resolved.identify = Some(cfg.clone());
        return run_shard(&args, &resolved, sh, &counts, &dir);
    }
    let stop = signals::install()?;
    let progress = Reporter::count("identify", estimate.steps_total, "rig steps");
    progress.announce(&estimate);
    let on_steps = |n: u64| progress.inc(n);
    let id = panel::identify_with(
        panel::IdentifyStudy {
            panel: &pc,
            rig: &cfg,
            particles: &s.particles,
            counts: &counts,
            seed: s.seed,
        },
        panel::IdentifyFit {
            degree: args.degree,
            force: args.force,
            connected_mass_kg: m,
        },
        &|_| {},
        IdentifyControl {
            stop: Some(stop),
            on_steps: Some(&on_steps),
        },
    );
    progress.finish();
    let id = id.with_context(|| format!("{origin}: building the identification rig"))?;
    let rec = id.recommend(args.recommend_for);
    let (rec_n, k_rec, c_rec, m_rec) = (
        rec.particles,
        rec.stiffness_n_per_m,
        rec.damping_n_s_per_m,
        rec.mass_kg,
    );
    let files = write_outputs(&id, &s, (pc.mount_stretch, cfg.omega_rad_s), &dir)?;
    let summary = Summary {
        scenario: &s.name,
        end: id.end.label(),
        complete: id.end.is_complete(),
        reason: ending::reason(&id.end),
        identification: &id,
        stiffness_fit: id.stiffness_fit.describe("N/m"),
        loss_factor_fit: id.loss_factor_fit.describe(""),
        recommended_particles: rec_n,
        recommended_stiffness_n_per_m: k_rec,
        recommended_damping_n_s_per_m: c_rec,
        files,
    };
    let what = format!("flipflow identify {origin}");
    let at_s = id
        .runs
        .iter()
        .map(|r| r.steps as f64 * cfg.dt_s)
        .fold(0.0, f64::max);
    if args.json {
        print_json(&summary)?;
        return ending::conclude(&id.end, &what, at_s);
    }
    println!(
        "{origin}: panel {:.3} kg, drive ±{:.2} mm at {} rad/s, dt {:.1e} s, mount stretch {}",
        id.panel_mass_kg,
        cfg.amplitude_m * 1e3,
        cfg.omega_rad_s,
        cfg.dt_s,
        pc.mount_stretch
    );
    println!(
        "K, D, θ from the {} force (--force); the other is shown as K_dp/θ_dp or K_tr/θ_tr; \
         means over {} bed(s) per count (seeds {}…{}), ±: their standard deviation",
        match id.force {
            EndForce::Transfer => "transfer (fixed clamp A)",
            EndForce::DrivingPoint => "driving-point (driven clamp B)",
        },
        cfg.replicates,
        s.seed,
        s.seed + cfg.replicates as u64 - 1
    );
    println!(
        "{:>5} {:>8} {:>9} {:>6} {:>9} {:>6} {:>9} {:>6} {:>7} {:>6} {:>5} {:>9} {:>9} {:>7} {:>7} {:>9} {:>7} {:>7} {:>8}",
        "n",
        "mass kg",
        "K_tr N/m",
        "θ_tr °",
        "K_dp N/m",
        "θ_dp °",
        "K N/m",
        "±",
        "D",
        "θ °",
        "±",
        "k_ez fit",
        "K sag est",
        "D fit",
        "m kg",
        "c_dz N·s/m",
        "DK/ω",
        "sim/wall",
        "lost/thru"
    );
    for r in &id.rows {
        println!(
            "{:>5} {:>8.3} {:>9.1} {:>6.3} {:>9.1} {:>6.3} {:>9.1} {:>6.1} {:>7.4} {:>6.3} {:>5.2} {:>9.1} {:>9.1} {:>7.4} {:>7.3} {:>9.2} {:>7.2} {:>7.3} {:>4}/{}",
            r.particles,
            r.particle_mass_kg,
            r.transfer.stiffness_n_per_m,
            r.transfer.loss_angle_deg,
            r.driving_point.stiffness_n_per_m,
            r.driving_point.loss_angle_deg,
            r.stiffness_n_per_m,
            r.stiffness_std_n_per_m,
            r.loss_factor,
            r.loss_angle_deg,
            r.loss_angle_std_deg,
            r.fitted_stiffness_n_per_m,
            r.estimated_stiffness_n_per_m.unwrap_or(f64::NAN),
            r.fitted_loss_factor,
            r.connected_mass_kg,
            r.damping_n_s_per_m,
            r.loop_damping_n_s_per_m,
            r.speed,
            r.particles_lost,
            r.particles_below_panel
        );
    }
    println!(
        "K sag est: bare K with the sag and bed inertia of each count \
         (panel::estimate, 1/K = 1/k + (16δ/3L)²/(16T/3L − (8/15)mω²))"
    );
    println!("k_ez(n) = {}   (Eq. 14)", summary.stiffness_fit);
    println!("D(n)    = {}   (Eq. 17)", summary.loss_factor_fit);
    println!(
        "lumped scenario for n = {rec_n}: --set machine.panel.stiffness_n_per_m={k_rec:.1} \
         --set machine.panel.damping_n_s_per_m={c_rec:.2}"
    );
    println!(
        "  (c_dz = 2 D √(k_ez m), Eq. 16, with m = {m_rec:.3} kg, {}; DK/ω is the \
         Kelvin–Voigt damping with the measured loop energy at ω)",
        if m.is_some() {
            "--connected-mass-kg"
        } else {
            "the mass the panel carries: panel + particles"
        }
    );
    if id.end != RunEnd::Completed {
        println!(
            "{}: the table and fits hold the {} count(s) whose runs all completed",
            id.end.label(),
            id.rows.len()
        );
    }
    for f in &summary.files {
        println!("wrote {f}");
    }
    ending::conclude(&id.end, &what, at_s)
}

/// Shard `sh` of the identification of `s` (its `identify` block final): run its
/// jobs, write their traces and the manifest into `dir/shard-I-of-N/`.
fn run_shard(
    args: &IdentifyArgs,
    s: &Scenario,
    sh: shard::Shard,
    counts: &[usize],
    dir: &std::path::Path,
) -> anyhow::Result<()> {
    let origin = s.origin();
    let cfg = s.identify.clone().expect("checked by run");
    let pc = s.panel_chain.clone().unwrap_or_default();
    let scenario_ron = s.to_ron();
    let study = shard::study_id(
        "identify",
        &[
            format!("{counts:?}"),
            format!("{} {:?}", args.degree, args.force),
            format!("{:?}", args.connected_mass_kg.map(f64::to_bits)),
            format!("{:?}", args.recommend_for),
            scenario_ron.clone(),
        ],
    );
    if let Some(done) = shard::already_complete(dir, sh, &study) {
        println!(
            "shard {sh} of this identification is already complete ({}); skipped (remove its folder to run it again)",
            done.display()
        );
        return Ok(());
    }
    let all_jobs = panel::identify::jobs(counts, cfg.replicates, s.seed);
    let mine = sh.items(all_jobs.len());
    let jobs: Vec<(usize, u64)> = mine.iter().map(|&k| all_jobs[k]).collect();
    let stop = signals::install()?;
    let steps = panel::identify::steps_per_run(&cfg).saturating_mul(jobs.len() as u64);
    let progress = Reporter::count("identify", steps, "rig steps");
    let on_steps = |n: u64| progress.inc(n);
    let runs = panel::identify::run_jobs(
        &pc,
        &cfg,
        &s.particles,
        &jobs,
        &|_| {},
        IdentifyControl {
            stop: Some(stop),
            on_steps: Some(&on_steps),
        },
    );
    progress.finish();
    let runs = runs.with_context(|| format!("{origin}: building the identification rig"))?;
    let out = sh.dir(dir);
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let firsts = first_jobs(counts, cfg.replicates);
    let mut records = Vec::new();
    let mut files = Vec::new();
    let mut end = RunEnd::Completed;
    for (&k, run) in mine.iter().zip(&runs) {
        let Some(run) = run else {
            if end == RunEnd::Completed {
                end = RunEnd::Interrupted;
            }
            continue;
        };
        if firsts.contains(&k) {
            let path = out.join(format!("identify_trace_{}.csv", run.particles));
            run.trace
                .write_csv(&path)
                .with_context(|| format!("writing {}", path.display()))?;
            files.push(path.display().to_string());
        }
        match &run.end {
            RunEnd::Completed => records.push(RunRecord {
                job: k,
                particles: run.particles,
                seed: all_jobs[k].1,
                panel_mass_kg: run.panel_mass_kg,
                particle_mass_kg: run.particle_mass_kg,
                summary: LoopRecord::of(&run.summary),
                transfer_summary: LoopRecord::of(&run.transfer_summary),
                steady_range: run.steady_range,
                mean_tension_n: run.mean_tension_n,
                particles_lost: run.particles_lost,
                particles_below_panel: run.particles_below_panel,
                steps: run.steps,
                wall_s: run.wall_s,
            }),
            RunEnd::Diverged(_) => end = run.end.clone(),
            RunEnd::Interrupted => {
                if end == RunEnd::Completed {
                    end = RunEnd::Interrupted;
                }
            }
        }
    }
    let what = format!("flipflow identify {origin}");
    let manifest = Manifest {
        format: shard::FORMAT.into(),
        command: "identify".into(),
        study,
        what: what.clone(),
        shard: sh,
        items: all_jobs.len(),
        complete: end.is_complete(),
        end: end.label().into(),
        data: serde_json::to_value(ShardData {
            scenario_ron,
            origin: origin.clone(),
            counts: counts.to_vec(),
            degree: args.degree,
            force: args.force,
            connected_mass_kg: args.connected_mass_kg,
            recommend_for: args.recommend_for,
            runs: records,
        })?,
    }
    .write(&out)?;
    files.push(manifest.display().to_string());
    if args.json {
        print_json(&serde_json::json!({
            "scenario": s.name,
            "shard": sh.to_string(),
            "runs": mine.len(),
            "study_runs": all_jobs.len(),
            "end": end.label(),
            "complete": end.is_complete(),
            "files": files,
        }))?;
    } else {
        println!(
            "{origin}: shard {sh}: {} of the study's {} rig runs",
            mine.len(),
            all_jobs.len()
        );
        for f in &files {
            println!("wrote {f}");
        }
    }
    let at_s = runs
        .iter()
        .flatten()
        .map(|r| r.steps as f64 * cfg.dt_s)
        .fold(0.0, f64::max);
    ending::conclude(&end, &what, at_s)
}

/// `flipflow merge` of identification shards (`found`: complete, one study, in shard
/// order): the fits of every shard's runs, and `identify.csv`, the traces and the
/// figures a single run writes, into `out`.
pub fn merge(
    found: &[shard::Found],
    out: &std::path::Path,
) -> anyhow::Result<super::merge::Merged> {
    let first = &found[0];
    let d0: ShardData = first.manifest.data(&first.path())?;
    let s = Scenario::from_ron_str(&d0.scenario_ron, &first.path().display().to_string())?;
    let cfg = s.identify.clone().ok_or_else(|| {
        anyhow::anyhow!(
            "{}: the scenario has no identify block; re-run the shard",
            first.path().display()
        )
    })?;
    let pc = s.panel_chain.clone().unwrap_or_default();
    let jobs = panel::identify::jobs(&d0.counts, cfg.replicates, s.seed);
    let firsts = first_jobs(&d0.counts, cfg.replicates);
    let mut all: Vec<Option<RigRun>> = vec![None; jobs.len()];
    for f in found {
        let d: ShardData = f.manifest.data(&f.path())?;
        for r in d.runs {
            if r.job >= jobs.len() || jobs[r.job] != (r.particles, r.seed) || all[r.job].is_some() {
                bail!(
                    "{}: run {} (n = {}, seed {}) is not one of the study's; re-run the shard",
                    f.path().display(),
                    r.job,
                    r.particles,
                    r.seed
                );
            }
            let trace = if firsts.contains(&r.job) {
                let path = f.dir.join(format!("identify_trace_{}.csv", r.particles));
                Trace::read_csv(&path)
                    .with_context(|| format!("{}: re-run the shard", path.display()))?
            } else {
                Trace::default()
            };
            all[r.job] = Some(RigRun {
                particles: r.particles,
                panel_mass_kg: r.panel_mass_kg,
                particle_mass_kg: r.particle_mass_kg,
                summary: r.summary.summary(),
                transfer_summary: r.transfer_summary.summary(),
                trace,
                steady_range: r.steady_range,
                mean_tension_n: r.mean_tension_n,
                particles_lost: r.particles_lost,
                particles_below_panel: r.particles_below_panel,
                steps: r.steps,
                wall_s: r.wall_s,
                end: RunEnd::Completed,
            });
        }
    }
    if let Some(k) = all.iter().position(|r| r.is_none()) {
        let owner = found[k % found.len()].path();
        bail!(
            "{}: run {k} (n = {}, seed {}) is missing from its shard; re-run the shard",
            owner.display(),
            jobs[k].0,
            jobs[k].1
        );
    }
    let id = panel::identify::assemble(
        &pc,
        &cfg,
        &d0.counts,
        all,
        panel::IdentifyFit {
            degree: d0.degree,
            force: d0.force,
            connected_mass_kg: d0.connected_mass_kg,
        },
    );
    let files = write_outputs(&id, &s, (pc.mount_stretch, cfg.omega_rad_s), out)?;
    let rec = id.recommend(d0.recommend_for);
    let result = format!(
        "{}: k_ez(n) = {}; for n = {}: --set machine.panel.stiffness_n_per_m={:.1} --set machine.panel.damping_n_s_per_m={:.2}",
        d0.origin,
        id.stiffness_fit.describe("N/m"),
        rec.particles,
        rec.stiffness_n_per_m,
        rec.damping_n_s_per_m
    );
    Ok((files.into_iter().map(PathBuf::from).collect(), Some(result)))
}

/// One row of `identify.csv` (the chosen force's figures first, then both forces').
#[derive(serde::Serialize, Default)]
struct IdentifyCsvRow {
    particles: usize,
    particle_mass_kg: f64,
    force: &'static str,
    stiffness_n_per_m: f64,
    loss_factor: f64,
    loss_angle_deg: f64,
    fitted_stiffness_n_per_m: f64,
    fitted_loss_factor: f64,
    connected_mass_kg: f64,
    damping_n_s_per_m: f64,
    loop_damping_n_s_per_m: f64,
    transfer_stiffness_n_per_m: f64,
    transfer_loss_factor: f64,
    transfer_loss_angle_deg: f64,
    driving_point_stiffness_n_per_m: f64,
    driving_point_loss_factor: f64,
    driving_point_loss_angle_deg: f64,
    estimated_stiffness_n_per_m: Option<f64>,
    wall_s: f64,
    particles_lost: usize,
    particles_below_panel: usize,
    replicates: usize,
    stiffness_std_n_per_m: f64,
    loss_angle_std_deg: f64,
}

/// Write `identify.csv`, the fits (`identify_fit.json`, [`panel::FitFile`]), the
/// traces and the figures of `id` into `dir`; the paths written.
/// Write identify's tables, figures and fit file (`identify_fit.json`, for the rig of
/// `s` at `(mount_stretch, omega_rad_s)`) into `dir`.
fn write_outputs(
    id: &Identification,
    s: &Scenario,
    (mount_stretch, omega_rad_s): (f64, f64),
    dir: &std::path::Path,
) -> anyhow::Result<Vec<String>> {
    let fit = &panel::FitFile::of(id, &s.particles, &s.name, mount_stretch, omega_rad_s);
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut files = Vec::new();
    let force = match id.force {
        EndForce::Transfer => "transfer",
        EndForce::DrivingPoint => "driving_point",
    };
    let rows = id.rows.iter().map(|r| IdentifyCsvRow {
        particles: r.particles,
        particle_mass_kg: r.particle_mass_kg,
        force,
        stiffness_n_per_m: r.stiffness_n_per_m,
        loss_factor: r.loss_factor,
        loss_angle_deg: r.loss_angle_deg,
        fitted_stiffness_n_per_m: r.fitted_stiffness_n_per_m,
        fitted_loss_factor: r.fitted_loss_factor,
        connected_mass_kg: r.connected_mass_kg,
        damping_n_s_per_m: r.damping_n_s_per_m,
        loop_damping_n_s_per_m: r.loop_damping_n_s_per_m,
        transfer_stiffness_n_per_m: r.transfer.stiffness_n_per_m,
        transfer_loss_factor: r.transfer.loss_factor,
        transfer_loss_angle_deg: r.transfer.loss_angle_deg,
        driving_point_stiffness_n_per_m: r.driving_point.stiffness_n_per_m,
        driving_point_loss_factor: r.driving_point.loss_factor,
        driving_point_loss_angle_deg: r.driving_point.loss_angle_deg,
        estimated_stiffness_n_per_m: r.estimated_stiffness_n_per_m,
        wall_s: r.wall_s,
        particles_lost: r.particles_lost,
        particles_below_panel: r.particles_below_panel,
        replicates: r.replicates,
        stiffness_std_n_per_m: r.stiffness_std_n_per_m,
        loss_angle_std_deg: r.loss_angle_std_deg,
    });
    let path = dir.join("identify.csv");
    crate::output::write_csv_headed(&path, &IdentifyCsvRow::default(), rows)
        .with_context(|| format!("writing {}", path.display()))?;
    files.push(path.display().to_string());
    let path = dir.join(panel::FIT_FILE_NAME);
    fit.write(&path)
        .with_context(|| format!("writing {}", path.display()))?;
    files.push(path.display().to_string());
    for run in &id.runs {
        let path = dir.join(format!("identify_trace_{}.csv", run.particles));
        run.trace
            .write_csv(&path)
            .with_context(|| format!("writing {}", path.display()))?;
        files.push(path.display().to_string());
    }
    let (channel, force_name) = match id.force {
        EndForce::Transfer => ("transfer_force_n", "force at the fixed clamp A (N)"),
        EndForce::DrivingPoint => ("force_n", "force at the driven clamp B (N)"),
    };
    let mut loops = Chart::new(
        "Hysteresis loops, steady cycles (Fig. 8)",
        "displacement of clamp B (mm)",
        force_name,
    );
    for run in id.runs.iter().filter(|r| r.end == RunEnd::Completed) {
        let (a, b) = run.steady_range;
        let x = run.trace.channel("x_m").expect("channel");
        let f = run.trace.channel(channel).expect("channel");
        let pts = (a..=b).map(|i| (x[i] * 1e3, f[i])).collect();
        loops = loops.with(Series::line(format!("n = {}", run.particles), pts));
    }
    let path = dir.join("identify_loops.png");
    save_png(&loops, &path, (900, 650)).with_context(|| format!("writing {}", path.display()))?;
    files.push(path.display().to_string());
    let n_max = id.rows.iter().map(|r| r.particles).max().unwrap_or(0) as f64;
    let curve = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
        (0..=50)
            .map(|i| n_max * i as f64 / 50.0)
            .map(|n| (n, f(n)))
            .collect()
    };
    let k_chart = Chart::new("Dynamic stiffness K (Fig. 9)", "particles n", "K (kN/m)")
        .with(Series::points(
            "transfer, clamp A (Eq. 10)",
            id.rows
                .iter()
                .map(|r| (r.particles as f64, r.transfer.stiffness_n_per_m * 1e-3))
                .collect(),
        ))
        .with(Series::points(
            "driving point, clamp B (Eq. 10)",
            id.rows
                .iter()
                .map(|r| (r.particles as f64, r.driving_point.stiffness_n_per_m * 1e-3))
                .collect(),
        ))
        .with(Series::line(
            "k_ez(n) fit (Eq. 14)",
            curve(&|n| id.stiffness_fit.eval(n) * 1e-3),
        ));
    let t_chart = Chart::new("Loss angle θ (Fig. 9)", "particles n", "θ (°)")
        .with(Series::points(
            "transfer, clamp A (Eq. 11)",
            id.rows
                .iter()
                .map(|r| (r.particles as f64, r.transfer.loss_angle_deg))
                .collect(),
        ))
        .with(Series::points(
            "driving point, clamp B (Eq. 11)",
            id.rows
                .iter()
                .map(|r| (r.particles as f64, r.driving_point.loss_angle_deg))
                .collect(),
        ))
        .with(Series::line(
            "arcsin D(n) fit (Eq. 17)",
            curve(&|n| {
                id.loss_factor_fit
                    .eval(n)
                    .clamp(-1.0, 1.0)
                    .asin()
                    .to_degrees()
            }),
        ));
    let path = dir.join("identify_k_theta.png");
    save_png_grid(&[k_chart, t_chart], 2, &path, (700, 500))
        .with_context(|| format!("writing {}", path.display()))?;
    files.push(path.display().to_string());
    Ok(files)
}
