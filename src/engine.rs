//! The one shape every engine's run has: [`RunOptions`] in, a run with its [`RunEnd`]
//! out.
//!
//! The lumped model ([`crate::lumped::simulate`]), the frames testbed
//! ([`crate::testbed::simulate`]) and the loaded machine ([`crate::machine::simulate`])
//! each take a validated [`Scenario`](crate::scenario::Scenario) and a `RunOptions`:
//! how long to simulate, a stop flag that a signal handler may raise, an observer that
//! sees the progress, and how much of the trace to keep. A command that drives a run
//! (progress lines, Ctrl-C, SIGTERM) sets these; a test or a sweep leaves them at their
//! defaults.
//!
//! The engine checks the stop flag between two steps, so a stopped run's trace is
//! complete up to its last step, and reports [`RunEnd::Interrupted`]. Its divergence
//! watchdog ([`crate::watchdog`]) ends a run whose state is no longer physical the
//! same way, with [`RunEnd::Diverged`]. Library callers that need a finished run
//! turn a divergence into their engine's error (e.g. `LumpedRun::completed`).
//!
//! What the engines share beyond the run shape lives here too: [`spring_params`],
//! the bridge from the scenario's shear-spring section to the spring's own type.

use std::sync::atomic::{AtomicBool, Ordering};

pub use crate::watchdog::Divergence;

use crate::scenario::{FractionalMethod, ShearSprings, X0Policy};
use crate::spring::{FractionalScheme, FrictionParams, SpringParams, ViscousParams, X0Rule};

/// How many times per run an engine calls the observer, at most.
pub const PROGRESS_CALLS_PER_RUN: u64 = 1000;

/// How much of a run the trace keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Detail {
    /// Every channel the engine has (displacements, velocities, every force, x0).
    #[default]
    Full,
    /// Displacements and velocities only (sweeps, optimisation). Engines whose trace
    /// is cheap next to their step (the testbed) keep every channel regardless.
    Motion,
}

/// Where a run is, as its observer sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Steps completed.
    pub step: u64,
    /// Steps the run will make if it is not stopped.
    pub steps: u64,
    /// The time step, s.
    pub dt_s: f64,
}

impl Progress {
    /// Simulated time reached, s.
    pub fn simulated_s(&self) -> f64 {
        self.step as f64 * self.dt_s
    }

    /// Simulated time the run aims for, s.
    pub fn duration_s(&self) -> f64 {
        self.steps as f64 * self.dt_s
    }

    /// Fraction done, 0…1.
    pub fn fraction(&self) -> f64 {
        if self.steps == 0 {
            1.0
        } else {
            self.step as f64 / self.steps as f64
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum RunEnd {
    /// Every requested step ran.
    Completed,
    /// The stop flag was raised; the steps before it are complete.
    Interrupted,
    /// The watchdog stopped the run ([`crate::watchdog`]); the steps before the
    /// offending one are complete.
    Diverged(Divergence),
}

impl RunEnd {
    /// Whether every requested step ran.
    pub fn is_complete(&self) -> bool {
        *self == RunEnd::Completed
    }

    /// One word for summaries and metadata: `completed`, `interrupted`, `diverged`.
    pub fn label(&self) -> &'static str {
        match self {
            RunEnd::Completed => "completed",
            RunEnd::Interrupted => "interrupted",
            RunEnd::Diverged(_) => "diverged",
        }
    }

    /// The divergence, if the watchdog ended the run.
    pub fn divergence(&self) -> Option<&Divergence> {
        match self {
            RunEnd::Diverged(d) => Some(d),
            _ => None,
        }
    }
}

/// What a caller controls while an engine runs. `RunOptions::default()` runs the
/// scenario's `solver.duration_s`, unobserved, unstoppable, with the full trace.
#[derive(Default)]
pub struct RunOptions<'a> {
    /// Simulated duration, s; `None` takes the scenario's `solver.duration_s`.
    pub duration_s: Option<f64>,
    /// Raised (by a signal handler, a watchdog) to stop the run between two steps.
    pub stop: Option<&'a AtomicBool>,
    /// Called with the progress up to [`PROGRESS_CALLS_PER_RUN`] times per run.
    pub observer: Option<&'a mut dyn FnMut(&Progress)>,
    /// How much of the trace to keep.
    pub detail: Detail,
}

impl<'a> RunOptions<'a> {
    /// Options that simulate `duration_s` seconds.
    pub fn for_duration(duration_s: f64) -> Self {
        Self {
            duration_s: Some(duration_s),
            ..Default::default()
        }
    }

    /// Default options keeping only the motion channels ([`Detail::Motion`]).
    pub fn motion() -> Self {
        Self::default().with_detail(Detail::Motion)
    }

    /// These options with the trace detail `detail`.
    pub fn with_detail(mut self, detail: Detail) -> Self {
        self.detail = detail;
        self
    }

    /// These options with the stop flag `stop`.
    pub fn with_stop(mut self, stop: &'a AtomicBool) -> Self {
        self.stop = Some(stop);
        self
    }

    /// These options with the observer `observer`.
    pub fn with_observer(mut self, observer: &'a mut dyn FnMut(&Progress)) -> Self {
        self.observer = Some(observer);
        self
    }

    /// The duration to simulate: the option's, or `scenario_duration_s`.
    pub fn duration_or(&self, scenario_duration_s: f64) -> f64 {
        self.duration_s.unwrap_or(scenario_duration_s)
    }

    /// Whether the stop flag is raised.
    pub fn stopped(&self) -> bool {
        self.stop.is_some_and(|s| s.load(Ordering::Relaxed))
    }

    /// A step loop's bookkeeping for `steps` steps of `dt_s`: call
    /// [`StepLoop::tick`] after each step.
    pub fn step_loop(&mut self, steps: u64, dt_s: f64) -> StepLoop<'_, 'a> {
        StepLoop {
            options: self,
            steps,
            dt_s,
            every: steps.div_ceil(PROGRESS_CALLS_PER_RUN).max(1),
        }
    }
}

/// The observer and stop-flag bookkeeping of one engine's step loop.
pub struct StepLoop<'o, 'a> {
    options: &'o mut RunOptions<'a>,
    steps: u64,
    dt_s: f64,
    every: u64,
}

impl StepLoop<'_, '_> {
    /// Whether the run should stop before its next step.
    pub fn stopped(&self) -> bool {
        self.options.stopped()
    }

    /// Note that `done` steps are complete: the observer is called every
    /// `⌈steps / PROGRESS_CALLS_PER_RUN⌉` steps and at the last one.
    pub fn tick(&mut self, done: u64) {
        if (done.is_multiple_of(self.every) || done == self.steps)
            && let Some(obs) = self.options.observer.as_mut()
        {
            obs(&Progress {
                step: done,
                steps: self.steps,
                dt_s: self.dt_s,
            });
        }
    }
}

/// One shear spring's parameters from a scenario's `machine.shear_springs` section:
/// the bridge between the scenario's file format and the spring's own type, which
/// every engine that builds springs (lumped, testbed, the optimiser's stiffness probe)
/// uses.
pub fn spring_params(s: &ShearSprings) -> SpringParams {
    SpringParams {
        elastic_poly: s.elastic_poly.clone(),
        stiffness_scale: s.stiffness_scale,
        friction: s.friction.enabled.then(|| FrictionParams {
            max_force_poly_n: s.friction.max_force_poly_n.clone(),
            a2_poly_mm: s.friction.a2_poly_mm.clone(),
        }),
        viscous: s.viscous.enabled.then_some(ViscousParams {
            alpha: s.viscous.alpha,
            coefficient_n_s_alpha_per_mm: s.viscous.coefficient_n_s_alpha_per_mm,
            scheme: match s.viscous.method {
                FractionalMethod::GrunwaldLetnikov => FractionalScheme::GrunwaldLetnikov,
                FractionalMethod::SumOfExponentials => FractionalScheme::SumOfExponentials,
            },
        }),
        x0: match s.x0_policy {
            X0Policy::PreviousPeriod {
                min_mm,
                max_mm,
                initial_mm,
            } => X0Rule::PreviousPeriod {
                min_mm,
                max_mm,
                initial_mm,
            },
            X0Policy::Fixed { x0_mm } => X0Rule::Fixed { x0_mm },
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observer_is_called_at_most_the_set_number_of_times_and_at_the_end() {
        let mut calls = Vec::new();
        let mut obs = |p: &Progress| calls.push(p.step);
        let mut o = RunOptions::default().with_observer(&mut obs);
        let steps = 12_345;
        let mut l = o.step_loop(steps, 1e-3);
        for i in 1..=steps {
            l.tick(i);
        }
        assert!(calls.len() as u64 <= PROGRESS_CALLS_PER_RUN + 1);
        assert_eq!(calls.last(), Some(&steps));
        assert!(calls.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn the_stop_flag_is_seen() {
        let flag = AtomicBool::new(false);
        let o = RunOptions::default().with_stop(&flag);
        assert!(!o.stopped());
        flag.store(true, Ordering::Relaxed);
        assert!(o.stopped());
        assert!(!RunOptions::default().stopped());
    }
}
