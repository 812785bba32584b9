//! ECS resources of the testbed: the rapier world, the step clock, the trace being
//! collected and the optional recording.
//!
//! bevy_ecs 0.20 stores resources as entities, so every query over bodies or elements
//! in [`super::systems`] filters by component (`With<…>` or a required component).

use bevy_ecs::prelude::*;
use rapier3d_f64::prelude::{PhysicsWorld, RigidBodyHandle};

use super::TestbedError;
use super::recording::TestbedRecording;
use crate::trace::Trace;

/// The rapier sets, pipeline and parameters.
#[derive(Resource)]
pub struct Physics(pub PhysicsWorld);

/// The integer step clock: t = step·dt, never accumulated, so t is exact to one
/// rounding at every step and two runs see identical times.
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct StepClock {
    /// Steps completed.
    pub step: u64,
    /// Time step, s.
    pub dt_s: f64,
}

impl StepClock {
    /// Time of the current step, s.
    pub fn time_s(&self) -> f64 {
        self.step as f64 * self.dt_s
    }
}

/// The divergence watchdog's bound on every frame's x displacement from rest, m
/// ([`crate::watchdog::frame_displacement_bound_m`]).
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct WatchdogBounds {
    /// Largest |x| of a frame, m.
    pub frame_displacement_m: f64,
}

/// The trace kept in memory: every `every`-th step's sample at t_n (the state and
/// the forces applied at t_n).
#[derive(Resource, Debug)]
pub struct TraceSink {
    /// The samples so far.
    pub trace: Trace,
    /// Steps between two samples (at least 1).
    pub every: u64,
}

/// The recording, when the run writes one, and the first error a system hit. A
/// non-send resource: the MCAP writer's compressor contexts are `Send` but not `Sync`
/// (the schedule is single-threaded anyway).
#[derive(Default)]
pub struct RecordingSlot {
    /// The open recording.
    pub recording: Option<TestbedRecording>,
    /// The first error of a system (recording or divergence); the run stops on it.
    pub error: Option<TestbedError>,
    /// The 3D machine's `/frames_3d` topic and its plot-unit copy `/plot_3d`, when the
    /// run records them.
    pub frames_3d: Option<crate::record::TraceTopics>,
}

/// The 3D machine (`testbed.x_only: false`): its model, the frames' rapier bodies, one
/// RSS per shear spring, and what the step's forces were (for the trace).
#[derive(Resource, Debug)]
pub struct Frames3dState {
    /// The world file's name (for errors).
    pub origin: String,
    /// The machine and its static equilibrium.
    pub machine: super::machine3d::Machine3d,
    /// Main and floating frame bodies.
    pub handles: [RigidBodyHandle; 2],
    /// One spring per shear spring, in element order.
    pub springs: Vec<crate::spring::ShearSpring>,
    /// The step's channel values of [`crate::channels::ALL`] that are forces and x0
    /// (exciter, RSS elastic, friction, viscous, panel, support, x0), about the
    /// static equilibrium.
    pub forces: [f64; 7],
    /// The step's [`crate::channels::FRAMES_3D`] and point channels.
    pub extra: Vec<f64>,
    /// The support and panel elements' x forces at the equilibrium (subtracted).
    pub static_x_n: (f64, f64),
    /// Scratch: the shear springs' dynamic deflections of the step, m.
    pub deflections: Vec<f64>,
    /// Scratch: their RSS forces, N.
    pub rss: Vec<f64>,
}
