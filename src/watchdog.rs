//! The divergence watchdog every engine runs between two steps.
//!
//! A run whose state stops making physical sense ends with
//! [`RunEnd::Diverged`](crate::engine::RunEnd::Diverged) and a [`Divergence`] naming
//! the time, the body and the quantity, instead of running on to a meaningless result
//! (or, with non-finite numbers, for ever). What is watched:
//!
//! - **non-finite state** (NaN, ±inf): every displacement, velocity and force the
//!   engine measures, in every engine;
//! - **frame displacements** (lumped model, testbed): beyond the main frame's longest
//!   side ([`frame_displacement_bound_m`]): a frame that moves by more than its own
//!   length has left the machine (a working screen moves by millimetres);
//! - **particles leaving the world** (loaded machine, identification rig, DEM tray):
//!   farther from the deck than the machine's size plus `v²/g` at the solver's
//!   velocity cap ([`particle_world_radius_m`]), which no particle under gravity and
//!   the cap can reach: only a blown-up contact throws one there.
//!
//! The outputs written so far stay readable: the engines stop between two steps, and
//! the commands finish their files and mark them incomplete.

use std::fmt;

/// Why and where a run was stopped by the watchdog.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Divergence {
    /// Simulated time of the offending state, s.
    pub time_s: f64,
    /// Step that produced it (1 = the first step).
    pub step: u64,
    /// The body, e.g. `main frame`, `particle 17`, `panel segment 3`.
    pub body: String,
    /// The quantity with its unit, e.g. `x displacement (m)`.
    pub quantity: String,
    /// Its value.
    pub value: f64,
    /// The largest magnitude accepted (`None`: the value is not finite).
    pub bound: Option<f64>,
    /// What to change, e.g. `reduce testbed.dt_s`.
    pub hint: String,
}

impl Divergence {
    /// A non-finite `quantity` of `body`.
    pub fn non_finite(time_s: f64, step: u64, body: &str, quantity: &str, value: f64) -> Self {
        Self {
            time_s,
            step,
            body: body.to_string(),
            quantity: quantity.to_string(),
            value,
            bound: None,
            hint: String::new(),
        }
    }

    /// `quantity` of `body` at `value`, beyond `bound`.
    pub fn beyond(
        time_s: f64,
        step: u64,
        body: &str,
        quantity: &str,
        value: f64,
        bound: f64,
    ) -> Self {
        Self {
            bound: Some(bound),
            ..Self::non_finite(time_s, step, body, quantity, value)
        }
    }

    /// The same with the advice `hint`.
    pub fn with_hint(mut self, hint: &str) -> Self {
        self.hint = hint.to_string();
        self
    }
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the run diverged at t = {:.6} s (step {}): {} {} = {:.4e}",
            self.time_s, self.step, self.body, self.quantity, self.value
        )?;
        match self.bound {
            Some(b) => write!(f, ", beyond the watchdog's bound of {b:e}")?,
            None => write!(f, ", not a finite number")?,
        }
        if !self.hint.is_empty() {
            write!(f, "; {}", self.hint)?;
        }
        Ok(())
    }
}

impl std::error::Error for Divergence {}

/// Largest frame displacement accepted, m: the longest side of the main frame's box
/// (`testbed.main_frame_size_m`, 3.2 m by default).
pub fn frame_displacement_bound_m(main_frame_size_m: [f64; 3]) -> f64 {
    main_frame_size_m.iter().copied().fold(0.0, f64::max)
}

/// Farthest a particle may be from the deck's origin, m: the machine's size plus
/// `v²/g` at the velocity cap `max_speed_m_s` (twice the height a particle thrown
/// straight up at the cap reaches).
pub fn particle_world_radius_m(machine_size_m: f64, max_speed_m_s: f64, gravity_m_s2: f64) -> f64 {
    machine_size_m + max_speed_m_s * max_speed_m_s / gravity_m_s2
}

/// Where bodies must stay: within `radius_m` of `origin_m`, unless below `floor_y_m`
/// (a particle that fell through an aperture or off the deck falls freely and is
/// counted as lost or passed, not diverged: below the floor only finiteness is
/// checked).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct World {
    /// Centre, m.
    pub origin_m: [f64; 3],
    /// Largest distance from the centre, m.
    pub radius_m: f64,
    /// Height below which a body is falling freely, m (−∞: none).
    pub floor_y_m: f64,
}

/// The first body among `positions` (index, centre in m) that is not finite or has
/// left `world`, as a divergence of `what` (e.g. `particle`) at `time_s`, `step`.
pub fn check_positions(
    positions: impl IntoIterator<Item = (usize, [f64; 3])>,
    world: &World,
    what: &str,
    time_s: f64,
    step: u64,
) -> Option<Divergence> {
    let (origin_m, radius_m) = (world.origin_m, world.radius_m);
    for (i, p) in positions {
        let d = [p[0] - origin_m[0], p[1] - origin_m[1], p[2] - origin_m[2]];
        let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        // The body's name only for a finding: formatting it for every body of every
        // step cost 2 % of a DEM step.
        let body = || format!("{what} {i}");
        if !r.is_finite() {
            return Some(Divergence::non_finite(
                time_s,
                step,
                &body(),
                "position (m)",
                r,
            ));
        }
        if r > radius_m && p[1] >= world.floor_y_m {
            return Some(Divergence::beyond(
                time_s,
                step,
                &body(),
                "distance from the deck (m)",
                r,
                radius_m,
            ));
        }
    }
    None
}

/// A divergence when `value` of `body` is not finite or (with `bound`) beyond it in
/// magnitude.
pub fn check_value(
    value: f64,
    bound: Option<f64>,
    body: &str,
    quantity: &str,
    time_s: f64,
    step: u64,
) -> Option<Divergence> {
    if !value.is_finite() {
        return Some(Divergence::non_finite(time_s, step, body, quantity, value));
    }
    match bound {
        Some(b) if value.abs() > b => {
            Some(Divergence::beyond(time_s, step, body, quantity, value, b))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_time_body_quantity_and_bound() {
        let d = Divergence::beyond(1.5, 42, "main frame", "x displacement (m)", 12.0, 3.2)
            .with_hint("reduce testbed.dt_s");
        let s = d.to_string();
        for part in [
            "t = 1.500000 s",
            "step 42",
            "main frame",
            "x displacement (m)",
            "1.2000e1",
            "3.2e0",
            "reduce testbed.dt_s",
        ] {
            assert!(s.contains(part), "{part} missing from {s}");
        }
        let n = Divergence::non_finite(0.0, 1, "particle 3", "position (m)", f64::NAN);
        assert!(n.to_string().contains("not a finite number"));
    }

    #[test]
    fn values_and_positions_are_checked() {
        assert!(check_value(1.0, Some(2.0), "b", "q", 0.0, 1).is_none());
        assert!(check_value(-2.5, Some(2.0), "b", "q", 0.0, 1).is_some());
        assert!(check_value(f64::INFINITY, None, "b", "q", 0.0, 1).is_some());
        assert!(check_value(1e300, None, "b", "q", 0.0, 1).is_none());
        let w = World {
            origin_m: [0.0; 3],
            radius_m: 2.0,
            floor_y_m: -1.0,
        };
        let ok = [(0, [0.0, 1.0, 0.0]), (1, [0.5, 0.0, 0.0])];
        assert!(check_positions(ok, &w, "particle", 0.0, 1).is_none());
        let far = [(0, [0.0, 1.0, 0.0]), (7, [0.0, 3.0, 0.0])];
        let d = check_positions(far, &w, "particle", 0.0, 1).unwrap();
        assert_eq!(d.body, "particle 7");
        // Falling freely below the floor: far, but not diverged.
        let falling = [(3, [0.0, -30.0, 0.0])];
        assert!(check_positions(falling, &w, "particle", 0.0, 1).is_none());
        let nan = [(2, [f64::NAN, 0.0, 0.0])];
        assert!(
            check_positions(nan, &w, "particle", 0.0, 1)
                .unwrap()
                .bound
                .is_none()
        );
    }

    #[test]
    fn bounds_follow_the_machine() {
        assert_eq!(frame_displacement_bound_m([3.2, 1.0, 2.2]), 3.2);
        let r = particle_world_radius_m(0.4, 15.0, 9.81);
        assert!((r - (0.4 + 225.0 / 9.81)).abs() < 1e-12);
    }
}
