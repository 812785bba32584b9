//! What `flipflow fit` shows of a fit: the table, the CSV and JSON records, the RON
//! snippets and the charts (the paper's Figs. 3 and 5) — built here from fit results,
//! drawn and written by the caller. Stresses are shown in MPa, strains as nominal
//! (engineering) strain; the JSON and RON keep SI.
//!
//! ## References
//! - The paper, Figs. 3 and 5.

use serde_json::{Value, json};

use super::data::RelaxationCurve;
use super::fit::FitResult;
use super::mode_data::ModeData;
use super::model::{HyperelasticModel, Mode, ParamKind};
use super::ogden::PA_PER_MPA;
use super::prony_fit::PronyFit;
use super::spec::to_ron_snippet;
use crate::plot::{Chart, Series};

/// Points per model curve in the charts.
pub const CURVE_POINTS: usize = 120;

/// `name = value unit` of each parameter, moduli in MPa.
pub fn parameter_text(model: &dyn HyperelasticModel) -> String {
    model
        .parameter_names()
        .iter()
        .zip(model.parameters())
        .zip(model.parameter_kinds())
        .map(|((n, v), k)| match k {
            ParamKind::ModulusPa => {
                format!("{} = {:.5} MPa", n.trim_end_matches("_pa"), v / PA_PER_MPA)
            }
            _ => format!("{n} = {v:.5}"),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn pct(x: f64) -> String {
    format!("{:.2} %", 100.0 * x)
}

/// The ranked table printed by `flipflow fit hyperelastic`.
pub fn hyperelastic_table(results: &[FitResult], data: &[ModeData]) -> String {
    let mut s = format!("{:<4} {:<7} {:>9}", "rank", "model", "mean err");
    for d in data {
        s += &format!(" {:>11}", d.mode.name());
    }
    s += &format!("  {:<22}  parameters\n", "stable (Drucker)");
    for (i, r) in results.iter().enumerate() {
        s += &format!(
            "{:<4} {:<7} {:>9}",
            i + 1,
            r.model.name(),
            pct(r.mean_error)
        );
        for e in &r.errors {
            s += &format!(" {:>11}", pct(e.relative_rms));
        }
        let st = match r.stability.first_failure {
            None => "yes".to_string(),
            Some((m, l)) => format!("no ({} λ={l:.3})", m.name()),
        };
        s += &format!("  {st:<22}  {}\n", parameter_text(r.model.as_ref()));
    }
    s
}

/// One CSV row per model: rank, model, mean error, per-mode errors, stability, then
/// `name=value` parameters in SI; written by the `csv` crate, floats in their shortest
/// round-trip form.
pub fn hyperelastic_csv(results: &[FitResult], data: &[ModeData]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let float = |v: f64| ryu::Buffer::new().format(v).to_string();
    let mut header = vec![
        "rank".to_string(),
        "model".into(),
        "mean_relative_rms".into(),
    ];
    header.extend(
        data.iter()
            .map(|d| format!("{}_relative_rms", d.mode.name())),
    );
    header.extend(["drucker_stable".into(), "parameters_si".into()]);
    let mut records = vec![header];
    for (i, r) in results.iter().enumerate() {
        let mut rec = vec![(i + 1).to_string(), r.model.name(), float(r.mean_error)];
        rec.extend(r.errors.iter().map(|e| float(e.relative_rms)));
        let p: Vec<String> = r
            .model
            .parameter_names()
            .iter()
            .zip(r.model.parameters())
            .map(|(n, v)| format!("{n}={}", float(v)))
            .collect();
        rec.extend([r.stability.stable.to_string(), p.join(" ")]);
        records.push(rec);
    }
    for rec in &records {
        w.write_record(rec).expect("writing to memory cannot fail");
    }
    String::from_utf8(w.into_inner().expect("writing to memory cannot fail"))
        .expect("CSV of UTF-8 fields is UTF-8")
}

/// The best Drucker-stable model (or the best one if none is stable).
pub fn recommended(results: &[FitResult]) -> Option<&FitResult> {
    results
        .iter()
        .find(|r| r.stability.stable)
        .or(results.first())
}

/// RON snippet of the recommended model, to paste into a scenario's `material: (...)`.
pub fn hyperelastic_ron(results: &[FitResult]) -> String {
    let Some(r) = recommended(results) else {
        return String::new();
    };
    format!(
        "// flipflow fit hyperelastic: {} (mean relative RMS error {}, {}); paste into material: ( ... )\nhyperelastic: {},\n",
        r.model.name(),
        pct(r.mean_error),
        if r.stability.stable {
            "Drucker-stable over the data"
        } else {
            "NOT Drucker-stable over the data"
        },
        to_ron_snippet(&r.model.spec(), 2)
    )
}

/// JSON record of a hyperelastic fit (SI units).
pub fn hyperelastic_json(
    results: &[FitResult],
    data: &[ModeData],
    ron: &str,
    outputs: &[String],
) -> Value {
    let models: Vec<Value> = results
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let params: serde_json::Map<String, Value> = r
                .model
                .parameter_names()
                .into_iter()
                .zip(r.model.parameters())
                .map(|(n, v)| (n, json!(v)))
                .collect();
            let errors: serde_json::Map<String, Value> =
                r.errors.iter().map(|e| (e.mode.name().to_string(), json!(e.relative_rms))).collect();
            json!({
                "rank": i + 1,
                "model": r.model.name(),
                "parameters": params,
                "initial_shear_modulus_pa": r.model.initial_shear_modulus_pa(),
                "relative_rms_error": errors,
                "mean_relative_rms_error": r.mean_error,
                "drucker_stable": r.stability.stable,
                "first_unstable": r.stability.first_failure.map(|(m, l)| json!({"mode": m, "stretch": l})),
                "spec": r.model.spec(),
            })
        })
        .collect();
    let modes: Vec<Value> = data
        .iter()
        .map(|d| json!({"mode": d.mode, "source": d.source, "points": d.len()}))
        .collect();
    json!({"data": modes, "models": models, "ron": ron, "outputs": outputs})
}

fn mode_title(m: Mode) -> &'static str {
    match m {
        Mode::Uniaxial => "(a) uniaxial tension",
        Mode::Equibiaxial => "(b) equibiaxial tension",
        Mode::Planar => "(c) planar tension",
    }
}

/// Fig. 3: one panel per mode (data markers, model lines) and an error summary panel
/// (one stem per model at its rank, height = mean error in %).
pub fn hyperelastic_charts(results: &[FitResult], data: &[ModeData]) -> Vec<Chart> {
    let mut charts: Vec<Chart> = data
        .iter()
        .map(|d| {
            let (_, hi) = d.stretch_range();
            let lo = d.stretch_range().0.min(1.0);
            let pts = d
                .stretch
                .iter()
                .zip(&d.stress_pa)
                .map(|(l, s)| (l - 1.0, s / PA_PER_MPA))
                .collect();
            let mut c = Chart::new(mode_title(d.mode), "nominal strain", "nominal stress (MPa)")
                .with(Series::points("test data", pts));
            for r in results {
                let curve = (0..CURVE_POINTS)
                    .map(|i| lo + (hi - lo) * i as f64 / (CURVE_POINTS - 1) as f64)
                    .map(|l| (l - 1.0, r.model.nominal_stress_pa(d.mode, l) / PA_PER_MPA))
                    .collect();
                c = c.with(Series::line(r.model.name(), curve));
            }
            c
        })
        .collect();
    // The baseline spans half a rank either side, so the end stems are not on the frame.
    let baseline = vec![(0.5, 0.0), (results.len() as f64 + 0.5, 0.0)];
    let mut err = Chart::new("(d) error analysis", "rank", "mean relative RMS error (%)")
        .with(Series::line("", baseline));
    for (i, r) in results.iter().enumerate() {
        let x = (i + 1) as f64;
        err = err.with(Series::line(
            format!("{} {:.1} %", r.model.name(), 100.0 * r.mean_error),
            vec![(x, 0.0), (x, 100.0 * r.mean_error)],
        ));
    }
    charts.push(err);
    charts
}

/// The Prony table: one line per order, `*` on the recommended one.
pub fn prony_table(fits: &[PronyFit], pick: usize) -> String {
    let mut s = format!(
        "{:<3} {:<6} {:>10} {:>10} {:>8}  terms (g_i, tau_i)\n",
        "", "order", "rms err", "max err", "c"
    );
    for (i, f) in fits.iter().enumerate() {
        let terms: Vec<String> = f
            .series
            .terms
            .iter()
            .map(|t| format!("({:.4}, {:.2} s)", t.g, t.tau_s))
            .collect();
        s += &format!(
            "{:<3} {:<6} {:>10.2e} {:>10.2e} {:>8.5}  {}\n",
            if i == pick { "*" } else { "" },
            f.series.terms.len(),
            f.rms_error,
            f.max_abs_error,
            f.amplitude,
            terms.join(" ")
        );
    }
    s
}

/// RON snippet of a Prony series.
pub fn prony_ron(fit: &PronyFit) -> String {
    format!(
        "// flipflow fit prony: order {} (RMS error in g_R {:.2e}); paste into material: ( ... )\nprony: {},\n",
        fit.series.terms.len(),
        fit.rms_error,
        to_ron_snippet(&fit.series.terms, 1)
    )
}

/// JSON record of the Prony fits.
pub fn prony_json(
    curve: &RelaxationCurve,
    fits: &[PronyFit],
    pick: usize,
    ron: &str,
    outputs: &[String],
) -> Value {
    let orders: Vec<Value> = fits
        .iter()
        .map(|f| json!({"order": f.series.terms.len(), "terms": f.series.terms, "rms_error": f.rms_error, "max_abs_error": f.max_abs_error, "amplitude": f.amplitude, "g_infinity": f.series.g_infinity()}))
        .collect();
    json!({"data": {"source": curve.file.display().to_string(), "points": curve.time_s.len()},
           "fits": orders, "recommended_order": fits.get(pick).map(|f| f.series.terms.len()), "ron": ron, "outputs": outputs})
}

/// Fig. 5: g_R(t) data and fitted curves c·g_R(t) against log10 t (t > 0 only).
pub fn prony_chart(curve: &RelaxationCurve, fits: &[PronyFit]) -> Chart {
    let pts: Vec<(f64, f64)> = curve
        .time_s
        .iter()
        .zip(&curve.g_r)
        .filter(|(t, _)| **t > 0.0)
        .map(|(t, g)| (t.log10(), *g))
        .collect();
    let (lo, hi) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let mut c = Chart::new("generalized Maxwell (Prony) fit", "log10(t / s)", "g_R(t)")
        .with(Series::points("test data", pts));
    for f in fits {
        let line = (0..CURVE_POINTS)
            .map(|i| lo + (hi - lo) * i as f64 / (CURVE_POINTS - 1) as f64)
            .map(|x| (x, f.amplitude * f.series.g_r(10f64.powf(x))))
            .collect();
        c = c.with(Series::line(format!("N = {}", f.series.terms.len()), line));
    }
    c
}
