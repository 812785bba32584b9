//! `flipflow sweep WORLD --omega FROM:TO:POINTS`: steady amplitudes against ω
//! (Fig. 13), optionally with the unloaded panel (`--no-material`) or one curve per
//! value of any scenario field (`--vary PATH=V1,V2,…`, Fig. 14).
//!
//! The sweep's size (points × curves, steps, memory) is estimated before the frequency
//! list is built and refused beyond this machine's limits (`crate::budget`; `--force`
//! for a big sweep that is meant). SIGINT and SIGTERM skip the points not yet done:
//! the CSV and chart hold the points that completed, the command says the sweep is
//! incomplete and exits with 130 / 143.
//!
//! `--shard I/N` (or `--shard auto` in a job array, [`super::shard`]) runs every N-th
//! point of every curve into `OUT/shard-I-of-N/` (its own `sweep.csv`, `sweep.png`,
//! and `shard.json` last); `flipflow merge OUT` puts the shards together into the
//! `sweep.csv` and `sweep.png` of the whole sweep ([`merge`]). A shard already
//! complete for the same study is skipped.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;

use super::common::{ScenarioArgs, check_budget, out_dir, print_json};
use super::progress::Reporter;
use super::shard::{self, Manifest, Shard};
use super::signals;
use crate::lumped::sweep::{SweepPoint, sweep_with};
use crate::numeric::linspace;
use crate::output::write_csv;
use crate::plot::{Chart, Series, save_png_grid};

/// One row of `sweep.csv`.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct SweepRow {
    curve: String,
    omega_rad_s: f64,
    f0_n: f64,
    x1_mm: f64,
    x2_mm: f64,
    x1_phase_lag_deg: f64,
    x2_phase_lag_deg: f64,
    settled: bool,
    motion: String,
    complexity: usize,
}

/// Arguments of `flipflow sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Frequencies as FROM:TO:POINTS in rad/s, e.g. 40:130:91.
    #[arg(long, value_name = "FROM:TO:POINTS")]
    omega: String,
    /// Also sweep without the panel + material element (Fig. 13's unloaded curve).
    #[arg(long)]
    no_material: bool,
    /// One curve per value of a scenario field: PATH=V1,V2,… (e.g.
    /// machine.panel.stiffness_n_per_m=3600,7200,14400).
    #[arg(long, value_name = "PATH=V1,V2,...")]
    vary: Option<String>,
    /// Print the points as JSON.
    #[arg(long)]
    json: bool,
    /// Output folder (default recordings/<scenario name>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run only shard I of N (the points whose index modulo N is I, 0-based, of every
    /// curve) into OUT/shard-I-of-N/, for job arrays; `auto` takes the scheduler's
    /// array index (SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX). `flipflow merge OUT`
    /// makes the whole sweep's files from the shards.
    #[arg(long, value_name = "I/N|auto")]
    shard: Option<String>,
    /// Run even beyond the run-count, step and CPU-time limits (not the memory and
    /// disk ones).
    #[arg(long)]
    force: bool,
}

/// Parse I/N with 0 ≤ I < N.
pub fn parse_shard(text: &str) -> anyhow::Result<(usize, usize)> {
    let s = Shard::parse(text, "--shard")?;
    Ok((s.index, s.count))
}

/// What a sweep shard's manifest holds for [`merge`].
#[derive(serde::Serialize, serde::Deserialize)]
struct ShardData {
    /// The curves' labels, in order.
    labels: Vec<String>,
    /// Points per curve in the whole sweep.
    points: usize,
}

#[derive(serde::Serialize)]
struct Curve {
    label: String,
    overrides: Vec<String>,
    points: Vec<SweepPoint>,
}

/// Parse FROM:TO:POINTS.
pub fn parse_range(text: &str) -> anyhow::Result<Vec<f64>> {
    let (from, to, n) = parse_range_spec(text)?;
    Ok(linspace(from, to, n))
}

/// Parse FROM:TO:POINTS into its three numbers (without building the list).
pub fn parse_range_spec(text: &str) -> anyhow::Result<(f64, f64, usize)> {
    let parts: Vec<&str> = text.split(':').collect();
    if parts.len() != 3 {
        bail!("--omega {text}: expected FROM:TO:POINTS, e.g. 40:130:91");
    }
    let from: f64 = parts[0]
        .trim()
        .parse()
        .with_context(|| format!("--omega {text}: FROM is not a number"))?;
    let to: f64 = parts[1]
        .trim()
        .parse()
        .with_context(|| format!("--omega {text}: TO is not a number"))?;
    let n: usize = parts[2]
        .trim()
        .parse()
        .with_context(|| format!("--omega {text}: POINTS is not a whole number"))?;
    if !(from > 0.0 && to > 0.0 && from.is_finite() && to.is_finite()) || n == 0 {
        bail!("--omega {text}: frequencies must be positive and POINTS at least 1");
    }
    Ok((from, to, n))
}

/// Run the command.
pub fn run(args: SweepArgs) -> anyhow::Result<()> {
    let base = args.scenario.load()?;
    let (from, to, points) = parse_range_spec(&args.omega)?;
    let shard = shard::resolve(args.shard.as_deref())?;
    let shard_points = match shard {
        Some(sh) => sh.items(points).len(),
        None => points,
    };
    // Every curve's scenario is built and validated before any simulation starts.
    let mut variants: Vec<(String, Vec<String>)> = Vec::new();
    match &args.vary {
        Some(v) => {
            let Some((path, values)) = v.split_once('=') else {
                bail!("--vary {v}: expected PATH=V1,V2,…");
            };
            for value in values.split(',') {
                variants.push((format!("{path} = {value}"), vec![format!("{path}={value}")]));
            }
        }
        None => variants.push(("loaded panel".into(), vec![])),
    }
    if args.no_material {
        variants.push((
            "no material".into(),
            vec!["machine.panel.enabled=false".into()],
        ));
    }
    let mut curves_s = Vec::new();
    for (label, ov) in &variants {
        let mut s = base.clone();
        s.apply_overrides(ov)?;
        s.validate()?;
        curves_s.push((label, ov, s));
    }
    // The size of every curve, before the frequency list exists.
    let threads = rayon::current_num_threads() as u64;
    let dir = out_dir(&args.out, &base);
    let mut estimate = crate::budget::sweep(&base, from, to, shard_points as u64, 0, threads);
    for (_, _, s) in &curves_s {
        let e = crate::budget::sweep(s, from, to, shard_points as u64, 1, threads);
        estimate.runs = estimate.runs.saturating_add(e.runs);
        estimate.steps_total = estimate.steps_total.saturating_add(e.steps_total);
        estimate.steps_per_run = estimate.steps_per_run.max(e.steps_per_run);
        // The traces in flight (the results are added below, for all curves).
        let results = e.runs.saturating_mul(256);
        estimate.memory_bytes = estimate
            .memory_bytes
            .max(e.memory_bytes.saturating_sub(results));
        estimate.output_bytes = estimate.output_bytes.saturating_add(e.output_bytes);
        estimate.cpu_s += e.cpu_s;
        estimate.trace_rows = estimate.trace_rows.max(e.trace_rows);
        estimate.cpu_knob = e.cpu_knob;
    }
    // One result per point, in memory: with many points they set the memory.
    let results = estimate.runs.saturating_mul(256);
    estimate.memory_bytes = estimate.memory_bytes.saturating_add(results);
    if results > estimate.memory_bytes / 2 {
        estimate.memory_knob = estimate.runs_knob.clone();
    }
    check_budget(&estimate, args.force, Some(dir.as_path()))?;
    // The study: the frequencies and every curve's resolved scenario.
    let study = shard::study_id(
        "sweep",
        &std::iter::once(format!("{:x}:{:x}:{points}", from.to_bits(), to.to_bits()))
            .chain(
                curves_s
                    .iter()
                    .map(|(label, _, s)| format!("{label}\n{}", s.to_ron())),
            )
            .collect::<Vec<_>>(),
    );
    if let Some(sh) = shard
        && let Some(done) = shard::already_complete(&dir, sh, &study)
    {
        println!(
            "shard {sh} of this sweep is already complete ({}); skipped (remove its folder to run it again)",
            done.display()
        );
        return Ok(());
    }
    let labels: Vec<String> = curves_s.iter().map(|(l, _, _)| l.to_string()).collect();
    let mut omegas = linspace(from, to, points);
    if let Some(sh) = shard {
        omegas = omegas
            .into_iter()
            .enumerate()
            .filter(|(k, _)| sh.owns(*k))
            .map(|(_, w)| w)
            .collect();
    }
    let mut scenarios = Vec::new();
    for (label, ov, s) in curves_s {
        for &w in &omegas {
            let mut t = s.clone();
            t.machine.exciter.omega_rad_s = w;
            t.validate().with_context(|| format!("at ω = {w} rad/s"))?;
        }
        scenarios.push((label.clone(), ov.clone(), s));
    }
    let stop = signals::install()?;
    let progress = Reporter::count("sweep", (omegas.len() * scenarios.len()) as u64, "points");
    progress.announce(&estimate);
    let mut curves = Vec::new();
    let mut missing = 0;
    for (label, overrides, s) in &scenarios {
        let points = sweep_with(s, &omegas, Some(stop), &|| progress.inc(1));
        let points = match points {
            Ok(p) => p,
            Err(e) => {
                progress.finish();
                return Err(e.into());
            }
        };
        missing += points.iter().filter(|p| p.is_none()).count();
        curves.push(Curve {
            label: label.clone(),
            overrides: overrides.clone(),
            points: points.into_iter().flatten().collect(),
        });
    }
    progress.finish();
    let out = match shard {
        Some(sh) => sh.dir(&dir),
        None => dir.clone(),
    };
    let rows: Vec<SweepRow> = curves
        .iter()
        .flat_map(|c| {
            c.points.iter().map(|p| SweepRow {
                curve: c.label.clone(),
                omega_rad_s: p.omega_rad_s,
                f0_n: p.f0_n,
                x1_mm: p.x1_m * 1e3,
                x2_mm: p.x2_m * 1e3,
                x1_phase_lag_deg: p.x1_phase_deg,
                x2_phase_lag_deg: p.x2_phase_deg,
                settled: p.settled,
                motion: p.motion.to_string(),
                complexity: p.complexity,
            })
        })
        .collect();
    let (csv, png) = write_files(&out, &labels, &rows)?;
    let what = format!("flipflow sweep {}", base.origin());
    let total = omegas.len() * curves.len();
    let end = if missing > 0 {
        crate::engine::RunEnd::Interrupted
    } else {
        crate::engine::RunEnd::Completed
    };
    let at = format!("after {} of {total} points", total - missing);
    if let Some(sh) = shard {
        Manifest {
            format: shard::FORMAT.into(),
            command: "sweep".into(),
            study: study.clone(),
            what: format!("{what} --omega {}", args.omega),
            shard: sh,
            items: points * curves.len(),
            complete: missing == 0,
            end: end.label().into(),
            data: serde_json::to_value(ShardData {
                labels: labels.clone(),
                points,
            })?,
        }
        .write(&out)?;
    }
    if args.json {
        print_json(&curves)?;
        return super::ending::conclude_at(&end, &what, &at);
    }
    println!(
        "{}: {} frequencies × {} curves",
        base.origin(),
        omegas.len(),
        curves.len()
    );
    for c in &curves {
        let (mut best_w, mut best) = (0.0, 0.0);
        for p in &c.points {
            if p.x2_m > best {
                (best_w, best) = (p.omega_rad_s, p.x2_m);
            }
        }
        let unsettled = c.points.iter().filter(|p| !p.settled).count();
        println!(
            "  {:<28} largest x2 {:.3} mm at ω = {:.1} rad/s{}",
            c.label,
            best * 1e3,
            best_w,
            if unsettled > 0 {
                format!(" ({unsettled} points not settled)")
            } else {
                String::new()
            }
        );
    }
    if missing > 0 {
        println!("incomplete: {missing} of {total} points were not run");
    }
    println!("wrote {}\nwrote {}", csv.display(), png.display());
    super::ending::conclude_at(&end, &what, &at)
}

/// Write `sweep.csv` and `sweep.png` of `rows` (curve by curve, in `labels` order) into
/// `dir`; returns their paths.
fn write_files(
    dir: &std::path::Path,
    labels: &[String],
    rows: &[SweepRow],
) -> anyhow::Result<(PathBuf, PathBuf)> {
    let csv = dir.join("sweep.csv");
    write_csv(&csv, rows).with_context(|| format!("writing {}", csv.display()))?;
    let mut c1 = Chart::new("x1 amplitude against ω (Fig. 13a)", "ω (rad/s)", "x1 (mm)");
    let mut c2 = Chart::new("x2 amplitude against ω (Fig. 13b)", "ω (rad/s)", "x2 (mm)");
    // The rows come curve by curve; a label may repeat (the same --vary value twice).
    let mut k = 0;
    for label in labels {
        let start = k;
        while k < rows.len() && rows[k].curve == *label {
            k += 1;
        }
        let curve = &rows[start..k];
        c1.series.push(Series::line(
            label,
            curve.iter().map(|r| (r.omega_rad_s, r.x1_mm)).collect(),
        ));
        c2.series.push(Series::line(
            label,
            curve.iter().map(|r| (r.omega_rad_s, r.x2_mm)).collect(),
        ));
    }
    let png = dir.join("sweep.png");
    save_png_grid(&[c1, c2], 2, &png, (700, 500))?;
    Ok((csv, png))
}

/// `flipflow merge` of sweep shards (`found`, complete, one study, in shard order):
/// `sweep.csv` and `sweep.png` of the whole sweep into `out`, the same bytes a single
/// run writes (the CSV) and the same figure.
pub fn merge(
    found: &[shard::Found],
    out: &std::path::Path,
) -> anyhow::Result<super::merge::Merged> {
    let n = found.len();
    let first = &found[0];
    let data: ShardData = first.manifest.data(&first.path())?;
    let points = data.points;
    // Each shard's rows, curve by curve: blocks[shard][curve].
    let mut blocks: Vec<Vec<Vec<SweepRow>>> = Vec::with_capacity(n);
    for f in found {
        let d: ShardData = f.manifest.data(&f.path())?;
        if d.labels != data.labels || d.points != points {
            bail!(
                "{}: the curves or points differ from {}'s; re-run the shard",
                f.path().display(),
                first.path().display()
            );
        }
        let path = f.dir.join("sweep.csv");
        let mut r = csv::Reader::from_path(&path)
            .with_context(|| format!("{}: cannot read; re-run the shard", path.display()))?;
        let rows: Vec<SweepRow> = r
            .deserialize()
            .collect::<Result<_, _>>()
            .with_context(|| format!("{}: not a sweep table; re-run the shard", path.display()))?;
        let per_curve = f.manifest.shard.items(points).len();
        if rows.len() != per_curve * data.labels.len() {
            bail!(
                "{}: {} rows, shard {} of {} curves × {points} points has {}; re-run the shard",
                path.display(),
                rows.len(),
                f.manifest.shard,
                data.labels.len(),
                per_curve * data.labels.len()
            );
        }
        let mut curves = Vec::new();
        for (c, label) in data.labels.iter().enumerate() {
            let block = rows[c * per_curve..(c + 1) * per_curve].to_vec();
            if let Some(bad) = block.iter().find(|r| r.curve != *label) {
                bail!(
                    "{}: a row of curve {:?} where {label:?} was expected; re-run the shard",
                    path.display(),
                    bad.curve
                );
            }
            curves.push(block);
        }
        blocks.push(curves);
    }
    let mut rows = Vec::with_capacity(points * data.labels.len());
    for c in 0..data.labels.len() {
        for k in 0..points {
            rows.push(blocks[k % n][c][k / n].clone());
        }
    }
    let (csv, png) = write_files(out, &data.labels, &rows)?;
    Ok((vec![csv, png], None))
}
