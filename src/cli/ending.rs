//! How a command reports a run that did not complete: a summary field, a metadata
//! record, one line on stderr and the exit status.
//!
//! | end | exit status | stderr |
//! | --- | --- | --- |
//! | completed | 0 | nothing |
//! | stopped by SIGINT / SIGTERM | 130 / 143 | `… stopped by SIGTERM at t = …; … marked incomplete` |
//! | stopped by the divergence watchdog | [`EXIT_DIVERGED`] (3) | `error: the run diverged at t = … s (step …): BODY QUANTITY = …` |
//! | bad input, refused estimate, I/O error | 1 | `error: …` |
//!
//! (clap's usage errors exit with 2.)

use std::collections::BTreeMap;
use std::fmt;

use crate::cli::signals;
use crate::engine::RunEnd;

/// Exit status of a command whose run the divergence watchdog stopped.
pub const EXIT_DIVERGED: i32 = 3;

/// A command that stopped early and exits with `code` after printing `message` (one
/// line) on stderr; `main` handles it.
#[derive(Debug, Clone, PartialEq)]
pub struct Stopped {
    /// Exit status.
    pub code: i32,
    /// The line printed on stderr.
    pub message: String,
}

impl fmt::Display for Stopped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Stopped {}

/// Why a run did not complete, in a few words: the signal's name, or the divergence.
pub fn reason(end: &RunEnd) -> Option<String> {
    match end {
        RunEnd::Completed => None,
        RunEnd::Interrupted => Some(
            signals::received()
                .map(|s| s.name().to_string())
                .unwrap_or_else(|| "stop flag".into()),
        ),
        RunEnd::Diverged(d) => Some(d.to_string()),
    }
}

/// The key/values of the recording's run-end record (`record::RUN_END_RECORD_NAME`).
pub fn run_end_metadata(end: &RunEnd, steps: u64, simulated_s: f64) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("end".into(), end.label().into());
    m.insert("complete".into(), end.is_complete().to_string());
    m.insert("steps".into(), steps.to_string());
    m.insert("simulated_s".into(), format!("{simulated_s}"));
    if let Some(r) = reason(end) {
        m.insert("reason".into(), r);
    }
    m
}

/// `Ok` for a completed run; for a stopped one the [`Stopped`] error that `main` turns
/// into the line on stderr and the exit status. `what` names the run (e.g. `flipflow
/// run worlds/frames.ron`), `at_s` the simulated time reached.
pub fn conclude(end: &RunEnd, what: &str, at_s: f64) -> anyhow::Result<()> {
    conclude_at(end, what, &format!("at t = {at_s:.4} s"))
}

/// [`conclude`] for a command of many runs: `at` says how far it got (e.g. `after 12
/// of 91 points`).
pub fn conclude_at(end: &RunEnd, what: &str, at: &str) -> anyhow::Result<()> {
    match end {
        RunEnd::Completed => Ok(()),
        RunEnd::Interrupted => {
            let sig = signals::received();
            Err(Stopped {
                code: sig.map_or(signals::Signal::Interrupt.exit_code(), |s| s.exit_code()),
                message: format!(
                    "{what}: stopped by {} {at}; the outputs are complete up to there and \
                     marked incomplete",
                    sig.map_or("the stop flag", |s| s.name())
                ),
            }
            .into())
        }
        RunEnd::Diverged(d) => Err(Stopped {
            code: EXIT_DIVERGED,
            message: format!(
                "error: {what}: {d}; the outputs are complete up to the step before it and \
                 marked incomplete"
            ),
        }
        .into()),
    }
}

/// A [`Stopped`] error for a command stopped by a signal before any output was written
/// (nothing to finish).
pub fn stopped_before_output(what: &str) -> anyhow::Error {
    let sig = signals::received();
    Stopped {
        code: sig.map_or(signals::Signal::Interrupt.exit_code(), |s| s.exit_code()),
        message: format!(
            "{what}: stopped by {} before any output was written",
            sig.map_or("the stop flag", |s| s.name())
        ),
    }
    .into()
}

/// The [`Stopped`] error of a command that writes nothing until its runs are done and
/// whose run ended with `end` (not completed): a signal (exit 130 / 143) or a
/// divergence (exit [`EXIT_DIVERGED`]), with nothing written.
pub fn without_outputs(end: &RunEnd, what: &str) -> anyhow::Error {
    match end {
        RunEnd::Diverged(d) => Stopped {
            code: EXIT_DIVERGED,
            message: format!("error: {what}: {d}; nothing was written"),
        }
        .into(),
        _ => stopped_before_output(what),
    }
}
