//! The loaded machine's run: [`simulate`] under [`RunOptions`].

use super::install::install;
use super::state::DeckState;
use crate::dem::ScreeningSummary;
use crate::engine::{RunEnd, RunOptions};
use crate::scenario::Scenario;
use crate::testbed::{Testbed, TestbedError};
use crate::trace::Trace;

/// A finished (or stopped) run of the loaded machine.
#[derive(Debug, Clone)]
pub struct MachineRun {
    /// The frames' trace.
    pub trace: Trace,
    /// The deck's trace ([`DECK_CHANNELS`](super::DECK_CHANNELS)).
    pub deck_trace: Trace,
    /// The screening counts.
    pub screening: ScreeningSummary,
    /// Whether every step ran.
    pub end: RunEnd,
}

impl MachineRun {
    /// This run, or its divergence as [`TestbedError::Diverged`] if the watchdog
    /// ended it (for callers that analyse the traces).
    pub fn completed(self) -> Result<Self, TestbedError> {
        match self.end {
            RunEnd::Diverged(d) => Err(TestbedError::Diverged(d)),
            _ => Ok(self),
        }
    }
}

/// Run the loaded machine of `scenario` headless under `options`.
pub fn simulate(scenario: &Scenario, mut options: RunOptions) -> Result<MachineRun, TestbedError> {
    let mut tb = Testbed::new(scenario)?;
    install(&mut tb, scenario)?;
    let end = tb.run(&mut options)?;
    let deck = tb
        .world_mut()
        .remove_resource::<DeckState>()
        .expect("installed above");
    Ok(MachineRun {
        trace: tb.take_trace(),
        deck_trace: deck.trace,
        screening: deck.screening.summary(),
        end,
    })
}
