//! Speed of the loaded machine (`flipflow bench --only machine --full`): frames, shear
//! springs, the 16-segment panel chain and 100 / 800 / 3 200 / 12 800 particles.
//!
//! The panel's width grows with the count (150 mm × n / 800, span fixed), so the bed
//! is as deep as the paper's 800 particles on its 150 × 328 mm panel at every count.
//! Each world first runs `SETTLE_S` so the particles land, then whole excitation
//! periods are timed (a step's cost depends on the bed's phase); the figures are wall
//! and thread-CPU time per simulated second and CPU per particle-step, at the loaded
//! worlds' dt 4e-4 s (4 deck substeps) and, at 800 particles, also at 2e-4 s (2).

use std::time::Instant;

use crate::bench::Figure;
use crate::dem::bench::thread_cpu_s;
use crate::scenario::Scenario;
use crate::testbed::Testbed;

/// Particle counts benchmarked.
pub const COUNTS: [usize; 4] = [100, 800, 3200, 12_800];
/// Time step of the benchmark, s (the loaded worlds' `testbed.dt_s`).
pub const DT_S: f64 = 4.0e-4;
/// The smaller step also timed at 800 particles, s (an early spike's step).
pub const DT_SMALL_S: f64 = 2.0e-4;
/// Excitation frequency of the benchmark machine, rad/s (the scenario default).
const OMEGA_RAD_S: f64 = 70.0;
/// Simulated time before timing (the particles fall onto the panel), s.
pub const SETTLE_S: f64 = 0.15;

/// The loaded machine with `count` particles on a panel widened for the count, at
/// time step `dt_s` (the deck's substeps follow it and the contacts,
/// `machine::deck_substeps`).
pub fn bench_scenario(count: usize, dt_s: f64) -> Scenario {
    let mut s = Scenario {
        name: format!("loaded_{count}"),
        seed: 1,
        ..Default::default()
    };
    s.testbed.dt_s = Some(dt_s);
    s.machine.exciter.omega_rad_s = OMEGA_RAD_S;
    let mut panel = crate::panel::PanelChainConfig::taut();
    panel.width_m *= (count as f64 / crate::dem::PAPER_PARTICLE_COUNT as f64).max(1.0);
    s.panel_chain = Some(panel);
    s.particles.count = count;
    s
}

/// Timing of one loaded machine.
pub struct MachineTiming {
    /// Particles.
    pub count: usize,
    /// Time step, s.
    pub dt_s: f64,
    /// Solver substeps of the deck's world.
    pub substeps: usize,
    /// Steps timed.
    pub steps: u64,
    /// Wall time per simulated second: the median over the timed periods.
    pub wall_per_sim: f64,
    /// The fastest and slowest period's simulated s per wall s.
    pub sim_per_wall_range: (f64, f64),
    /// Thread CPU time per step, s.
    pub cpu_step_s: f64,
    /// Wall time per step, s.
    pub step_s: f64,
    /// Rapier's stages in the deck's world per step (wall clock).
    pub deck_stages: crate::dem::bench::StageTimes,
}

/// Build, settle and time the machine with `count` particles at `dt_s` for `periods`
/// excitation periods, each timed on its own (the VM's speed drifts by up to ±20 %
/// between runs; the median period is the figure).
pub fn time_machine(count: usize, dt_s: f64, periods: u32) -> anyhow::Result<MachineTiming> {
    let s = bench_scenario(count, dt_s);
    let per_period = (std::f64::consts::TAU / OMEGA_RAD_S / dt_s).round() as u64;
    let steps = per_period * periods.max(1) as u64;
    let mut tb = Testbed::new(&s)?;
    super::install(&mut tb, &s)?;
    for _ in 0..(SETTLE_S / dt_s).round() as u64 {
        tb.step()?;
    }
    tb.world_mut()
        .resource_mut::<super::DeckState>()
        .world
        .physics_pipeline
        .counters
        .enable();
    let mut stages = crate::dem::bench::StageTimes::default();
    let mut period_wall = Vec::new();
    let cpu = thread_cpu_s();
    for _ in 0..periods.max(1) {
        let start = Instant::now();
        for _ in 0..per_period {
            tb.step()?;
            let d = tb.world().resource::<super::DeckState>();
            stages.add(&d.world.physics_pipeline.counters);
        }
        period_wall.push(start.elapsed().as_secs_f64());
    }
    let cpu = thread_cpu_s() - cpu;
    let substeps = tb
        .world()
        .resource::<super::DeckState>()
        .world
        .integration_parameters
        .num_solver_iterations;
    let wall: f64 = period_wall.iter().sum();
    period_wall.sort_by(f64::total_cmp);
    let median = period_wall[period_wall.len() / 2];
    let sim = per_period as f64 * dt_s;
    let n = steps as f64;
    Ok(MachineTiming {
        count,
        dt_s,
        substeps,
        steps,
        wall_per_sim: median / sim,
        sim_per_wall_range: (
            sim / period_wall[0],
            sim / period_wall[period_wall.len() - 1],
        ),
        cpu_step_s: cpu / n,
        step_s: wall / n,
        deck_stages: stages.scaled(1.0 / n),
    })
}

/// Simulated s per wall s of the loaded machine with `count` particles at `dt_s` and of
/// the bare DEM tray of as many particles (`dem::bench`, its own dt and substeps),
/// stepping the two in alternating excitation periods, `rounds` of each, so that both
/// see the same machine: the VM's speed drifts by up to ±20 % between minutes, their
/// ratio much less.
pub fn machine_and_tray(count: usize, dt_s: f64, rounds: u32) -> anyhow::Result<(f64, f64)> {
    let s = bench_scenario(count, dt_s);
    let mut tb = Testbed::new(&s)?;
    super::install(&mut tb, &s)?;
    for _ in 0..(SETTLE_S / dt_s).round() as u64 {
        tb.step()?;
    }
    let mut tray = crate::dem::bench::warm_tray(count, crate::dem::PairwiseMode::Auto, 1);
    let period = std::f64::consts::TAU / OMEGA_RAD_S;
    let machine_steps = (period / dt_s).round() as u64;
    let tray_dt = tray.config().dt_s;
    let tray_steps = (period / tray_dt).round() as u64;
    let (mut machine_wall, mut tray_wall) = (0.0, 0.0);
    for round in 0..rounds.max(1) {
        // Alternate which goes first (the first of a pair measured ~5 % slower).
        for machine_first in [round % 2 == 0, round % 2 == 1] {
            let start = Instant::now();
            if machine_first {
                for _ in 0..machine_steps {
                    tb.step()?;
                }
                machine_wall += start.elapsed().as_secs_f64();
            } else {
                for _ in 0..tray_steps {
                    tray.step();
                }
                tray_wall += start.elapsed().as_secs_f64();
            }
        }
    }
    let rounds = rounds.max(1) as f64;
    let machine_speed = rounds * machine_steps as f64 * dt_s / machine_wall;
    let tray_speed = rounds * tray_steps as f64 * tray_dt / tray_wall;
    Ok((machine_speed, tray_speed))
}

/// Simulated s per wall s of the loaded machine with `count` particles at `dt_s` on
/// the x-only frames and on the 3D frames (`testbed.x_only: false`, the default
/// geometry), stepped in alternating excitation periods, `rounds` of each (as
/// [`machine_and_tray`]), and the thread-CPU time per particle-step of each, µs.
pub fn x_only_and_3d(count: usize, dt_s: f64, rounds: u32) -> anyhow::Result<[(f64, f64); 2]> {
    let x_only = bench_scenario(count, dt_s);
    let mut free = x_only.clone();
    free.testbed.x_only = false;
    alternating([&x_only, &free], count, dt_s, rounds)
}

/// Simulated s per wall s and thread-CPU µs per particle-step of the loaded machine
/// with `count` particles at `dt_s` with our own particle pairs and with rapier's
/// (`particles.pair_contacts`), stepped in alternating periods as [`x_only_and_3d`].
pub fn own_and_rapier_pairs(
    count: usize,
    dt_s: f64,
    rounds: u32,
) -> anyhow::Result<[(f64, f64); 2]> {
    let rapier = bench_scenario(count, dt_s);
    let mut own = rapier.clone();
    own.particles.pair_contacts = crate::scenario::PairContacts::Own;
    alternating([&own, &rapier], count, dt_s, rounds)
}

/// Build the two machines `scenarios` (`count` particles, time step `dt_s`), let the
/// particles land, then step them in alternating excitation periods, `rounds` of each,
/// the first of a pair alternating; each one's simulated s per wall s and thread-CPU µs
/// per particle-step.
fn alternating(
    scenarios: [&Scenario; 2],
    count: usize,
    dt_s: f64,
    rounds: u32,
) -> anyhow::Result<[(f64, f64); 2]> {
    let mut worlds = Vec::new();
    for s in scenarios {
        let mut tb = Testbed::new(s)?;
        super::install(&mut tb, s)?;
        for _ in 0..(SETTLE_S / dt_s).round() as u64 {
            tb.step()?;
        }
        worlds.push(tb);
    }
    let steps = (std::f64::consts::TAU / OMEGA_RAD_S / dt_s).round() as u64;
    let mut wall = [0.0; 2];
    let mut cpu = [0.0; 2];
    for round in 0..rounds.max(1) {
        // Alternate which goes first (the first of a pair measured ~5 % slower).
        let order = if round % 2 == 0 { [0, 1] } else { [1, 0] };
        for i in order {
            let (start, c) = (Instant::now(), thread_cpu_s());
            for _ in 0..steps {
                worlds[i].step()?;
            }
            wall[i] += start.elapsed().as_secs_f64();
            cpu[i] += thread_cpu_s() - c;
        }
    }
    let n = (rounds.max(1) as u64 * steps) as f64;
    Ok([0, 1].map(|i| (n * dt_s / wall[i], cpu[i] / n / count as f64 * 1e6)))
}

/// Particle counts of the own-pairs machine benchmark; `--full` adds 12 800.
pub const OWN_PAIR_COUNTS: [usize; 2] = [800, 3200];

/// The loaded machine with our own particle pairs against rapier's at `counts`
/// (`flipflow bench --only machine-own`, and with `--full`): alternating periods in one
/// process, the CPU per particle-step of each and their ratio.
pub fn own_pairs_figures(counts: &[usize]) -> anyhow::Result<Vec<Figure>> {
    let mut out = Vec::new();
    for &n in counts {
        let rounds = if n <= 1000 { 4 } else { 2 };
        let [(own_speed, own_cpu), (rapier_speed, rapier_cpu)] =
            own_and_rapier_pairs(n, DT_S, rounds)?;
        let tag = format!("loaded machine, {n} particles, dt {DT_S:.0e} s");
        out.push(Figure::new(
            format!("{tag}: CPU per particle-step, own pairs"),
            own_cpu,
            "µs",
            format!("{:.3} simulated s per wall s", own_speed),
        ));
        out.push(Figure::new(
            format!("{tag}: CPU per particle-step, rapier's pairs"),
            rapier_cpu,
            "µs",
            format!("{:.3} simulated s per wall s", rapier_speed),
        ));
        out.push(Figure::new(
            format!("{tag}: own pairs over rapier's, CPU"),
            own_cpu / rapier_cpu,
            "×",
            format!(
                "≈ the tray's own / rapier's factor (about 0.25 since its own walls, \
                 docs/dem.md); alternating periods, {rounds} of each"
            ),
        ));
    }
    Ok(out)
}

/// The loaded machine on the x-only and on the 3D frames (`flipflow bench --only
/// machine-3d`, and with `--full`).
pub fn frames_3d_figures() -> anyhow::Result<Vec<Figure>> {
    let n = crate::dem::PAPER_PARTICLE_COUNT;
    let [(sx, cx), (s3, c3)] = x_only_and_3d(n, DT_S, 4)?;
    let tag = format!("loaded machine, {n} particles, dt {DT_S:.0e} s");
    Ok(vec![
        Figure::new(
            format!("{tag}, x-only frames: simulated s per wall s"),
            sx,
            "s/s",
            format!("alternating periods with the 3D frames; {cx:.2} µs CPU per particle-step"),
        ),
        Figure::new(
            format!("{tag}, 3D frames: simulated s per wall s"),
            s3,
            "s/s",
            format!("alternating periods with the x-only frames; {c3:.2} µs CPU per particle-step"),
        ),
        Figure::new(
            format!("{tag}, 3D frames: CPU per particle-step"),
            c3,
            "µs",
            format!("x-only frames {cx:.2} µs"),
        ),
        Figure::new(
            format!("{tag}: 3D over x-only speed"),
            s3 / sx,
            "×",
            "≈ 1: the deck's world dominates a step; the 3D coupling adds the contents' \
             angular momentum and the frames' six degrees of freedom",
        ),
    ])
}

/// Figures for `flipflow bench`.
pub fn bench_figures() -> anyhow::Result<Vec<Figure>> {
    let mut out = frames_3d_figures()?;
    let runs = COUNTS
        .iter()
        .map(|&n| (n, DT_S))
        .chain([(crate::dem::PAPER_PARTICLE_COUNT, DT_SMALL_S)]);
    for (n, dt) in runs {
        let periods = match n {
            0..=1000 => 5,
            1001..=4000 => 2,
            _ => 1,
        };
        let t = time_machine(n, dt, periods)?;
        let tag = format!(
            "loaded machine, {n} particles, dt {dt:.0e} s, {} deck substeps",
            t.substeps
        );
        out.push(Figure::new(
            format!("{tag}: simulated s per wall s"),
            1.0 / t.wall_per_sim,
            "s/s",
            format!(
                "{}median of {periods} periods, range {:.3}–{:.3}",
                if n == 800 { "≥ 0.15; " } else { "" },
                t.sim_per_wall_range.1,
                t.sim_per_wall_range.0
            ),
        ));
        out.push(Figure::new(
            format!("{tag}: wall s per simulated s"),
            t.wall_per_sim,
            "s/s",
            "",
        ));
        out.push(Figure::new(
            format!("{tag}: CPU per particle-step"),
            t.cpu_step_s / n as f64 * 1e6,
            "µs",
            "flat across counts",
        ));
        let st = &t.deck_stages;
        let pct = |x: f64| 100.0 * x / t.step_s;
        if !crate::dem::STAGE_TIMES_ENABLED {
            out.push(Figure::new(
                format!("{tag}: step split"),
                0.0,
                "",
                "not measured: build with --features profiler",
            ));
            continue;
        }
        out.push(Figure::new(
            format!("{tag}: step split"),
            pct(st.solver_s),
            "% solver",
            format!(
                "narrow phase {:.0} %, broad phase {:.0} %, other rapier {:.0} %, outside the deck's rapier step (frames, springs, coupling, screening) {:.0} %",
                pct(st.narrow_phase_s),
                pct(st.broad_phase_s),
                pct(st.other_s()),
                pct((t.step_s - st.step_s).max(0.0))
            ),
        ));
    }
    let n = crate::dem::PAPER_PARTICLE_COUNT;
    for dt in [DT_S, DT_SMALL_S] {
        let (machine, tray) = machine_and_tray(n, dt, 3)?;
        out.push(Figure::new(
            format!(
                "loaded machine over bare DEM tray, {n} particles, machine dt {dt:.0e} s, tray dt {:.0e} s: speed ratio",
                crate::dem::DEFAULT_DT_S
            ),
            machine / tray,
            "×",
            format!(
                "1 means the machine costs what its bare particles cost (they once ran ~2× faster); alternating periods: machine {machine:.3}, tray {tray:.3} simulated s per wall s"
            ),
        ));
    }
    Ok(out)
}
