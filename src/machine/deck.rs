//! [`DeckState`] and the systems that couple a loaded panel to the testbed's frames.

use bevy_ecs::prelude::*;
use rapier3d_f64::prelude::{PhysicsWorld, Vector};

use super::scene;
use crate::dem::{DEFAULT_MAX_SPEED_M_S, ScreeningCounter, ScreeningSummary};
use crate::engine::{RunEnd, RunOptions};
use crate::panel::End;
use crate::panel::deck::PanelDeck;
use crate::record::ScalarChannel;
use crate::scenario::Scenario;
use crate::testbed::components::{
    BodyLink, ElementForce, FrameRole, KelvinVoigt, Kinematics, PanelElement,
};
use crate::testbed::resources::{Physics, RecordingSlot, StepClock, TraceSink};
use crate::testbed::{Testbed, TestbedError, systems};
use crate::trace::Trace;

/// Largest time step with a panel chain, s. The deck's world finds contacts once per
/// step; the loaded machine's comparison, screening (no oversize passing) and the bare
/// panel's stiffness were measured at 2e-4 and 4e-4 s (docs/machine.md), nothing beyond.
pub const MAX_DECK_DT_S: f64 = 4.0e-4;
/// The deck world's solver substeps for time step `dt_s` and contact softness
/// frequency `contact_frequency_hz`: `configured`, or the fewest that sample the
/// contacts at least twice per period (`dem::MAX_SUBSTEP_CONTACT_PERIODS`): 3 at dt
/// 4e-4 s with the paper's smallest 4.5 mm spheres (3.5 kHz), 5 with 3 mm ones.
pub fn deck_substeps(dt_s: f64, contact_frequency_hz: f64, configured: Option<u32>) -> u32 {
    configured.unwrap_or_else(|| crate::dem::substeps_resolving(dt_s, contact_frequency_hz) as u32)
}

/// Gap between the floating frame's top face and the panel in the scene, m.
const DECK_CLEARANCE_M: f64 = 0.05;
/// Screening samples per second (the passing-rate trace and `/screening`).
const SCREENING_RATE_HZ: f64 = 100.0;
/// How far below the deck a particle that passed is removed from the world, m.
const REMOVE_BELOW_M: f64 = 0.05;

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
    hooks: Option<crate::dem::PairwiseMaterials>,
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
    momentum_before: f64,
    /// Force of the deck on the main frame (one panel), N, to apply next step.
    pub force_main_n: f64,
    /// Force of the deck on the floating frame (one panel), N, to apply next step.
    pub force_floating_n: f64,
    /// Clamp reactions along x of the last step (one panel), N.
    pub clamp_force_x_n: (f64, f64),
    /// The deck's trace (at the testbed trace's decimation).
    pub trace: Trace,
    /// Recording channels (`/deck`, `/screening`), made on the first recorded step.
    channels: Option<(ScalarChannel, ScalarChannel)>,
    /// Steps between two screening samples.
    screening_every: u64,
}

/// The deck's force on the frames as the testbed's panel-element channel: a marker
/// entity carrying only an [`ElementForce`] (no [`KelvinVoigt`], so the element system
/// leaves it alone).
#[derive(Component)]
struct DeckElement;

/// Build the deck of `scenario` (its `panel_chain` and `particles`) into `tb` and add
/// the coupling systems to its schedule. The scenario's lumped panel element (k_ez,
/// c_dz) is removed: the chain replaces it. The deck lives in its own rapier world
/// with the particles' integration parameters (`dem::particle_integration_parameters`)
/// and [`deck_substeps`] substeps, its contact frequency scaled by
/// `testbed.deck_contact_frequency_scale`; the frames' world keeps the testbed's (one
/// substep, see the `machine` module docs for why).
pub fn install(tb: &mut Testbed, scenario: &Scenario) -> Result<(), TestbedError> {
    let Some(panel) = &scenario.panel_chain else {
        return Ok(());
    };
    let origin = scenario.origin();
    let invalid = |field: &str, value: f64, reason: &str| TestbedError::Invalid {
        file: origin.clone(),
        field: field.into(),
        value: format!("{value}"),
        reason: reason.into(),
    };
    let dt = tb.dt_s();
    if dt > MAX_DECK_DT_S * (1.0 + 1e-9) {
        return Err(invalid(
            "testbed.dt_s",
            dt,
            "a loaded machine was validated up to dt = 4e-4 s (the deck finds contacts \
             once per step); set testbed.dt_s=4e-4 or smaller",
        ));
    }
    let config = tb.config().clone();
    let (main, floating, float_pos) = {
        let world = tb.world_mut();
        let mut q = world.query::<(Entity, &FrameRole, &Kinematics)>();
        let mut main = None;
        let mut floating = None;
        for (e, role, k) in q.iter(world) {
            match role {
                FrameRole::MainFrame => main = Some((e, k.rest_m)),
                FrameRole::FloatingFrame => floating = Some((e, k.rest_m)),
                FrameRole::Ground => {}
            }
        }
        let (main, floating) = (main.expect("main frame"), floating.expect("floating frame"));
        (main.0, floating.0, floating.1)
    };
    let span = panel.mount_stretch * panel.length_m;
    let deck_origin = Vector::new(
        float_pos.x - 0.5 * span,
        float_pos.y + 0.5 * config.floating_frame_size_m[1] + DECK_CLEARANCE_M,
        float_pos.z,
    );
    let stroke = stroke_allowance_m(scenario);
    let particles = &scenario.particles;
    let mut deck_world = PhysicsWorld {
        gravity: Vector::new(0.0, -crate::testbed::GRAVITY_M_S2, 0.0),
        integration_parameters: crate::dem::particle_integration_parameters(
            dt,
            particles.min_radius_m(),
            DEFAULT_MAX_SPEED_M_S,
        ),
        ..Default::default()
    };
    let ip = &mut deck_world.integration_parameters;
    ip.contact_softness.natural_frequency *= config.deck_contact_frequency_scale;
    ip.static_contact_softness.natural_frequency *= config.deck_contact_frequency_scale;
    let f = ip.contact_softness.natural_frequency;
    let substeps = deck_substeps(dt, f, config.deck_solver_substeps);
    if dt / substeps as f64 * f > crate::dem::MAX_SUBSTEP_CONTACT_PERIODS * (1.0 + 1e-9) {
        let need = deck_substeps(dt, f, None);
        return Err(invalid(
            "testbed.deck_solver_substeps",
            substeps as f64,
            &format!(
                "the deck's substep dt/substeps = {:.3e} s samples its {f:.0} Hz contacts less \
                 than twice per period; set testbed.deck_solver_substeps={need} or more, or \
                 leave it unset",
                dt / substeps as f64
            ),
        ));
    }
    ip.num_solver_iterations = substeps as usize;
    let deck = PanelDeck::build(
        &mut deck_world,
        panel,
        particles,
        deck_origin,
        stroke,
        scenario.seed,
    )?;
    let radii: Vec<f64> = particles.size_classes.iter().map(|c| c.radius_m).collect();
    let screening = ScreeningCounter::new(
        &radii,
        deck.bed.classes(),
        particles.cut_size_m,
        [deck_origin.x, deck_origin.x + span],
    );
    let n = deck.bed.len();
    let every = tb.config().decimation(SCREENING_RATE_HZ, dt);
    let world = tb.world_mut();
    // The chain replaces the lumped panel element.
    let kv: Vec<Entity> = world
        .query_filtered::<Entity, (With<PanelElement>, With<KelvinVoigt>)>()
        .iter(world)
        .collect();
    for e in kv {
        world.despawn(e);
    }
    world.spawn((PanelElement, DeckElement, ElementForce::default()));
    world.insert_resource(DeckState {
        world: deck_world,
        hooks: deck.bed.hooks(),
        deck,
        copies: config.panel_chain_copies as f64,
        frames: (main, floating),
        alive: vec![true; n],
        screening,
        deck_bottom_y_m: deck_origin.y - 0.5 * panel.thickness_m,
        lost: 0,
        momentum_before: 0.0,
        force_main_n: 0.0,
        force_floating_n: 0.0,
        clamp_force_x_n: (0.0, 0.0),
        trace: Trace::new(&DECK_CHANNELS),
        channels: None,
        screening_every: every,
    });
    tb.schedule_mut().add_systems(
        (deck_frame_forces, deck_drive, deck_step)
            .chain()
            .after(systems::shear_spring_banks)
            .before(systems::physics_step),
    );
    tb.schedule_mut().add_systems(
        deck_sense
            .after(systems::physics_step)
            .before(systems::record),
    );
    tb.schedule_mut().add_systems(
        deck_record
            .after(systems::record)
            .before(systems::advance_clock),
    );
    Ok(())
}

/// The relative stroke of clamp B the end walls leave room for: the identification
/// rig's drive amplitude (`identify.amplitude_m`, 9.58 mm by default), so the loaded
/// machine's bed has the geometry of the bed that was identified. A larger x2 is
/// harmless: the panel slides under the end walls and never touches them.
fn stroke_allowance_m(scenario: &Scenario) -> f64 {
    scenario
        .identify
        .as_ref()
        .map(|i| i.amplitude_m)
        .unwrap_or_else(|| crate::panel::IdentifyConfig::default().amplitude_m)
}

fn apply_x(phys: &mut Physics, links: &Query<&BodyLink>, body: Entity, force_n: f64) {
    if let Ok(link) = links.get(body) {
        if let Some(rb) = phys.0.bodies.get_mut(link.0) {
            rb.add_force(Vector::new(force_n, 0.0, 0.0), false);
        }
    }
}

/// Apply the deck's forces of the previous step to the frames (× copies).
fn deck_frame_forces(
    deck: Res<DeckState>,
    mut phys: ResMut<Physics>,
    links: Query<&BodyLink>,
    mut element: Query<&mut ElementForce, With<DeckElement>>,
) {
    let (main, floating) = deck.frames;
    apply_x(&mut phys, &links, main, deck.copies * deck.force_main_n);
    apply_x(
        &mut phys,
        &links,
        floating,
        deck.copies * deck.force_floating_n,
    );
    // The panel channel's sign: the force resisting x2 (+F on main, −F on floating).
    for mut f in &mut element {
        f.0 = -deck.copies * deck.force_floating_n;
    }
}

/// Advance the deck's world by one step (from t_n to t_{n+1}, like the frames').
fn deck_step(mut deck: ResMut<DeckState>) {
    let deck = &mut *deck;
    match &deck.hooks {
        Some(h) => deck.world.step_with_events(h, &()),
        None => deck.world.step(),
    }
}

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
}

fn contents_momentum_x(deck: &DeckState) -> f64 {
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

/// Move clamps and walls with the frames, advance the panel's tension laws, and note
/// the contents' momentum before the step.
fn deck_drive(clock: Res<StepClock>, mut deck: ResMut<DeckState>, kin: Query<&Kinematics>) {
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
    for s in &deck.deck.chain.segments {
        let b = &mut world.bodies[*s];
        b.reset_forces(false);
        b.reset_torques(false);
    }
    deck.deck.chain.pre_step(world);
    deck.momentum_before = contents_momentum_x(deck);
}

/// Measure the deck's forces on the frames, count and remove screened or lost
/// particles, and stop on a non-finite state.
fn deck_sense(
    clock: Res<StepClock>,
    mut deck: ResMut<DeckState>,
    mut slot: NonSendMut<RecordingSlot>,
) {
    let deck = &mut *deck;
    let dt = clock.dt_s;
    let after = contents_momentum_x(deck);
    let world = &mut deck.world;
    let fa = deck.deck.chain.anchor_force_n(world, End::A).x;
    let fb = deck.deck.chain.anchor_force_n(world, End::B).x;
    deck.clamp_force_x_n = (fa, fb);
    let content_force = (after - deck.momentum_before) / dt;
    deck.force_floating_n = fb;
    deck.force_main_n = -content_force - fb;
    let t_next = clock.time_s() + dt;
    if !(after.is_finite() && fa.is_finite() && fb.is_finite()) && slot.error.is_none() {
        slot.error = Some(TestbedError::Diverged {
            body: "panel deck".into(),
            t_s: t_next,
            step: clock.step + 1,
        });
        return;
    }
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
            world.remove_body_with_colliders(h, true);
        }
    }
    if (clock.step + 1) % deck.screening_every == 0 {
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

/// Append the deck's sample of t_n to its trace, and log it, the screening counts and
/// the deck's scene entities to the recording.
fn deck_record(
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
    if clock.step % sink.every == 0 {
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
            .and_then(|d| {
                rec.add_scalars("/screening", "Screening", &units)
                    .map(|s| (d, s))
            });
        match made {
            Ok(c) => deck.channels = Some(c),
            Err(e) => {
                slot.error.get_or_insert(e.into());
                return;
            }
        }
    }
    let (deck_ch, screen_ch) = deck.channels.expect("made above");
    if rec.wants_numeric(clock.step) {
        r = rec.log_scalars(deck_ch, t, &sample);
    }
    if r.is_ok() && clock.step % deck.screening_every == 0 {
        let tr = deck.screening.trace();
        if !tr.is_empty() {
            let row: Vec<f64> = tr
                .channels
                .iter()
                .map(|c| c.values[c.values.len() - 1])
                .collect();
            r = rec.log_scalars(screen_ch, t, &row);
        }
    }
    if r.is_ok() && rec.wants_display(clock.step) {
        let entities = scene::deck_entities(&deck.deck, &deck.alive, &deck.world, t);
        r = rec.log_scene_entities(t, entities);
    }
    if let Err(e) = r {
        slot.error.get_or_insert(e.into());
    }
}

/// A finished (or stopped) run of the loaded machine.
#[derive(Debug, Clone)]
pub struct MachineRun {
    /// The frames' trace.
    pub trace: Trace,
    /// The deck's trace ([`DECK_CHANNELS`]).
    pub deck_trace: Trace,
    /// The screening counts.
    pub screening: ScreeningSummary,
    /// Whether every step ran.
    pub end: RunEnd,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Unset, the substeps are the fewest that sample the contact frequency at least
    /// twice per period (a step that is a whole multiple, up to rounding, needs no
    /// extra one); set, they are taken as given.
    #[test]
    fn deck_substeps_resolve_the_contacts() {
        let bound = crate::dem::MAX_SUBSTEP_CONTACT_PERIODS;
        for f in [3460.0, 5190.0, 1.0 / (2.0 * 1e-4)] {
            for dt in [5e-5, 1e-4, 2e-4, 2.5e-4, 3e-4, 4e-4] {
                let n = deck_substeps(dt, f, None);
                assert!(
                    dt / n as f64 * f <= bound * (1.0 + 1e-9),
                    "dt {dt:e}, f {f}"
                );
                if n > 1 {
                    assert!(
                        dt / (n - 1) as f64 * f > bound,
                        "dt {dt:e}, f {f}: fewer would do"
                    );
                }
            }
        }
        // At 5 kHz a 100 µs substep is exactly half a period: 4e-4 s needs 4, not 5.
        assert_eq!(deck_substeps(4e-4, 5000.0, None), 4);
        assert_eq!(deck_substeps(4e-4, 3460.0, None), 3);
        assert_eq!(deck_substeps(4e-4, 3460.0, Some(7)), 7);
    }
}
