//! The `flipflow` command line. Parsing and dispatch only; every command lives in
//! `flipflow::cli`.

use clap::{Parser, Subcommand};

/// flipflow: dynamics testbed for vibrating flip-flow screens.
#[derive(Parser)]
#[command(name = "flipflow", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Steady-state response of the lumped 2-DOF model (Eq. 18).
    Lumped(flipflow::cli::lumped::LumpedArgs),
    /// Frequency sweep of the lumped model (Figs. 13, 14).
    Sweep(flipflow::cli::sweep::SweepArgs),
    /// Find the exciter eccentricity r for a target x2 amplitude.
    Calibrate(flipflow::cli::calibrate::CalibrateArgs),
    /// The paper's §4.1 robustness cases next to the paper's numbers.
    Paper(flipflow::cli::paper::PaperArgs),
    /// Print the fully resolved scenario as RON.
    Show(flipflow::cli::show::ShowArgs),
    /// Shear-spring design with NSGA-II (§4, Tables 4–5, Figs. 16–19).
    Optimize(flipflow::cli::optimize::OptimizeArgs),
    /// Measure and print the speed figures.
    Bench(flipflow::cli::bench::BenchArgs),
    /// Identify the panel material: hyperelastic and Prony fits to test data.
    Fit(flipflow::cli::fit::FitArgs),
    /// Run a testbed world headless and record it to MCAP for Foxglove.
    Run(flipflow::cli::run::RunArgs),
    /// A deck of flip-flow panels under a continuous feed: throughput, partition curve.
    Screen(flipflow::cli::screen::ScreenArgs),
    /// Compare the lumped model and the testbed on one scenario.
    Compare(flipflow::cli::compare::CompareArgs),
    /// Natural frequencies and mode shapes of the 3D machine at its static equilibrium.
    Modes(flipflow::cli::modes::ModesArgs),
    /// Identify the panel + particles as a Kelvin–Voigt element (§3.3–3.4, Figs. 8–9).
    Identify(flipflow::cli::identify::IdentifyArgs),
    /// Merge the shards of one study (`--shard I/N` runs) into a single run's files.
    Merge(flipflow::cli::merge::MergeArgs),
}

fn main() {
    // Die quietly on a closed pipe (`flipflow … | head`) like other command-line tools,
    // instead of panicking on the next print.
    // SAFETY: called first thing in main, before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let result: anyhow::Result<()> = match cli.command {
        Command::Lumped(a) => flipflow::cli::lumped::run(a),
        Command::Sweep(a) => flipflow::cli::sweep::run(a),
        Command::Calibrate(a) => flipflow::cli::calibrate::run(a),
        Command::Paper(a) => flipflow::cli::paper::run(a),
        Command::Show(a) => flipflow::cli::show::run(a),
        Command::Optimize(a) => flipflow::cli::optimize::run(a),
        Command::Bench(a) => flipflow::cli::bench::run(a),
        Command::Fit(args) => flipflow::cli::fit::run(args),
        Command::Run(a) => flipflow::cli::run::run(a),
        Command::Screen(a) => flipflow::cli::screen::run(a),
        Command::Compare(a) => flipflow::cli::compare::run(a),
        Command::Identify(a) => flipflow::cli::identify::run(a),
        Command::Merge(a) => flipflow::cli::merge::run(a),
        Command::Modes(a) => flipflow::cli::modes::run(a),
    };
    if let Err(e) = result {
        // A run that stopped early (signal, divergence) exits with its own status.
        if let Some(s) = e.downcast_ref::<flipflow::cli::ending::Stopped>() {
            eprintln!("{s}");
            std::process::exit(s.code);
        }
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
