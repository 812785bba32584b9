//! The deck's share of a recording: its trace sample of each step, the `/deck` and
//! `/screening` topics and the deck's 3D scene on a topic of its own, `/deck_scene`
//! (the frames' `/scene` is the testbed's; one `SceneUpdate` per topic and time keeps
//! each whole after a seek).

use bevy_ecs::prelude::*;

use super::scene;
use super::state::{DECK_CHANNELS, DeckState};
use crate::record::ScalarChannel;
use crate::testbed::recording::SceneChannel;
use crate::testbed::resources::{RecordingSlot, StepClock, TraceSink};

/// Topic of the deck's 3D scene (`foxglove.SceneUpdate`): the entities `panel`,
/// `deck_walls` and `particles`, all in one message per display tick.
pub const DECK_SCENE_TOPIC: &str = "/deck_scene";

/// The deck's recording channels, made on the first recorded step.
#[derive(Debug, Clone, Copy)]
pub(super) struct DeckChannels {
    deck: ScalarChannel,
    screening: ScalarChannel,
    scene: SceneChannel,
}

/// Append the deck's sample of t_n to its trace, and log it, the screening counts and
/// the deck's scene entities to the recording.
pub(super) fn deck_record(
    clock: Res<StepClock>,
    sink: Res<TraceSink>,
    mut deck: ResMut<DeckState>,
    mut slot: NonSendMut<RecordingSlot>,
) {
    let deck = &mut *deck;
    let mid = deck.deck.chain.links.len() / 2;
    let on_deck = deck.on_deck();
    let sample = [
        deck.copies * deck.force_main_n,
        deck.copies * deck.force_floating_n,
        deck.clamp_force_x_n.0,
        deck.clamp_force_x_n.1,
        deck.deck.chain.links[mid].tension_n,
        on_deck as f64,
        deck.screening.passed_total() as f64,
    ];
    let t = clock.time_s();
    if clock.step.is_multiple_of(sink.every) {
        deck.trace.push(t, &sample);
    }
    let slot = &mut *slot;
    let Some(rec) = slot.recording.as_mut() else {
        return;
    };
    let mut r = Ok(());
    if deck.channels.is_none() {
        let fields: Vec<(String, String)> = deck
            .screening
            .trace()
            .channels
            .iter()
            .map(|c| (c.name.replace('.', "_"), c.unit.clone()))
            .collect();
        let units: Vec<(&str, &str)> = fields
            .iter()
            .map(|(n, u)| (n.as_str(), u.as_str()))
            .collect();
        let made = rec
            .add_scalars("/deck", "Deck", &DECK_CHANNELS)
            .and_then(|deck| {
                Ok(DeckChannels {
                    deck,
                    screening: rec.add_scalars("/screening", "Screening", &units)?,
                    scene: rec.add_scene(DECK_SCENE_TOPIC)?,
                })
            });
        match made {
            Ok(c) => deck.channels = Some(c),
            Err(e) => {
                slot.error.get_or_insert(e.into());
                return;
            }
        }
    }
    let ch = deck.channels.expect("made above");
    if rec.wants_numeric(clock.step) {
        r = rec.log_scalars(ch.deck, t, &sample);
    }
    if r.is_ok() && clock.step.is_multiple_of(deck.screening_every) {
        let tr = deck.screening.trace();
        if !tr.is_empty() {
            let row: Vec<f64> = tr
                .channels
                .iter()
                .map(|c| c.values[c.values.len() - 1])
                .collect();
            r = rec.log_scalars(ch.screening, t, &row);
        }
    }
    if r.is_ok() && rec.wants_display(clock.step) {
        let entities = scene::deck_entities(&deck.deck, &deck.alive, &deck.world, t);
        r = rec.log_scene(ch.scene, t, entities);
    }
    if let Err(e) = r {
        slot.error.get_or_insert(e.into());
    }
}
