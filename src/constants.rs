//! Physical constants shared by every engine.

/// Gravitational acceleration, m/s², acting along −y in every world (engines, rigs,
/// DEM trays): standard gravity (9.80665) rounded to 9.81.
pub const GRAVITY_M_S2: f64 = 9.81;
