//! `flipflow screen WORLD [--duration S] [--out DIR] [--set PATH=VALUE] [--json]`: a
//! deck of flip-flow panels under a continuous feed (`crate::screen_deck`), with its
//! summary (throughput, recovery, contamination, d50, Ep, hold-up, residence, the
//! steady window, speed), `screen.json`, `partition.csv`, `passing_along_deck.csv`,
//! `screen_bins.csv`, four PNGs and the MCAP recording, all under `DIR` (default
//! `recordings/<name>/`), each written under a temporary name and renamed when
//! complete.
//!
//! `--identification FILE` (the `identify_fit.json` of `flipflow identify`, read and
//! checked before anything runs): each panel's k_ez, c_dz at its mean count and the
//! lumped model with their sum beside the frames' amplitudes ([`crate::panel_load`]),
//! in the summary, `screen.json` and `panel_load.csv`.
//!
//! Like `flipflow run`: the run's size is estimated first, SIGINT and SIGTERM stop it
//! between two steps (the outputs are written for the part that ran, marked
//! incomplete, exit 130 / 143), the watchdog's divergence exits with 3, bad input with
//! one line naming the file and field (exit 1).
//!
//! `--vary PATH=V1,V2,…`: one run per value (all validated first), each into
//! `DIR/PATH=V/`, and `study.csv` and `study.png` in `DIR`. With `--shard I/N` (or
//! `auto` in a job array, [`super::shard`]) a study runs the values whose index modulo
//! N is I into `DIR/shard-I-of-N/` (their run folders, the shard's own `study.csv` and
//! `study.png`, and `shard.json` last); `flipflow merge DIR` copies the run folders into
//! `DIR` and writes the whole study's `study.csv` and `study.png` ([`merge`]). A shard
//! already complete is skipped on a re-run.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;

use crate::cli::common::{ScenarioArgs, check_budget, out_dir, print_json};
use crate::cli::ending;
use crate::cli::progress::Reporter;
use crate::cli::shard::{self, Manifest};
use crate::cli::signals;
use crate::engine::{Divergence, RunOptions};
use crate::panel::FitFile;
use crate::panel_load::MachineLoad;
use crate::plot::{Chart, Series, save_png};
use crate::record::{Metadata, RUN_END_RECORD_NAME};
use crate::screen_deck::{ScreenReport, ScreenRun};
use crate::testbed::{self, Testbed};

/// Arguments of `flipflow screen`.
#[derive(Debug, Args)]
pub struct ScreenArgs {
    /// The scenario (with a `screen` and a `panel_chain` section) and its overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Simulated duration in s (default: the scenario's solver.duration_s).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Output folder (default: recordings/<scenario name>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run without writing the MCAP recording (the other outputs are written).
    #[arg(long)]
    pub no_record: bool,
    /// Print the summary as one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
    /// A study: one run per value of a scenario field, PATH=V1,V2,… (e.g.
    /// screen.feed_rate_t_h_per_m=10,20,40), each into DIR/PATH=V/, with study.csv and
    /// study.png (recovery, d50, throughput against the value) in DIR.
    #[arg(long, value_name = "PATH=V1,V2,…")]
    pub vary: Option<String>,
    /// With --vary: run only shard I of N (the values whose index modulo N is I,
    /// 0-based) into DIR/shard-I-of-N/, for job arrays; `auto` takes the scheduler's
    /// array index (Slurm, Kubernetes). `flipflow merge DIR` makes the whole study's
    /// files from the shards.
    #[arg(long, value_name = "I/N|auto")]
    pub shard: Option<String>,
    /// The panel identification's fits (`identify_fit.json`, written by `flipflow
    /// identify`): each panel's k_ez and c_dz at its mean particle count, and the lumped
    /// model with their sum beside the frames' amplitudes (`panel_load.csv`).
    #[arg(long, value_name = "FILE")]
    pub identification: Option<PathBuf>,
    /// Run even beyond the step and CPU-time limits (not the memory and disk ones).
    #[arg(long)]
    pub force: bool,
}

/// What `screen.json` and `--json` hold.
#[derive(Debug, serde::Serialize)]
struct Summary {
    scenario: String,
    completed: bool,
    end: &'static str,
    reason: Option<String>,
    divergence: Option<Divergence>,
    panels: usize,
    deck_length_m: f64,
    width_m: f64,
    inclination_deg: f64,
    steps: u64,
    dt_s: f64,
    simulated_s: f64,
    wall_s: f64,
    /// Simulated seconds per wall second.
    sim_s_per_wall_s: f64,
    /// Process CPU time per particle-step over the run, µs.
    cpu_per_particle_step_us: f64,
    /// Particles in the world per step, on average.
    mean_particles: f64,
    fed: usize,
    on_deck: usize,
    lost: usize,
    report: ScreenReport,
    /// With `--identification`: each panel's element, the lumped model with their sum
    /// and the frames' amplitudes (`crate::panel_load`).
    machine_load: Option<MachineLoad>,
    outputs: Vec<PathBuf>,
    #[serde(skip)]
    end_state: crate::engine::RunEnd,
    /// The world file, for the lumped command line printed.
    #[serde(skip)]
    world: String,
}

/// Particles the deck is expected to hold: the feed's count rate times the time a
/// particle takes to cross the deck at 0.1 m/s (or the whole run, if shorter).
fn expected_particles(s: &crate::scenario::Scenario, duration_s: f64) -> u64 {
    let (Some(screen), Some(panel)) = (&s.screen, &s.panel_chain) else {
        return 0;
    };
    let Ok(classes) = screen.feed.classes() else {
        return 0;
    };
    let rate = screen.feed_rate_kg_s(panel.width_m);
    let per_kg: f64 = classes
        .iter()
        .map(|c| {
            let m = s.particles.density_kg_m3 * crate::dem::sphere_volume(0.5 * c.diameter_m);
            c.mass_fraction / m
        })
        .sum();
    let span = panel.length_m * panel.mount_stretch;
    let length = screen.panels as f64 * (span - screen.overlap_m) + screen.overlap_m;
    (rate * per_kg * (length / 0.1).min(duration_s)).ceil() as u64
}

/// One value of a `--vary` study: the path, the value and its scenario.
struct Variant {
    vary: Option<(String, String)>,
    scenario: crate::scenario::Scenario,
}

/// What a screen study shard's manifest holds for [`merge`].
#[derive(Debug, serde::Serialize, serde::Deserialize)]
struct ShardData {
    /// The varied field.
    path: String,
    /// Every value of the study, in order.
    values: Vec<String>,
}

/// One row of `study.csv`.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
struct StudyRow {
    path: String,
    value: String,
    completed: bool,
    settled: bool,
    throughput_t_h: f64,
    throughput_t_h_per_m: f64,
    /// Mass fed over the window, t/h (below the rate set when the feed box was full).
    fed_t_h: f64,
    undersize_recovery: Option<f64>,
    oversize_contamination: Option<f64>,
    d50_m: Option<f64>,
    ep_m: Option<f64>,
    holdup_kg: f64,
    mean_residence_s: Option<f64>,
    /// With `--identification`: the lumped element Σ k_ez(n_i) (× copies), N/m.
    panel_stiffness_n_per_m: Option<f64>,
    /// Σ c_dz(n_i) (× copies), N·s/m.
    panel_damping_n_s_per_m: Option<f64>,
    /// The testbed's x1 and x2 over the window, m.
    testbed_x1_m: Option<f64>,
    /// See `testbed_x1_m`.
    testbed_x2_m: Option<f64>,
    /// The lumped model's x1 and x2 with that element, m.
    lumped_x1_m: Option<f64>,
    /// See `lumped_x1_m`.
    lumped_x2_m: Option<f64>,
}

/// Run `flipflow screen`.
pub fn run(args: ScreenArgs) -> anyhow::Result<()> {
    let base = args.scenario.load()?;
    let origin = base.origin();
    if base.screen.is_none() {
        bail!(
            "{origin}: screen: the world has no screen section (a deck of panels under a feed); \
             see worlds/screen_deck.ron"
        );
    }
    let duration =
        crate::cli::common::checked_duration(args.duration.unwrap_or(base.solver.duration_s))?;
    // The fit file is read and checked before anything runs or is written.
    let fit = match &args.identification {
        Some(p) => Some(FitFile::read(p)?),
        None => None,
    };
    // Every value's scenario is built and validated before any run starts.
    let mut variants = Vec::new();
    match &args.vary {
        Some(v) => {
            let Some((path, values)) = v
                .split_once('=')
                .filter(|(p, v)| !p.is_empty() && !v.is_empty())
            else {
                bail!(
                    "--vary {v}: expected PATH=V1,V2,…, e.g. screen.feed_rate_t_h_per_m=10,20,40"
                );
            };
            for value in values.split(',') {
                let mut s = base.clone();
                s.apply_overrides(&[format!("{path}={value}")])?;
                s.validate()?;
                variants.push(Variant {
                    vary: Some((path.to_string(), value.to_string())),
                    scenario: s,
                });
            }
        }
        None => variants.push(Variant {
            vary: None,
            scenario: base.clone(),
        }),
    }
    let dir = out_dir(&args.out, &base);
    let shard = shard::resolve(args.shard.as_deref())?;
    if shard.is_some() && args.vary.is_none() {
        bail!(
            "--shard splits a --vary study into job-array tasks; give --vary PATH=V1,V2,… or drop --shard"
        );
    }
    let study = shard::study_id(
        "screen",
        &[
            format!("{:x}:{}", duration.to_bits(), args.no_record),
            args.vary.clone().unwrap_or_default(),
            fit.as_ref().map_or(String::new(), |f| {
                serde_json::to_string(f).unwrap_or_default()
            }),
        ]
        .into_iter()
        .chain(variants.iter().map(|v| v.scenario.to_ron()))
        .collect::<Vec<_>>(),
    );
    if let Some(sh) = shard
        && let Some(done) = shard::already_complete(&dir, sh, &study)
    {
        println!(
            "shard {sh} of this study is already complete ({}); skipped (remove its folder to run it again)",
            done.display()
        );
        return Ok(());
    }
    let all_values: Vec<String> = variants
        .iter()
        .filter_map(|v| v.vary.as_ref().map(|(_, x)| x.clone()))
        .collect();
    let items = variants.len();
    if let Some(sh) = shard {
        variants = variants
            .into_iter()
            .enumerate()
            .filter(|(k, _)| sh.owns(*k))
            .map(|(_, v)| v)
            .collect();
    }
    // A shard's runs and tables go into its own folder.
    let study_dir = dir.clone();
    let dir = match shard {
        Some(sh) => sh.dir(&study_dir),
        None => study_dir.clone(),
    };
    let mut est: Option<crate::budget::Estimate> = None;
    for v in &variants {
        let e = estimate(&v.scenario, duration, !args.no_record);
        est = Some(match est {
            None => e,
            Some(mut t) => {
                t.runs += 1;
                t.steps_total = t.steps_total.saturating_add(e.steps_total);
                t.cpu_s += e.cpu_s;
                t.output_bytes = t.output_bytes.saturating_add(e.output_bytes);
                t.memory_bytes = t.memory_bytes.max(e.memory_bytes);
                t.particles = t.particles.max(e.particles);
                t
            }
        });
    }
    // The shard's manifest, written last into its folder.
    let varied = args
        .vary
        .as_deref()
        .and_then(|v| v.split_once('='))
        .map_or("", |p| p.0)
        .to_string();
    let write_manifest = |sh: shard::Shard, complete: bool, end: &crate::engine::RunEnd| {
        Manifest {
            format: shard::FORMAT.into(),
            command: "screen".into(),
            study: study.clone(),
            what: format!(
                "flipflow screen {origin} --vary {}",
                args.vary.clone().unwrap_or_default()
            ),
            shard: sh,
            items,
            complete,
            end: end.label().into(),
            data: serde_json::to_value(ShardData {
                path: varied.clone(),
                values: all_values.clone(),
            })?,
        }
        .write(&dir)
    };
    let Some(est) = est else {
        // More shards than values: this one has none; it completes at once.
        let sh = shard.expect("only a shard can own no value");
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        write_study(&dir, &[]).with_context(|| format!("writing to {}", dir.display()))?;
        write_manifest(sh, true, &crate::engine::RunEnd::Completed)?;
        println!("{origin}: shard {sh}: none of the study's {items} values");
        return Ok(());
    };
    check_budget(&est, args.force, Some(&dir))?;
    let stop = signals::install()?;
    let what = format!("flipflow screen {origin}");
    let mut summaries = Vec::new();
    let mut rows = Vec::new();
    let mut last_end = crate::engine::RunEnd::Completed;
    for (k, v) in variants.iter().enumerate() {
        if signals::received().is_some() {
            if k == 0 {
                return Err(ending::stopped_before_output(&what));
            }
            last_end = crate::engine::RunEnd::Interrupted;
            break;
        }
        let d = match &v.vary {
            Some((p, x)) => dir.join(format!("{p}={x}")),
            None => dir.clone(),
        };
        let summary = run_one(&args, &v.scenario, &d, duration, fit.as_ref(), stop, &est)?;
        if let Some((p, x)) = &v.vary {
            let r = &summary.report;
            let m = summary.machine_load.as_ref();
            rows.push(StudyRow {
                path: p.clone(),
                value: x.clone(),
                completed: summary.completed,
                settled: r.window.settled,
                throughput_t_h: r.throughput_t_h,
                throughput_t_h_per_m: r.throughput_t_h_per_m,
                fed_t_h: r.fed_t_h,
                undersize_recovery: r.separation.undersize_recovery,
                oversize_contamination: r.separation.oversize_contamination,
                d50_m: r.separation.d50_m,
                ep_m: r.separation.ep_m,
                holdup_kg: r.holdup_kg,
                mean_residence_s: r.mean_residence_s,
                panel_stiffness_n_per_m: m.map(|m| m.stiffness_n_per_m),
                panel_damping_n_s_per_m: m.map(|m| m.damping_n_s_per_m),
                testbed_x1_m: m.map(|m| m.testbed.x1_m),
                testbed_x2_m: m.map(|m| m.testbed.x2_m),
                lumped_x1_m: m.and_then(|m| m.lumped.as_ref()).map(|l| l.x1_m),
                lumped_x2_m: m.and_then(|m| m.lumped.as_ref()).map(|l| l.x2_m),
            });
        }
        last_end = summary.end_state.clone();
        let complete = last_end.is_complete();
        summaries.push(summary);
        if !complete {
            break;
        }
    }
    let simulated_s = summaries.last().map_or(0.0, |s| s.simulated_s);
    if args.vary.is_some() {
        let mut study_files =
            write_study(&dir, &rows).with_context(|| format!("writing to {}", dir.display()))?;
        if let Some(sh) = shard {
            let ran_all = rows.len() == variants.len();
            let manifest = write_manifest(sh, ran_all && last_end.is_complete(), &last_end)?;
            study_files.push(manifest);
        }
        let study = study_files;
        if args.json {
            print_json(&serde_json::json!({ "study": rows, "runs": summaries, "outputs": study }))?;
        } else {
            for s in &summaries {
                print_summary(s);
            }
            println!(
                "study of {} over {} values:",
                variants[0].vary.as_ref().map_or("", |v| v.0.as_str()),
                rows.len()
            );
            println!(
                "  value      t/h  recovery  contamination     d50      Ep  hold-up kg  settled"
            );
            for r in &rows {
                println!(
                    "  {:>8}  {:>7.3}  {:>8}  {:>13}  {:>7}  {:>7}  {:>10.3}  {}",
                    r.value,
                    r.throughput_t_h,
                    opt_pct(r.undersize_recovery),
                    opt_pct(r.oversize_contamination),
                    opt_mm(r.d50_m),
                    opt_mm(r.ep_m),
                    r.holdup_kg,
                    r.settled
                );
            }
            for o in &study {
                println!("wrote {}", o.display());
            }
        }
    } else if let Some(s) = summaries.first() {
        if args.json {
            print_json(s)?;
        } else {
            print_summary(s);
        }
    }
    ending::conclude(&last_end, &what, simulated_s)
}

/// The size of one run of `s`: the testbed's, with the particles the feed is expected
/// to keep on the deck.
fn estimate(
    s: &crate::scenario::Scenario,
    duration: f64,
    recording: bool,
) -> crate::budget::Estimate {
    let mut est = crate::budget::testbed_run(s, duration, recording);
    let n = expected_particles(s, duration);
    let panels = s.screen.as_ref().map_or(1, |c| c.panels) as f64;
    est.particles = n;
    est.memory_bytes = est
        .memory_bytes
        .saturating_add(n.saturating_mul(crate::budget::PARTICLE_BYTES));
    est.cpu_s = est.steps_per_run as f64
        * (panels * crate::budget::DECK_STEP_S + n as f64 * crate::budget::DECK_PARTICLE_STEP_S);
    est
}

/// `study.csv` and `study.png` (recovery, d50 and throughput against the value).
fn write_study(dir: &Path, rows: &[StudyRow]) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let csv = dir.join("study.csv");
    crate::output::write_csv(&csv, rows)?;
    let x = |i: usize, r: &StudyRow| r.value.parse::<f64>().unwrap_or(i as f64);
    let pts = |f: &dyn Fn(&StudyRow) -> Option<f64>| -> Vec<(f64, f64)> {
        rows.iter()
            .enumerate()
            .filter_map(|(i, r)| f(r).map(|y| (x(i, r), y)))
            .collect()
    };
    let label = rows.first().map_or(String::new(), |r| r.path.clone());
    let chart = |title: &str, y: &str, p: Vec<(f64, f64)>| {
        Chart::new(title, label.as_str(), y)
            .with_padded_x()
            .with(Series::line("", p.clone()))
            .with(Series::points("", p))
    };
    let charts = [
        chart(
            "Undersize recovery",
            "recovery (%)",
            pts(&|r| r.undersize_recovery.map(|v| 100.0 * v)),
        ),
        chart(
            "Cut size d50",
            "d50 (mm)",
            pts(&|r| r.d50_m.map(|v| 1e3 * v)),
        ),
        chart("Throughput", "t/h", pts(&|r| Some(r.throughput_t_h))),
    ];
    let png = dir.join("study.png");
    crate::plot::save_png_grid(&charts, 3, &png, (600, 450))?;
    Ok(vec![csv, png])
}

/// One run of `scenario` with every output under `dir`; its summary (also written as
/// `screen.json`).
fn run_one(
    args: &ScreenArgs,
    scenario: &crate::scenario::Scenario,
    dir: &Path,
    duration: f64,
    fit: Option<&FitFile>,
    stop: &'static std::sync::atomic::AtomicBool,
    est: &crate::budget::Estimate,
) -> anyhow::Result<Summary> {
    let origin = scenario.origin();
    let screen = scenario.screen.clone().expect("checked by the caller");
    let mut tb =
        Testbed::new(scenario).with_context(|| format!("building the testbed of {origin}"))?;
    crate::screen_deck::install(&mut tb, scenario)
        .with_context(|| format!("building the screen deck of {origin}"))?;
    let dt = tb.dt_s();
    let steps = testbed::steps_for(duration, dt);
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mcap = dir.join(format!("{}.mcap", scenario.name));
    if !args.no_record {
        let mut meta = Metadata::new("screen", &scenario.to_ron(), scenario.seed, dt);
        meta.extra
            .insert("world".into(), args.scenario.world.display().to_string());
        meta.extra.insert(
            "command".into(),
            std::env::args().collect::<Vec<_>>().join(" "),
        );
        tb.start_recording(&mcap, &meta)
            .with_context(|| format!("opening the recording {}", mcap.display()))?;
    }
    let progress = Reporter::steps("screen", steps, dt);
    progress.announce(est);
    let started = Instant::now();
    let cpu0 = crate::dem::process_cpu_s();
    let mut observe = |p: &crate::engine::Progress| progress.set(p.step);
    let mut options = RunOptions::for_duration(duration)
        .with_stop(stop)
        .with_observer(&mut observe);
    let end = tb.run(&mut options);
    progress.finish();
    let end = end.context("running the screen deck")?;
    let wall = started.elapsed().as_secs_f64();
    let cpu = crate::dem::process_cpu_s() - cpu0;
    let done = tb.step_count();
    let recorded = tb
        .finish_recording_with(Some((
            RUN_END_RECORD_NAME,
            ending::run_end_metadata(&end, done, done as f64 * dt),
        )))
        .context("finishing the recording")?;
    let run = ScreenRun::take(&mut tb, scenario, end.clone());
    let simulated_s = done as f64 * dt;
    let machine_load = match (fit, &args.identification) {
        (Some(fit), Some(path)) => Some(crate::panel_load::machine_load(
            scenario,
            &run.report,
            &run.trace,
            duration,
            fit,
            &path.display().to_string(),
        )),
        _ => None,
    };
    let mut outputs =
        write_outputs(dir, &run).with_context(|| format!("writing to {}", dir.display()))?;
    if let Some(m) = &machine_load {
        let p = dir.join("panel_load.csv");
        write_panel_load(&p, m).with_context(|| format!("writing {}", p.display()))?;
        outputs.push(p);
    }
    if let Some(r) = &recorded {
        outputs.push(r.path.clone());
    }
    let json_path = dir.join("screen.json");
    outputs.push(json_path.clone());
    let summary = Summary {
        scenario: scenario.name.clone(),
        completed: end.is_complete(),
        end: end.label(),
        reason: ending::reason(&end),
        divergence: end.divergence().cloned(),
        panels: run.geometry.origins_m.len(),
        deck_length_m: run.geometry.length_m,
        width_m: run.geometry.width_m,
        inclination_deg: screen.inclination_deg,
        steps: done,
        dt_s: dt,
        simulated_s,
        wall_s: wall,
        sim_s_per_wall_s: simulated_s / wall.max(1e-9),
        cpu_per_particle_step_us: 1e6 * cpu / (run.particle_steps.max(1) as f64),
        mean_particles: run.particle_steps as f64 / done.max(1) as f64,
        fed: run.ledger.len(),
        on_deck: run.on_deck,
        lost: run.lost,
        report: run.report.clone(),
        machine_load,
        outputs,
        end_state: end,
        world: args.scenario.world.display().to_string(),
    };
    let json = serde_json::to_string_pretty(&summary).context("serialising screen.json")?;
    crate::output::write_atomic(&json_path, json.as_bytes())
        .with_context(|| format!("writing {}", json_path.display()))?;
    Ok(summary)
}

fn opt_mm(x: Option<f64>) -> String {
    x.map_or("—".into(), |v| format!("{:.2} mm", v * 1e3))
}

fn opt_pct(x: Option<f64>) -> String {
    x.map_or("undefined".into(), |v| format!("{:.1} %", 100.0 * v))
}

fn print_summary(s: &Summary) {
    let r = &s.report;
    println!(
        "{}: {}, {} panels ({:.3} m deck, {:.0} mm wide, inclined {:.1}°), {} steps of {:.1e} s = {:.2} s simulated in {:.1} s wall",
        s.scenario,
        s.end,
        s.panels,
        s.deck_length_m,
        s.width_m * 1e3,
        s.inclination_deg,
        s.steps,
        s.dt_s,
        s.simulated_s,
        s.wall_s
    );
    println!(
        "speed: {:.4} simulated s per wall s, {:.2} µs CPU per particle-step, {:.0} particles in the world on average",
        s.sim_s_per_wall_s, s.cpu_per_particle_step_us, s.mean_particles
    );
    let w = &r.window;
    if w.settled {
        println!(
            "steady state from {:.2} s to {:.2} s ({} bins within {:.0} % of their means)",
            w.from_s,
            w.to_s,
            w.bins,
            100.0 * w.tolerance
        );
    } else if w.long_enough {
        println!(
            "steady state: NOT reached (hold-up or product rates vary by more than {:.0} % over the last {} bins); figures over {:.2}–{:.2} s",
            100.0 * w.tolerance,
            w.bins,
            w.from_s,
            w.to_s
        );
    } else {
        println!(
            "steady state: NOT reached (the run is shorter than one window); figures over {:.2}–{:.2} s",
            w.from_s, w.to_s
        );
    }
    println!(
        "fed {} particles: {} on the deck, {} lost; feed {:.3} t/h, throughput {:.3} t/h ({:.2} t/h per m), oversize {:.3} t/h, undersize {:.3} t/h",
        s.fed,
        s.on_deck,
        s.lost,
        r.feed_rate_t_h,
        r.throughput_t_h,
        r.throughput_t_h_per_m,
        r.oversize_t_h,
        r.undersize_t_h
    );
    let short = r.fed_t_h < 0.95 * r.feed_rate_t_h;
    println!(
        "fed over the window {:.3} t/h ({:.1} % of the rate set{}), {} finer than the cut ({:.1} % set); the feed box had no room for {:.2} s of the run{}",
        r.fed_t_h,
        100.0 * r.fed_t_h / r.feed_rate_t_h.max(f64::MIN_POSITIVE),
        if short { ": SHORT" } else { "" },
        opt_pct(r.fed_fine_fraction),
        100.0 * r.feed_fine_fraction,
        r.feed_blocked_s,
        if short {
            "; the figures are of what was fed: enlarge the box (screen.feed_box_length_m, feed_box_height_m) or lower the rate"
        } else {
            ""
        }
    );
    let sep = &r.separation;
    println!(
        "cut size {:.1} mm: undersize recovery {}, oversize contamination {}; d50 {}, Ep {} (d25 {}, d75 {})",
        sep.cut_m * 1e3,
        opt_pct(sep.undersize_recovery),
        opt_pct(sep.oversize_contamination),
        opt_mm(sep.d50_m),
        opt_mm(sep.ep_m),
        opt_mm(sep.d25_m),
        opt_mm(sep.d75_m)
    );
    println!(
        "hold-up {:.3} kg ({:.0} particles), mean residence {}",
        r.holdup_kg,
        r.holdup_count,
        r.mean_residence_s
            .map_or("—".into(), |t| format!("{t:.2} s"))
    );
    println!("  d mm   oversize kg  undersize kg  partition");
    for c in &r.products {
        println!(
            "  {:>5.1}  {:>11.4}  {:>12.4}  {}",
            c.diameter_m * 1e3,
            c.oversize_kg,
            c.undersize_kg,
            c.partition().map_or("—".into(), |t| format!("{t:.3}"))
        );
    }
    println!("  panel  undersize kg/s  share   particles  bed depth mm");
    for p in &r.panels {
        println!(
            "  {:>5}  {:>14.4}  {:>5.1} %  {:>9.0}  {:>12.2}",
            p.panel,
            p.undersize_kg_s,
            100.0 * p.undersize_share,
            p.mean_count,
            p.mean_depth_m * 1e3
        );
    }
    print_machine_load(s);
    for o in &s.outputs {
        println!("wrote {}", o.display());
    }
}

/// The per-panel load and the machine, or how to get it.
fn print_machine_load(s: &Summary) {
    let Some(m) = &s.machine_load else {
        println!(
            "per-panel load and the machine: give --identification identify_fit.json (written by `flipflow identify WORLD --particles 0,400,800`)"
        );
        return;
    };
    println!(
        "per-panel load ({}, mean count over the window; c_dz = 2 D √(k_ez m), Eq. 16):",
        m.fit_file
    );
    if m.fit_mount_stretch != m.deck_mount_stretch || m.fit_omega_rad_s != m.deck_omega_rad_s {
        println!(
            "  note: the fit is of a panel mounted at stretch {} driven at {} rad/s; the deck's panels: {} at {} rad/s",
            m.fit_mount_stretch, m.fit_omega_rad_s, m.deck_mount_stretch, m.deck_omega_rad_s
        );
    }
    println!("  panel  particles  k_ez N/m       D    m kg  c_dz N·s/m");
    for p in &m.panels {
        println!(
            "  {:>5}  {:>9.1}  {:>8.1}  {:>6.4}  {:>6.3}  {:>10.3}{}",
            p.panel,
            p.mean_count,
            p.stiffness_n_per_m,
            p.loss_factor,
            p.mass_kg,
            p.damping_n_s_per_m,
            if p.outside_fit {
                "  (outside the identified counts: extrapolated)"
            } else {
                ""
            }
        );
    }
    println!(
        "lumped element: {} × Σ = {:.1} N/m, {:.3} N·s/m (flipflow lumped {} --set machine.panel.stiffness_n_per_m={} --set machine.panel.damping_n_s_per_m={} --set solver.duration_s={})",
        m.copies,
        m.stiffness_n_per_m,
        m.damping_n_s_per_m,
        s.world,
        m.stiffness_n_per_m,
        m.damping_n_s_per_m,
        m.lumped_duration_s
    );
    let row = |what: &str, a: &crate::panel_load::FrameAmplitudes| {
        println!(
            "  {what:<8} {:>6.2}–{:<6.2} {:>7}  {:>8.3}  {:>8.3}  {:>8.3}  {:>8.3}  {}",
            a.from_s,
            a.to_s,
            a.cycles,
            a.x1_m * 1e3,
            a.x2_m * 1e3,
            a.x1_fundamental_m * 1e3,
            a.x2_fundamental_m * 1e3,
            if a.settled { "steady" } else { "NOT steady" }
        );
    };
    println!("  frames   window s       cycles  x1 mm     x2 mm     x1(ω) mm  x2(ω) mm");
    row("testbed", &m.testbed);
    match (&m.lumped, &m.lumped_error) {
        (Some(l), _) => row("lumped", l),
        (None, e) => println!(
            "  lumped   not run: {}",
            e.as_deref().unwrap_or("no element")
        ),
    }
}

/// `panel_load.csv`: per panel the mean count and its element, then the sum.
fn write_panel_load(path: &Path, m: &MachineLoad) -> anyhow::Result<()> {
    use crate::output::{commit_csv, csv_writer};
    let mut w = csv_writer(path)?;
    w.write_record([
        "panel",
        "mean_count",
        "stiffness_n_per_m",
        "loss_factor",
        "mass_kg",
        "damping_n_s_per_m",
        "outside_fit",
    ])?;
    for p in &m.panels {
        w.write_record([
            p.panel.to_string(),
            format!("{}", p.mean_count),
            format!("{}", p.stiffness_n_per_m),
            format!("{}", p.loss_factor),
            format!("{}", p.mass_kg),
            format!("{}", p.damping_n_s_per_m),
            p.outside_fit.to_string(),
        ])?;
    }
    w.write_record([
        format!("sum x {}", m.copies),
        String::new(),
        format!("{}", m.stiffness_n_per_m),
        String::new(),
        String::new(),
        format!("{}", m.damping_n_s_per_m),
        String::new(),
    ])?;
    commit_csv(w)?;
    Ok(())
}

/// Write the CSVs and PNGs of `run` under `dir`; the paths written.
fn write_outputs(dir: &Path, run: &ScreenRun) -> anyhow::Result<Vec<PathBuf>> {
    use crate::output::{commit_csv, csv_writer};
    let r = &run.report;
    let mut out = Vec::new();
    let p = dir.join("partition.csv");
    let mut w = csv_writer(&p)?;
    w.write_record([
        "diameter_m",
        "feed_mass_fraction",
        "oversize_kg",
        "undersize_kg",
        "partition",
    ])?;
    for (c, k) in r.products.iter().zip(&r.classes) {
        w.write_record([
            format!("{}", c.diameter_m),
            format!("{}", k.mass_fraction),
            format!("{}", c.oversize_kg),
            format!("{}", c.undersize_kg),
            c.partition().map_or(String::new(), |t| format!("{t}")),
        ])?;
    }
    commit_csv(w)?;
    out.push(p);
    let p = dir.join("passing_along_deck.csv");
    let mut w = csv_writer(&p)?;
    let mut head = vec![
        "panel".to_string(),
        "x_from_m".into(),
        "x_to_m".into(),
        "undersize_kg_s".into(),
        "undersize_share".into(),
        "mean_count".into(),
        "mean_depth_m".into(),
    ];
    head.extend(
        r.classes
            .iter()
            .map(|c| format!("undersize_kg_d{:.1}mm", c.diameter_m * 1e3)),
    );
    w.write_record(&head)?;
    for f in &r.panels {
        let mut row = vec![
            f.panel.to_string(),
            format!("{}", f.x_from_m),
            format!("{}", f.x_to_m),
            format!("{}", f.undersize_kg_s),
            format!("{}", f.undersize_share),
            format!("{}", f.mean_count),
            format!("{}", f.mean_depth_m),
        ];
        row.extend(f.undersize_kg.iter().map(|x| format!("{x}")));
        w.write_record(&row)?;
    }
    commit_csv(w)?;
    out.push(p);
    let p = dir.join("screen_bins.csv");
    let mut w = csv_writer(&p)?;
    w.write_record(["t_from_s", "holdup_kg", "oversize_kg_s", "undersize_kg_s"])?;
    for i in 0..r.bin_start_s.len() {
        w.write_record([
            format!("{}", r.bin_start_s[i]),
            format!("{}", r.bin_holdup_kg[i]),
            format!("{}", r.bin_oversize_kg_s[i]),
            format!("{}", r.bin_undersize_kg_s[i]),
        ])?;
    }
    commit_csv(w)?;
    out.push(p);
    let size = (900, 560);
    let curve: Vec<(f64, f64)> = r
        .separation
        .curve
        .iter()
        .map(|(d, t)| (d * 1e3, *t))
        .collect();
    let mut chart = Chart::new(
        "Partition curve (fraction of each class to the oversize)",
        "particle diameter (mm)",
        "partition number T",
    )
    .with_padded_x()
    .with(Series::line("DEM deck", curve.clone()))
    .with(Series::points("", curve));
    if let Some(d50) = r.separation.d50_m {
        chart = chart.with(Series::line(
            format!("d50 = {:.2} mm", d50 * 1e3),
            vec![(d50 * 1e3, 0.0), (d50 * 1e3, 1.0)],
        ));
    }
    let p = dir.join("partition.png");
    save_png(&chart, &p, size)?;
    out.push(p);
    let bars = |f: &dyn Fn(&crate::screen_deck::PanelFigures) -> f64| -> Vec<(f64, f64)> {
        r.panels
            .iter()
            .map(|p| (p.panel as f64 + 1.0, f(p)))
            .collect()
    };
    let mut chart = Chart::new(
        "Undersize passing along the deck",
        "panel from the feed end",
        "undersize passed (kg/s)",
    )
    .with_padded_x()
    .with(Series::line("all classes", bars(&|p| p.undersize_kg_s)));
    let window = (r.window.to_s - r.window.from_s).max(f64::MIN_POSITIVE);
    for (k, c) in r.classes.iter().enumerate() {
        let pts = bars(&|p| p.undersize_kg[k] / window);
        if pts.iter().any(|(_, y)| *y > 0.0) {
            chart = chart.with(Series::line(format!("{:.1} mm", c.diameter_m * 1e3), pts));
        }
    }
    let p = dir.join("passing_along_deck.png");
    save_png(&chart, &p, size)?;
    out.push(p);
    let mid = |i: usize| r.bin_start_s[i] + 0.5 * (r.bin_start_s.get(1).copied().unwrap_or(0.0));
    let series = |v: &[f64]| (0..v.len()).map(|i| (mid(i), v[i])).collect::<Vec<_>>();
    let chart = Chart::new(
        "Hold-up and product rates",
        "time (s)",
        "hold-up (kg), rates (kg/s)",
    )
    .with(Series::line("hold-up kg", series(&r.bin_holdup_kg)))
    .with(Series::line("oversize kg/s", series(&r.bin_oversize_kg_s)))
    .with(Series::line(
        "undersize kg/s",
        series(&r.bin_undersize_kg_s),
    ));
    let p = dir.join("holdup_rates.png");
    save_png(&chart, &p, size)?;
    out.push(p);
    let chart = Chart::new(
        "Bed depth per panel over the window",
        "panel from the feed end",
        "bed depth (mm)",
    )
    .with_padded_x()
    .with(Series::line("bed depth", bars(&|p| p.mean_depth_m * 1e3)))
    .with(Series::points("", bars(&|p| p.mean_depth_m * 1e3)));
    let p = dir.join("bed_depth.png");
    save_png(&chart, &p, size)?;
    out.push(p);
    Ok(out)
}

/// `flipflow merge` of screen study shards (`found`: complete, one study, in shard
/// order): every shard's run folders copied into `out` (each file under a temporary
/// name, renamed when whole), and the whole study's `study.csv` and `study.png` — the
/// files a single `--vary` run writes.
pub fn merge(found: &[shard::Found], out: &Path) -> anyhow::Result<super::merge::Merged> {
    let first = &found[0];
    let data: ShardData = first.manifest.data(&first.path())?;
    let total = data.values.len();
    let mut rows: Vec<Option<StudyRow>> = (0..total).map(|_| None).collect();
    let mut copies: Vec<(PathBuf, PathBuf)> = Vec::new();
    // Every shard is read and checked before anything is written.
    for f in found {
        let d: ShardData = f.manifest.data(&f.path())?;
        if d.path != data.path || d.values != data.values {
            bail!(
                "{}: the varied field or its values differ from {}'s; re-run the shard",
                f.path().display(),
                first.path().display()
            );
        }
        let csv_path = f.dir.join("study.csv");
        let mut r = csv::Reader::from_path(&csv_path)
            .with_context(|| format!("{}: cannot read; re-run the shard", csv_path.display()))?;
        let mine: Vec<StudyRow> = r.deserialize().collect::<Result<_, _>>().with_context(|| {
            format!(
                "{}: not a screen study table; re-run the shard",
                csv_path.display()
            )
        })?;
        let owned = f.manifest.shard.items(total);
        if mine.len() != owned.len() {
            bail!(
                "{}: {} rows, shard {} of {total} values has {}; re-run the shard",
                csv_path.display(),
                mine.len(),
                f.manifest.shard,
                owned.len()
            );
        }
        for (row, k) in mine.into_iter().zip(owned) {
            if row.value != data.values[k] || row.path != d.path {
                bail!(
                    "{}: a row for {}={} where {}={} was expected; re-run the shard",
                    csv_path.display(),
                    row.path,
                    row.value,
                    d.path,
                    data.values[k]
                );
            }
            let name = format!("{}={}", d.path, row.value);
            let run_dir = f.dir.join(&name);
            if !run_dir.is_dir() {
                bail!(
                    "{}: the run folder is missing; re-run the shard",
                    run_dir.display()
                );
            }
            copies.push((run_dir, out.join(&name)));
            rows[k] = Some(row);
        }
    }
    let rows: Vec<StudyRow> = rows.into_iter().flatten().collect();
    if rows.len() != total {
        bail!(
            "{}: the shards hold {} of the study's {total} values; run the missing shards",
            out.display(),
            rows.len()
        );
    }
    let mut files = Vec::new();
    for (from, to) in &copies {
        std::fs::create_dir_all(to).with_context(|| format!("creating {}", to.display()))?;
        let mut entries: Vec<PathBuf> = std::fs::read_dir(from)
            .with_context(|| format!("reading {}", from.display()))?
            .map(|e| e.map(|e| e.path()))
            .collect::<Result<_, _>>()?;
        entries.sort();
        for file in entries.iter().filter(|p| p.is_file()) {
            let dest = to.join(file.file_name().expect("a file name"));
            let bytes =
                std::fs::read(file).with_context(|| format!("reading {}", file.display()))?;
            crate::output::write_atomic(&dest, &bytes)
                .with_context(|| format!("writing {}", dest.display()))?;
        }
        files.push(to.clone());
    }
    files.extend(write_study(out, &rows).with_context(|| format!("writing to {}", out.display()))?);
    Ok((files, None))
}
