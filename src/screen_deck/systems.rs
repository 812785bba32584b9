//! The deck's systems in the testbed's schedule: the deck's forces on the frames, the
//! feed, the clamps and walls driven with the frames, the deck's step, the forces
//! measured for the next step (with the divergence watchdog), the products, and the
//! recording.

use bevy_ecs::prelude::*;
use rapier3d_f64::prelude::*;

use super::build::BED_PACKING_FRACTION;
use super::state::ScreenDeckState;
use crate::dem::MaterialTag;
use crate::panel::End;
use crate::panel::deck::{BAFFLE_GAP_M, WALL_THICKNESS_M};
use crate::testbed::TestbedError;
use crate::testbed::components::{BodyLink, ElementForce, Kinematics};
use crate::testbed::resources::{Physics, RecordingSlot, StepClock};

/// The deck's force on the frames as the testbed's panel-element channel.
#[derive(Component)]
pub(super) struct ScreenElement;

/// How far behind the back wall a particle counts as lost, m.
const BEHIND_BACK_WALL_M: f64 = 0.05;

/// Apply the deck's forces of the previous step to the frames (× copies).
pub(super) fn frame_forces(
    deck: Res<ScreenDeckState>,
    mut phys: ResMut<Physics>,
    links: Query<&BodyLink>,
    mut element: Query<&mut ElementForce, With<ScreenElement>>,
    frames_3d: Option<ResMut<crate::testbed::resources::Frames3dState>>,
) {
    if let (Some(c), Some(mut f3)) = (&deck.frames_3d, frames_3d) {
        let w = &c.wrenches;
        w.apply(&mut phys.0, &c.handles, deck.copies, c.o_m);
        f3.forces[4] = -deck.copies * w.force_n[1].x + c.static_floating_x_n;
        return;
    }
    crate::machine::push_frames_x(
        &mut phys,
        &links,
        deck.frames,
        (
            deck.copies * deck.force_main_n,
            deck.copies * deck.force_floating_n,
        ),
    );
    for mut f in &mut element {
        f.0 = -deck.copies * deck.force_floating_n;
    }
}

/// Put the particles the feed owes by the end of this step into the feed box, each
/// clear of every particle in the world, and record them in the ledger.
pub(super) fn feed(clock: Res<StepClock>, mut deck: ResMut<ScreenDeckState>) {
    let deck = &mut *deck;
    let t_next = clock.time_s() + clock.dt_s;
    let bx = deck.geometry.feed_box_m;
    let reach = 2.0
        * deck
            .classes
            .iter()
            .map(|c| c.diameter_m)
            .fold(0.0, f64::max);
    let near: Vec<([f64; 3], f64)> = deck
        .live
        .iter()
        .filter_map(|&i| {
            let p = deck.world.bodies[deck.bodies[i]?].translation();
            (p.x < bx[0].1 + reach && p.y > bx[1].0 - reach).then(|| {
                (
                    [p.x, p.y, p.z],
                    0.5 * deck.classes[deck.class_of[i]].diameter_m,
                )
            })
        })
        .collect();
    let placed = deck.feeder.step(t_next, clock.dt_s, |c, r| {
        near.iter().all(|(q, rq)| {
            let d2: f64 = (0..3).map(|k| (c[k] - q[k]).powi(2)).sum();
            d2 > (r + rq).powi(2)
        })
    });
    for p in placed {
        let id = deck.ledger.feed(p.class, p.mass_kg, t_next);
        let body = crate::dem::particle_body(p.center_m).linvel(Vector::new(
            deck.feed_speed_m_s,
            0.0,
            0.0,
        ));
        let collider = deck.table.collider(
            ColliderBuilder::ball(p.radius_m).density(deck.density_kg_m3),
            MaterialTag::Particle,
            id as u64,
        );
        let (h, _) = deck.world.insert(body, collider);
        deck.bodies.push(Some(h));
        deck.class_of.push(p.class);
        deck.mass_of.push(p.mass_kg);
        deck.live.push(id);
    }
}

/// Move the clamps and walls with the frames, advance the panels' tension laws, and
/// note the contents' momentum and mass before the step.
pub(super) fn drive(
    clock: Res<StepClock>,
    mut deck: ResMut<ScreenDeckState>,
    kin: Query<&Kinematics>,
    phys: Res<Physics>,
) {
    if let Some(c) = &deck.frames_3d {
        let pred = c.predict(&phys, clock.dt_s);
        let o = c.o_m;
        let deck = &mut *deck;
        let origin = deck.geometry.origins_m[0];
        let origin = Vector::new(origin[0], origin[1], origin[2]);
        // The products' classification takes x relative to the main frame.
        deck.offset_main_m = pred.pose(0, origin).translation.x - origin.x;
        crate::machine::frames3d::drive_chains(
            &mut deck.world,
            &mut deck.chains,
            (deck.walls, origin),
            &pred,
        );
        let before = deck.contents_momenta(o);
        let (p, m) = (before.momentum.x, before.mass_kg);
        deck.momentum_before = p;
        deck.last_step.before = p;
        deck.last_step.mass_kg = m;
        deck.particle_steps += deck.live.len() as u64;
        if let Some(c) = deck.frames_3d.as_mut() {
            c.before = before;
        }
        return;
    }
    let (Ok(main), Ok(floating)) = (kin.get(deck.frames.0), kin.get(deck.frames.1)) else {
        return;
    };
    let dt = clock.dt_s;
    let x_main = main.x_m + main.v_m_s * dt;
    let x_float = floating.x_m + floating.v_m_s * dt;
    let deck = &mut *deck;
    deck.offset_main_m = x_main;
    let world = &mut deck.world;
    for chain in &mut deck.chains {
        chain.set_anchor_offset(world, End::A, Vector::X * x_main);
        chain.set_anchor_offset(world, End::B, Vector::X * x_float);
        chain.pre_step(world);
    }
    let origin = deck.geometry.origins_m[0];
    world.bodies[deck.walls].set_next_kinematic_translation(Vector::new(
        origin[0] + x_main,
        origin[1],
        origin[2],
    ));
    let (p, m) = deck.contents();
    deck.momentum_before = p;
    deck.last_step.before = p;
    deck.last_step.mass_kg = m;
    deck.particle_steps += deck.live.len() as u64;
}

/// Advance the deck's world by one step.
pub(super) fn step_deck(mut deck: ResMut<ScreenDeckState>) {
    let deck = &mut *deck;
    crate::dem::step_world(&mut deck.world, deck.hooks.as_ref());
}

/// Measure the deck's forces on the frames after the step — Σ of the clamps B on the
/// floating frame, the rest of the contents' momentum change less gravity's impulse
/// on the main frame — and stop on a non-finite force or a body out of the world.
pub(super) fn sense(
    clock: Res<StepClock>,
    mut deck: ResMut<ScreenDeckState>,
    mut slot: NonSendMut<RecordingSlot>,
) {
    let deck = &mut *deck;
    let dt = clock.dt_s;
    let (after, fb) = if let Some(o) = deck.frames_3d.as_ref().map(|c| c.o_m) {
        let now = deck.contents_momenta(o);
        let on_floating = crate::machine::frames3d::clamps_b_wrench(&deck.world, &deck.chains, o);
        if let Some(c) = deck.frames_3d.as_mut() {
            (deck.force_main_n, deck.force_floating_n) = c.measure(&now, dt, on_floating);
        }
        (now.momentum.x, on_floating.0.x)
    } else {
        let (after, mass) = deck.contents();
        let fb: f64 = deck
            .chains
            .iter()
            .map(|c| c.anchor_force_n(&deck.world, End::B).x)
            .sum();
        let content_force = (after - deck.momentum_before) / dt - mass * deck.gravity_x_m_s2;
        deck.force_floating_n = fb;
        deck.force_main_n = -content_force - fb;
        (after, fb)
    };
    deck.last_step.after = after;
    if slot.error.is_some() {
        return;
    }
    let t_next = clock.time_s() + dt;
    let step = clock.step + 1;
    let found = [
        (after, "screen deck", "x momentum of its contents (kg·m/s)"),
        (fb, "screen deck clamps B", "x force (N)"),
        (
            deck.force_main_n,
            "screen deck",
            "force on the main frame (N)",
        ),
    ]
    .into_iter()
    .find_map(|(v, body, q)| crate::watchdog::check_value(v, None, body, q, t_next, step))
    .or_else(|| {
        let o = deck.geometry.origins_m[0];
        let bodies = &deck.world.bodies;
        let at = |(i, h): (usize, &RigidBodyHandle)| {
            let p = bodies[*h].translation();
            (i, [p.x, p.y, p.z])
        };
        let w = crate::watchdog::World {
            origin_m: o,
            radius_m: deck.world_radius_m,
            floor_y_m: f64::NEG_INFINITY,
        };
        let segments = deck
            .chains
            .iter()
            .flat_map(|c| c.segments.iter())
            .enumerate()
            .map(at);
        let particles = deck
            .live
            .iter()
            .filter_map(|&i| deck.bodies[i].as_ref().map(|h| (i, h)))
            .map(at);
        crate::watchdog::check_positions(segments, &w, "panel segment", t_next, step)
            .or_else(|| crate::watchdog::check_positions(particles, &w, "particle", t_next, step))
    });
    if let Some(d) = found {
        slot.error = Some(TestbedError::Diverged(d.with_hint(
            "reduce testbed.dt_s or raise testbed.deck_solver_substeps, or check the \
             screen's and the panel's settings",
        )));
    }
}

/// The panel's lower face at `x_m`: linear between segment centres `profile` (x,
/// lower-face y), constant beyond the end segments.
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

/// Where each particle in the world is after the step: through the panel under it
/// (undersize, with that panel), beyond the last panel's end (oversize), out of the
/// deck otherwise (lost), or still on the deck; every one that left is recorded and
/// removed. Samples the deck's trace.
pub(super) fn products(clock: Res<StepClock>, mut deck: ResMut<ScreenDeckState>) {
    let deck = &mut *deck;
    let t_next = clock.time_s() + clock.dt_s;
    let half_t = 0.5 * deck.geometry.thickness_m;
    let seg_half = 0.5 * deck.chains[0].config.segment_length_m();
    let profiles: Vec<Vec<(f64, f64)>> = deck
        .chains
        .iter()
        .map(|c| {
            c.segments
                .iter()
                .map(|h| {
                    let p = deck.world.bodies[*h].translation();
                    (p.x, p.y - half_t)
                })
                .collect()
        })
        .collect();
    let end_x = profiles
        .last()
        .and_then(|p| p.last())
        .map_or(f64::INFINITY, |p| p.0 + seg_half);
    let half_w = 0.5 * deck.geometry.width_m + BAFFLE_GAP_M + WALL_THICKNESS_M;
    let n_panels = deck.chains.len();
    let sample = (clock.step + 1).is_multiple_of(deck.sample_every);
    let mut per_panel = vec![(0usize, 0.0f64); n_panels];
    let mut keep = Vec::with_capacity(deck.live.len());
    let live = std::mem::take(&mut deck.live);
    for id in live {
        let Some(h) = deck.bodies[id] else { continue };
        let p = deck.world.bodies[h].translation();
        let r = 0.5 * deck.classes[deck.class_of[id]].diameter_m;
        let panel = deck.geometry.panel_at(p.x - deck.offset_main_m);
        let out = if let Some(k) = panel.filter(|_| p.x <= end_x) {
            if p.y < lower_face_y(&profiles[k], p.x) - r {
                deck.ledger.pass(id, k, t_next).map(|_| 1)
            } else if (p.z - deck.geometry.centre_z_m).abs() > half_w + r
                || p.y < deck.geometry.floor_y_m
            {
                Ok(2)
            } else {
                if sample {
                    per_panel[k].0 += 1;
                    per_panel[k].1 += crate::dem::sphere_volume(r);
                }
                Ok(usize::MAX)
            }
        } else if p.x > end_x {
            deck.ledger.discharge(id, t_next).map(|_| 0)
        } else if p.x < deck.geometry.back_wall_x_m - BEHIND_BACK_WALL_M
            || p.y < deck.geometry.floor_y_m
        {
            Ok(2)
        } else {
            Ok(usize::MAX)
        };
        match out {
            Ok(k) if k < 3 => {
                if k == 2 {
                    deck.lost += 1;
                }
                deck.out_kg[k] += deck.mass_of[id];
                deck.world.remove_body_with_colliders(h, true);
                deck.bodies[id] = None;
            }
            _ => keep.push(id),
        }
    }
    deck.live = keep;
    if sample {
        let holdup_kg: f64 = deck.live.iter().map(|&i| deck.mass_of[i]).sum();
        let fed: f64 = deck.feeder.fed_kg().iter().sum();
        let area = deck.geometry.span_m * deck.geometry.width_m;
        let mid = deck.chains[0].links.len() / 2;
        let mut row = vec![
            deck.live.len() as f64,
            holdup_kg,
            fed,
            deck.out_kg[0],
            deck.out_kg[1],
            deck.lost as f64,
            deck.copies * deck.force_main_n,
            deck.copies * deck.force_floating_n,
            deck.chains[0].links[mid].tension_n,
        ];
        row.extend(per_panel.iter().map(|(n, _)| *n as f64));
        row.extend(
            per_panel
                .iter()
                .map(|(_, v)| v / (area * BED_PACKING_FRACTION)),
        );
        deck.trace.push(t_next, &row);
    }
}

/// Log the deck's numbers (`/screen`, the first channels of the trace's last row) and
/// its scene (`/deck_scene`) to the recording.
pub(super) fn record(
    clock: Res<StepClock>,
    mut deck: ResMut<ScreenDeckState>,
    mut slot: NonSendMut<RecordingSlot>,
) {
    let slot = &mut *slot;
    let Some(rec) = slot.recording.as_mut() else {
        return;
    };
    let deck = &mut *deck;
    if deck.channels.is_none() {
        let made = rec
            .add_scalars(super::SCREEN_TOPIC, "Screen", &super::SCREEN_CHANNELS)
            .and_then(|a| Ok((a, rec.add_scene(super::SCREEN_SCENE_TOPIC)?)));
        match made {
            Ok(c) => deck.channels = Some(c),
            Err(e) => {
                slot.error.get_or_insert(e.into());
                return;
            }
        }
    }
    let (numbers, scene) = deck.channels.expect("made above");
    let t = clock.time_s();
    let mut r = Ok(());
    if rec.wants_numeric(clock.step) && !deck.trace.is_empty() {
        let n = super::SCREEN_CHANNELS.len();
        let row: Vec<f64> = deck.trace.channels[..n]
            .iter()
            .map(|c| c.values[c.values.len() - 1])
            .collect();
        r = rec.log_scalars(numbers, t, &row);
    }
    if r.is_ok() && rec.wants_display(clock.step) {
        r = rec.log_scene(scene, t, super::scene::entities(deck, t));
    }
    if let Err(e) = r {
        slot.error.get_or_insert(e.into());
    }
}
