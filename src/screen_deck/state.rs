//! [`ScreenDeckState`]: the deck of panels in the testbed world — its own rapier world,
//! the chains, walls, feeder, ledger and live particles, and what the coupling measured.

use bevy_ecs::prelude::*;
use rapier3d_f64::prelude::{PhysicsWorld, RigidBodyHandle};

use super::build::DeckGeometry;
use crate::dem::{MaterialTable, PairwiseMaterials};
use crate::panel::PanelChain;
use crate::screen::{Feeder, Ledger, SizeClass};
use crate::trace::Trace;

/// Channels of the deck's sampled trace (and the `/screen` topic), in order; the
/// per-panel channels (`panel{i}_count`, `panel{i}_depth_m`) follow them in the trace.
pub const SCREEN_CHANNELS: [(&str, &str); 9] = [
    ("holdup_count", "1"),
    ("holdup_kg", "kg"),
    ("fed_kg", "kg"),
    ("oversize_kg", "kg"),
    ("undersize_kg", "kg"),
    ("lost", "1"),
    ("deck_force_main_n", "N"),
    ("deck_force_floating_n", "N"),
    ("panel_tension_mid_n", "N"),
];

/// The deck's contents over one step: the same bodies before and after it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepMomentum {
    /// x momentum before the step, kg·m/s.
    pub before: f64,
    /// x momentum after the step, kg·m/s.
    pub after: f64,
    /// Mass, kg.
    pub mass_kg: f64,
}

/// The deck of panels in the testbed world, and what its coupling measured.
#[derive(Resource)]
pub struct ScreenDeckState {
    /// The deck's own rapier world (tilted gravity, particle parameters, substeps).
    pub world: PhysicsWorld,
    /// The panels, from the feed end.
    pub chains: Vec<PanelChain>,
    /// The kinematic body of the baffles and the back wall (follows the main frame).
    pub walls: RigidBodyHandle,
    /// Where everything is.
    pub geometry: DeckGeometry,
    /// Pairwise friction and restitution.
    pub table: MaterialTable,
    pub(super) hooks: Option<PairwiseMaterials>,
    /// The feed box.
    pub feeder: Feeder,
    /// The feed's size classes, finest first (the ledger's class indices).
    pub classes: Vec<SizeClass>,
    /// Every fed particle's fate.
    pub ledger: Ledger,
    /// Body of each fed particle while it is in the world (by ledger id).
    pub bodies: Vec<Option<RigidBodyHandle>>,
    /// Class of each fed particle (by ledger id).
    pub class_of: Vec<usize>,
    /// Mass of each fed particle, kg (by ledger id).
    pub mass_of: Vec<f64>,
    /// Mass in the oversize, the undersize and lost so far, kg.
    pub out_kg: [f64; 3],
    pub(super) density_kg_m3: f64,
    pub(super) feed_speed_m_s: f64,
    /// The main frame's x offset the clamps A and walls were driven to, m.
    pub(super) offset_main_m: f64,
    /// Ledger ids of the particles in the world, in feed order.
    pub live: Vec<usize>,
    /// Particles that left the deck other than as a product (over a baffle, behind
    /// the back wall).
    pub lost: usize,
    /// Main frame and floating frame entities.
    pub frames: (Entity, Entity),
    /// Identical decks the simulated one stands for (forces on the frames × this).
    pub copies: f64,
    /// Gravity along the deck, m/s² (g sin α).
    pub gravity_x_m_s2: f64,
    pub(super) momentum_before: f64,
    /// The contents' momentum before and after the last step and their mass.
    pub last_step: StepMomentum,
    /// Force of the deck on the main frame, N (one deck), to apply next step.
    pub force_main_n: f64,
    /// Force of the deck on the floating frame, N (one deck): Σ of the clamps B.
    pub force_floating_n: f64,
    /// The sampled trace: [`SCREEN_CHANNELS`], then each panel's count and bed depth.
    pub trace: Trace,
    pub(super) sample_every: u64,
    /// Σ over steps of the particles in the world (particle-steps).
    pub particle_steps: u64,
    pub(super) channels: Option<(
        crate::record::ScalarChannel,
        crate::testbed::recording::SceneChannel,
    )>,
    pub(super) world_radius_m: f64,
    /// On the 3D frames (`testbed.x_only: false`): the coupling in six degrees of
    /// freedom (`crate::machine::frames3d`, the loaded machine's).
    pub frames_3d: Option<crate::machine::frames3d::Frames3dCoupling>,
}

impl ScreenDeckState {
    /// Particles in the world (on the deck).
    pub fn on_deck(&self) -> usize {
        self.live.len()
    }

    /// x momentum of the deck's contents (segments and particles), kg·m/s.
    pub fn contents_momentum_x(&self) -> f64 {
        self.contents().0
    }

    /// (x momentum, mass) of the deck's contents: every panel segment and every
    /// particle in the world.
    pub(super) fn contents(&self) -> (f64, f64) {
        let b = &self.world.bodies;
        let mut p = 0.0;
        let mut m = 0.0;
        for h in self
            .chains
            .iter()
            .flat_map(|c| c.segments.iter())
            .chain(self.live.iter().filter_map(|&i| self.bodies[i].as_ref()))
        {
            let body = &b[*h];
            p += body.mass() * body.linvel().x;
            m += body.mass();
        }
        (p, m)
    }

    /// The contents' bodies: every panel segment and every particle in the world.
    pub fn content_bodies(&self) -> impl Iterator<Item = &RigidBodyHandle> {
        self.chains
            .iter()
            .flat_map(|c| c.segments.iter())
            .chain(self.live.iter().filter_map(|&i| self.bodies[i].as_ref()))
    }

    /// The contents' momenta about `o` (3D bookkeeping).
    pub fn contents_momenta(
        &self,
        o: nalgebra::Vector3<f64>,
    ) -> crate::machine::frames3d::ContentsMomenta {
        crate::machine::frames3d::ContentsMomenta::of(&self.world, self.content_bodies(), o)
    }

    /// Mass of the deck's contents (segments and particles in the world), kg.
    pub fn contents_mass_kg(&self) -> f64 {
        self.contents().1
    }
}
