//! The bare vibrated tray as a scenario (`worlds/dem_tray.ron`, the `tray` section):
//! what `flipflow run` runs for a world without frames, and what the steady-vibration
//! benchmark times.
//!
//! [`run_tray`] builds the tray of the scenario's particles (deck scaled with the
//! count unless the section gives its size, so the bed is equally deep at every
//! `particles.count`), settles the bed on the still deck, vibrates it for the run's
//! duration, samples the bed's observables into a [`Trace`] ([`TRAY_CHANNELS`]), and
//! measures the process CPU time of the steps after `steady_from_s` (steady
//! vibration). The run is stopped between two steps by the stop flag or the watchdog.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::{Deserialize, Serialize};

#[cfg(feature = "f32-tray")]
use super::Tray32;
use super::observables::{BedObservables, bed_observables};
use super::{
    DEFAULT_AMPLITUDE_M, DEFAULT_DT_S, DEFAULT_OMEGA_RAD_S, DemError, ParticlesConfig, SlabTray,
    Tray, TrayConfig,
};
use crate::engine::RunEnd;
use crate::trace::Trace;

/// Channels of a tray run's trace: the deck's top face, the bed's mass-weighted
/// centre height (lab frame and above the deck) and its kinetic energy per particle
/// (translation + rotation).
pub const TRAY_CHANNELS: [(&str, &str); 4] = [
    ("deck_y_m", "m"),
    ("com_y_m", "m"),
    ("com_above_deck_m", "m"),
    ("ke_per_particle_j", "J"),
];

/// The `tray` section of a scenario: a bare vibrated tray (solid deck, side baffles,
/// end walls, all on one body moving as `A sin ωt`) under the scenario's particles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TraySection {
    /// Deck length along x, m; `None`: the paper's 328 mm scaled by √(count / 800).
    pub length_m: Option<f64>,
    /// Deck width along z, m; `None`: the paper's 150 mm scaled by √(count / 800).
    pub width_m: Option<f64>,
    /// Vertical vibration amplitude of the deck, m.
    pub amplitude_m: f64,
    /// Vibration frequency, rad/s.
    pub omega_rad_s: f64,
    /// Time step of the vibrated run, s.
    pub dt_s: f64,
    /// Settling on the still deck before the run, s (not part of the run's duration).
    pub settle_s: f64,
    /// Time step of the settling, s.
    pub settle_dt_s: f64,
    /// Trace samples per simulated second.
    pub sample_rate_hz: f64,
    /// Start of steady vibration, s after the deck starts moving: the observables and
    /// the CPU time per particle-step are taken from here on.
    pub steady_from_s: f64,
    /// Slabs the deck is cut into along x, one rapier world each, stepped in parallel
    /// (`crate::dem::SlabTray`); 1: one world, the plain [`Tray`].
    pub slabs: usize,
    /// Width of the ghost band on each side of a slab, m; `None`: two largest
    /// particle diameters.
    pub halo_m: Option<f64>,
    /// Floating-point build of rapier the tray's world runs in: `F64` (`rapier3d-f64`,
    /// the [`Tray`]) or `F32` (`rapier3d`, the `Tray32` (feature `f32-tray`); one world only).
    pub precision: Precision,
}

/// Floating-point build of rapier a tray world runs in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Precision {
    /// `rapier3d-f64`: the [`Tray`] (and the [`SlabTray`]).
    #[default]
    F64,
    /// `rapier3d` (f32): the `Tray32` (feature `f32-tray`).
    F32,
}

impl Default for TraySection {
    fn default() -> Self {
        Self {
            length_m: None,
            width_m: None,
            amplitude_m: DEFAULT_AMPLITUDE_M,
            omega_rad_s: DEFAULT_OMEGA_RAD_S,
            dt_s: DEFAULT_DT_S,
            settle_s: super::bench::SETTLE_S,
            settle_dt_s: super::bench::SETTLE_DT_S,
            sample_rate_hz: 1000.0,
            steady_from_s: 1.0,
            slabs: 1,
            halo_m: None,
            precision: Precision::F64,
        }
    }
}

impl TraySection {
    /// The tray's geometry and stepping for `particles`.
    pub fn tray_config(&self, particles: &ParticlesConfig) -> TrayConfig {
        let scaled = TrayConfig::for_count(particles.count);
        TrayConfig {
            length_m: self.length_m.unwrap_or(scaled.length_m),
            width_m: self.width_m.unwrap_or(scaled.width_m),
            amplitude_m: self.amplitude_m,
            omega_rad_s: self.omega_rad_s,
            dt_s: self.dt_s,
            ..TrayConfig::default()
        }
    }

    /// Run steps between two trace samples.
    pub fn sample_every(&self) -> u64 {
        ((1.0 / (self.sample_rate_hz * self.dt_s)).round() as u64).max(1)
    }

    /// Check the section; `v(field, value, reason)` makes the error.
    pub fn validate<E>(&self, v: &dyn Fn(&str, f64, &str) -> E) -> Result<(), E> {
        let positive = |field: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(v(field, x, "must be a positive number"))
            }
        };
        for (f, x) in [
            ("tray.length_m", self.length_m),
            ("tray.width_m", self.width_m),
        ] {
            if let Some(x) = x {
                positive(f, x)?;
            }
        }
        if let Some(h) = self.halo_m {
            positive("tray.halo_m", h)?;
        }
        if self.precision == Precision::F32 && !cfg!(feature = "f32-tray") {
            return Err(v(
                "tray.precision",
                32.0,
                "this flipflow is built without the f32 tray: build it with \
                 `cargo build --release --features f32-tray`, or use precision: F64",
            ));
        }
        if self.precision == Precision::F32 && self.slabs > 1 {
            return Err(v(
                "tray.slabs",
                self.slabs as f64,
                "slabs run in the f64 build only: use precision: F64 or slabs: 1",
            ));
        }
        if self.slabs == 0 {
            return Err(v(
                "tray.slabs",
                0.0,
                "give at least one slab (1: one world)",
            ));
        }
        positive("tray.omega_rad_s", self.omega_rad_s)?;
        positive("tray.dt_s", self.dt_s)?;
        positive("tray.settle_dt_s", self.settle_dt_s)?;
        positive("tray.sample_rate_hz", self.sample_rate_hz)?;
        if !(self.amplitude_m.is_finite() && self.amplitude_m >= 0.0) {
            return Err(v(
                "tray.amplitude_m",
                self.amplitude_m,
                "must be zero (still deck) or positive",
            ));
        }
        for (f, x) in [
            ("tray.settle_s", self.settle_s),
            ("tray.steady_from_s", self.steady_from_s),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(v(f, x, "must be zero or a positive number of seconds"));
            }
        }
        Ok(())
    }
}

/// Mass-weighted centre height (lab frame) and kinetic energy per particle of `tray`'s
/// bed, with the deck's top face: one row of [`TRAY_CHANNELS`].
pub fn tray_sample(tray: &Tray) -> [f64; 4] {
    let (mut m_sum, mut my, mut ke) = (0.0, 0.0, 0.0);
    for (h, p) in tray.bed.bodies.iter().zip(&tray.bed.spawned) {
        let b = &tray.world.bodies[*h];
        let m = b.mass();
        let v = b.linvel();
        let w = b.angvel();
        m_sum += m;
        my += m * b.translation().y;
        ke += 0.5 * m * v.length_squared()
            + 0.5 * 0.4 * m * p.radius_m * p.radius_m * w.length_squared();
    }
    let deck = tray.deck_y_m(tray.time_s());
    let com = if m_sum > 0.0 { my / m_sum } else { deck };
    let n = tray.particles().max(1) as f64;
    [deck, com, com - deck, ke / n]
}

/// A vibrated tray that [`run_tray`] steps: one world ([`Tray`]) or slabs
/// ([`SlabTray`]).
pub trait VibratedBed {
    /// Let the bed fall onto the still deck for `duration_s` at `dt_s`.
    fn settle(&mut self, duration_s: f64, dt_s: f64) -> f64;
    /// One step of the vibrated run.
    fn step(&mut self);
    /// Simulated time since the deck started moving, s.
    fn time_s(&self) -> f64;
    /// One row of [`TRAY_CHANNELS`].
    fn sample(&self) -> [f64; 4];
    /// The watchdog's finding, if it stopped the bed.
    fn divergence(&self) -> Option<&crate::watchdog::Divergence>;
    /// Number of particles.
    fn particles(&self) -> usize;
}

impl VibratedBed for Tray {
    fn settle(&mut self, duration_s: f64, dt_s: f64) -> f64 {
        Tray::settle(self, duration_s, dt_s)
    }
    fn step(&mut self) {
        Tray::step(self)
    }
    fn time_s(&self) -> f64 {
        Tray::time_s(self)
    }
    fn sample(&self) -> [f64; 4] {
        tray_sample(self)
    }
    fn divergence(&self) -> Option<&crate::watchdog::Divergence> {
        Tray::divergence(self)
    }
    fn particles(&self) -> usize {
        self.bed.len()
    }
}

#[cfg(feature = "f32-tray")]
impl VibratedBed for Tray32 {
    fn settle(&mut self, duration_s: f64, dt_s: f64) -> f64 {
        Tray32::settle(self, duration_s, dt_s)
    }
    fn step(&mut self) {
        Tray32::step(self)
    }
    fn time_s(&self) -> f64 {
        Tray32::time_s(self)
    }
    fn sample(&self) -> [f64; 4] {
        Tray32::sample(self)
    }
    fn divergence(&self) -> Option<&crate::watchdog::Divergence> {
        Tray32::divergence(self)
    }
    fn particles(&self) -> usize {
        self.len()
    }
}

impl VibratedBed for SlabTray {
    fn settle(&mut self, duration_s: f64, dt_s: f64) -> f64 {
        SlabTray::settle(self, duration_s, dt_s)
    }
    fn step(&mut self) {
        SlabTray::step(self)
    }
    fn time_s(&self) -> f64 {
        SlabTray::time_s(self)
    }
    fn sample(&self) -> [f64; 4] {
        let (mut m_sum, mut my, mut ke) = (0.0, 0.0, 0.0);
        for ((m, p, v, w), sp) in self.owned_states().into_iter().zip(&self.spawned) {
            let sq = |a: [f64; 3]| a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
            m_sum += m;
            my += m * p[1];
            ke += 0.5 * m * sq(v) + 0.5 * 0.4 * m * sp.radius_m * sp.radius_m * sq(w);
        }
        let deck = self.deck_y_m(self.time_s());
        let com = if m_sum > 0.0 { my / m_sum } else { deck };
        [deck, com, com - deck, ke / self.len().max(1) as f64]
    }
    fn divergence(&self) -> Option<&crate::watchdog::Divergence> {
        SlabTray::divergence(self)
    }
    fn particles(&self) -> usize {
        self.len()
    }
}

/// The bed of `section` under `particles` with `seed`: a [`Tray`] with one slab, a
/// [`SlabTray`] with more, a `Tray32` (feature `f32-tray`) in the f32 build.
pub fn vibrated_bed(
    section: &TraySection,
    particles: &ParticlesConfig,
    seed: u64,
) -> Result<Box<dyn VibratedBed>, DemError> {
    let config = section.tray_config(particles);
    if particles.pair_contacts == super::PairContacts::Own
        && (section.slabs > 1 || section.precision == Precision::F32)
    {
        return Err(DemError::Invalid {
            field: "particles.pair_contacts".to_string(),
            value: "Own".to_string(),
            reason: "Own runs in one f64 world only: use slabs: 1 and precision: F64, or Rapier"
                .to_string(),
        });
    }
    Ok(if section.precision == Precision::F32 {
        if section.slabs > 1 {
            return Err(DemError::invalid(
                "tray.slabs",
                section.slabs as f64,
                "slabs run in the f64 build only: use precision: F64 or slabs: 1",
            ));
        }
        #[cfg(feature = "f32-tray")]
        {
            Box::new(Tray32::new(particles, &config, seed)?)
        }
        #[cfg(not(feature = "f32-tray"))]
        {
            return Err(DemError::invalid(
                "tray.precision",
                32.0,
                "this flipflow is built without the f32 tray: build it with \
                 `cargo build --release --features f32-tray`, or use precision: F64",
            ));
        }
    } else if section.slabs <= 1 {
        Box::new(Tray::new(particles, &config, seed)?)
    } else {
        let halo = section
            .halo_m
            .unwrap_or_else(|| super::slabs::default_halo_m(particles));
        Box::new(SlabTray::new(
            particles,
            &config,
            seed,
            section.slabs,
            halo,
        )?)
    })
}

/// A finished (or stopped) tray run.
#[derive(Debug, Clone)]
pub struct TrayRun {
    /// How the run ended.
    pub end: RunEnd,
    /// Steps made after settling.
    pub steps: u64,
    /// Particles.
    pub particles: usize,
    /// The bed's trace ([`TRAY_CHANNELS`]), t = 0 when the deck starts moving.
    pub trace: Trace,
    /// Observables of steady vibration (from `steady_from_s`), if the run reached it.
    pub steady: Option<BedObservables>,
    /// Timing of the steps in steady vibration, if any were made.
    pub timing: Option<SteadyTiming>,
    /// Wall time of building the tray and settling the bed, s.
    pub setup_wall_s: f64,
}

/// Process CPU and wall time of the steady-vibration steps of a tray run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyTiming {
    /// Steps timed.
    pub steps: u64,
    /// Process CPU time (every thread) per particle-step, µs.
    pub cpu_per_particle_step_us: f64,
    /// Process CPU seconds per simulated second.
    pub cpu_per_sim_s: f64,
    /// Wall seconds per simulated second.
    pub wall_per_sim_s: f64,
}

/// Run the tray of `section` under `particles` with `seed` for `duration_s` of
/// vibration, stopping between two steps when `stop` is raised; `observe(steps_done)`
/// is called after every step.
pub fn run_tray(
    section: &TraySection,
    particles: &ParticlesConfig,
    seed: u64,
    duration_s: f64,
    stop: Option<&AtomicBool>,
    observe: &mut dyn FnMut(u64),
) -> Result<TrayRun, DemError> {
    let started = Instant::now();
    let mut tray = vibrated_bed(section, particles, seed)?;
    if section.settle_s > 0.0 {
        tray.settle(section.settle_s, section.settle_dt_s);
    }
    let setup_wall_s = started.elapsed().as_secs_f64();
    let steps = (duration_s / section.dt_s).round() as u64;
    let every = section.sample_every();
    let steady_step = (section.steady_from_s / section.dt_s).round() as u64;
    let mut trace = Trace::new(&TRAY_CHANNELS);
    trace.push(0.0, &tray.sample());
    let mut end = RunEnd::Completed;
    let mut clock: Option<(f64, Instant, u64)> = None;
    let mut done = 0;
    while done < steps {
        if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            end = RunEnd::Interrupted;
            break;
        }
        if done == steady_step {
            clock = Some((process_cpu_s(), Instant::now(), done));
        }
        tray.step();
        done += 1;
        if let Some(d) = tray.divergence() {
            end = RunEnd::Diverged(d.clone());
            break;
        }
        if done.is_multiple_of(every) {
            trace.push(tray.time_s(), &tray.sample());
        }
        observe(done);
    }
    let timing = clock.and_then(|(cpu0, wall0, from)| {
        let n = done - from;
        (n > 0).then(|| {
            let cpu = process_cpu_s() - cpu0;
            let sim = n as f64 * section.dt_s;
            SteadyTiming {
                steps: n,
                cpu_per_particle_step_us: cpu / (n as f64 * tray.particles().max(1) as f64) * 1e6,
                cpu_per_sim_s: cpu / sim,
                wall_per_sim_s: wall0.elapsed().as_secs_f64() / sim,
            }
        })
    });
    let steady = {
        let ch = |name: &str| trace.channel(name).expect("a tray channel");
        bed_observables(
            &trace.time_s,
            ch("com_y_m"),
            ch("com_above_deck_m"),
            ch("ke_per_particle_j"),
            section.omega_rad_s,
            section.steady_from_s,
        )
    };
    Ok(TrayRun {
        end,
        steps: done,
        particles: tray.particles(),
        trace,
        steady,
        timing,
        setup_wall_s,
    })
}

/// CPU time of the whole process (every thread), s.
pub fn process_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_PROCESS_CPUTIME_ID is supported
    // on Linux and the BSDs, and on failure `ts` stays zero.
    unsafe {
        libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts);
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}
