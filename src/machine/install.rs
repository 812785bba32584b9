//! Building a loaded deck into a testbed: validation of its stepping, the deck's own
//! rapier world, the panel chain and particles, and the coupling systems in the
//! testbed's schedule.

use bevy_ecs::prelude::*;
use rapier3d_f64::prelude::{PhysicsWorld, Vector};

use super::state::{DECK_CHANNELS, DeckElement, DeckState};
use super::{coupling, recording, screening};
use crate::dem::{DEFAULT_MAX_SPEED_M_S, ScreeningCounter};
use crate::panel::deck::PanelDeck;
use crate::scenario::Scenario;
use crate::testbed::components::{ElementForce, FrameRole, KelvinVoigt, Kinematics, PanelElement};
use crate::testbed::resources::Frames3dState;
use crate::testbed::{StepSet, Testbed, TestbedError};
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
    if scenario.screen.is_some() {
        // A deck of panels (`crate::screen_deck`) copies the panel; it is not one.
        return Ok(());
    }
    let origin = scenario.origin();
    let invalid = |field: &str, value: f64, reason: &str| {
        TestbedError::invalid(&origin, field, value, reason)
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
    let stroke = panel.end_wall_stroke_m;
    let particles = &scenario.particles;
    // On the 3D frames the deck's world has the machine's axes and its gravity,
    // g·(sin α, −cos α, 0) on a deck inclined by α; on the x-only frames the deck is
    // level.
    let gravity_3d = tb
        .world()
        .get_resource::<Frames3dState>()
        .map(|f3| f3.machine.gravity_m_s2);
    let gravity = gravity_3d.map_or(
        Vector::new(0.0, -crate::constants::GRAVITY_M_S2, 0.0),
        super::frames3d::gl,
    );
    let mut deck_world = PhysicsWorld {
        gravity,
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
    // Our own pairs solve at least the deck's substeps (their step then resolves the
    // contacts as rapier's does; the tray's default of two is too coarse at 4e-4 s).
    let own_pairs = if particles.pair_contacts == crate::scenario::PairContacts::Own {
        let mut s = particles.own_pairs;
        s.substeps = s.substeps.max(substeps as usize);
        Some(crate::dem::OwnPairs::on_panel_deck(&mut deck_world, &deck.bed)?.with_settings(s))
    } else {
        None
    };
    let copies = config.panel_chain_copies as f64;
    let frames_3d = match gravity_3d {
        Some(g) => Some(super::frames3d::couple(
            tb,
            std::slice::from_ref(&deck.chain),
            deck.particle_mass_kg,
            deck.origin_m,
            g,
            copies,
        )?),
        None => None,
    };
    let every = tb.config().decimation(SCREENING_RATE_HZ, dt);
    let world = tb.world_mut();
    // The chain replaces the lumped panel element.
    // (On the 3D frames the machine's own panel element went in `frames3d::couple`.)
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
        own_pairs,
        deck,
        copies,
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
        world_radius_m: crate::watchdog::particle_world_radius_m(
            crate::watchdog::frame_displacement_bound_m(config.main_frame_size_m),
            DEFAULT_MAX_SPEED_M_S,
            crate::constants::GRAVITY_M_S2,
        ),
        frames_3d,
    });
    let schedule = tb.schedule_mut();
    schedule.add_systems(
        (
            coupling::deck_frame_forces,
            coupling::deck_drive,
            coupling::deck_step,
        )
            .chain()
            .in_set(StepSet::Coupling),
    );
    schedule.add_systems(
        (coupling::deck_sense, screening::deck_screen)
            .chain()
            .in_set(StepSet::Sense),
    );
    schedule.add_systems(recording::deck_record.in_set(StepSet::RecordAttached));
    Ok(())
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
