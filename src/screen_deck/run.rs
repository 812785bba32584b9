//! A screen deck's run: [`simulate`] under [`RunOptions`], or [`ScreenRun::take`] from
//! a testbed a command ran itself (with a recording).

use super::build::install;
use super::report::{ReportSettings, ScreenReport};
use super::state::ScreenDeckState;
use crate::engine::{RunEnd, RunOptions};
use crate::scenario::Scenario;
use crate::screen::{Ledger, SizeClass};
use crate::testbed::{Testbed, TestbedError};
use crate::trace::Trace;

/// A finished (or stopped) run of the screen deck.
#[derive(Debug, Clone)]
pub struct ScreenRun {
    /// The frames' trace.
    pub trace: Trace,
    /// The deck's sampled trace ([`SCREEN_CHANNELS`](super::SCREEN_CHANNELS), then
    /// per panel).
    pub deck_trace: Trace,
    /// Every fed particle's fate.
    pub ledger: Ledger,
    /// The feed's classes, finest first.
    pub classes: Vec<SizeClass>,
    /// The screen's figures.
    pub report: ScreenReport,
    /// Particles lost other than as a product.
    pub lost: usize,
    /// Particles still on the deck at the end.
    pub on_deck: usize,
    /// Σ over steps of the particles in the world.
    pub particle_steps: u64,
    /// Steps run.
    pub steps: u64,
    /// Time step, s.
    pub dt_s: f64,
    /// Deck geometry.
    pub geometry: super::DeckGeometry,
    /// Whether every step ran.
    pub end: RunEnd,
}

impl ScreenRun {
    /// Take the deck out of `tb` after a run of `scenario` that ended with `end`.
    pub fn take(tb: &mut Testbed, scenario: &Scenario, end: RunEnd) -> Self {
        let deck = tb
            .world_mut()
            .remove_resource::<ScreenDeckState>()
            .expect("a screen deck installed");
        let screen = scenario.screen.clone().unwrap_or_default();
        let steps = tb.step_count();
        let dt = tb.dt_s();
        let settings = ReportSettings {
            bin_s: screen.bin_s,
            window_bins: screen.window_bins(),
            tolerance: screen.steady_tolerance,
            cut_m: scenario.particles.cut_size_m,
            width_m: deck.geometry.width_m,
            feed_rate_kg_s: screen.feed_rate_kg_s(deck.geometry.width_m),
            span_m: deck.geometry.span_m,
            pitch_m: deck.geometry.pitch_m,
            end_s: steps as f64 * dt,
            feed_blocked_s: deck.feeder.blocked_s(),
        };
        let report = ScreenReport::new(
            &deck.ledger,
            &deck.trace,
            &deck.classes,
            deck.chains.len(),
            &settings,
        );
        Self {
            trace: tb.take_trace(),
            on_deck: deck.live.len(),
            deck_trace: deck.trace,
            ledger: deck.ledger,
            classes: deck.classes,
            report,
            lost: deck.lost,
            particle_steps: deck.particle_steps,
            steps,
            dt_s: dt,
            geometry: deck.geometry,
            end,
        }
    }

    /// This run, or its divergence as [`TestbedError::Diverged`].
    pub fn completed(self) -> Result<Self, TestbedError> {
        match self.end {
            RunEnd::Diverged(d) => Err(TestbedError::Diverged(d)),
            _ => Ok(self),
        }
    }
}

/// Run the screen deck of `scenario` headless under `options`.
pub fn simulate(scenario: &Scenario, mut options: RunOptions) -> Result<ScreenRun, TestbedError> {
    let mut tb = Testbed::new(scenario)?;
    install(&mut tb, scenario)?;
    let end = tb.run(&mut options)?;
    Ok(ScreenRun::take(&mut tb, scenario, end))
}
