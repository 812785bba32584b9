//! `flipflow sweep WORLD --omega FROM:TO:POINTS`: steady amplitudes against ω
//! (Fig. 13), optionally with the unloaded panel (`--no-material`) or one curve per
//! value of any scenario field (`--vary PATH=V1,V2,…`, Fig. 14).

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;

use super::common::{ScenarioArgs, out_dir, print_json, progress};
use crate::lumped::sweep::{SweepPoint, sweep};
use crate::numeric::linspace;
use crate::output::write_csv;
use crate::plot::{Chart, Series, save_png_grid};

/// One row of `sweep.csv`.
#[derive(serde::Serialize)]
struct SweepRow<'a> {
    curve: &'a str,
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
    /// Run only shard I of N (points whose index modulo N is I, 0-based), for job
    /// arrays; each shard writes sweep.shard-I-of-N.csv, and the CSVs concatenate.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
}

/// Parse I/N with 0 ≤ I < N.
pub fn parse_shard(text: &str) -> anyhow::Result<(usize, usize)> {
    let err = || anyhow::anyhow!("--shard {text}: expected I/N with 0 <= I < N, e.g. 0/4");
    let (i, n) = text.split_once('/').ok_or_else(err)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| err())?,
        n.trim().parse().map_err(|_| err())?,
    );
    if n == 0 || i >= n {
        return Err(err());
    }
    Ok((i, n))
}

#[derive(serde::Serialize)]
struct Curve {
    label: String,
    overrides: Vec<String>,
    points: Vec<SweepPoint>,
}

/// Parse FROM:TO:POINTS.
pub fn parse_range(text: &str) -> anyhow::Result<Vec<f64>> {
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
    if !(from > 0.0 && to > 0.0) || n == 0 {
        bail!("--omega {text}: frequencies must be positive and POINTS at least 1");
    }
    Ok(linspace(from, to, n))
}

/// Run the command.
pub fn run(args: SweepArgs) -> anyhow::Result<()> {
    let base = args.scenario.load()?;
    let mut omegas = parse_range(&args.omega)?;
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    if let Some((i, n)) = shard {
        omegas = omegas
            .into_iter()
            .enumerate()
            .filter(|(k, _)| k % n == i)
            .map(|(_, w)| w)
            .collect();
    }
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
    let mut scenarios = Vec::new();
    for (label, ov) in &variants {
        let mut s = base.clone();
        s.apply_overrides(ov)?;
        s.validate()?;
        for &w in &omegas {
            let mut t = s.clone();
            t.machine.exciter.omega_rad_s = w;
            t.validate().with_context(|| format!("at ω = {w} rad/s"))?;
        }
        scenarios.push((label.clone(), ov.clone(), s));
    }
    let pb = progress((omegas.len() * scenarios.len()) as u64, "sweep");
    let mut curves = Vec::new();
    for (label, overrides, s) in &scenarios {
        let points = sweep(s, &omegas, &|| pb.inc(1))?;
        curves.push(Curve {
            label: label.clone(),
            overrides: overrides.clone(),
            points,
        });
    }
    pb.finish_and_clear();
    let dir = out_dir(&args.out, &base);
    let csv = match shard {
        Some((i, n)) => dir.join(format!("sweep.shard-{i}-of-{n}.csv")),
        None => dir.join("sweep.csv"),
    };
    let rows = curves.iter().flat_map(|c| {
        c.points.iter().map(|p| SweepRow {
            curve: &c.label,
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
    });
    write_csv(&csv, rows).with_context(|| format!("writing {}", csv.display()))?;
    let mut c1 = Chart::new("x1 amplitude against ω (Fig. 13a)", "ω (rad/s)", "x1 (mm)");
    let mut c2 = Chart::new("x2 amplitude against ω (Fig. 13b)", "ω (rad/s)", "x2 (mm)");
    for c in &curves {
        c1.series.push(Series::line(
            &c.label,
            c.points
                .iter()
                .map(|p| (p.omega_rad_s, p.x1_m * 1e3))
                .collect(),
        ));
        c2.series.push(Series::line(
            &c.label,
            c.points
                .iter()
                .map(|p| (p.omega_rad_s, p.x2_m * 1e3))
                .collect(),
        ));
    }
    let png = match shard {
        Some((i, n)) => dir.join(format!("sweep.shard-{i}-of-{n}.png")),
        None => dir.join("sweep.png"),
    };
    save_png_grid(&[c1, c2], 2, &png, (700, 500))?;
    if args.json {
        return print_json(&curves);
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
    println!("wrote {}\nwrote {}", csv.display(), png.display());
    Ok(())
}
