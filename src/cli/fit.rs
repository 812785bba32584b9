//! `flipflow fit`: identify the panel material from test data (§2 of the paper).
//!
//! - `fit hyperelastic --uniaxial U.csv [--compression C.csv | --equibiaxial B.csv]
//!   [--planar P.csv] [--models mr,nh,yeoh,ogden3,ab] [--json] [--out DIR]`
//! - `fit prony --relaxation R.csv [--terms 1..4] [--json] [--out DIR]`
//! - `fit synth [--out assets/materials]`: write the synthetic sample data.
//!
//! All inputs are read and all fits done before any file is written, so bad input
//! leaves no output behind.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use crate::material::data::{read_relaxation, read_stress_curve};
use crate::material::{
    CurveKind, FitOptions, Mode, ModeData, ModelKind, fit_model, fit_prony_orders, report,
    synthetic,
};
use crate::plot::{save_png, save_png_grid};

/// Default output folder of `flipflow fit`.
pub const DEFAULT_OUT: &str = "recordings/fit";

/// Arguments of `flipflow fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    #[command(subcommand)]
    command: FitCommand,
}

#[derive(Debug, Subcommand)]
enum FitCommand {
    /// Fit hyperelastic models to uniaxial, equibiaxial (or compression) and planar tests.
    Hyperelastic(HyperelasticArgs),
    /// Fit Prony series (Eq. 7) to a shear relaxation test.
    Prony(PronyArgs),
    /// Write the synthetic sample data (from the paper's Tables 1 and 2).
    Synth(SynthArgs),
}

/// Arguments of `flipflow fit hyperelastic`.
#[derive(Debug, Args)]
pub struct HyperelasticArgs {
    /// Uniaxial tension CSV (`strain` or `stretch`, `nominal_stress_mpa`).
    #[arg(long)]
    uniaxial: PathBuf,
    /// Uniaxial compression CSV (negative strain and stress), converted by Eq. 6.
    #[arg(long, conflicts_with = "equibiaxial")]
    compression: Option<PathBuf>,
    /// Equibiaxial tension CSV.
    #[arg(long)]
    equibiaxial: Option<PathBuf>,
    /// Planar tension (pure shear) CSV.
    #[arg(long)]
    planar: Option<PathBuf>,
    /// Models to fit: mr, nh, yeoh, ogden1, ogden2, ogden3, ab.
    #[arg(long, default_value = "mr,nh,yeoh,ogden3,ab")]
    models: String,
    #[command(flatten)]
    output: FitOutput,
}

/// The output options every fit shares.
#[derive(Debug, Args)]
pub struct FitOutput {
    /// Print one JSON document on stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// Output folder.
    #[arg(long, default_value = DEFAULT_OUT)]
    out: PathBuf,
    /// Seed of the multi-start generator.
    #[arg(long, default_value_t = FitOptions::default().seed)]
    seed: u64,
}

/// Arguments of `flipflow fit prony`.
#[derive(Debug, Args)]
pub struct PronyArgs {
    /// Relaxation CSV (`time_s` and `force_n`, `modulus_pa` or `g_r`).
    #[arg(long)]
    relaxation: PathBuf,
    /// Prony orders to fit: `N` or `A..B` within 1..4.
    #[arg(long, default_value = "1..4")]
    terms: String,
    #[command(flatten)]
    output: FitOutput,
}

/// Arguments of `flipflow fit synth`.
#[derive(Debug, Args)]
pub struct SynthArgs {
    /// Output folder.
    #[arg(long, default_value = "assets/materials")]
    out: PathBuf,
}

/// Largest Prony order accepted.
pub const MAX_PRONY_TERMS: usize = 4;

/// Run `flipflow fit`.
pub fn run(args: FitArgs) -> Result<()> {
    match args.command {
        FitCommand::Hyperelastic(a) => hyperelastic(a),
        FitCommand::Prony(a) => prony(a),
        FitCommand::Synth(a) => {
            for p in synthetic::write_samples(&a.out).context("writing sample data")? {
                println!("{}", p.display());
            }
            Ok(())
        }
    }
}

fn progress(n: usize, quiet: bool) -> ProgressBar {
    if quiet || n < 2 {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(n as u64);
    if let Ok(st) = ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}") {
        pb.set_style(st);
    }
    pb
}

fn path_list(paths: &[PathBuf]) -> Vec<String> {
    paths.iter().map(|p| p.display().to_string()).collect()
}

fn hyperelastic(a: HyperelasticArgs) -> Result<()> {
    let kinds = ModelKind::parse_list(&a.models).context("--models")?;
    if kinds.is_empty() {
        bail!("--models is empty; give e.g. --models mr,nh,yeoh,ogden3,ab");
    }
    let inputs: Vec<&Path> = [
        Some(&a.uniaxial),
        a.compression.as_ref(),
        a.equibiaxial.as_ref(),
        a.planar.as_ref(),
    ]
    .into_iter()
    .flatten()
    .map(|p| p.as_path())
    .collect();
    super::common::check_budget(&crate::budget::fit_inputs(&inputs), false, None)?;
    let mut data = vec![ModeData::from_curve(
        Mode::Uniaxial,
        &read_stress_curve(&a.uniaxial, CurveKind::Tension)?,
    )];
    if let Some(c) = &a.compression {
        data.push(ModeData::from_compression(&read_stress_curve(
            c,
            CurveKind::Compression,
        )?));
    }
    if let Some(b) = &a.equibiaxial {
        data.push(ModeData::from_curve(
            Mode::Equibiaxial,
            &read_stress_curve(b, CurveKind::Tension)?,
        ));
    }
    if let Some(p) = &a.planar {
        data.push(ModeData::from_curve(
            Mode::Planar,
            &read_stress_curve(p, CurveKind::Tension)?,
        ));
    }
    let opts = FitOptions {
        seed: a.output.seed,
        ..FitOptions::default()
    };
    let pb = progress(kinds.len(), a.output.json);
    let mut results = Vec::new();
    for k in &kinds {
        pb.set_message(k.name());
        results.push(fit_model(k.template().as_ref(), &data, &opts)?);
        pb.inc(1);
    }
    pb.finish_and_clear();
    results.sort_by(|x, y| x.mean_error.total_cmp(&y.mean_error));

    let ron = report::hyperelastic_ron(&results);
    let outs = [
        a.output.out.join("hyperelastic.png"),
        a.output.out.join("hyperelastic.csv"),
        a.output.out.join("hyperelastic.json"),
        a.output.out.join("hyperelastic.ron"),
    ];
    let json = report::hyperelastic_json(&results, &data, &ron, &path_list(&outs));
    let charts = report::hyperelastic_charts(&results, &data);
    save_png_grid(&charts, 2, &outs[0], (640, 480)).context("writing the plot")?;
    write(&outs[1], &report::hyperelastic_csv(&results, &data))?;
    write(&outs[2], &serde_json::to_string_pretty(&json)?)?;
    write(&outs[3], &ron)?;
    if a.output.json {
        println!("{}", serde_json::to_string(&json)?);
    } else {
        for d in &data {
            println!("{}: {} points from {}", d.mode.name(), d.len(), d.source);
        }
        println!(
            "error: relative RMS (Σ(P_model − P_data)²/ΣP_data²)^½ per mode; ranked by the mean\n"
        );
        print!("{}", report::hyperelastic_table(&results, &data));
        println!("\n{ron}");
        println!("wrote {}", path_list(&outs).join(", "));
    }
    Ok(())
}

fn write(path: &Path, text: &str) -> Result<()> {
    crate::output::write_atomic(path, text.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

/// Parse `--terms`: `N`, `A..B` or `A..=B`, within 1..=[`MAX_PRONY_TERMS`].
pub fn parse_terms(s: &str) -> Result<std::ops::RangeInclusive<usize>> {
    let bad =
        || anyhow::anyhow!("--terms `{s}`: give N or A..B with 1 ≤ A ≤ B ≤ {MAX_PRONY_TERMS}");
    let (a, b) = match s.split_once("..") {
        Some((a, b)) => (a.trim(), b.trim().trim_start_matches('=')),
        None => (s.trim(), s.trim()),
    };
    let (a, b): (usize, usize) = (a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?);
    if a < 1 || b < a || b > MAX_PRONY_TERMS {
        return Err(bad());
    }
    Ok(a..=b)
}

fn prony(a: PronyArgs) -> Result<()> {
    let orders = parse_terms(&a.terms)?;
    super::common::check_budget(
        &crate::budget::fit_inputs(&[a.relaxation.as_path()]),
        false,
        None,
    )?;
    let curve = read_relaxation(&a.relaxation)?;
    let opts = FitOptions {
        seed: a.output.seed,
        ..FitOptions::default()
    };
    let (fits, pick) = fit_prony_orders(&curve, orders, &opts)?;
    let ron = report::prony_ron(&fits[pick]);
    let outs = [
        a.output.out.join("prony.png"),
        a.output.out.join("prony.json"),
        a.output.out.join("prony.ron"),
    ];
    let json = report::prony_json(&curve, &fits, pick, &ron, &path_list(&outs));
    save_png(&report::prony_chart(&curve, &fits), &outs[0], (900, 600))
        .context("writing the plot")?;
    write(&outs[1], &serde_json::to_string_pretty(&json)?)?;
    write(&outs[2], &ron)?;
    if a.output.json {
        println!("{}", serde_json::to_string(&json)?);
    } else {
        println!(
            "{} points from {}; error: RMS of c·g_R(model) − g_R(data), c = fitted level (≈ 1)\n",
            curve.time_s.len(),
            curve.file.display()
        );
        print!("{}", report::prony_table(&fits, pick));
        println!(
            "(* recommended: lowest order within {:.0} % of the best error)\n",
            100.0 * (crate::material::prony_fit::ORDER_TOLERANCE - 1.0)
        );
        println!("{ron}");
        println!("wrote {}", path_list(&outs).join(", "));
    }
    Ok(())
}
