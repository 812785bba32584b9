//! [`DeckState`]: the loaded panel's resource in the testbed world — the deck's own
//! rapier world, the chain, walls and particles, and what the coupling measured.

use bevy_ecs::prelude::*;
use rapier3d_f64::prelude::PhysicsWorld;

use crate::dem::ScreeningCounter;
use crate::panel::deck::PanelDeck;
use crate::trace::Trace;

/// Channels of the deck's trace (also the `/deck` topic), in order.
pub const DECK_CHANNELS: [(&str, &str); 7] = [
    ("deck_force_main_n", "N"),
    ("deck_force_floating_n", "N"),
    ("clamp_a_force_x_n", "N"),
    ("clamp_b_force_x_n", "N"),
    ("panel_tension_mid_n", "N"),
    ("particles_on_deck", "1"),
    ("particles_passed", "1"),
];

/// The loaded panel in the testbed world, and what its coupling measured.
#[derive(Resource)]
pub struct DeckState {
    /// The deck's own rapier world (particle integration parameters, substeps).
    pub world: PhysicsWorld,
    /// The panel chain, walls and particles.
    pub deck: PanelDeck,
    /// Contact hooks for pairwise coefficients the Max rule cannot express.
    pub(super) hooks: Option<crate::dem::PairwiseMaterials>,
    /// The particle contacts of our own (`particles.pair_contacts: Own`): pairs, and
    /// the panel segments, baffles and end walls as cuboids (rapier makes none).
    pub own_pairs: Option<crate::dem::OwnPairs>,
    /// Identical panels the simulated one stands for (forces on the frames × this).
    pub copies: f64,
    /// Main frame and floating frame entities.
    pub frames: (Entity, Entity),
    /// Whether each particle is still in the world.
    pub alive: Vec<bool>,
    /// The screening counter.
    pub screening: ScreeningCounter,
    /// Lower face of the panel at rest, m (y).
    pub deck_bottom_y_m: f64,
    /// Particles removed without passing an aperture (over an end or a baffle).
    pub lost: usize,
    /// x momentum of the deck's contents before the current step, kg·m/s.
    pub(super) momentum_before: f64,
    /// Force of the deck on the main frame (one panel), N, to apply next step.
    pub force_main_n: f64,
    /// Force of the deck on the floating frame (one panel), N, to apply next step.
    pub force_floating_n: f64,
    /// Clamp reactions along x of the last step (one panel), N.
    pub clamp_force_x_n: (f64, f64),
    /// The deck's trace (at the testbed trace's decimation).
    pub trace: Trace,
    /// Recording channels (`/deck`, `/screening`, `/deck_scene`), made on the first
    /// recorded step.
    pub(super) channels: Option<super::recording::DeckChannels>,
    /// Steps between two screening samples.
    pub(super) screening_every: u64,
    /// The watchdog's bound on a body's distance from the deck's origin, m
    /// ([`crate::watchdog::particle_world_radius_m`]).
    pub(super) world_radius_m: f64,
    /// On the 3D frames (`testbed.x_only: false`): the coupling in six degrees of
    /// freedom (`None` on the x-only frames).
    pub frames_3d: Option<super::frames3d::Frames3dCoupling>,
}

/// The deck's force on the frames as the testbed's panel-element channel: a marker
/// entity carrying only an [`ElementForce`](crate::testbed::components::ElementForce) (no [`KelvinVoigt`](crate::testbed::components::KelvinVoigt), so the element system
/// leaves it alone).
#[derive(Component)]
pub(super) struct DeckElement;

impl DeckState {
    /// Particles on the deck: in the world and not screened.
    pub fn on_deck(&self) -> usize {
        (0..self.alive.len())
            .filter(|&i| self.alive[i] && !self.screening.has_passed(i))
            .count()
    }

    /// x momentum of the deck's contents (segments and the particles still in the
    /// world), kg·m/s.
    pub fn contents_momentum_x(&self) -> f64 {
        contents_momentum_x(self)
    }

    /// The contents' bodies: segments and the particles still in the world.
    pub fn contents(&self) -> impl Iterator<Item = &rapier3d_f64::prelude::RigidBodyHandle> {
        let alive = &self.alive;
        self.deck.chain.segments.iter().chain(
            self.deck
                .bed
                .bodies
                .iter()
                .zip(alive)
                .filter(|(_, a)| **a)
                .map(|(h, _)| h),
        )
    }

    /// The contents' momenta about `o` (3D bookkeeping).
    pub fn contents_momenta(&self, o: nalgebra::Vector3<f64>) -> super::frames3d::ContentsMomenta {
        super::frames3d::ContentsMomenta::of(&self.world, self.contents(), o)
    }
}

pub(super) fn contents_momentum_x(deck: &DeckState) -> f64 {
    let bodies = &deck.world.bodies;
    let seg: f64 = deck
        .deck
        .chain
        .segments
        .iter()
        .map(|h| bodies[*h].mass() * bodies[*h].linvel().x)
        .sum();
    let part: f64 = deck
        .deck
        .bed
        .bodies
        .iter()
        .zip(&deck.alive)
        .filter(|(_, a)| **a)
        .map(|(h, _)| bodies[*h].mass() * bodies[*h].linvel().x)
        .sum();
    seg + part
}
