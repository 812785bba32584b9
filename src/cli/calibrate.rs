//! `flipflow calibrate WORLD --target-x2-mm 9.58`: the eccentricity r that yields a
//! target steady x2 amplitude (the paper does not give r).

use clap::Args;

use super::common::{ScenarioArgs, print_json};
use crate::lumped::calibrate::calibrate_eccentricity;

/// Arguments of `flipflow calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Target steady-state x2 amplitude in mm (the scenario's amplitude convention).
    #[arg(long, default_value_t = 9.58)]
    target_x2_mm: f64,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
    /// Run even beyond the step and CPU-time limits (not the memory one).
    #[arg(long)]
    force: bool,
}

/// Run the command.
pub fn run(args: CalibrateArgs) -> anyhow::Result<()> {
    let s = args.scenario.load()?;
    let estimate = crate::budget::lumped_runs(
        &s,
        crate::lumped::calibrate::MAX_ITERATIONS as u64,
        1,
        crate::engine::Detail::Motion,
        crate::budget::Knob::new("solver.duration_s", s.solver.duration_s),
    );
    super::common::check_budget(&estimate, args.force, None)?;
    let c = calibrate_eccentricity(&s, args.target_x2_mm * 1e-3)?;
    if args.json {
        return print_json(&c);
    }
    println!(
        "{}: ω = {} rad/s, m = {} kg, target x2 = {} mm ({:?})",
        s.origin(),
        s.machine.exciter.omega_rad_s,
        s.machine.exciter.unbalance_mass_kg,
        args.target_x2_mm,
        s.analysis.amplitude
    );
    println!(
        "  eccentricity r = {:.6e} m ({:.4} mm)",
        c.eccentricity_m,
        c.eccentricity_m * 1e3
    );
    println!("  F0 = m·r·ω²    = {:.2} N", c.f0_n);
    println!(
        "  x2 reached     = {:.5} mm after {} simulations",
        c.x2_m * 1e3,
        c.evaluations
    );
    println!(
        "  use it with: --set machine.exciter.eccentricity_m={:.9e}",
        c.eccentricity_m
    );
    Ok(())
}
