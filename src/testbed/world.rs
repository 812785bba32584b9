//! [`Testbed`]: the bevy_ecs world of the frames machine and its fixed schedule.

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::SingleThreadedExecutor;
use rapier3d_f64::prelude::{
    ColliderBuilder, IntegrationParameters, InteractionGroups, LockedAxes, MassProperties,
    PhysicsWorld, RigidBodyBuilder, RigidBodyHandle, Vector,
};

use super::components::*;
use super::recording::TestbedRecording;
use super::resources::{Physics, RecordingSlot, StepClock, TraceSink, WatchdogBounds};
use super::{TestbedConfig, TestbedError, systems};
use crate::channels;
use crate::engine::{RunEnd, RunOptions};
use crate::record::{Metadata, RecordingSummary};
use crate::scenario::Scenario;
use crate::spring::ShearSpring;
use crate::trace::Trace;

/// The 3D machine's topic: [`channels::FRAMES_3D`] and the traced points' channels,
/// at `numeric_rate_hz`.
pub const FRAMES_3D_TOPIC: &str = "/frames_3d";
/// The plot-unit copy of [`FRAMES_3D_TOPIC`] (mm, mrad), which the 3D layout plots.
pub const PLOT_3D_TOPIC: &str = "/plot_3d";
/// Gap between the ground slab's top and the main frame's bottom in the scene, m.
const GROUND_GAP_M: f64 = 0.4;
/// Most trace samples reserved up front (longer runs grow the trace as they go).
const MAX_RESERVED_SAMPLES: u64 = 1 << 22;
/// Thickness of the ground slab in the scene, m.
const GROUND_THICKNESS_M: f64 = 0.1;

/// The frames machine as a bevy_ecs world holding the rapier sets as resources:
/// ground, main frame and floating frame entities (rapier rigid bodies with the
/// scenario's masses and box inertia), and force-generator entities — exciter,
/// support springs (k1, c1), the shear-spring bank (the `spring` module) and the
/// panel Kelvin–Voigt element (k_ez, c_dz). [`step`](Self::step) runs the fixed
/// schedule once.
pub struct Testbed {
    world: World,
    schedule: Schedule,
    dt_s: f64,
    config: TestbedConfig,
    /// The scenario's `solver.duration_s`, what a run without a duration simulates.
    duration_s: f64,
}

fn locked_axes(x_only: bool) -> LockedAxes {
    if x_only {
        LockedAxes::TRANSLATION_LOCKED_Y
            | LockedAxes::TRANSLATION_LOCKED_Z
            | LockedAxes::ROTATION_LOCKED
    } else {
        LockedAxes::empty()
    }
}

fn spawn_body(
    world: &mut World,
    role: FrameRole,
    body: RigidBodyBuilder,
    size_m: [f64; 3],
    mass_kg: Option<f64>,
) -> Entity {
    let half = Vector::new(size_m[0], size_m[1], size_m[2]) * 0.5;
    let mut collider =
        ColliderBuilder::cuboid(half.x, half.y, half.z).collision_groups(InteractionGroups::none());
    collider = match mass_kg {
        Some(m) => collider.mass(m),
        None => collider.density(0.0),
    };
    insert_frame(world, role, body, collider, size_m)
}

/// Spawn frame `i` of the 3D machine at its static equilibrium: free in six degrees
/// of freedom, with its mass, centre of mass and principal inertia.
fn spawn_body_3d(
    world: &mut World,
    role: FrameRole,
    m3: &super::machine3d::Machine3d,
    i: usize,
    size_m: [f64; 3],
) -> Entity {
    let f = &m3.frames[i];
    let eq = &m3.equilibrium[i];
    let local_com = f.com_m - f.box_centre_m;
    let origin = eq.com_m - eq.rotation * local_com;
    let q = eq.rotation.scaled_axis();
    let half = Vector::new(size_m[0], size_m[1], size_m[2]) * 0.5;
    let collider = ColliderBuilder::cuboid(half.x, half.y, half.z)
        .collision_groups(InteractionGroups::none())
        .mass_properties(MassProperties::new(
            Vector::new(local_com.x, local_com.y, local_com.z),
            f.mass_kg,
            Vector::new(f.inertia_kg_m2[0], f.inertia_kg_m2[1], f.inertia_kg_m2[2]),
        ));
    let body = RigidBodyBuilder::dynamic()
        .translation(Vector::new(origin.x, origin.y, origin.z))
        .rotation(Vector::new(q.x, q.y, q.z))
        .can_sleep(false);
    insert_frame(world, role, body, collider, size_m)
}

/// The support and panel elements' x forces at `m3`'s equilibrium, N.
fn static_x_forces(m3: &super::machine3d::Machine3d) -> (f64, f64) {
    let eq = m3.forces(&m3.equilibrium, 0.0, &vec![0.0; m3.shear_count()]);
    let mut static_x = (0.0, 0.0);
    for (e, on_b) in m3.elements.iter().zip(&eq.element_on_b_n) {
        match e.kind {
            super::machine3d::ElementKind::Support => static_x.0 -= on_b.x,
            super::machine3d::ElementKind::Panel => static_x.1 -= on_b.x,
            super::machine3d::ElementKind::Shear(_) => {}
        }
    }
    static_x
}

/// Insert a frame's rapier body and collider into the world's physics and spawn its
/// entity, at rest where the body was built.
fn insert_frame(
    world: &mut World,
    role: FrameRole,
    body: RigidBodyBuilder,
    collider: ColliderBuilder,
    size_m: [f64; 3],
) -> Entity {
    let mut phys = world.resource_mut::<Physics>();
    let (handle, _) = phys.0.insert(body, collider);
    let rb = &phys.0.bodies[handle];
    let p = rb.translation();
    let kin = Kinematics {
        rest_m: p,
        x_m: 0.0,
        v_m_s: 0.0,
        position_m: p,
        rotation: *rb.rotation(),
    };
    world
        .spawn((
            role,
            BodyLink(handle),
            BoxGeometry { size_m },
            kin,
            Measured(kin),
        ))
        .id()
}

impl Testbed {
    /// Build the world of `scenario` with its `testbed` settings.
    pub fn new(scenario: &Scenario) -> Result<Self, TestbedError> {
        Self::with_config(scenario, &scenario.testbed)
    }

    /// Build the world of `scenario` with explicit testbed settings `config`.
    pub fn with_config(scenario: &Scenario, config: &TestbedConfig) -> Result<Self, TestbedError> {
        let m = &scenario.machine;
        let omega = m.exciter.omega_rad_s;
        let origin = scenario.origin();
        config.validate(omega, &|field: &str, value: f64, reason: &str| {
            TestbedError::invalid(&origin, field, value, reason)
        })?;
        let dt = config.dt_s(omega);
        let integration_parameters = IntegrationParameters {
            dt,
            length_unit: config.length_unit_m,
            num_solver_iterations: config.solver_iterations as usize,
            ..Default::default()
        };
        let pw = PhysicsWorld {
            // Normal to the deck: with `x_only` the y translation is locked and gravity
            // does no work on the x dynamics.
            gravity: Vector::new(0.0, -crate::constants::GRAVITY_M_S2, 0.0),
            integration_parameters,
            ..Default::default()
        };

        let mut world = World::new();
        world.insert_resource(Physics(pw));
        world.insert_resource(StepClock { step: 0, dt_s: dt });
        world.insert_resource(WatchdogBounds {
            frame_displacement_m: crate::watchdog::frame_displacement_bound_m(
                config.main_frame_size_m,
            ),
        });
        let machine_3d = if config.x_only {
            None
        } else {
            Some(
                super::machine3d::Machine3d::new(scenario).map_err(|e| TestbedError::Invalid {
                    file: origin.clone(),
                    field: e.field,
                    value: e.value,
                    reason: e.reason,
                })?,
            )
        };
        let trace = match &machine_3d {
            None => Trace::new(&channels::ALL),
            Some(m3) => {
                let names: Vec<&str> = m3.points.iter().map(|p| p.name.as_str()).collect();
                let list = channels::frames_3d(&names);
                let refs: Vec<(&str, &str)> =
                    list.iter().map(|(n, u)| (n.as_str(), u.as_str())).collect();
                Trace::new(&refs)
            }
        };
        world.insert_resource(TraceSink {
            trace,
            every: config.trace_decimation(omega),
        });
        world.insert_non_send(RecordingSlot::default());

        let axes = locked_axes(config.x_only);
        let main_size = config.main_frame_size_m;
        let ground_size = [main_size[0] * 1.3, GROUND_THICKNESS_M, main_size[2] * 1.3];
        let ground_y = -0.5 * main_size[1] - GROUND_GAP_M - 0.5 * GROUND_THICKNESS_M;
        let ground = spawn_body(
            &mut world,
            FrameRole::Ground,
            RigidBodyBuilder::fixed().translation(Vector::new(0.0, ground_y, 0.0)),
            ground_size,
            None,
        );
        if let Some(m3) = machine_3d {
            let main = spawn_body_3d(&mut world, FrameRole::MainFrame, &m3, 0, main_size);
            let floating = spawn_body_3d(
                &mut world,
                FrameRole::FloatingFrame,
                &m3,
                1,
                config.floating_frame_size_m,
            );
            let _ = ground;
            let handles = [main, floating].map(|e| world.get::<BodyLink>(e).expect("a body").0);
            let params = crate::engine::spring_params(&m.shear_springs);
            let springs = (0..m3.shear_count())
                .map(|_| ShearSpring::new(&params, dt, scenario.period_s()))
                .collect::<Result<Vec<_>, _>>()?;
            let static_x = static_x_forces(&m3);
            world.resource_mut::<Physics>().0.gravity =
                Vector::new(m3.gravity_m_s2.x, m3.gravity_m_s2.y, m3.gravity_m_s2.z);
            world.insert_resource(super::resources::Frames3dState {
                origin: origin.clone(),
                machine: m3,
                handles,
                springs,
                forces: [0.0; 7],
                extra: Vec::new(),
                static_x_n: static_x,
                deflections: Vec::new(),
                rss: Vec::new(),
            });
            let schedule = Self::schedule(true);
            return Ok(Self {
                world,
                schedule,
                dt_s: dt,
                config: config.clone(),
                duration_s: scenario.solver.duration_s,
            });
        }
        let dynamic = |at: Vector| {
            RigidBodyBuilder::dynamic()
                .translation(at)
                .locked_axes(axes)
                .can_sleep(false)
        };
        let main = spawn_body(
            &mut world,
            FrameRole::MainFrame,
            dynamic(Vector::ZERO),
            main_size,
            Some(m.main_frame.mass_kg),
        );
        let o = config.floating_frame_offset_m;
        let floating = spawn_body(
            &mut world,
            FrameRole::FloatingFrame,
            dynamic(Vector::new(o[0], o[1], o[2])),
            config.floating_frame_size_m,
            Some(m.floating_frame.mass_kg),
        );

        world.spawn((
            Exciter {
                body: main,
                force_amplitude_n: m.exciter.force_amplitude_n(),
                omega_rad_s: omega,
            },
            ElementForce::default(),
        ));
        world.spawn((
            SupportSpring,
            KelvinVoigt {
                stiffness_n_per_m: m.support.stiffness_n_per_m,
                damping_n_s_per_m: m.support.damping_n_s_per_m,
            },
            BodyPair { a: ground, b: main },
            ElementForce::default(),
        ));
        let pair = BodyPair {
            a: main,
            b: floating,
        };
        world.spawn((
            ShearSpringBank {
                spring: ShearSpring::new(
                    &crate::engine::spring_params(&m.shear_springs),
                    dt,
                    scenario.period_s(),
                )?,
                count: m.shear_springs.count,
                force: Default::default(),
            },
            pair,
            ElementForce::default(),
        ));
        if m.panel.enabled {
            world.spawn((
                PanelElement,
                KelvinVoigt {
                    stiffness_n_per_m: m.panel.stiffness_n_per_m,
                    damping_n_s_per_m: m.panel.damping_n_s_per_m,
                },
                pair,
                ElementForce::default(),
            ));
        }

        let schedule = Self::schedule(false);
        Ok(Self {
            world,
            schedule,
            dt_s: dt,
            config: config.clone(),
            duration_s: scenario.solver.duration_s,
        })
    }

    /// The step schedule; `frames_3d` adds the 3D machine's force system.
    fn schedule(frames_3d: bool) -> Schedule {
        let mut schedule = Schedule::default();
        schedule.set_executor(SingleThreadedExecutor::new());
        use systems::StepSet;
        schedule.configure_sets(
            (
                StepSet::Forces,
                StepSet::Coupling,
                StepSet::Physics,
                StepSet::Sense,
                StepSet::Record,
                StepSet::RecordAttached,
                StepSet::Advance,
            )
                .chain(),
        );
        schedule.add_systems(
            (
                systems::clear_forces,
                systems::exciters,
                systems::kelvin_voigt_elements,
                systems::shear_spring_banks,
            )
                .chain()
                .in_set(StepSet::Forces),
        );
        schedule.add_systems((
            systems::physics_step.in_set(StepSet::Physics),
            systems::sensors.in_set(StepSet::Sense),
            systems::record.in_set(StepSet::Record),
            systems::advance_clock.in_set(StepSet::Advance),
        ));
        if frames_3d {
            schedule.add_systems(
                systems::frames_3d_forces
                    .after(systems::clear_forces)
                    .in_set(StepSet::Forces),
            );
        }
        schedule
    }

    /// With the 3D frames, before the first step: replace the machine by the one `f`
    /// makes of it (a loaded deck's: its weight in the static equilibrium, the panel
    /// element removed) and put both frames at rest at its equilibrium.
    pub fn remake_machine_3d(
        &mut self,
        f: impl FnOnce(
            super::machine3d::Machine3d,
        ) -> Result<super::machine3d::Machine3d, super::machine3d::Machine3dError>,
    ) -> Result<(), TestbedError> {
        let origin = self
            .world
            .resource::<super::resources::Frames3dState>()
            .origin
            .clone();
        let mut st = self
            .world
            .remove_resource::<super::resources::Frames3dState>()
            .expect("the 3D frames");
        let m3 = f(st.machine).map_err(|e| TestbedError::Invalid {
            file: origin,
            field: e.field,
            value: e.value,
            reason: e.reason,
        })?;
        st.static_x_n = static_x_forces(&m3);
        let mut moved = Vec::new();
        {
            let phys = &mut self.world.resource_mut::<Physics>().0;
            for (i, h) in st.handles.iter().enumerate() {
                let fr = &m3.frames[i];
                let eq = &m3.equilibrium[i];
                let local_com = fr.com_m - fr.box_centre_m;
                let o = eq.com_m - eq.rotation * local_com;
                let q = eq.rotation.quaternion();
                let rb = &mut phys.bodies[*h];
                rb.set_position(
                    rapier3d_f64::prelude::Pose::from_parts(
                        Vector::new(o.x, o.y, o.z),
                        rapier3d_f64::prelude::Rotation::from_xyzw(q.i, q.j, q.k, q.w),
                    ),
                    true,
                );
                rb.set_linvel(Vector::ZERO, true);
                rb.set_angvel(Vector::ZERO, true);
                moved.push((*h, rb.translation(), *rb.rotation()));
            }
        }
        let mut q = self
            .world
            .query::<(&BodyLink, &mut Kinematics, &mut Measured)>();
        for (link, mut k, mut m) in q.iter_mut(&mut self.world) {
            if let Some((_, p, r)) = moved.iter().find(|(h, _, _)| *h == link.0) {
                *k = Kinematics {
                    rest_m: *p,
                    x_m: 0.0,
                    v_m_s: 0.0,
                    position_m: *p,
                    rotation: *r,
                };
                m.0 = *k;
            }
        }
        st.machine = m3;
        self.world.insert_resource(st);
        Ok(())
    }

    /// The rapier time step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Steps completed.
    pub fn step_count(&self) -> u64 {
        self.world.resource::<StepClock>().step
    }

    /// Simulation time of the next step, s.
    pub fn time_s(&self) -> f64 {
        self.world.resource::<StepClock>().time_s()
    }

    /// The settings the world was built with.
    pub fn config(&self) -> &TestbedConfig {
        &self.config
    }

    /// The ECS world (for inspection in tests and tools).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Mutable access to the ECS world (for tools that add entities or systems' data).
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// The step schedule, for worlds that add systems to it (the loaded machine).
    pub fn schedule_mut(&mut self) -> &mut Schedule {
        &mut self.schedule
    }

    /// The rapier handle of the body with `role`.
    pub fn body_handle(&mut self, role: FrameRole) -> Option<RigidBodyHandle> {
        let mut q = self.world.query::<(&FrameRole, &BodyLink)>();
        q.iter(&self.world)
            .find(|(r, _)| **r == role)
            .map(|(_, l)| l.0)
    }

    /// The rapier world.
    pub fn physics(&self) -> &PhysicsWorld {
        &self.world.resource::<Physics>().0
    }

    /// Start recording to `path`: `/trace` and `/plot` at `numeric_rate_hz`, `/scene`
    /// and `/tf` at `display_rate_hz` (both from the testbed settings, on the time grid
    /// of [`RateGrid`](super::recording::RateGrid)).
    pub fn start_recording(
        &mut self,
        path: &std::path::Path,
        meta: &Metadata,
    ) -> Result<(), TestbedError> {
        let c = &self.config;
        let mut rec =
            TestbedRecording::create(path, meta, self.dt_s, c.numeric_rate_hz, c.display_rate_hz)?;
        let mut frames_3d = None;
        if let Some(f3) = self.world.get_resource::<super::resources::Frames3dState>() {
            let names: Vec<&str> = f3.machine.points.iter().map(|p| p.name.as_str()).collect();
            let list = channels::frames_3d(&names);
            let fields: Vec<(&str, &str)> = list[channels::ALL.len()..]
                .iter()
                .map(|(n, u)| (n.as_str(), u.as_str()))
                .collect();
            frames_3d = Some(rec.add_scalar_pair(
                (FRAMES_3D_TOPIC, "Frames3d"),
                (PLOT_3D_TOPIC, "Plot3d"),
                &fields,
            )?);
            rec.set_deck_inclination(c.frames_3d.deck_inclination_deg.to_radians());
        }
        let slot = &mut *self.world.non_send_mut::<RecordingSlot>();
        slot.recording = Some(rec);
        slot.frames_3d = frames_3d;
        Ok(())
    }

    /// Finish the recording, if one is open, and rename it into place.
    pub fn finish_recording(&mut self) -> Result<Option<RecordingSummary>, TestbedError> {
        self.finish_recording_with(None)
    }

    /// [`finish_recording`](Self::finish_recording), first writing the metadata record
    /// `end` (name, key/values), e.g. how the run ended.
    pub fn finish_recording_with(
        &mut self,
        end: Option<(&str, std::collections::BTreeMap<String, String>)>,
    ) -> Result<Option<RecordingSummary>, TestbedError> {
        match self.world.non_send_mut::<RecordingSlot>().recording.take() {
            Some(mut rec) => {
                if let Some((name, map)) = end {
                    rec.write_metadata(name, map)?;
                }
                Ok(Some(rec.finish()?))
            }
            None => Ok(None),
        }
    }

    /// Run the schedule once: forces at t_n, one rapier step, sample t_n.
    pub fn step(&mut self) -> Result<(), TestbedError> {
        self.schedule.run(&mut self.world);
        match self.world.non_send_mut::<RecordingSlot>().error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Steps a run under `options` makes (its duration, or the scenario's).
    pub fn steps_for(&self, options: &RunOptions) -> u64 {
        steps_for(options.duration_or(self.duration_s), self.dt_s)
    }

    /// Run for the options' duration (the scenario's `solver.duration_s` when unset),
    /// reporting progress to its observer, and stop early (cleanly, between steps)
    /// when its stop flag is raised ([`RunEnd::Interrupted`]) or the divergence
    /// watchdog finds a state that is not physical ([`RunEnd::Diverged`]); the trace
    /// and the recording are complete up to the last good step either way.
    pub fn run(&mut self, options: &mut RunOptions) -> Result<RunEnd, TestbedError> {
        let steps = self.steps_for(options);
        let sink = &mut *self.world.resource_mut::<TraceSink>();
        let samples = (steps / sink.every + 1).min(MAX_RESERVED_SAMPLES);
        sink.trace.reserve(samples as usize);
        let mut lp = options.step_loop(steps, self.dt_s);
        for i in 0..steps {
            if lp.stopped() {
                return Ok(RunEnd::Interrupted);
            }
            match self.step() {
                Ok(()) => {}
                Err(TestbedError::Diverged(d)) => return Ok(RunEnd::Diverged(d)),
                Err(e) => return Err(e),
            }
            lp.tick(i + 1);
        }
        Ok(RunEnd::Completed)
    }

    /// The trace so far (every `trace_decimation`-th step).
    pub fn trace(&self) -> &Trace {
        &self.world.resource::<TraceSink>().trace
    }

    /// Take the trace out, leaving an empty one.
    pub fn take_trace(&mut self) -> Trace {
        std::mem::take(&mut self.world.resource_mut::<TraceSink>().trace)
    }
}

/// A finished (or stopped) run of the frames testbed.
#[derive(Debug, Clone)]
pub struct TestbedRun {
    /// The frames' trace (at the scenario's `testbed.trace_samples_per_period`).
    pub trace: Trace,
    /// Whether every step ran.
    pub end: RunEnd,
}

impl TestbedRun {
    /// This run, or its divergence as [`TestbedError::Diverged`] if the watchdog
    /// ended it (for callers that analyse the trace).
    pub fn completed(self) -> Result<Self, TestbedError> {
        match self.end {
            RunEnd::Diverged(d) => Err(TestbedError::Diverged(d)),
            _ => Ok(self),
        }
    }
}

/// Run `scenario`'s frames world headless under `options`.
pub fn simulate(scenario: &Scenario, mut options: RunOptions) -> Result<TestbedRun, TestbedError> {
    let mut tb = Testbed::new(scenario)?;
    let end = tb.run(&mut options)?;
    Ok(TestbedRun {
        trace: tb.take_trace(),
        end,
    })
}

/// Number of steps of `dt_s` that cover `duration_s` (rounded to the nearest step).
pub fn steps_for(duration_s: f64, dt_s: f64) -> u64 {
    (duration_s / dt_s).round().max(0.0) as u64
}
