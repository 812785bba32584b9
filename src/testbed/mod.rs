//! The multibody testbed: the machine's frames as rapier3d rigid bodies in a bevy_ecs
//! world, driven by explicit force generators, recorded to MCAP for Foxglove.
//!
//! Owns the world (entities, components, resources), the fixed schedule, the sensors
//! and the recording of a run. It must not re-implement element physics: the shear
//! springs are [`crate::spring::ShearSpring`], the same code the lumped model uses.
//!
//! ## The world and Eq. 18
//! Ground (fixed), main frame (m1) and floating frame (m2) are rapier rigid bodies
//! with box colliders that carry their mass and inertia and collide with nothing.
//! Force generators act along x:
//! - exciter on the main frame: F0·cos(ωt), F0 = m·r·ω²;
//! - support springs, ground to main frame: k1·x1 + c1·ẋ1;
//! - the shear-spring bank and the panel element, main to floating frame, on the
//!   relative displacement x2 = x_floating − x1 (Eq. 18's x2 is relative, so the
//!   floating frame's absolute displacement is x1 + x2): F = 24·F_spring(x2) +
//!   k_ez·x2 + c_dz·ẋ2, +F on the main frame and −F on the floating frame.
//!
//! With `x_only` (`LockedAxes`: no y, z translation, no rotation) the bodies obey
//! (m1+m2)ẍ1 + m2ẍ2 + c1ẋ1 + k1x1 = F0 cos ωt and m2(ẍ1+ẍ2) + F = 0: exactly Eq. 18.
//!
//! ## Three dimensions
//! With `x_only: false` both frames are free in six degrees of freedom and the
//! force generators above are replaced by one system, `frames_3d_forces`: every
//! element at its mount points (supports, one RSS per shear spring, the panel
//! element), the exciter along its direction through its point, gravity on the
//! inclined deck; the frames start at the static equilibrium [`machine3d`] solves
//! (docs/machine_3d.md). A loaded deck (`crate::machine`, `crate::screen_deck`) puts
//! its static loads into that equilibrium ([`Testbed::remake_machine_3d`]) and drives
//! its parts with the frames' full poses.
//!
//! ## Integration
//! rapier3d-f64 0.36 (the f64 build of rapier 0.36): the support springs are stiff
//! (k1 = 3.6e6 N/m) while x1 is a fraction of a millimetre, and the comparison with
//! the lumped model is held to 1 % and 2°; f32's 7 digits would put round-off of
//! forces of 10⁴ N differences at the 1e-3 level over 10⁵ steps. Forces are applied
//! explicitly each step (`reset_forces` + `reset_torques`, then `add_force`), which
//! rapier integrates with symplectic Euler; dt is chosen per period
//! ([`TestbedConfig::steps_per_period`]) so dt·√(k/m) stays below 0.01, and the
//! convergence in dt is tested. The implicit `SpringJoint` is not used: it adds
//! numerical damping where damping is a model parameter. Sleeping is off, rapier's
//! `parallel` feature is not enabled, and the schedule runs single-threaded, so runs
//! are bitwise deterministic.
//!
//! ## Schedule
//! `clear_forces → exciters → kelvin_voigt_elements → shear_spring_banks →
//! physics_step → sensors → record → advance_clock`, in the chained phases of
//! [`StepSet`] (attached worlds, such as the loaded machine's deck, add their systems
//! to a phase), driven by an integer step clock (t = step·dt; there is no
//! `FixedUpdate` without bevy_app).
//!
//! ## References
//! - Eq. 18 and Table 3 of the paper (*Dynamic Analysis and Optimization of the
//!   Coupling System of Vibrating Flip-Flow Screen and Material Group*).
//! - Rapier user guide: <https://rapier.rs/docs/>

pub mod bench;
pub use crate::channels;
pub mod components;
mod error;
pub mod machine3d;
pub mod recording;
pub mod resources;
pub mod systems;
mod world;

pub use crate::engine::RunEnd;
pub use crate::scenario::{DEFAULT_STEPS_PER_PERIOD, MIN_TESTBED_STEPS_PER_PERIOD, TestbedConfig};
pub use bench::bench_figures;
pub use error::TestbedError;
pub use systems::StepSet;
pub use world::{FRAMES_3D_TOPIC, PLOT_3D_TOPIC, Testbed, TestbedRun, simulate, steps_for};
