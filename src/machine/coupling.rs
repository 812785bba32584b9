//! The staggered coupling's systems (see the module docs of [`crate::machine`]): the
//! deck's forces on the frames, the clamps and walls driven with the frames, the deck's
//! world stepped, and the forces measured for the next step.

use bevy_ecs::prelude::*;
use rapier3d_f64::prelude::Vector;

use super::state::{DeckElement, DeckState, contents_momentum_x};
use crate::panel::End;
use crate::testbed::TestbedError;
use crate::testbed::components::{BodyLink, ElementForce, Kinematics};
use crate::testbed::resources::{Frames3dState, Physics, RecordingSlot, StepClock};

fn apply_x(phys: &mut Physics, links: &Query<&BodyLink>, body: Entity, force_n: f64) {
    if let Ok(link) = links.get(body)
        && let Some(rb) = phys.0.bodies.get_mut(link.0)
    {
        rb.add_force(Vector::new(force_n, 0.0, 0.0), false);
    }
}

/// Push the frames `(main, floating)` along x by `forces_n` (a deck's forces on them),
/// for every world that couples a deck to the x-only frames.
pub(crate) fn push_frames_x(
    phys: &mut Physics,
    links: &Query<&BodyLink>,
    (main, floating): (Entity, Entity),
    (on_main_n, on_floating_n): (f64, f64),
) {
    apply_x(phys, links, main, on_main_n);
    apply_x(phys, links, floating, on_floating_n);
}

/// Apply the deck's forces of the previous step to the frames (× copies).
pub(super) fn deck_frame_forces(
    deck: Res<DeckState>,
    mut phys: ResMut<Physics>,
    links: Query<&BodyLink>,
    mut element: Query<&mut ElementForce, With<DeckElement>>,
    frames_3d: Option<ResMut<Frames3dState>>,
) {
    if let (Some(c), Some(mut f3)) = (&deck.frames_3d, frames_3d) {
        let w = &c.wrenches;
        w.apply(&mut phys.0, &c.handles, deck.copies, c.o_m);
        // The panel channel (about the equilibrium), as on the x-only frames: the
        // force resisting x2.
        f3.forces[4] = -deck.copies * w.force_n[1].x + c.static_floating_x_n;
        return;
    }
    push_frames_x(
        &mut phys,
        &links,
        deck.frames,
        (
            deck.copies * deck.force_main_n,
            deck.copies * deck.force_floating_n,
        ),
    );
    // The panel channel's sign: the force resisting x2 (+F on main, −F on floating).
    for mut f in &mut element {
        f.0 = -deck.copies * deck.force_floating_n;
    }
}

/// Advance the deck's world by one step (from t_n to t_{n+1}, like the frames').
pub(super) fn deck_step(mut deck: ResMut<DeckState>) {
    let deck = &mut *deck;
    if let Some(own) = &mut deck.own_pairs {
        own.apply(&mut deck.world, None);
    }
    crate::dem::step_world(&mut deck.world, deck.hooks.as_ref());
}

/// Move clamps and walls with the frames, advance the panel's tension laws, and note
/// the contents' momentum before the step.
pub(super) fn deck_drive(
    clock: Res<StepClock>,
    mut deck: ResMut<DeckState>,
    kin: Query<&Kinematics>,
    phys: Res<Physics>,
) {
    if deck.frames_3d.is_some() {
        drive_3d(&mut deck, &phys, clock.dt_s);
        return;
    }
    let (Ok(main), Ok(floating)) = (kin.get(deck.frames.0), kin.get(deck.frames.1)) else {
        return;
    };
    let dt = clock.dt_s;
    let x_main = main.x_m + main.v_m_s * dt;
    let x_float = floating.x_m + floating.v_m_s * dt;
    let deck = &mut *deck;
    let world = &mut deck.world;
    deck.deck
        .chain
        .set_anchor_offset(world, End::A, Vector::X * x_main);
    deck.deck
        .chain
        .set_anchor_offset(world, End::B, Vector::X * x_float);
    deck.deck.set_walls_offset(world, Vector::X * x_main);
    deck.deck.chain.pre_step(world);
    deck.momentum_before = contents_momentum_x(deck);
}

/// [`deck_drive`] on the 3D frames: clamps and walls to the frames' predicted poses.
fn drive_3d(deck: &mut DeckState, phys: &Physics, dt: f64) {
    let Some(c) = &deck.frames_3d else {
        return;
    };
    let pred = c.predict(phys, dt);
    let o = c.o_m;
    super::frames3d::drive_chains(
        &mut deck.world,
        std::slice::from_mut(&mut deck.deck.chain),
        (deck.deck.walls, deck.deck.origin_m),
        &pred,
    );
    let before = deck.contents_momenta(o);
    if let Some(c) = deck.frames_3d.as_mut() {
        c.before = before;
    }
}

/// [`deck_sense`]'s measurement on the 3D frames: the wrenches from the contents'
/// momenta and clamp B's reaction; returns the contents' x momentum.
fn sense_3d(deck: &mut DeckState, dt: f64) -> f64 {
    let Some(o) = deck.frames_3d.as_ref().map(|c| c.o_m) else {
        return 0.0;
    };
    let after = deck.contents_momenta(o);
    let world = &deck.world;
    let chain = &deck.deck.chain;
    let fa = chain.anchor_force_n(world, End::A);
    let fb = chain.anchor_force_n(world, End::B);
    let on_floating = super::frames3d::clamps_b_wrench(world, std::slice::from_ref(chain), o);
    deck.clamp_force_x_n = (fa.x, fb.x);
    if let Some(c) = deck.frames_3d.as_mut() {
        (deck.force_main_n, deck.force_floating_n) = c.measure(&after, dt, on_floating);
    }
    after.momentum.x
}

/// Measure the deck's forces on the frames after the step, and stop (the divergence
/// watchdog) on a non-finite force or momentum, or a segment or particle that left the
/// deck's world.
pub(super) fn deck_sense(
    clock: Res<StepClock>,
    mut deck: ResMut<DeckState>,
    mut slot: NonSendMut<RecordingSlot>,
) {
    let deck = &mut *deck;
    let dt = clock.dt_s;
    let (after, fa, fb) = if deck.frames_3d.is_some() {
        let after = sense_3d(deck, dt);
        (after, deck.clamp_force_x_n.0, deck.clamp_force_x_n.1)
    } else {
        let after = contents_momentum_x(deck);
        let world = &mut deck.world;
        let fa = deck.deck.chain.anchor_force_n(world, End::A).x;
        let fb = deck.deck.chain.anchor_force_n(world, End::B).x;
        deck.clamp_force_x_n = (fa, fb);
        let content_force = (after - deck.momentum_before) / dt;
        deck.force_floating_n = fb;
        deck.force_main_n = -content_force - fb;
        (after, fa, fb)
    };
    let world = &mut deck.world;
    let t_next = clock.time_s() + dt;
    if slot.error.is_some() {
        return;
    }
    let step = clock.step + 1;
    let found = [
        (after, "panel deck", "x momentum of its contents (kg·m/s)"),
        (fa, "panel clamp A", "x force (N)"),
        (fb, "panel clamp B", "x force (N)"),
    ]
    .into_iter()
    .find_map(|(v, body, q)| crate::watchdog::check_value(v, None, body, q, t_next, step))
    .or_else(|| {
        let o = deck.deck.chain.origin_m;
        let bodies = &world.bodies;
        let at = |(i, h): (usize, &rapier3d_f64::prelude::RigidBodyHandle)| {
            let p = bodies[*h].translation();
            (i, [p.x, p.y, p.z])
        };
        let segments = deck.deck.chain.segments.iter().enumerate().map(at);
        let alive = &deck.alive;
        let particles = deck
            .deck
            .bed
            .bodies
            .iter()
            .enumerate()
            .filter(|(i, _)| alive[*i])
            .map(at);
        // Particles below the deck are removed (passed or lost) before they fall far.
        let w = crate::watchdog::World {
            origin_m: [o.x, o.y, o.z],
            radius_m: deck.world_radius_m,
            floor_y_m: f64::NEG_INFINITY,
        };
        crate::watchdog::check_positions(segments, &w, "panel segment", t_next, step)
            .or_else(|| crate::watchdog::check_positions(particles, &w, "particle", t_next, step))
    });
    if let Some(d) = found {
        slot.error = Some(TestbedError::Diverged(d.with_hint(
            "reduce testbed.dt_s or raise testbed.deck_solver_substeps, or check the \
             particles' and the panel's settings",
        )));
    }
}
