//! Building the deck of panels into a testbed: validation, the deck's world (tilted
//! gravity, particle parameters, substeps), N panel chains, the walls, the feeder and
//! the ledger, and the systems in the testbed's schedule.

use bevy_ecs::prelude::*;
use rapier3d_f64::prelude::*;

use super::state::{SCREEN_CHANNELS, ScreenDeckState};
use super::systems;
use crate::dem::{DEFAULT_MAX_SPEED_M_S, MaterialTag};
use crate::panel::PanelChain;
use crate::panel::chain::{GROUP_PARTICLE, GROUP_WALL};
use crate::panel::deck::{BAFFLE_DEPTH_M, BAFFLE_GAP_M, END_WALL_GAP_M, WALL_THICKNESS_M};
use crate::scenario::{Scenario, ScreenConfig};
use crate::screen::{FeedBox, Feeder, Ledger};
use crate::testbed::components::{ElementForce, FrameRole, KelvinVoigt, Kinematics, PanelElement};
use crate::testbed::{StepSet, Testbed, TestbedError};
use crate::trace::Trace;

/// Gap between the floating frame's top face and the first panel in the scene, m.
const DECK_CLEARANCE_M: f64 = 0.05;
/// Samples of the deck's trace per second.
pub const SAMPLE_RATE_HZ: f64 = 50.0;
/// Room left between the back wall and the feed box for the main frame's stroke, m.
const FEED_BOX_CLEARANCE_M: f64 = 0.005;
/// Length along the deck of the crossbeam under each junction, m.
pub const CROSSBEAM_LENGTH_M: f64 = 0.01;
/// Gap between a crossbeam's downstream face and the clamp A behind it, m.
pub const CROSSBEAM_CLEARANCE_M: f64 = 0.002;
/// Gap between a crossbeam's top and the lower face of the panel above it, m (below
/// the smallest particle diameter).
pub const CROSSBEAM_GAP_M: f64 = 0.002;
/// How far a crossbeam reaches below the clamp line of the panel behind it, m.
pub const CROSSBEAM_DEPTH_M: f64 = 0.03;
/// Random packing fraction of a bed, for the bed depth from the solid volume.
pub const BED_PACKING_FRACTION: f64 = 0.6;

/// Where the deck's parts are, in the deck's world (x along the deck from the feed end,
/// y normal to it, z across), at rest.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DeckGeometry {
    /// Clamp A of each panel, m.
    pub origins_m: Vec<[f64; 3]>,
    /// Distance between a panel's clamps, m.
    pub span_m: f64,
    /// Distance along the deck between two panels' clamps A, m.
    pub pitch_m: f64,
    /// Panel width, m.
    pub width_m: f64,
    /// Panel thickness, m.
    pub thickness_m: f64,
    /// Deck length from clamp A of the first panel to clamp B of the last, m.
    pub length_m: f64,
    /// x of the discharge lip at rest (the last panel's clamp B): beyond the last
    /// panel's end a particle has left as oversize, m.
    pub discharge_x_m: f64,
    /// Inner face of the back wall, m.
    pub back_wall_x_m: f64,
    /// The feed box (particle centres), m.
    pub feed_box_m: [(f64, f64); 3],
    /// Deck inclination, rad.
    pub inclination_rad: f64,
    /// Centre line of the deck across its width (z), m.
    pub centre_z_m: f64,
    /// Lowest y of the walls' body (the baffles' lower edge), m.
    pub floor_y_m: f64,
}

impl DeckGeometry {
    /// The geometry of `screen` with `panel` as each panel, clamp A of the first panel
    /// at `origin`, for particles up to `r_max` in radius.
    pub fn new(
        screen: &ScreenConfig,
        panel: &crate::scenario::PanelChainConfig,
        origin: Vector,
        r_max: f64,
    ) -> Self {
        let span = panel.length_m * panel.mount_stretch;
        let pitch = span - screen.overlap_m;
        let n = screen.panels as usize;
        let origins_m: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                [
                    origin.x + i as f64 * pitch,
                    origin.y - i as f64 * screen.step_m,
                    origin.z,
                ]
            })
            .collect();
        let length = (n - 1) as f64 * pitch + span;
        let back = origin.x + END_WALL_GAP_M + WALL_THICKNESS_M;
        let top = origin.y + 0.5 * panel.thickness_m;
        let half_w = 0.5 * panel.width_m;
        let x_lo = back + FEED_BOX_CLEARANCE_M + r_max;
        let y_lo = top + screen.feed_box_drop_m + r_max;
        let feed_box_m = [
            (x_lo, (back + screen.feed_box_length_m - r_max).max(x_lo)),
            (
                y_lo,
                (top + screen.feed_box_drop_m + screen.feed_box_height_m - r_max).max(y_lo),
            ),
            (origin.z - half_w + r_max, origin.z + half_w - r_max),
        ];
        Self {
            span_m: span,
            pitch_m: pitch,
            width_m: panel.width_m,
            thickness_m: panel.thickness_m,
            length_m: length,
            discharge_x_m: origin.x + length,
            back_wall_x_m: back,
            feed_box_m,
            inclination_rad: screen.inclination_deg.to_radians(),
            centre_z_m: origin.z,
            floor_y_m: origins_m[n - 1][1] - BAFFLE_DEPTH_M,
            origins_m,
        }
    }

    /// Index of the panel whose span holds `x_m` (the lower one where two overlap),
    /// relative to the main frame's offset `offset_x_m`; `None` upstream of the first.
    pub fn panel_at(&self, x_m: f64) -> Option<usize> {
        let k = self.origins_m.partition_point(|o| o[0] <= x_m);
        k.checked_sub(1)
    }
}

/// Build the deck of `scenario` (its `screen`, `panel_chain` and `particles`
/// material) into `tb` and add its systems to the schedule. The scenario's lumped
/// panel element is removed (the chains replace it).
pub fn install(tb: &mut Testbed, scenario: &Scenario) -> Result<(), TestbedError> {
    let (Some(screen), Some(panel)) = (&scenario.screen, &scenario.panel_chain) else {
        return Ok(());
    };
    let origin_name = scenario.origin();
    let invalid = |field: &str, value: f64, reason: &str| {
        TestbedError::invalid(&origin_name, field, value, reason)
    };
    // On the 3D frames the deck's world has the machine's axes and gravity: its
    // inclination is the machine's.
    let gravity_3d = tb
        .world()
        .get_resource::<crate::testbed::resources::Frames3dState>()
        .map(|f3| f3.machine.gravity_m_s2);
    let alpha_3d = tb.config().frames_3d.deck_inclination_deg;
    if gravity_3d.is_some() && (screen.inclination_deg - alpha_3d).abs() > 1e-9 {
        return Err(invalid(
            "screen.inclination_deg",
            screen.inclination_deg,
            &format!(
                "on the 3D frames the deck is inclined by testbed.frames_3d.deck_inclination_deg \
                 = {alpha_3d}; set testbed.frames_3d.deck_inclination_deg={} (or \
                 screen.inclination_deg={alpha_3d})",
                screen.inclination_deg
            ),
        ));
    }
    let dt = tb.dt_s();
    if dt > crate::machine::MAX_DECK_DT_S * (1.0 + 1e-9) {
        return Err(invalid(
            "testbed.dt_s",
            dt,
            "a deck of panels was validated up to dt = 4e-4 s; set testbed.dt_s=4e-4 or smaller",
        ));
    }
    let classes = screen
        .feed
        .classes()
        .map_err(|e| invalid("screen.feed", f64::NAN, &e.to_string()))?;
    let r_min = classes
        .iter()
        .map(|c| 0.5 * c.diameter_m)
        .fold(f64::INFINITY, f64::min);
    let r_max = classes
        .iter()
        .map(|c| 0.5 * c.diameter_m)
        .fold(0.0, f64::max);
    let config = tb.config().clone();
    let (main, floating, float_pos) = {
        let world = tb.world_mut();
        let mut q = world.query::<(Entity, &FrameRole, &Kinematics)>();
        let (mut main, mut floating) = (None, None);
        for (e, role, k) in q.iter(world) {
            match role {
                FrameRole::MainFrame => main = Some(e),
                FrameRole::FloatingFrame => floating = Some((e, k.rest_m)),
                FrameRole::Ground => {}
            }
        }
        let (f, p) = floating.expect("floating frame");
        (main.expect("main frame"), f, p)
    };
    let span = panel.length_m * panel.mount_stretch;
    let n = screen.panels as usize;
    let length = (n - 1) as f64 * (span - screen.overlap_m) + span;
    let origin = Vector::new(
        float_pos.x - 0.5 * length,
        float_pos.y + 0.5 * config.floating_frame_size_m[1] + DECK_CLEARANCE_M,
        float_pos.z,
    );
    let geometry = DeckGeometry::new(screen, panel, origin, r_max);
    let g = crate::constants::GRAVITY_M_S2;
    let alpha = geometry.inclination_rad;
    let mut world = PhysicsWorld {
        gravity: gravity_3d.map_or(
            Vector::new(g * alpha.sin(), -g * alpha.cos(), 0.0),
            crate::machine::frames3d::gl,
        ),
        integration_parameters: crate::dem::particle_integration_parameters(
            dt,
            r_min,
            DEFAULT_MAX_SPEED_M_S,
        ),
        ..Default::default()
    };
    let ip = &mut world.integration_parameters;
    ip.contact_softness.natural_frequency *= config.deck_contact_frequency_scale;
    ip.static_contact_softness.natural_frequency *= config.deck_contact_frequency_scale;
    let f = ip.contact_softness.natural_frequency;
    let substeps = crate::machine::deck_substeps(dt, f, config.deck_solver_substeps);
    if dt / substeps as f64 * f > crate::dem::MAX_SUBSTEP_CONTACT_PERIODS * (1.0 + 1e-9) {
        let need = crate::machine::deck_substeps(dt, f, None);
        return Err(invalid(
            "testbed.deck_solver_substeps",
            substeps as f64,
            &format!(
                "the deck's substep samples its {f:.0} Hz contacts less than twice per \
                 period; set testbed.deck_solver_substeps={need} or more, or leave it unset"
            ),
        ));
    }
    ip.num_solver_iterations = substeps as usize;
    let table = scenario.particles.material_table();
    let mut chains = Vec::with_capacity(n);
    for o in &geometry.origins_m {
        let c = PanelChain::build(&mut world, panel, Vector::new(o[0], o[1], o[2]), &table)
            .map_err(|e| invalid("panel_chain", f64::NAN, &e.to_string()))?;
        chains.push(c);
    }
    let walls = build_walls(&mut world, &geometry, panel, &table, origin);
    let width = panel.width_m;
    let feeder = Feeder::new(
        FeedBox {
            range_m: geometry.feed_box_m,
            rate_kg_s: screen.feed_rate_kg_s(width),
            density_kg_m3: scenario.particles.density_kg_m3,
            attempts: screen.feed_attempts,
        },
        classes.clone(),
        scenario.seed,
    );
    let mut channels: Vec<(String, String)> = SCREEN_CHANNELS
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
    for i in 0..n {
        channels.push((format!("panel{i}_count"), "1".into()));
    }
    for i in 0..n {
        channels.push((format!("panel{i}_depth_m"), "m".into()));
    }
    let refs: Vec<(&str, &str)> = channels
        .iter()
        .map(|(a, b)| (a.as_str(), b.as_str()))
        .collect();
    let every = config.decimation(SAMPLE_RATE_HZ, dt);
    let copies = config.panel_chain_copies as f64;
    // The deck starts empty (the feed fills it): its static loads are the panels'.
    let frames_3d = match gravity_3d {
        Some(g3) => Some(crate::machine::frames3d::couple(
            tb, &chains, 0.0, origin, g3, copies,
        )?),
        None => None,
    };
    let world_ecs = tb.world_mut();
    let kv: Vec<Entity> = world_ecs
        .query_filtered::<Entity, (With<PanelElement>, With<KelvinVoigt>)>()
        .iter(world_ecs)
        .collect();
    for e in kv {
        world_ecs.despawn(e);
    }
    world_ecs.spawn((
        PanelElement,
        systems::ScreenElement,
        ElementForce::default(),
    ));
    world_ecs.insert_resource(ScreenDeckState {
        world,
        chains,
        walls,
        geometry,
        hooks: table.needs_hooks().then(|| crate::dem::PairwiseMaterials {
            table: table.clone(),
        }),
        table,
        feeder,
        ledger: Ledger::new(classes.len()),
        classes,
        bodies: Vec::new(),
        class_of: Vec::new(),
        mass_of: Vec::new(),
        out_kg: [0.0; 3],
        density_kg_m3: scenario.particles.density_kg_m3,
        feed_speed_m_s: screen.feed_speed_m_s,
        offset_main_m: 0.0,
        live: Vec::new(),
        lost: 0,
        frames: (main, floating),
        copies,
        gravity_x_m_s2: g * alpha.sin(),
        frames_3d,
        momentum_before: 0.0,
        last_step: Default::default(),
        force_main_n: 0.0,
        force_floating_n: 0.0,
        trace: Trace::new(&refs),
        sample_every: every,
        particle_steps: 0,
        channels: None,
        world_radius_m: crate::watchdog::particle_world_radius_m(
            crate::watchdog::frame_displacement_bound_m(config.main_frame_size_m) + length,
            DEFAULT_MAX_SPEED_M_S,
            g,
        ),
    });
    let schedule = tb.schedule_mut();
    schedule.add_systems(
        (
            systems::frame_forces,
            systems::feed,
            systems::drive,
            systems::step_deck,
        )
            .chain()
            .in_set(StepSet::Coupling),
    );
    schedule.add_systems(
        (systems::sense, systems::products)
            .chain()
            .in_set(StepSet::Sense),
    );
    schedule.add_systems(systems::record.in_set(StepSet::RecordAttached));
    Ok(())
}

/// The walls' kinematic body at `origin`: two baffles along the whole deck (from
/// [`BAFFLE_DEPTH_M`] below the lowest panel to `baffle_height_m` above the first), a
/// lid on them, a back wall across the width at the feed end, its lower edge
/// [`END_WALL_GAP_M`] above the first panel (whose clamp A is on the same frame, so it
/// needs no room for a stroke), and a crossbeam under each junction. The discharge
/// end is open.
fn build_walls(
    world: &mut PhysicsWorld,
    g: &DeckGeometry,
    panel: &crate::scenario::PanelChainConfig,
    table: &crate::dem::MaterialTable,
    origin: Vector,
) -> RigidBodyHandle {
    let walls = world.insert_body(RigidBodyBuilder::kinematic_position_based().translation(origin));
    let groups = InteractionGroups::new(GROUP_WALL, GROUP_PARTICLE, InteractionTestMode::And);
    let add = |world: &mut PhysicsWorld, c: ColliderBuilder, i: u64| {
        let c = table
            .collider(c, MaterialTag::Baffle, i)
            .density(0.0)
            .collision_groups(groups);
        world.insert_collider(c, Some(walls));
    };
    let top = panel.baffle_height_m;
    let bottom = g.floor_y_m - origin.y;
    let half_w = 0.5 * g.width_m;
    let x0 = -WALL_THICKNESS_M;
    let x1 = g.length_m + panel.end_wall_stroke_m + 2.0 * WALL_THICKNESS_M;
    let half = Vector::new(
        0.5 * (x1 - x0),
        0.5 * (top - bottom),
        0.5 * WALL_THICKNESS_M,
    );
    for (i, side) in [-1.0, 1.0].into_iter().enumerate() {
        let at = Vector::new(
            0.5 * (x0 + x1),
            0.5 * (top + bottom),
            side * (half_w + BAFFLE_GAP_M + half.z),
        );
        add(
            world,
            ColliderBuilder::cuboid(half.x, half.y, half.z).translation(at),
            i as u64,
        );
    }
    let y0 = 0.5 * g.thickness_m + END_WALL_GAP_M;
    let back = Vector::new(
        0.5 * WALL_THICKNESS_M,
        0.5 * (top - y0),
        half_w + BAFFLE_GAP_M,
    );
    let at = Vector::new(g.back_wall_x_m - origin.x - back.x, 0.5 * (top + y0), 0.0);
    add(
        world,
        ColliderBuilder::cuboid(back.x, back.y, back.z).translation(at),
        2,
    );
    // The lid: a flipping panel throws fines higher than the baffles.
    let lid = Vector::new(
        half.x,
        0.5 * WALL_THICKNESS_M,
        half_w + BAFFLE_GAP_M + 2.0 * half.z,
    );
    let at = Vector::new(0.5 * (x0 + x1), top + lid.y, 0.0);
    add(
        world,
        ColliderBuilder::cuboid(lid.x, lid.y, lid.z).translation(at),
        3,
    );
    // The crossbeam under panel i's end, just upstream of panel i + 1's clamp A (on the
    // main frame, like that clamp): it closes the pocket between the two panels, so
    // nothing on panel i + 1 can travel upstream under panel i and fall off the deck.
    for (i, o) in g.origins_m.iter().enumerate().skip(1) {
        let upper = g.origins_m[i - 1][1] - 0.5 * g.thickness_m - CROSSBEAM_GAP_M;
        let lower = o[1] - CROSSBEAM_DEPTH_M;
        let beam = Vector::new(
            0.5 * CROSSBEAM_LENGTH_M,
            0.5 * (upper - lower),
            half_w + BAFFLE_GAP_M,
        );
        let at = Vector::new(
            o[0] - origin.x - CROSSBEAM_CLEARANCE_M - beam.x,
            0.5 * (upper + lower) - origin.y,
            0.0,
        );
        add(
            world,
            ColliderBuilder::cuboid(beam.x, beam.y, beam.z).translation(at),
            3 + i as u64,
        );
    }
    walls
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panels_cascade_along_the_deck_and_the_lower_one_holds_the_overlap() {
        let screen = ScreenConfig {
            panels: 3,
            ..Default::default()
        };
        let panel = crate::scenario::PanelChainConfig::taut();
        let g = DeckGeometry::new(&screen, &panel, Vector::new(1.0, 2.0, 0.5), 0.006);
        let span = 0.328 * 1.04;
        assert!((g.pitch_m - (span - 0.02)).abs() < 1e-12);
        assert!((g.length_m - (2.0 * g.pitch_m + span)).abs() < 1e-12);
        assert!((g.origins_m[2][1] - (2.0 - 0.04)).abs() < 1e-12);
        // Panel 0's end overlaps panel 1's start: the lower panel (1) holds it.
        let x = g.origins_m[0][0] + span - 0.01;
        assert_eq!(g.panel_at(x), Some(1));
        assert_eq!(g.panel_at(g.origins_m[0][0] + 0.1), Some(0));
        assert_eq!(g.panel_at(0.9), None);
        // The feed box lies over the first panel, clear of the back wall.
        assert!(g.feed_box_m[0].0 > g.back_wall_x_m + 0.006);
        assert!(g.feed_box_m[0].1 < g.origins_m[1][0]);
        assert!(g.feed_box_m[1].0 > 2.0 + 0.002 + 0.006);
    }
}
