//! Progress on stderr: a bar on a terminal, plain lines in a batch job's log.
//!
//! When stderr is a terminal, [`Reporter`] draws an indicatif bar. When it is not (a
//! job log, a pipe), it prints one plain line at most every
//! [`interval`] seconds (5 s, or `FLIPFLOW_PROGRESS_INTERVAL_S`), with the simulated
//! time or the count done, the rate and the time left, so the log shows where a run
//! is; a command that ends within the first interval prints none. The first line of a
//! run whose estimate is longer than the interval states the estimate.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use crate::budget::{Estimate, duration};

/// Default seconds between two progress lines.
pub const DEFAULT_INTERVAL_S: f64 = 5.0;
/// Environment variable that sets the seconds between two progress lines.
pub const INTERVAL_ENV: &str = "FLIPFLOW_PROGRESS_INTERVAL_S";

/// Seconds between two progress lines: `FLIPFLOW_PROGRESS_INTERVAL_S` if it is a
/// positive number, else [`DEFAULT_INTERVAL_S`].
pub fn interval() -> Duration {
    let s = std::env::var(INTERVAL_ENV)
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v > 0.0)
        .unwrap_or(DEFAULT_INTERVAL_S);
    Duration::from_secs_f64(s)
}

/// What a reporter counts.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Unit {
    /// Steps of one run of this time step, s: shown as simulated time.
    Steps(f64),
    /// Things (points, runs, generations, steps of many runs), with their noun.
    Count(&'static str),
}

struct Lines {
    next: Mutex<Instant>,
    every: Duration,
}

/// Progress of one command, shared by the threads that advance it.
pub struct Reporter {
    what: String,
    unit: Unit,
    total: AtomicU64,
    done: AtomicU64,
    started: Instant,
    bar: Option<indicatif::ProgressBar>,
    lines: Option<Lines>,
    message: Mutex<String>,
}

impl Reporter {
    fn new(what: &str, total: u64, unit: Unit) -> Self {
        let tty = std::io::stderr().is_terminal();
        let bar = tty.then(|| {
            let pb = indicatif::ProgressBar::new(total);
            let template = match unit {
                Unit::Steps(_) => "{spinner} [{bar:40}] {percent:>3}% {msg}",
                Unit::Count(_) => {
                    "{prefix:12} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta} {msg}"
                }
            };
            pb.set_style(
                indicatif::ProgressStyle::with_template(template)
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            pb.set_prefix(what.to_string());
            pb
        });
        let every = interval();
        Self {
            what: what.to_string(),
            unit,
            total: AtomicU64::new(total),
            done: AtomicU64::new(0),
            started: Instant::now(),
            bar,
            lines: (!tty).then(|| Lines {
                next: Mutex::new(Instant::now() + every),
                every,
            }),
            message: Mutex::new(String::new()),
        }
    }

    /// Progress of one run of `steps` steps of `dt_s`, shown as simulated time.
    pub fn steps(what: &str, steps: u64, dt_s: f64) -> Self {
        Self::new(what, steps, Unit::Steps(dt_s))
    }

    /// Progress of `total` `noun` (e.g. `points`, `runs`, `generations`).
    pub fn count(what: &str, total: u64, noun: &'static str) -> Self {
        Self::new(what, total, Unit::Count(noun))
    }

    /// In a job log, state `estimate` first when it is longer than one progress
    /// interval.
    pub fn announce(&self, estimate: &Estimate) {
        if let Some(l) = &self.lines
            && estimate.cpu_s > l.every.as_secs_f64()
        {
            eprintln!("flipflow {}: estimate: {}", self.what, estimate.describe());
        }
    }

    /// Set the total.
    pub fn set_total(&self, total: u64) {
        self.total.store(total, Ordering::Relaxed);
        if let Some(b) = &self.bar {
            b.set_length(total);
        }
    }

    /// Set a note shown after the numbers (e.g. NSGA-II's front size).
    pub fn set_message(&self, message: String) {
        if let Some(b) = &self.bar
            && matches!(self.unit, Unit::Count(_))
        {
            b.set_message(message.clone());
        }
        *self.message.lock().expect("message lock") = message;
    }

    /// `done` are complete.
    pub fn set(&self, done: u64) {
        self.done.store(done, Ordering::Relaxed);
        self.show(done);
    }

    /// `n` more are complete.
    pub fn inc(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        self.show(done);
    }

    fn show(&self, done: u64) {
        if let Some(b) = &self.bar {
            b.set_position(done);
            if let Unit::Steps(dt) = self.unit {
                let total = self.total.load(Ordering::Relaxed);
                let sim = done as f64 * dt;
                let rtf = sim / self.started.elapsed().as_secs_f64().max(1e-9);
                b.set_message(format!(
                    "t = {sim:.3} / {:.3} s  {rtf:.2}× real time",
                    total as f64 * dt
                ));
            }
        }
        if let Some(l) = &self.lines {
            let now = Instant::now();
            let Ok(mut next) = l.next.try_lock() else {
                return;
            };
            if now < *next {
                return;
            }
            *next = now + l.every;
            drop(next);
            eprintln!("{}", self.line(done));
        }
    }

    /// The progress line for `done`.
    fn line(&self, done: u64) -> String {
        let total = self.total.load(Ordering::Relaxed);
        let elapsed = self.started.elapsed().as_secs_f64().max(1e-9);
        let frac = if total == 0 {
            1.0
        } else {
            done as f64 / total as f64
        };
        let eta = if done == 0 {
            "unknown".to_string()
        } else {
            duration(elapsed * (1.0 - frac) / frac)
        };
        let body = match self.unit {
            Unit::Steps(dt) => {
                let sim = done as f64 * dt;
                format!(
                    "t = {sim:.4} / {:.4} s simulated ({:.1} %), {:.3}× real time, {:.0} steps/s",
                    total as f64 * dt,
                    100.0 * frac,
                    sim / elapsed,
                    done as f64 / elapsed
                )
            }
            Unit::Count(noun) => format!(
                "{done} / {total} {noun} ({:.1} %), {:.3} {noun}/s",
                100.0 * frac,
                done as f64 / elapsed
            ),
        };
        let msg = self.message.lock().expect("message lock");
        let msg = if msg.is_empty() {
            String::new()
        } else {
            format!(", {msg}")
        };
        format!(
            "flipflow {}: {body}, elapsed {}, eta {eta}{msg}",
            self.what,
            duration(elapsed)
        )
    }

    /// Clear the bar (lines need no finishing).
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_give_simulated_time_rate_and_eta() {
        let r = Reporter::steps("run", 1000, 1e-3);
        r.done.store(250, Ordering::Relaxed);
        let l = r.line(250);
        assert!(
            l.starts_with("flipflow run: t = 0.2500 / 1.0000 s simulated (25.0 %)"),
            "{l}"
        );
        assert!(
            l.contains("real time") && l.contains("steps/s") && l.contains("eta"),
            "{l}"
        );
        let c = Reporter::count("sweep", 91, "points");
        c.set_message("front 12".into());
        let l = c.line(13);
        assert!(
            l.contains("13 / 91 points (14.3 %)") && l.ends_with("front 12"),
            "{l}"
        );
    }
}
