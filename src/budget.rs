//! Resource estimates every command makes before it starts work, and the limits they
//! are checked against.
//!
//! A command builds an [`Estimate`] from its validated inputs (steps per run, runs,
//! particles, trace rows kept in memory, bytes it will write) with the cost model
//! below, and [`Estimate::check`] refuses it with one line naming the estimate and the
//! field or flag to change when it is beyond a limit:
//!
//! | limit | value | override |
//! | --- | --- | --- |
//! | memory | half of this machine's RAM (`MemTotal` of `/proc/meminfo`; 8 GiB if unreadable) | none: lower the named field |
//! | disk | the free space of the output folder's file system | none |
//! | steps of one run | [`MAX_STEPS_PER_RUN`] | `--force` |
//! | independent runs (sweep points, rig runs, evaluations) | [`MAX_RUNS`] | `--force` |
//! | estimated CPU time | [`MAX_CPU_S`] | `--force` |
//!
//! Memory and disk cannot be overridden: a run beyond them would fail part-way (or
//! take the machine down with it). The others are there to catch a slip (an `ω` of
//! 1e9, a duration of 1e5 s, 1e8 sweep points) before it runs for days; a long run
//! that is meant takes `--force`.
//!
//! ## The cost model
//! Measured on the project's 2-core VM (README, "Benchmarks"), rounded up:
//! - the lumped model: [`LUMPED_STEP_S`] per step, plus [`LUMPED_FULL_TERM_S`] per
//!   history term with the full Grünwald–Letnikov memory (O(N²) per run);
//! - the frames testbed: [`TESTBED_STEP_S`] per step;
//! - the loaded machine: [`DECK_STEP_S`] + [`DECK_PARTICLE_STEP_S`] per particle, per
//!   step;
//! - the identification rig: [`RIG_STEP_S`] + [`RIG_PARTICLE_SUBSTEP_S`] per
//!   particle and solver substep, per step;
//! - memory: [`BASE_BYTES`] for the process, [`PARTICLE_BYTES`] per particle (rapier
//!   body, collider, contacts: 12 kB measured at 3 200 particles after settling),
//!   8 bytes per value of every trace row kept in memory.

use std::fmt;
use std::path::Path;

/// Most steps one run may make without `--force` (4 h of the frames testbed, 3 min of
/// the lumped model).
pub const MAX_STEPS_PER_RUN: u64 = 1_000_000_000;
/// Most independent runs (sweep points × curves, rig runs, NSGA-II evaluations) one
/// command may make without `--force`.
pub const MAX_RUNS: u64 = 100_000;
/// Most estimated CPU time one command may take without `--force`, s (24 h).
pub const MAX_CPU_S: f64 = 24.0 * 3600.0;
/// Memory assumed when `/proc/meminfo` cannot be read, bytes (8 GiB).
pub const FALLBACK_MEMORY_BYTES: u64 = 8 << 30;

/// CPU time of one lumped step (fast fractional memory), s (0.12–0.18 µs measured).
pub const LUMPED_STEP_S: f64 = 2.5e-7;
/// CPU time per history term of the full Grünwald–Letnikov memory, s (0.7 ns measured).
pub const LUMPED_FULL_TERM_S: f64 = 1.0e-9;
/// CPU time of one frames-testbed step with its recording, s (4.3 µs measured).
pub const TESTBED_STEP_S: f64 = 5.0e-6;
/// CPU time of the loaded machine's step without particles (frames and chain), s.
pub const DECK_STEP_S: f64 = 1.0e-4;
/// CPU time of the loaded machine per particle and step, s (2.9 µs at 800 particles,
/// 6.8 µs at 12 800).
pub const DECK_PARTICLE_STEP_S: f64 = 4.0e-6;
/// CPU time of the identification rig's step without particles, s.
pub const RIG_STEP_S: f64 = 5.0e-5;
/// CPU time of the identification rig per particle and solver substep, s (3.6 ms per
/// step at 800 particles and 4 substeps).
pub const RIG_PARTICLE_SUBSTEP_S: f64 = 1.2e-6;
/// Resident memory of the process before any run, bytes.
pub const BASE_BYTES: u64 = 32 << 20;
/// Resident memory per DEM particle, bytes.
pub const PARTICLE_BYTES: u64 = 16 << 10;
/// Bytes per value of a trace kept in memory.
pub const VALUE_BYTES: u64 = 8;
/// Recorded bytes per numeric field per sample (MCAP, zstd: 136 B per 12-field sample
/// measured, with the header).
pub const RECORDED_FIELD_BYTES: u64 = 10;
/// Recorded bytes per particle per display frame (55 B measured at 800 particles).
pub const RECORDED_PARTICLE_BYTES: u64 = 64;
/// Recorded bytes per display frame of the frames' scene and transforms.
pub const RECORDED_SCENE_BYTES: u64 = 600;
/// Bytes per value of a trace written as CSV (`{:.9e},`).
pub const CSV_VALUE_BYTES: u64 = 17;

/// What this machine allows.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// The machine's RAM, bytes.
    pub machine_memory_bytes: u64,
    /// Most memory a command may plan to use, bytes (half the RAM).
    pub memory_bytes: u64,
    /// Most steps of one run without `--force`.
    pub max_steps_per_run: u64,
    /// Most independent runs without `--force`.
    pub max_runs: u64,
    /// Most estimated CPU time without `--force`, s.
    pub max_cpu_s: f64,
}

impl Limits {
    /// The limits of this machine: half its RAM ([`machine_memory_bytes`]) and the
    /// constants of this module.
    pub fn of_this_machine() -> Self {
        let ram = machine_memory_bytes().unwrap_or(FALLBACK_MEMORY_BYTES);
        Self {
            machine_memory_bytes: ram,
            memory_bytes: ram / 2,
            max_steps_per_run: MAX_STEPS_PER_RUN,
            max_runs: MAX_RUNS,
            max_cpu_s: MAX_CPU_S,
        }
    }
}

/// The machine's RAM from `MemTotal` in `/proc/meminfo`, bytes.
pub fn machine_memory_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    parse_mem_total(&text)
}

fn parse_mem_total(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Free space for an unprivileged user on the file system holding `path` (or its
/// nearest existing ancestor), bytes.
pub fn free_disk_bytes(path: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let mut p = if path.as_os_str().is_empty() {
        Path::new(".")
    } else {
        path
    };
    while !p.exists() {
        p = match p.parent() {
            Some(q) if !q.as_os_str().is_empty() => q,
            _ => Path::new("."),
        };
    }
    let c = std::ffi::CString::new(p.as_os_str().as_bytes()).ok()?;
    let mut st = std::mem::MaybeUninit::<libc::statvfs>::uninit();
    // SAFETY: `c` is a valid NUL-terminated path and `st` is a properly sized buffer
    // that statvfs fills on success.
    let r = unsafe { libc::statvfs(c.as_ptr(), st.as_mut_ptr()) };
    if r != 0 {
        return None;
    }
    // SAFETY: statvfs returned 0, so it initialised `st`.
    let st = unsafe { st.assume_init() };
    // The field types differ between platforms (u32 on some 32-bit ones).
    #[allow(clippy::unnecessary_cast)]
    let (available, block) = (st.f_bavail as u64, st.f_frsize as u64);
    Some(available.saturating_mul(block))
}

/// A quantity an estimate scales with, and what to change to lower it: the field or
/// flag `name` at `value` (the quantity is proportional to it).
#[derive(Debug, Clone, PartialEq)]
pub struct Knob {
    /// The field or flag, e.g. `solver.duration_s` or `--omega POINTS`.
    pub name: String,
    /// Its current value.
    pub value: f64,
    /// Whether it takes whole numbers.
    pub integer: bool,
    /// Other fields or flags that change the same quantity, e.g. `or raise
    /// testbed.dt_s`.
    pub or: String,
}

impl Knob {
    /// A knob `name` at `value`.
    pub fn new(name: &str, value: f64) -> Self {
        Self {
            name: name.to_string(),
            value,
            integer: false,
            or: String::new(),
        }
    }

    /// The same, taking whole numbers.
    pub fn integer(mut self) -> Self {
        self.integer = true;
        self
    }

    /// The same with the alternatives `or` (e.g. `or raise testbed.dt_s`).
    pub fn or(mut self, or: &str) -> Self {
        self.or = or.to_string();
        self
    }

    /// "lower NAME (at most V) OR" for a quantity at `estimate` over `limit`.
    fn advice(&self, estimate: f64, limit: f64) -> String {
        let most = self.value * limit / estimate.max(f64::MIN_POSITIVE);
        let most = if self.integer {
            format!("{}", most.floor().max(0.0))
        } else {
            format!("{most:.3e}")
        };
        let or = if self.or.is_empty() {
            String::new()
        } else {
            format!(" {}", self.or)
        };
        format!("lower {} (at most {most}){or}", self.name)
    }
}

/// What a command will use, estimated before it starts.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// What is estimated, e.g. `worlds/frames.ron` (starts the refusal line).
    pub what: String,
    /// Independent runs.
    pub runs: u64,
    /// Steps of the longest run.
    pub steps_per_run: u64,
    /// Steps of all runs together.
    pub steps_total: u64,
    /// Particles of the largest run.
    pub particles: u64,
    /// Trace rows kept in memory (the largest run).
    pub trace_rows: u64,
    /// Peak memory, bytes.
    pub memory_bytes: u64,
    /// Bytes written to the output folder (recordings, CSV).
    pub output_bytes: u64,
    /// CPU time of all runs together, s.
    pub cpu_s: f64,
    /// What sets the memory.
    pub memory_knob: Knob,
    /// What sets the steps of a run.
    pub steps_knob: Knob,
    /// What sets the number of runs.
    pub runs_knob: Knob,
    /// What sets the CPU time besides the steps' knob, if anything.
    pub cpu_knob: Option<Knob>,
    /// The command's override of the step, run and CPU limits (`--force`).
    pub force_flag: &'static str,
}

impl Estimate {
    /// An estimate of nothing yet, for `what`.
    pub fn new(what: &str) -> Self {
        Self {
            what: what.to_string(),
            runs: 1,
            steps_per_run: 0,
            steps_total: 0,
            particles: 0,
            trace_rows: 0,
            memory_bytes: BASE_BYTES,
            output_bytes: 0,
            cpu_s: 0.0,
            memory_knob: Knob::new("the run's size", 1.0),
            steps_knob: Knob::new("the simulated duration", 1.0),
            runs_knob: Knob::new("the number of runs", 1.0),
            cpu_knob: None,
            force_flag: "--force",
        }
    }

    /// Check against `limits`: memory always, the output bytes against the free space
    /// of `out_dir` (when given), steps, runs and CPU time unless `force`. Of the
    /// limits exceeded, the line names a hard one (memory, disk) if any, else a soft
    /// one, the one that needs the largest cut, and offers the override only when no
    /// hard limit is exceeded.
    pub fn check(
        &self,
        limits: &Limits,
        force: bool,
        out_dir: Option<&Path>,
    ) -> Result<(), Refusal> {
        // (allowed / estimated, hard, reason, advice)
        let mut over: Vec<(f64, bool, String, String)> = Vec::new();
        let ratio = |est: f64, lim: f64| lim / est.max(f64::MIN_POSITIVE);
        if self.memory_bytes > limits.memory_bytes {
            let (est, lim) = (
                self.memory_bytes.saturating_sub(BASE_BYTES) as f64,
                limits.memory_bytes.saturating_sub(BASE_BYTES) as f64,
            );
            over.push((
                ratio(est, lim),
                true,
                format!(
                    "needs an estimated {} of memory ({}), more than half of this machine's {}",
                    bytes(self.memory_bytes),
                    self.describe(),
                    bytes(limits.machine_memory_bytes)
                ),
                self.memory_knob.advice(est, lim),
            ));
        }
        if let Some(dir) = out_dir
            && self.output_bytes > 0
            && let Some(free) = free_disk_bytes(dir)
            && self.output_bytes > free
        {
            over.push((
                ratio(self.output_bytes as f64, free as f64),
                true,
                format!(
                    "would write an estimated {} to {}, which has {} free",
                    bytes(self.output_bytes),
                    dir.display(),
                    bytes(free)
                ),
                if free == 0 {
                    "write to another folder (--out)".to_string()
                } else {
                    format!(
                        "write to another folder (--out) or {}",
                        self.steps_knob
                            .advice(self.output_bytes as f64, free as f64)
                    )
                },
            ));
        }
        if !force && self.steps_per_run > limits.max_steps_per_run {
            let (est, lim) = (self.steps_per_run as f64, limits.max_steps_per_run as f64);
            over.push((
                ratio(est, lim),
                false,
                format!(
                    "a run of {} steps ({}) is more than the {} allowed",
                    self.steps_per_run,
                    self.describe(),
                    limits.max_steps_per_run
                ),
                self.steps_knob.advice(est, lim),
            ));
        }
        if !force && self.runs > limits.max_runs {
            let (est, lim) = (self.runs as f64, limits.max_runs as f64);
            over.push((
                ratio(est, lim),
                false,
                format!(
                    "{} runs ({}) are more than the {} allowed",
                    self.runs,
                    self.describe(),
                    limits.max_runs
                ),
                self.runs_knob.advice(est, lim),
            ));
        }
        if !force && self.cpu_s > limits.max_cpu_s {
            over.push((
                ratio(self.cpu_s, limits.max_cpu_s),
                false,
                format!(
                    "needs an estimated {} of CPU time ({}), more than the {} allowed",
                    duration(self.cpu_s),
                    self.describe(),
                    duration(limits.max_cpu_s)
                ),
                match &self.cpu_knob {
                    Some(k) => format!(
                        "{}, or {}",
                        self.steps_knob.advice(self.cpu_s, limits.max_cpu_s),
                        k.advice(self.cpu_s, limits.max_cpu_s)
                    ),
                    None => self.steps_knob.advice(self.cpu_s, limits.max_cpu_s),
                },
            ));
        }
        // A hard limit must be met whatever else is done: it is named first.
        let hard = over.iter().any(|o| o.1);
        let Some((_, _, reason, advice)) = over
            .into_iter()
            .filter(|o| o.1 || !hard)
            .min_by(|a, b| a.0.total_cmp(&b.0))
        else {
            return Ok(());
        };
        let force = if hard {
            String::new()
        } else {
            format!(", or pass {}", self.force_flag)
        };
        Err(Refusal(format!("{}: {reason}; {advice}{force}", self.what)))
    }

    /// The estimate in a few words: runs, steps, particles, trace, output, CPU time.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if self.runs != 1 {
            parts.push(format!("{} runs", self.runs));
        }
        parts.push(format!("{} steps", self.steps_total));
        if self.particles > 0 {
            parts.push(format!("{} particles", self.particles));
        }
        if self.trace_rows > 0 {
            parts.push(format!("{} trace rows", self.trace_rows));
        }
        if self.output_bytes > 0 {
            parts.push(format!("{} written", bytes(self.output_bytes)));
        }
        parts.push(format!("~{} CPU", duration(self.cpu_s)));
        parts.join(", ")
    }
}

/// Why an estimate was refused: one line naming the estimate and what to change.
#[derive(Debug, Clone, PartialEq)]
pub struct Refusal(pub String);

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Refusal {}

/// `n` bytes for a person: `1.5 GB`, `12 kB`.
pub fn bytes(n: u64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut v = n as f64;
    let mut i = 0;
    while v >= 1000.0 && i + 1 < units.len() {
        v /= 1000.0;
        i += 1;
    }
    if i == 0 {
        format!("{n} B")
    } else {
        format!("{v:.1} {}", units[i])
    }
}

/// `s` seconds for a person: `3.2 s`, `4.1 min`, `2.5 h`, `12 days`.
pub fn duration(s: f64) -> String {
    if !s.is_finite() {
        return format!("{s} s");
    }
    if s < 60.0 {
        format!("{s:.1} s")
    } else if s < 3600.0 {
        format!("{:.1} min", s / 60.0)
    } else if s < 3.0 * 86400.0 {
        format!("{:.1} h", s / 3600.0)
    } else {
        format!("{:.0} days", s / 86400.0)
    }
}

/// Bytes of `rows` trace rows of `values` values each (time included by the caller).
pub fn trace_bytes(rows: u64, values: u64) -> u64 {
    rows.saturating_mul(values).saturating_mul(VALUE_BYTES)
}

// ---------------------------------------------------------------------------------
// Estimates of the engines' runs.

use crate::engine::Detail;
use crate::scenario::{FractionalMethod, Scenario};

/// Lumped steps of a run of `s` over `duration_s`.
pub fn lumped_steps(s: &Scenario, duration_s: f64) -> u64 {
    (duration_s / s.dt_s()).round().max(0.0) as u64
}

/// CPU time of one lumped run of `steps` steps of `s`, s.
fn lumped_cpu_s(s: &Scenario, steps: u64) -> f64 {
    let full = s.machine.shear_springs.viscous.enabled
        && s.machine.shear_springs.viscous.method == FractionalMethod::GrunwaldLetnikov;
    let n = steps as f64;
    n * LUMPED_STEP_S
        + if full {
            0.5 * n * n * LUMPED_FULL_TERM_S
        } else {
            0.0
        }
}

/// One lumped run of `s` over `duration_s` keeping `detail` in memory; with `files`,
/// the outputs of `flipflow lumped` (trace CSV and MCAP, two PNGs).
pub fn lumped_run(s: &Scenario, duration_s: f64, detail: Detail, files: bool) -> Estimate {
    let steps = lumped_steps(s, duration_s);
    let rows = steps + 1;
    let channels = match detail {
        Detail::Full => crate::channels::ALL.len(),
        Detail::Motion => crate::channels::MOTION.len(),
    } as u64;
    let mut e = Estimate::new(&s.origin());
    e.steps_per_run = steps;
    e.steps_total = steps;
    e.trace_rows = rows;
    // The trace, the full fractional memory's history, and with files the charts'
    // points (x1, x2 against time and the phase portrait: three (x, y) series).
    let history = trace_bytes(rows, 1);
    let charts = if files { trace_bytes(rows, 6) } else { 0 };
    e.memory_bytes = BASE_BYTES
        .saturating_add(trace_bytes(rows, channels + 1))
        .saturating_add(history)
        .saturating_add(charts);
    if files {
        let every = s.solver.output_decimation(s.machine.exciter.omega_rad_s);
        e.output_bytes = (crate::trace::Trace::decimated_len(rows as usize, every) as u64)
            .saturating_mul(channels + 1)
            .saturating_mul(CSV_VALUE_BYTES + RECORDED_FIELD_BYTES);
    }
    e.cpu_s = lumped_cpu_s(s, steps);
    let knob = Knob::new("solver.duration_s", duration_s).or("or solver.steps_per_period");
    e.memory_knob = knob.clone();
    e.steps_knob = knob;
    e
}

/// `runs` lumped runs of `s` (or of scenarios like it) keeping `detail`, `threads` at
/// a time, each over the scenario's duration; `runs_knob` sets the number of runs.
pub fn lumped_runs(
    s: &Scenario,
    runs: u64,
    threads: u64,
    detail: Detail,
    runs_knob: Knob,
) -> Estimate {
    let one = lumped_run(s, s.solver.duration_s, detail, false);
    let mut e = one.clone();
    e.runs = runs;
    e.steps_total = one.steps_total.saturating_mul(runs);
    e.memory_bytes = BASE_BYTES.saturating_add(
        (one.memory_bytes - BASE_BYTES).saturating_mul(threads.clamp(1, runs.max(1))),
    );
    e.cpu_s = one.cpu_s * runs as f64;
    e.runs_knob = runs_knob;
    e
}

/// A sweep of `s` at `points` frequencies evenly spaced from `from_rad_s` to
/// `to_rad_s`, once per curve of `curves`, `threads` points at a time (the frequency
/// list is not built: 1e8 points are estimated, not allocated).
pub fn sweep(
    s: &Scenario,
    from_rad_s: f64,
    to_rad_s: f64,
    points: u64,
    curves: u64,
    threads: u64,
) -> Estimate {
    let runs = points.saturating_mul(curves);
    // With steps_per_period fixed, a run's steps grow with ω: the mean ω sets the
    // total, the largest ω the longest run.
    let at = |w: f64| {
        let mut t = s.clone();
        t.machine.exciter.omega_rad_s = w;
        lumped_steps(&t, t.solver.duration_s)
    };
    let longest = at(from_rad_s).max(at(to_rad_s));
    let mean = (at(from_rad_s) + at(to_rad_s)) / 2;
    let mut longest_s = s.clone();
    longest_s.machine.exciter.omega_rad_s = from_rad_s.max(to_rad_s);
    let mut e = lumped_runs(
        &longest_s,
        runs,
        threads,
        Detail::Motion,
        Knob::new("POINTS of --omega", points as f64)
            .integer()
            .or("or give --vary fewer values"),
    );
    e.steps_per_run = longest;
    e.steps_total = mean.saturating_mul(runs);
    e.cpu_s = lumped_cpu_s(s, mean) * runs as f64;
    // One result row per point, in memory and in the CSV.
    e.memory_bytes = e.memory_bytes.saturating_add(runs.saturating_mul(256));
    e.output_bytes = runs.saturating_mul(128);
    // The results grow with the points, the traces in flight with a run's steps.
    if runs.saturating_mul(256) > e.memory_bytes / 2 {
        e.memory_knob = e.runs_knob.clone();
    }
    e.cpu_knob = Some(e.runs_knob.clone());
    e
}

/// One run of the testbed world of `s` (frames, and the loaded deck with a panel
/// chain) over `duration_s`, recorded to MCAP when `recording`.
pub fn testbed_run(s: &Scenario, duration_s: f64, recording: bool) -> Estimate {
    let tb = &s.testbed;
    let omega = s.machine.exciter.omega_rad_s;
    let dt = tb.dt_s(omega);
    let steps = crate::testbed::steps_for(duration_s, dt);
    let loaded = s.panel_chain.is_some();
    let n = if loaded { s.particles.count as u64 } else { 0 };
    let segments = s.panel_chain.as_ref().map_or(0, |p| p.segments as u64);
    let rows = steps / tb.trace_decimation(omega) + 1;
    let values = crate::channels::ALL.len() as u64
        + 1
        + if loaded {
            crate::machine::DECK_CHANNELS.len() as u64 + 1
        } else {
            0
        };
    let mut e = Estimate::new(&s.origin());
    e.steps_per_run = steps;
    e.steps_total = steps;
    e.particles = n;
    e.trace_rows = rows;
    // The trace grows as it goes (up to twice its length in capacity).
    e.memory_bytes = BASE_BYTES
        .saturating_add(trace_bytes(rows, values).saturating_mul(2))
        .saturating_add(n.saturating_mul(PARTICLE_BYTES));
    if recording {
        let numeric = steps / tb.decimation(tb.numeric_rate_hz, dt) + 1;
        let display = steps / tb.decimation(tb.display_rate_hz, dt) + 1;
        let fields = values - 1;
        e.output_bytes =
            numeric
                .saturating_mul(fields * RECORDED_FIELD_BYTES)
                .saturating_add(display.saturating_mul(
                    RECORDED_SCENE_BYTES + (n + segments) * RECORDED_PARTICLE_BYTES,
                ));
    }
    let per_step = if loaded {
        DECK_STEP_S + n as f64 * DECK_PARTICLE_STEP_S
    } else {
        TESTBED_STEP_S
    };
    e.cpu_s = steps as f64 * per_step;
    let steps_knob = Knob::new("--duration", duration_s).or(if tb.dt_s.is_some() {
        "(or solver.duration_s), or raise testbed.dt_s"
    } else {
        "(or solver.duration_s), or machine.exciter.omega_rad_s or testbed.steps_per_period"
    });
    e.memory_knob = if n.saturating_mul(PARTICLE_BYTES) > trace_bytes(rows, values) {
        Knob::new("particles.count", n as f64).integer()
    } else {
        steps_knob.clone()
    };
    e.steps_knob = steps_knob;
    e
}

/// The rig runs of `flipflow identify` for `counts` with the rig `cfg`, `threads` at
/// a time.
pub fn identify_runs(
    s: &Scenario,
    cfg: &crate::panel::IdentifyConfig,
    counts: &[usize],
    threads: u64,
) -> Estimate {
    let jobs = crate::panel::identify::jobs(counts, cfg.replicates, 0);
    let steps = crate::panel::identify::steps_per_run(cfg);
    let largest = counts.iter().copied().max().unwrap_or(0) as u64;
    let per_sample =
        ((cfg.period_s() / cfg.dt_s / cfg.samples_per_period as f64).round() as u64).max(1);
    let rows = steps / per_sample + 1;
    let mut e = Estimate::new(&s.origin());
    e.runs = jobs.len() as u64;
    e.steps_per_run = steps;
    e.steps_total = steps.saturating_mul(e.runs);
    e.particles = largest;
    e.trace_rows = rows;
    let at_once = threads.clamp(1, e.runs.max(1));
    e.memory_bytes = BASE_BYTES.saturating_add(
        (largest.saturating_mul(PARTICLE_BYTES) + trace_bytes(rows, 7)).saturating_mul(at_once),
    );
    e.output_bytes = (jobs.len() as u64).saturating_mul(rows * 7 * CSV_VALUE_BYTES);
    let substeps = cfg.solver_iterations as f64;
    e.cpu_s = jobs
        .iter()
        .map(|&(n, _)| steps as f64 * (RIG_STEP_S + n as f64 * substeps * RIG_PARTICLE_SUBSTEP_S))
        .sum();
    let particles_knob = Knob::new("the largest count of --particles", largest as f64).integer();
    e.steps_knob = Knob::new("identify.drive_cycles", cfg.drive_cycles as f64)
        .integer()
        .or("or identify.settle_s, or raise identify.dt_s");
    // The bed or the trace, whichever is larger, sets the memory.
    e.memory_knob = if largest.saturating_mul(PARTICLE_BYTES) > trace_bytes(rows, 7) {
        particles_knob.clone()
    } else {
        e.steps_knob.clone()
    };
    if largest > 0 {
        e.cpu_knob = Some(particles_knob);
    }
    e.runs_knob = Knob::new("--replicates", cfg.replicates as f64)
        .integer()
        .or("or give --particles fewer counts");
    e
}

/// Memory to read and fit the material test files `inputs` (`size × 32`: parsed
/// values, residuals and Jacobians of every model).
pub fn fit_inputs(inputs: &[&Path]) -> Estimate {
    let total: u64 = inputs
        .iter()
        .filter_map(|p| std::fs::metadata(p).ok())
        .map(|m| m.len())
        .sum();
    let mut e = Estimate::new(
        &inputs
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
    );
    e.memory_bytes = BASE_BYTES.saturating_add(total.saturating_mul(32));
    e.memory_knob = Knob::new("the input files' size in bytes", total as f64)
        .integer()
        .or("(thin the test data)");
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> Limits {
        Limits {
            machine_memory_bytes: 16 << 30,
            memory_bytes: 8 << 30,
            max_steps_per_run: MAX_STEPS_PER_RUN,
            max_runs: MAX_RUNS,
            max_cpu_s: MAX_CPU_S,
        }
    }

    #[test]
    fn mem_total_is_read_in_kilobytes() {
        let text = "MemTotal:       24683584 kB\nMemFree:         7459828 kB\n";
        assert_eq!(parse_mem_total(text), Some(24683584 * 1024));
        assert_eq!(parse_mem_total("nothing"), None);
        assert!(machine_memory_bytes().is_some_and(|b| b > 0));
    }

    #[test]
    fn memory_is_refused_even_with_force_and_names_the_knob() {
        let mut e = Estimate::new("w.ron");
        e.memory_bytes = 20 << 30;
        e.memory_knob = Knob::new("particles.count", 1e6).integer();
        let r = e.check(&limits(), true, None).unwrap_err().to_string();
        assert!(r.starts_with("w.ron: "), "{r}");
        assert!(
            r.contains("21.5 GB") && r.contains("particles.count"),
            "{r}"
        );
        assert!(!r.contains('\n'));
        // At most the limit's share of the current value.
        let most = 1e6 * (8u64 << 30).saturating_sub(BASE_BYTES) as f64
            / ((20u64 << 30) - BASE_BYTES) as f64;
        assert!(r.contains(&format!("at most {}", most.floor())), "{r}");
    }

    #[test]
    fn steps_runs_and_cpu_are_refused_unless_forced() {
        let mut e = Estimate::new("w.ron");
        e.steps_per_run = MAX_STEPS_PER_RUN + 1;
        e.steps_knob = Knob::new("--duration", 10.0).or("or raise testbed.dt_s");
        let r = e.check(&limits(), false, None).unwrap_err().to_string();
        assert!(r.contains("--duration") && r.contains("--force"), "{r}");
        assert!(r.contains("testbed.dt_s"), "{r}");
        assert!(e.check(&limits(), true, None).is_ok());
        let mut e = Estimate::new("w.ron");
        e.runs = MAX_RUNS * 10;
        e.runs_knob = Knob::new("--omega POINTS", 1e6).integer();
        let r = e.check(&limits(), false, None).unwrap_err().to_string();
        assert!(r.contains("at most 100000"), "{r}");
        let mut e = Estimate::new("w.ron");
        e.cpu_s = 2.0 * MAX_CPU_S;
        assert!(e.check(&limits(), false, None).is_err());
        assert!(Estimate::new("ok").check(&limits(), false, None).is_ok());
    }

    #[test]
    fn output_beyond_the_free_disk_is_refused() {
        let mut e = Estimate::new("w.ron");
        e.output_bytes = u64::MAX / 2;
        let dir = std::env::temp_dir();
        assert!(free_disk_bytes(&dir).is_some());
        let r = e
            .check(&limits(), true, Some(&dir))
            .unwrap_err()
            .to_string();
        assert!(r.contains("free"), "{r}");
        // A folder that does not exist yet is measured at its nearest ancestor.
        assert!(free_disk_bytes(&dir.join("not/yet/made")).is_some());
    }

    #[test]
    fn sizes_and_durations_read_well() {
        assert_eq!(bytes(999), "999 B");
        assert_eq!(bytes(1_500_000), "1.5 MB");
        assert_eq!(duration(3.25), "3.2 s");
        assert_eq!(duration(7200.0), "2.0 h");
    }
}
