//! Reductions of a [`crate::trace::Trace`], whichever engine produced it: per-cycle
//! amplitudes ([`cycles`]), motion complexity ([`complexity`]), the machine's steady
//! state built from both ([`steady`], used by every engine and command) and hysteresis
//! loops (Eqs. 10–12, [`hysteresis`]).

pub mod complexity;
pub mod cycles;
pub mod hysteresis;
pub mod steady;

pub use complexity::{Motion, MotionClass};
pub use cycles::{CycleAmplitudes, SteadyWindow};
pub use hysteresis::HysteresisSummary;
pub use steady::{SteadySettings, SteadyState, steady_state};
