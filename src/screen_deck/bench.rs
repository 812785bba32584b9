//! `flipflow bench --only screen`: the default deck's speed at steady state, against the
//! loaded machine's cost per particle-step.
//!
//! The default world (`worlds/screen_deck.ron`, compiled in) runs to the start of its
//! steady window ([`STEADY_FROM_S`], the window `flipflow screen` finds on it), then one
//! simulated second is timed step by step: thread CPU and wall time, and the particles
//! in the deck's world at every step. The loaded machine (`machine::bench`, 800
//! particles at the same dt) is timed in the same process for the ratio.

use std::time::Instant;

use crate::bench::Figure;
use crate::dem::bench::thread_cpu_s;
use crate::scenario::Scenario;
use crate::testbed::Testbed;

/// The default deck, as shipped.
const WORLD: &str = include_str!("../../worlds/screen_deck.ron");
/// Where the default deck is steady (its steady window starts at 7 s, docs/screen.md).
pub const STEADY_FROM_S: f64 = 7.0;
/// Simulated time timed at steady state, s.
pub const TIMED_S: f64 = 1.0;

/// Figures for `flipflow bench --only screen` (and `--full`).
pub fn bench_figures() -> anyhow::Result<Vec<Figure>> {
    let s = Scenario::from_ron_str(WORLD, "worlds/screen_deck.ron")?;
    let mut tb = Testbed::new(&s)?;
    super::install(&mut tb, &s)?;
    let dt = tb.dt_s();
    for _ in 0..(STEADY_FROM_S / dt).round() as u64 {
        tb.step()?;
    }
    let steps = (TIMED_S / dt).round() as u64;
    let before = tb
        .world()
        .resource::<super::ScreenDeckState>()
        .particle_steps;
    let (cpu, wall) = (thread_cpu_s(), Instant::now());
    for _ in 0..steps {
        tb.step()?;
    }
    let (cpu, wall) = (thread_cpu_s() - cpu, wall.elapsed().as_secs_f64());
    let particle_steps = tb
        .world()
        .resource::<super::ScreenDeckState>()
        .particle_steps
        - before;
    let per_particle_step_us = 1e6 * cpu / particle_steps.max(1) as f64;
    let machine = crate::machine::bench::time_machine(800, dt, 3)?;
    let machine_us = 1e6 * machine.cpu_step_s / 800.0;
    let tag =
        format!("screen deck (worlds/screen_deck.ron) from {STEADY_FROM_S} s, {TIMED_S} s timed");
    Ok(vec![
        Figure::new(
            format!("{tag}: simulated s per wall s"),
            TIMED_S / wall,
            "s/s",
            ">= 0.03",
        ),
        Figure::new(
            format!("{tag}: particles in the deck's world (mean)"),
            particle_steps as f64 / steps as f64,
            "",
            "several thousand",
        ),
        Figure::new(
            format!("{tag}: CPU per particle-step"),
            per_particle_step_us,
            "µs",
            "",
        ),
        Figure::new(
            "loaded machine, 800 particles, same dt: CPU per particle-step".to_string(),
            machine_us,
            "µs",
            "",
        ),
        Figure::new(
            "screen deck over the loaded machine: CPU per particle-step".to_string(),
            per_particle_step_us / machine_us,
            "×",
            "",
        ),
    ])
}
