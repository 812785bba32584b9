//! `flipflow bench`: speed figures of every engine, measured here and printed.

use clap::Args;

use super::common::print_json;
use crate::bench::Figure;

/// Arguments of `flipflow bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print the figures as JSON.
    #[arg(long)]
    json: bool,
    /// Only the groups whose name contains this (lumped, material, testbed, optimize, …).
    #[arg(long)]
    only: Option<String>,
    /// Also run the long benchmarks (the full NSGA-II study to termination).
    #[arg(long)]
    full: bool,
}

/// A benchmark group: its name and the function that measures its figures.
type Group = (&'static str, fn() -> anyhow::Result<Vec<Figure>>);

/// Rapier's floor at the DEM benchmark's counts (`crate::dem::floor`).
fn rapier_floor() -> anyhow::Result<Vec<Figure>> {
    use crate::dem::floor;
    Ok(floor::floor_figures(
        &[800, 3200, 12_800],
        floor::TIMED_BODY_STEPS,
    ))
}

/// Run the command.
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    let groups: Vec<Group> = vec![
        ("lumped", || {
            let mut f = crate::lumped::bench::figures()?;
            f.extend(super::lumped::process_figures()?);
            Ok(f)
        }),
        ("material", || Ok(crate::material::bench_figures())),
        ("testbed", || Ok(crate::testbed::bench_figures())),
        ("optimize", || Ok(crate::optimize::bench_figures())),
    ];
    // Without --full, the steady DEM tray at 800 and 3 200 particles runs only when
    // asked for (`--only dem-steady`: the f64 world with rapier's and with our own particle
    // pairs, and the f32 world, ~5 CPU-minutes); --full adds 12 800.
    // Likewise the default screen deck at steady state (`--only screen`, ~3 wall-minutes:
    // 7 s simulated to reach it), and the loaded machine at 800 particles on the x-only
    // and the 3D frames (`--only machine-3d`, ~20 wall-seconds), and the loaded machine
    // with our own particle pairs against rapier's at 800 and 3 200 (`--only
    // machine-own`, ~4 CPU-minutes; --full adds 12 800), and rapier's bare per-body cost
    // at 800, 3 200 and 12 800 free bodies (`--only rapier-floor`, ~15 s).
    let groups: Vec<Group> = match args.only.as_deref() {
        Some("dem-steady") if !args.full => vec![("dem-steady", || {
            Ok(crate::dem::bench::steady_figures(
                &crate::dem::bench::STEADY_COUNTS,
            ))
        })],
        Some("screen") if !args.full => {
            vec![("screen", crate::screen_deck::bench::bench_figures)]
        }
        Some("machine-3d") if !args.full => {
            vec![("machine-3d", crate::machine::bench::frames_3d_figures)]
        }
        Some("rapier-floor") if !args.full => vec![("rapier-floor", rapier_floor)],
        Some("machine-own") if !args.full => vec![("machine-own", || {
            crate::machine::bench::own_pairs_figures(&crate::machine::bench::OWN_PAIR_COUNTS)
        })],
        _ => groups,
    };
    // Long benchmarks (minutes on two cores) run only with --full.
    let long: Vec<Group> = vec![
        ("optimize-full", crate::optimize::bench_full_figures),
        ("dem", || Ok(crate::dem::bench_figures())),
        ("dem-steady", || {
            let mut counts = crate::dem::bench::STEADY_COUNTS.to_vec();
            counts.push(crate::dem::bench::STEADY_COUNT_FULL);
            Ok(crate::dem::bench::steady_figures(&counts))
        }),
        ("panel", || Ok(crate::panel::bench_figures())),
        ("machine", crate::machine::bench_figures),
        ("machine-own", || {
            let mut counts = crate::machine::bench::OWN_PAIR_COUNTS.to_vec();
            counts.push(12_800);
            crate::machine::bench::own_pairs_figures(&counts)
        }),
        ("screen", crate::screen_deck::bench::bench_figures),
        ("rapier-floor", rapier_floor),
    ];
    // The largest workload: the loaded machine's 12 800 particles with --full.
    let mut estimate = crate::budget::Estimate::new("flipflow bench");
    if args.full {
        estimate.particles = 12_800;
        estimate.memory_bytes += estimate.particles * crate::budget::PARTICLE_BYTES;
        estimate.memory_knob = crate::budget::Knob::new("the benchmark groups (--only)", 1.0);
    }
    super::common::check_budget(&estimate, false, None)?;
    let groups: Vec<Group> = if args.full {
        groups.into_iter().chain(long).collect()
    } else {
        groups
    };
    let mut all = Vec::new();
    for (name, f) in groups {
        if args
            .only
            .as_ref()
            .is_some_and(|o| !name.contains(o.as_str()))
        {
            continue;
        }
        eprintln!("running {name} benchmarks…");
        all.extend(f()?);
    }
    if args.json {
        return print_json(&all);
    }
    let threads = rayon::current_num_threads();
    println!(
        "flipflow {} on {threads} threads",
        env!("CARGO_PKG_VERSION")
    );
    for f in &all {
        println!(
            "  {:<58} {:>10.3} {:<8} target {}",
            f.name, f.value, f.unit, f.target
        );
    }
    Ok(())
}
