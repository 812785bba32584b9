//! `flipflow paper WORLD`: §4.1's robustness cases side by side with the paper.
//!
//! The paper gives neither the eccentricity r nor its amplitude convention, so the
//! cases are run under both conventions, each at the r calibrated to the paper's
//! baseline 9.58 mm in that convention (unless `--no-calibrate`).

use clap::Args;

use super::common::{ScenarioArgs, print_json};
use crate::lumped::calibrate::calibrate_eccentricity;
use crate::lumped::cases::PAPER_BASELINE_X2_MM;
use crate::lumped::{PaperCases, paper_cases};
use crate::scenario::AmplitudeConvention;

/// Arguments of `flipflow paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Use the scenario's eccentricity and amplitude convention as they are.
    #[arg(long)]
    no_calibrate: bool,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
    /// Run even beyond the step and CPU-time limits (not the memory one).
    #[arg(long)]
    force: bool,
}

#[derive(serde::Serialize)]
struct Reading {
    convention: AmplitudeConvention,
    eccentricity_m: f64,
    /// Excitation force amplitude F0 = m·r·ω² at that eccentricity, N.
    f0_n: f64,
    cases: PaperCases,
}

/// Run the command.
pub fn run(args: PaperArgs) -> anyhow::Result<()> {
    let base = args.scenario.load()?;
    let conventions = if args.no_calibrate {
        vec![base.analysis.amplitude]
    } else {
        vec![
            AmplitudeConvention::ZeroToPeak,
            AmplitudeConvention::PeakToPeak,
        ]
    };
    // Per convention: the calibration's simulations, the baseline and the cases.
    let per = if args.no_calibrate {
        0
    } else {
        crate::lumped::calibrate::MAX_ITERATIONS
    } + 1
        + crate::lumped::cases::case_overrides(&base).len();
    let estimate = crate::budget::lumped_runs(
        &base,
        (per * conventions.len()) as u64,
        1,
        crate::engine::Detail::Motion,
        crate::budget::Knob::new("solver.duration_s", base.solver.duration_s),
    );
    super::common::check_budget(&estimate, args.force, None)?;
    let mut readings = Vec::new();
    for conv in conventions {
        let mut s = base.clone();
        s.analysis.amplitude = conv;
        if !args.no_calibrate {
            s.machine.exciter.eccentricity_m =
                calibrate_eccentricity(&s, PAPER_BASELINE_X2_MM * 1e-3)?.eccentricity_m;
        }
        readings.push(Reading {
            convention: conv,
            eccentricity_m: s.machine.exciter.eccentricity_m,
            f0_n: s.machine.exciter.force_amplitude_n(),
            cases: paper_cases(&s)?,
        });
    }
    if args.json {
        return print_json(&readings);
    }
    for r in &readings {
        let c = &r.cases;
        println!(
            "{}: §4.1 cases at ω = {} rad/s, {:?} amplitudes, r = {:.6e} m (F0 = {:.1} N){}",
            base.origin(),
            base.machine.exciter.omega_rad_s,
            r.convention,
            r.eccentricity_m,
            r.f0_n,
            if args.no_calibrate {
                ""
            } else {
                ", r calibrated to x2 = 9.58 mm"
            }
        );
        println!(
            "  {:<20} {:>9} {:>9} {:>11} {:>10}  motion",
            "case", "x2 (mm)", "paper", "change (%)", "paper (%)"
        );
        println!(
            "  {:<20} {:>9.3} {:>9.2} {:>11} {:>10}  {}",
            "baseline",
            c.baseline.x2.steady_mean * 1e3,
            c.paper_baseline_x2_mm,
            "-",
            "-",
            c.baseline.motion.class
        );
        for k in &c.cases {
            println!(
                "  {:<20} {:>9.3} {:>9} {:>11.2} {:>10.2}  {}",
                k.name,
                k.steady.x2.steady_mean * 1e3,
                k.paper_x2_mm
                    .map(|v| format!("{v:.2}"))
                    .unwrap_or_else(|| "-".into()),
                k.change_pct,
                k.paper_change_pct,
                k.steady.motion.class
            );
        }
        println!();
    }
    println!(
        "reproduce a case with `flipflow lumped {} --set …`:",
        base.origin()
    );
    for k in &readings[0].cases.cases {
        let sets: Vec<String> = k.overrides.iter().map(|o| format!("--set {o}")).collect();
        println!("  {:<20} {}", k.name, sets.join(" "));
    }
    Ok(())
}
