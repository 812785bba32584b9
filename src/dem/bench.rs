//! DEM benchmark: bare particles in a vibrated tray (figures for `flipflow bench`).
//!
//! The tray's deck is the paper's 328 × 150 mm panel scaled by √(n/800), so every
//! count makes a bed as deep as the paper's 800 particles ([`TrayConfig::for_count`]).
//! Particles are spawned, left to fall into the vibrated tray for a warm-up, then a
//! run of steps is timed with the thread's CPU clock (the machine is shared, so wall
//! time includes other processes). Figures: CPU microseconds per particle-step (the
//! cost that should stay flat across counts), wall seconds per simulated second and
//! its inverse, simulated seconds per CPU second, contacts per particle
//! ([`contact_counts`]), and interleaved A/B ratios ([`ab_cpu_ratio`]) of the settings
//! that matter at 800 particles.

use std::time::Instant;

use rapier3d_f64::prelude::IntegrationParameters;

pub use super::profile::{ContactCounts, StageTimes, contact_counts};
use super::{DEFAULT_SOLVER_SUBSTEPS, PairwiseMode, ParticlesConfig, Tray, TrayConfig};
use crate::bench::Figure;

/// Time step of the settling phase, s: five run steps, stable for spheres falling
/// 0.2 m (1.4 mm per step at 2 m/s, well under the smallest radius).
pub const SETTLE_DT_S: f64 = 1e-3;

/// One timed tray run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TrayTiming {
    /// Particles.
    pub count: usize,
    /// Rapier length unit used, m.
    pub length_unit_m: f64,
    /// Whether the pairwise hooks were on.
    pub hooks: bool,
    /// Steps timed.
    pub steps: u64,
    /// Wall time per step, s.
    pub step_s: f64,
    /// CPU time of the stepping thread per step, s (what a step costs when other
    /// processes share the cores).
    pub cpu_step_s: f64,
    /// Time step, s.
    pub dt_s: f64,
    /// Mean wall time per step of rapier's stages, s.
    pub stages: StageTimes,
}

impl TrayTiming {
    /// Wall seconds per simulated second.
    pub fn wall_per_sim(&self) -> f64 {
        self.step_s / self.dt_s
    }

    /// Wall time per particle-step, s.
    pub fn particle_step_s(&self) -> f64 {
        self.step_s / self.count.max(1) as f64
    }
}

/// Options of [`time_tray`].
#[derive(Debug, Clone, PartialEq)]
pub struct TrayBench {
    /// Particles (the paper's classes and materials).
    pub count: usize,
    /// Rapier length unit of the timed steps, m (settling and warm-up use the
    /// recommended one); `None`: the recommended one.
    pub length_unit_m: Option<f64>,
    /// How pairwise materials are enforced.
    pub pairwise: PairwiseMode,
    /// Settling on the still deck before the run, s (at [`SETTLE_DT_S`]).
    pub settle_s: f64,
    /// Untimed steps of the vibrated run first.
    pub warmup_steps: u64,
    /// Timed steps.
    pub steps: u64,
    /// Spawn seed.
    pub seed: u64,
}

/// Particle counts of the benchmark (the 800 of the paper, and 4× and 16× as many).
pub const COUNTS: [usize; 4] = [100, 800, 3200, 12_800];
/// Settling time on the still deck before timing, s (the bed forms in ~0.3 s).
pub const SETTLE_S: f64 = 0.35;
/// Untimed vibrated steps after settling.
pub const WARMUP_STEPS: u64 = 50;
/// Timed steps: one excitation period (2π / 70 rad/s / 2e-4 s ≈ 449 steps). The cost
/// of a step depends on the phase (a bed in flight has few touching contacts, one
/// landing has many; 100 steps measured up to 1.3× off the period's mean), so every
/// count and every A/B side averages over a whole period.
pub const TIMED_STEPS: u64 = 450;
/// Timed steps at `length_unit` = 1 m (each costs ~100× more).
pub const TIMED_STEPS_METRE: u64 = 3;

/// A settled, warmed-up tray of `count` particles.
pub fn warm_tray(count: usize, pairwise: PairwiseMode, seed: u64) -> Tray {
    let particles = ParticlesConfig {
        count,
        pairwise,
        ..ParticlesConfig::paper()
    };
    let tray = TrayConfig::for_count(count);
    let mut t = Tray::new(&particles, &tray, seed).expect("the paper's particles are valid");
    t.settle(SETTLE_S, SETTLE_DT_S);
    for _ in 0..WARMUP_STEPS {
        t.step();
    }
    t
}

/// Time `steps` steps of `t`.
pub fn time_steps(t: &mut Tray, steps: u64) -> TrayTiming {
    let mut stages = StageTimes::default();
    let cpu0 = thread_cpu_s();
    let start = Instant::now();
    for _ in 0..steps {
        t.step();
        stages.add(&t.world.physics_pipeline.counters);
    }
    let wall = start.elapsed().as_secs_f64();
    let cpu = thread_cpu_s() - cpu0;
    let n = steps.max(1) as f64;
    TrayTiming {
        stages: stages.scaled(1.0 / n),
        count: t.bed.len(),
        length_unit_m: t.world.integration_parameters.length_unit,
        hooks: t.bed.table.needs_hooks(),
        steps,
        step_s: wall / n,
        cpu_step_s: cpu / n,
        dt_s: t.config().dt_s,
    }
}

/// Build, settle and warm the tray of `b.count` particles, switch to
/// `b.length_unit_m` if given, and time `b.steps` steps.
pub fn time_tray(b: &TrayBench) -> TrayTiming {
    let particles = ParticlesConfig {
        count: b.count,
        pairwise: b.pairwise,
        ..ParticlesConfig::paper()
    };
    let tray = TrayConfig::for_count(b.count);
    let mut t = Tray::new(&particles, &tray, b.seed).expect("the paper's particles are valid");
    t.settle(b.settle_s, SETTLE_DT_S);
    for _ in 0..b.warmup_steps {
        t.step();
    }
    if let Some(l) = b.length_unit_m {
        set_length_unit(&mut t, l);
    }
    time_steps(&mut t, b.steps)
}

/// CPU time per step of `a` over that of `b`, stepping both in alternating chunks of
/// [`AB_CHUNK_STEPS`] for `steps` steps each, so both see the same machine load; which
/// goes first alternates too (the first of a pair measured ~5 % slower in A/A runs).
pub fn ab_cpu_ratio(a: &mut Tray, b: &mut Tray, steps: u64) -> f64 {
    let (mut ta, mut tb) = (0.0, 0.0);
    let mut done = 0;
    let mut a_first = true;
    while done < steps {
        let k = AB_CHUNK_STEPS.min(steps - done);
        if a_first {
            ta += time_steps(a, k).cpu_step_s;
            tb += time_steps(b, k).cpu_step_s;
        } else {
            tb += time_steps(b, k).cpu_step_s;
            ta += time_steps(a, k).cpu_step_s;
        }
        a_first = !a_first;
        done += k;
    }
    ta / tb
}

/// Chunk length of [`ab_cpu_ratio`], steps.
pub const AB_CHUNK_STEPS: u64 = 10;

/// Change the tray's `length_unit`, keeping its velocity cap in m/s.
pub fn set_length_unit(t: &mut Tray, length_unit_m: f64) {
    let ip = &mut t.world.integration_parameters;
    ip.normalized_max_linear_velocity *= ip.length_unit / length_unit_m;
    ip.length_unit = length_unit_m;
}

/// Time `steps` steps of `t` in chunks of [`AB_CHUNK_STEPS`], counting contacts
/// between chunks (outside the timing); the counts are averaged over the chunks.
pub fn time_steps_counting(t: &mut Tray, steps: u64) -> (TrayTiming, ContactCounts) {
    let (mut wall, mut cpu, mut done) = (0.0, 0.0, 0);
    let mut stages = StageTimes::default();
    let mut sum = ContactCounts::default();
    let mut samples = 0.0;
    while done < steps {
        let k = AB_CHUNK_STEPS.min(steps - done);
        let r = time_steps(t, k);
        stages = stages.plus(&r.stages.scaled(k as f64));
        wall += r.step_s * k as f64;
        cpu += r.cpu_step_s * k as f64;
        done += k;
        let c = contact_counts(&t.world);
        sum.pairs_per_particle += c.pairs_per_particle;
        sum.touching_per_particle += c.touching_per_particle;
        samples += 1.0;
    }
    let mut r = time_steps(t, 0);
    r.steps = steps;
    r.step_s = wall / steps.max(1) as f64;
    r.cpu_step_s = cpu / steps.max(1) as f64;
    r.stages = stages.scaled(1.0 / steps.max(1) as f64);
    let k = f64::max(samples, 1.0);
    let mean = ContactCounts {
        pairs_per_particle: sum.pairs_per_particle / k,
        touching_per_particle: sum.touching_per_particle / k,
    };
    (r, mean)
}

/// Figures of the DEM benchmark (see docs/dem.md): per count, CPU microseconds per
/// particle-step, wall seconds per simulated second and its inverse, simulated seconds
/// per CPU second and the contacts per particle; at 800 particles, the recommended
/// parameters against rapier's default 4 substeps, `length_unit` = 1 m, the pairwise
/// hooks and CCD (interleaved A/B).
pub fn bench_figures() -> Vec<Figure> {
    let mut out = Vec::new();
    for &n in &COUNTS {
        let mut t = warm_tray(n, PairwiseMode::Auto, 1);
        let (r, c) = time_steps_counting(&mut t, TIMED_STEPS);
        let tag = format!("dem tray, {n} particles, dt {:.0e} s", r.dt_s);
        let fig = |what: &str, value: f64, unit: &str, target: &str| {
            Figure::new(format!("{tag}: {what}"), value, unit, target)
        };
        let target_800 = |s: &'static str| if n == 800 { s } else { "" };
        out.push(fig(
            "CPU per particle-step",
            r.cpu_step_s / n as f64 * 1e6,
            "µs",
            "flat across counts",
        ));
        out.push(fig("wall s per simulated s", r.wall_per_sim(), "s/s", ""));
        out.push(fig(
            "simulated s per wall s",
            1.0 / r.wall_per_sim(),
            "s/s",
            target_800(">= 0.15 with the 16-segment panel"),
        ));
        out.push(fig(
            "simulated s per CPU s",
            r.dt_s / r.cpu_step_s,
            "s/s",
            "",
        ));
        out.push(fig(
            "contact pairs per particle",
            c.pairs_per_particle,
            "",
            "",
        ));
        out.push(fig(
            "touching contacts per particle",
            c.touching_per_particle,
            "",
            "",
        ));
        let st = &r.stages;
        if !super::profile::STAGE_TIMES_ENABLED {
            out.push(fig(
                "share of a step by rapier stage",
                0.0,
                "",
                "not measured: build with --features profiler",
            ));
        }
        let split = [
            ("solver", st.solver_s),
            ("narrow phase", st.narrow_phase_s),
            ("broad phase", st.broad_phase_s),
            ("islands, CCD, update, other", st.other_s()),
        ];
        let measured = if super::profile::STAGE_TIMES_ENABLED {
            &split[..]
        } else {
            &[]
        };
        for &(what, x) in measured {
            out.push(fig(
                &format!("share of a step: {what}"),
                100.0 * x / st.step_s.max(f64::MIN_POSITIVE),
                "%",
                "",
            ));
        }
        if n == 800 {
            set_length_unit(&mut t, 1.0);
            let m = time_steps(&mut t, TIMED_STEPS_METRE);
            out.push(Figure::new(
                "dem tray, 800 particles: CPU per step, length_unit 1 m over 9 mm",
                m.cpu_step_s / r.cpu_step_s,
                "×",
                "~300× measured early on (1000 balls)",
            ));
        }
    }
    out.extend(ab_figures());
    out
}

/// The interleaved A/B figures at 800 particles.
fn ab_figures() -> Vec<Figure> {
    let mut out = Vec::new();
    // Rapier's default 4 substeps against the recommended ones: the same bed from the
    // same start, statistically equal afterwards.
    let mut new = warm_tray(800, PairwiseMode::Auto, 1);
    let mut old = warm_tray(800, PairwiseMode::Auto, 1);
    old.world.integration_parameters.num_solver_iterations =
        IntegrationParameters::default().num_solver_iterations;
    out.push(Figure::new(
        format!(
            "dem tray, 800 particles: CPU per step, {DEFAULT_SOLVER_SUBSTEPS} substeps over rapier's {} (A/B)",
            IntegrationParameters::default().num_solver_iterations
        ),
        ab_cpu_ratio(&mut new, &mut old, TIMED_STEPS),
        "×",
        "0.5 (2× on the particles)",
    ));
    // Same seed, same physics: the hooks set the very coefficients the Max rule
    // gives, so both trays follow the same trajectory and an interleaved A/B
    // cancels the phase-to-phase variation and the machine's load.
    let mut a = warm_tray(800, PairwiseMode::Auto, 1);
    let mut b = warm_tray(800, PairwiseMode::Hooks, 1);
    out.push(Figure::new(
        "dem tray, 800 particles: CPU per step, pairwise hooks over Max rule (A/B)",
        ab_cpu_ratio(&mut b, &mut a, TIMED_STEPS),
        "×",
        "1 (hooks disable contact recycling)",
    ));
    // CCD changes the trajectory slightly, so this A/B compares statistically
    // equal beds from the same start.
    let mut on = warm_tray(800, PairwiseMode::Auto, 1);
    let mut off = warm_tray(800, PairwiseMode::Auto, 1);
    off.world.integration_parameters.max_ccd_substeps = 0;
    out.push(Figure::new(
        "dem tray, 800 particles: CPU per step, CCD on over off (A/B)",
        ab_cpu_ratio(&mut on, &mut off, TIMED_STEPS),
        "×",
        "",
    ));
    out
}

/// CPU time consumed by the calling thread, s.
pub fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_THREAD_CPUTIME_ID is supported
    // on Linux and the BSDs, and on failure `ts` stays zero.
    unsafe {
        libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts);
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Periods of steady vibration the steady benchmark times (after
/// [`TraySection::steady_from_s`](super::TraySection)).
pub const STEADY_PERIODS: f64 = 4.0;
/// Counts of the steady benchmark without `--full` (12 800 in both builds takes ~25
/// CPU-minutes).
pub const STEADY_COUNTS: [usize; 2] = [800, 3200];
/// The further count of the steady benchmark with `--full`.
pub const STEADY_COUNT_FULL: usize = 12_800;

/// The steady-vibration run of the bare tray (`worlds/dem_tray.ron`'s defaults) with
/// `count` particles whose pairs are solved by `pairs`: settled, vibrated for the
/// first second, then [`STEADY_PERIODS`] periods timed (process CPU).
pub fn steady_run(
    count: usize,
    section: &super::TraySection,
    pairs: crate::scenario::PairContacts,
) -> super::TrayRun {
    let particles = ParticlesConfig {
        count,
        pair_contacts: pairs,
        ..ParticlesConfig::paper()
    };
    let period = std::f64::consts::TAU / section.omega_rad_s;
    let duration = section.steady_from_s + STEADY_PERIODS * period;
    super::run_tray(section, &particles, 1, duration, None, &mut |_| {})
        .expect("the paper's particles are valid")
}

/// One world the steady benchmark times: its label, rapier build and pair solver.
struct Variant {
    label: &'static str,
    precision: super::Precision,
    pairs: crate::scenario::PairContacts,
}

/// Figures of the steady-vibration benchmark at `counts`, in three worlds: rapier's
/// f64 build with rapier's particle pairs (the default), the same with the pairs of
/// our own (`particles.pair_contacts: Own`), and rapier's f32 build
/// (`tray.precision`, when built in). Per world and count: CPU µs per particle-step
/// (process CPU, every thread) and its ratio to the first count's in the same world,
/// CPU and wall s per simulated s, the bed's COM height and KE; per count, each other
/// world's CPU over the default's.
pub fn steady_figures(counts: &[usize]) -> Vec<Figure> {
    use super::Precision;
    use crate::scenario::PairContacts;
    let variants: Vec<Variant> = [
        Variant {
            label: "f64",
            precision: Precision::F64,
            pairs: PairContacts::Rapier,
        },
        Variant {
            label: "f64 own pairs",
            precision: Precision::F64,
            pairs: PairContacts::Own,
        },
    ]
    .into_iter()
    // The f32 build only in a flipflow built with it (`--features f32-tray`).
    .chain(cfg!(feature = "f32-tray").then_some(Variant {
        label: "f32",
        precision: Precision::F32,
        pairs: PairContacts::Rapier,
    }))
    .collect();
    let mut out = Vec::new();
    let mut first = vec![None; variants.len()];
    for &n in counts {
        let mut us_of = vec![f64::NAN; variants.len()];
        for (k, v) in variants.iter().enumerate() {
            let section = super::TraySection {
                precision: v.precision,
                ..super::TraySection::default()
            };
            let r = steady_run(n, &section, v.pairs);
            let tag = format!(
                "dem tray steady (from {} s, {STEADY_PERIODS} periods), {n} particles, {}",
                section.steady_from_s, v.label
            );
            let fig = |what: &str, value: f64, unit: &str, target: &str| {
                Figure::new(format!("{tag}: {what}"), value, unit, target)
            };
            let Some(t) = r.timing else { continue };
            let us = t.cpu_per_particle_step_us;
            us_of[k] = us;
            let base = *first[k].get_or_insert(us);
            out.push(fig("CPU per particle-step", us, "µs", "flat across counts"));
            out.push(fig(
                "CPU per particle-step over the first count's",
                us / base,
                "×",
                "<= 1.3",
            ));
            out.push(fig("CPU s per simulated s", t.cpu_per_sim_s, "s/s", ""));
            out.push(fig("wall s per simulated s", t.wall_per_sim_s, "s/s", ""));
            if let Some(o) = r.steady {
                out.push(fig(
                    "COM height above the deck",
                    o.com_height_above_deck_m * 1e3,
                    "mm",
                    "",
                ));
                out.push(fig("KE per particle", o.ke_per_particle_j * 1e3, "mJ", ""));
            }
        }
        for (k, v) in variants.iter().enumerate().skip(1) {
            if us_of[0].is_finite() && us_of[k].is_finite() {
                out.push(Figure::new(
                    format!(
                        "dem tray steady, {n} particles: CPU per particle-step, {} over f64",
                        v.label
                    ),
                    us_of[k] / us_of[0],
                    "×",
                    "",
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The steady benchmark times the steps after the first second (four periods) at
    /// each count and relates each count's cost to the first's.
    #[test]
    fn steady_figures_time_four_periods_after_the_first_second() {
        let section = crate::dem::TraySection::default();
        let r = steady_run(60, &section, crate::scenario::PairContacts::Rapier);
        let t = r.timing.expect("timed");
        let period_steps = std::f64::consts::TAU / section.omega_rad_s / section.dt_s;
        assert_eq!(t.steps, (STEADY_PERIODS * period_steps).round() as u64);
        assert_eq!(
            r.steps,
            t.steps + (section.steady_from_s / section.dt_s) as u64
        );
        assert!(t.cpu_per_particle_step_us > 0.0);
        let f = steady_figures(&[60, 90]);
        let f32_built = cfg!(feature = "f32-tray");
        let mut worlds = vec!["f64:", "f64 own pairs:"];
        if f32_built {
            worlds.push("f32:");
        }
        for world in &worlds {
            let ratio: Vec<f64> = f
                .iter()
                .filter(|x| {
                    x.name.contains(&format!(", {world}"))
                        && x.name.ends_with("over the first count's")
                })
                .map(|x| x.value)
                .collect();
            assert_eq!(ratio.len(), 2, "{world}");
            assert_eq!(ratio[0], 1.0);
            assert!(ratio[1] > 0.0);
        }
        let over = |what: &str| {
            f.iter()
                .filter(|x| x.name.ends_with(&format!("{what} over f64")))
                .count()
        };
        assert_eq!(over("own pairs"), 2);
        assert_eq!(over("f32"), if f32_built { 2 } else { 0 });
        if !f32_built {
            assert!(
                !f.iter().any(|x| x.name.contains("f32")),
                "no f32 rows without it"
            );
        }
    }
}
