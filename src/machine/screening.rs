//! Screening on the running deck: a particle has passed when it is below the panel's
//! lower face under it (the face sags under the bed, so the rest height would count
//! particles resting low on the panel); passed particles clear of the deck and lost
//! ones (over an end or a baffle) are removed from the deck's world.

use bevy_ecs::prelude::*;

use super::state::DeckState;
use crate::testbed::resources::StepClock;

/// How far below the deck a particle that passed is removed from the world, m.
const REMOVE_BELOW_M: f64 = 0.05;

/// Count the particles that passed an aperture, remove those clear of the deck (passed)
/// or gone over an end (lost), and sample the screening trace.
pub(super) fn deck_screen(clock: Res<StepClock>, mut deck: ResMut<DeckState>) {
    let deck = &mut *deck;
    let t_next = clock.time_s() + clock.dt_s;
    let world = &mut deck.world;
    let span = deck.deck.chain.config.mount_stretch * deck.deck.chain.config.length_m;
    let x_lo = deck.deck.chain.origin_m.x - span;
    let x_hi = deck.deck.chain.origin_m.x + 2.0 * span;
    let half_t = 0.5 * deck.deck.chain.config.thickness_m;
    // The panel's lower face under each particle: the segments sag under the bed, so
    // the rest height would count particles resting low on the panel as passed.
    let profile: Vec<(f64, f64)> = deck
        .deck
        .chain
        .segments
        .iter()
        .map(|h| {
            let p = world.bodies[*h].translation();
            (p.x, p.y - half_t)
        })
        .collect();
    for i in 0..deck.alive.len() {
        if !deck.alive[i] {
            continue;
        }
        let h = deck.deck.bed.bodies[i];
        let p = world.bodies[h].translation();
        let c = [p.x, p.y, p.z];
        let bottom = lower_face_y(&profile, p.x).min(deck.deck_bottom_y_m);
        deck.screening.observe(i, c, bottom);
        let gone = p.y < bottom - REMOVE_BELOW_M || p.x < x_lo || p.x > x_hi;
        if gone {
            if !deck.screening.has_passed(i) {
                deck.lost += 1;
            }
            deck.alive[i] = false;
            if let Some(own) = &mut deck.own_pairs {
                own.retire(i);
            }
            world.remove_body_with_colliders(h, true);
        }
    }
    if (clock.step + 1).is_multiple_of(deck.screening_every) {
        deck.screening.sample(t_next);
    }
}

/// The panel's lower face at `x_m`, m: linear between segment centres `profile`
/// (x, lower-face y, ordered along x), constant beyond the end segments.
fn lower_face_y(profile: &[(f64, f64)], x_m: f64) -> f64 {
    let k = profile.partition_point(|(x, _)| *x < x_m);
    match k {
        0 => profile.first().map_or(0.0, |p| p.1),
        k if k == profile.len() => profile[k - 1].1,
        k => {
            let ((x0, y0), (x1, y1)) = (profile[k - 1], profile[k]);
            y0 + (y1 - y0) * (x_m - x0) / (x1 - x0)
        }
    }
}
