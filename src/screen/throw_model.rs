//! The point-mass throw model of a vibrating conveyor deck: one particle on a rigid
//! deck inclined at α, vibrated linearly at angle β to the deck, with Coulomb friction
//! and plastic impact. Its mean transport velocity is the reference the DEM deck's
//! conveying is checked against; it shares no code with the DEM.
//!
//! Deck axes: x along the deck, positive down the slope (towards the discharge); y
//! normal to the deck, up. Gravity is (g sin α, −g cos α). The deck moves as
//! A sin(ωt)·(cos β, sin β). The particle is in one of three states:
//!
//! - **stuck**: it moves with the deck while the friction needed, |a_x,deck − g_x|,
//!   is within μ times the normal force per unit mass n = a_y,deck + g cos α;
//! - **sliding**: on the deck with a_x = g_x − μ n sign(u), u its velocity relative to
//!   the deck along x, until u reaches zero;
//! - **flying**: once n ≤ 0 it leaves the deck and moves under gravity alone, until
//!   it meets the deck again. The impact is plastic: the normal relative velocity
//!   vanishes, and the impulsive friction takes at most μ times the normal velocity
//!   change off |u|.
//!
//! Contact phases are stepped at a fixed fraction of the period; the lift-off and
//! landing instants are located by bisection on the gap, which is closed-form in flight.

use serde::Serialize;

use crate::constants::GRAVITY_M_S2;

/// A deck and its vibration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThrowDeck {
    /// Deck inclination α to the horizontal, rad (positive: descending along +x).
    pub inclination_rad: f64,
    /// Angle β of the vibration direction above the deck plane, rad.
    pub throw_angle_rad: f64,
    /// Vibration amplitude along that direction, zero-to-peak, m.
    pub amplitude_m: f64,
    /// Angular frequency ω, rad/s.
    pub omega_rad_s: f64,
    /// Coulomb friction coefficient μ between particle and deck.
    pub friction: f64,
}

/// What the throw model gives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Conveying {
    /// Mean velocity along the deck over the measured periods, m/s.
    pub mean_velocity_m_s: f64,
    /// Fraction of the measured time the particle is in flight.
    pub flight_fraction: f64,
    /// The throw number Γ_v = A ω² sin β / (g cos α): the particle leaves the deck
    /// each period when it exceeds 1.
    pub throw_number: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Stuck,
    Sliding,
    Flying,
}

impl ThrowDeck {
    fn gravity(&self) -> (f64, f64) {
        (
            GRAVITY_M_S2 * self.inclination_rad.sin(),
            -GRAVITY_M_S2 * self.inclination_rad.cos(),
        )
    }

    /// Deck position, velocity and acceleration along (x, y) at time `t`.
    fn deck(&self, t: f64) -> [(f64, f64); 3] {
        let (a, w) = (self.amplitude_m, self.omega_rad_s);
        let (c, s) = (self.throw_angle_rad.cos(), self.throw_angle_rad.sin());
        let (sin, cos) = (w * t).sin_cos();
        [
            (a * sin * c, a * sin * s),
            (a * w * cos * c, a * w * cos * s),
            (-a * w * w * sin * c, -a * w * w * sin * s),
        ]
    }

    /// Normal force per unit mass while on the deck, m/s².
    fn normal(&self, t: f64) -> f64 {
        self.deck(t)[2].1 - self.gravity().1
    }

    /// The throw number Γ_v.
    pub fn throw_number(&self) -> f64 {
        self.amplitude_m * self.omega_rad_s.powi(2) * self.throw_angle_rad.sin()
            / (GRAVITY_M_S2 * self.inclination_rad.cos())
    }

    /// Run the particle from rest on the deck for `settle_periods`, then measure its
    /// mean velocity over `periods`, at `steps_per_period` steps per period.
    pub fn convey(&self, settle_periods: u32, periods: u32, steps_per_period: u32) -> Conveying {
        let period = std::f64::consts::TAU / self.omega_rad_s;
        let dt = period / steps_per_period as f64;
        let (gx, gy) = self.gravity();
        let mu = self.friction;
        // Particle state: x, vx (absolute along the deck); on the deck y follows it.
        let (mut x, mut vx) = (0.0, 0.0);
        let mut phase = Phase::Stuck;
        // In flight: the lift-off time and state.
        let mut flight = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut t = 0.0;
        let t_start = settle_periods as f64 * period;
        let t_end = t_start + periods as f64 * period;
        let mut x_start = None;
        let mut flying_s = 0.0;
        let mut step = 0u64;
        while t < t_end {
            let t1 = (step + 1) as f64 * dt;
            step += 1;
            if x_start.is_none() && t >= t_start {
                x_start = Some(x);
            }
            match phase {
                Phase::Flying => {
                    let (t0, x0, vx0, y0, vy0) = flight;
                    let gap = |tt: f64| {
                        let tau = tt - t0;
                        y0 + vy0 * tau + 0.5 * gy * tau * tau - self.deck(tt)[0].1
                    };
                    let land = if gap(t1) < 0.0 {
                        Some(bisect(t, t1, |tt| gap(tt) >= 0.0))
                    } else {
                        None
                    };
                    let tl = land.unwrap_or(t1);
                    let tau = tl - t0;
                    x = x0 + vx0 * tau + 0.5 * gx * tau * tau;
                    vx = vx0 + gx * tau;
                    if tl > t_start {
                        flying_s += tl - t.max(t_start);
                    }
                    if land.is_some() {
                        // Plastic impact with impulsive friction.
                        let [_, (dvx, dvy), _] = self.deck(tl);
                        let vy = vy0 + gy * tau;
                        let dv_n = (dvy - vy).max(0.0);
                        let u = vx - dvx;
                        let u = u.signum() * (u.abs() - mu * dv_n).max(0.0);
                        vx = dvx + u;
                        phase = if u == 0.0 {
                            Phase::Stuck
                        } else {
                            Phase::Sliding
                        };
                        // The rest of the step on the deck, at its start state.
                        t = tl;
                        if self.normal(t) <= 0.0 {
                            flight = self.lift_off(t, x, vx);
                            phase = Phase::Flying;
                        }
                        // The rest of the step on the deck (a lift-off inside it is
                        // found at the next step, within one step).
                        if phase != Phase::Flying {
                            self.on_deck(&mut phase, &mut x, &mut vx, t, t1, mu);
                        }
                    }
                }
                Phase::Stuck | Phase::Sliding => {
                    if self.normal(t1) <= 0.0 {
                        // Lift-off inside this step: on the deck up to it, then fly.
                        let tl = bisect(t, t1, |tt| self.normal(tt) > 0.0);
                        self.on_deck(&mut phase, &mut x, &mut vx, t, tl, mu);
                        flight = self.lift_off(tl, x, vx);
                        phase = Phase::Flying;
                        let (t0, x0, vx0, _, _) = flight;
                        let tau = t1 - t0;
                        x = x0 + vx0 * tau + 0.5 * gx * tau * tau;
                        vx = vx0 + gx * tau;
                        if t1 > t_start {
                            flying_s += t1 - tl.max(t_start);
                        }
                    } else {
                        self.on_deck(&mut phase, &mut x, &mut vx, t, t1, mu);
                    }
                }
            }
            t = t1;
        }
        let measured = t - t_start;
        Conveying {
            mean_velocity_m_s: (x - x_start.unwrap_or(0.0)) / measured,
            flight_fraction: flying_s / measured,
            throw_number: self.throw_number(),
        }
    }

    /// The flight's start: time, x, vx, and the deck's y and y velocity.
    fn lift_off(&self, t: f64, x: f64, vx: f64) -> (f64, f64, f64, f64, f64) {
        let [(_, y), (_, vy), _] = self.deck(t);
        (t, x, vx, y, vy)
    }

    /// Advance a particle on the deck from `t0` to `t1` (no lift-off in between):
    /// stuck, it moves with the deck; sliding, semi-implicit Euler with the friction
    /// opposing the relative velocity, sticking when that velocity changes sign.
    fn on_deck(&self, phase: &mut Phase, x: &mut f64, vx: &mut f64, t0: f64, t1: f64, mu: f64) {
        let (gx, _) = self.gravity();
        let dt = t1 - t0;
        let tm = 0.5 * (t0 + t1);
        let n = self.normal(tm).max(0.0);
        let [(dx0, _), (dvx0, _), _] = self.deck(t0);
        let [(dx1, _), (dvx1, _), _] = self.deck(t1);
        let dax = self.deck(tm)[2].0;
        if *phase == Phase::Stuck {
            let needed = dax - gx;
            if needed.abs() <= mu * n {
                *x += dx1 - dx0;
                *vx = dvx1;
                return;
            }
            *phase = Phase::Sliding;
            // The slip starts in the direction gravity pulls relative to the deck.
            let s = (gx - dax).signum();
            *vx = dvx0 + s * f64::EPSILON * dvx0.abs().max(1.0);
        }
        let u0 = *vx - dvx0;
        let ax = gx - mu * n * u0.signum();
        let v1 = *vx + ax * dt;
        let u1 = v1 - dvx1;
        if u0 != 0.0 && u1.signum() != u0.signum() {
            // The relative velocity reaches zero in this step: stick at its end.
            *x += 0.5 * (*vx + dvx1) * dt;
            *vx = dvx1;
            *phase = Phase::Stuck;
        } else {
            *x += 0.5 * (*vx + v1) * dt;
            *vx = v1;
        }
    }
}

/// The last time in `[a, b]` where `inside` holds, given it holds at `a` and not at
/// `b` (60 halvings: to the double's resolution).
fn bisect(mut a: f64, mut b: f64, inside: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if inside(m) {
            a = m;
        } else {
            b = m;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deck(alpha_deg: f64, beta_deg: f64, amp_mm: f64, omega: f64, mu: f64) -> ThrowDeck {
        ThrowDeck {
            inclination_rad: alpha_deg.to_radians(),
            throw_angle_rad: beta_deg.to_radians(),
            amplitude_m: amp_mm * 1e-3,
            omega_rad_s: omega,
            friction: mu,
        }
    }

    #[test]
    fn vertical_vibration_of_a_level_deck_conveys_nothing() {
        let c = deck(0.0, 90.0, 4.0, 70.0, 0.5).convey(5, 20, 4000);
        assert!(c.throw_number > 1.0 && c.flight_fraction > 0.1, "{c:?}");
        assert!(c.mean_velocity_m_s.abs() < 1e-9, "{c:?}");
    }

    #[test]
    fn below_lift_off_with_high_friction_the_particle_rides_the_deck() {
        let d = deck(0.0, 30.0, 1.0, 70.0, 10.0);
        assert!(d.throw_number() < 1.0);
        let c = d.convey(5, 20, 4000);
        assert_eq!(c.flight_fraction, 0.0);
        assert!(c.mean_velocity_m_s.abs() < 1e-6, "{c:?}");
    }

    #[test]
    fn a_throw_converges_in_the_step() {
        let d = deck(5.0, 40.0, 3.0, 90.0, 0.6);
        let coarse = d.convey(10, 40, 2000).mean_velocity_m_s;
        let fine = d.convey(10, 40, 8000).mean_velocity_m_s;
        assert!(fine > 0.05, "conveys forward: {fine}");
        assert!((coarse - fine).abs() / fine < 2e-3, "{coarse} vs {fine}");
    }

    /// With friction high enough that the particle sticks at every landing and slides
    /// for no measurable time before lift-off (μ = 1e4: the friction capacity μn falls
    /// below the deck's x acceleration only within about 1 µs of lift-off; at μ = 50
    /// that slip is 0.2 ms and shifts the velocity by 0.5 %), on a level deck, each period is: lift-off where the normal force
    /// vanishes (sin ωt = 1/Γ), flight at the lift-off velocity, landing, riding the
    /// deck to the next lift-off. The mean velocity follows from the landing instant
    /// alone, found here by scanning the flight's gap on its own.
    #[test]
    fn sticking_throws_match_the_closed_form_period() {
        let d = deck(0.0, 45.0, 2.0, 100.0, 1e4);
        let gamma = d.throw_number();
        assert!(gamma > 1.0 && gamma < 3.0, "{gamma}");
        let w = d.omega_rad_s;
        let (a, c, s) = (
            d.amplitude_m,
            d.throw_angle_rad.cos(),
            d.throw_angle_rad.sin(),
        );
        let t_l = (1.0 / gamma).asin() / w;
        let (y0, vy0) = (a * s * (w * t_l).sin(), a * w * s * (w * t_l).cos());
        let vx0 = a * w * c * (w * t_l).cos();
        // First time after lift-off the particle is back on the deck.
        let gap = |t: f64| {
            let tau = t - t_l;
            y0 + vy0 * tau - 0.5 * GRAVITY_M_S2 * tau * tau - a * s * (w * t).sin()
        };
        let period = std::f64::consts::TAU / w;
        let mut t = t_l + period * 1e-4;
        while gap(t) > 0.0 {
            t += period * 1e-6;
        }
        assert!(t - t_l < period, "the flight ends within the period");
        let flight = t - t_l;
        let per_period = vx0 * flight + a * c * ((w * (t_l + period)).sin() - (w * t).sin());
        let want = per_period / period;
        let got = d.convey(20, 40, 20_000);
        assert!(
            (got.mean_velocity_m_s - want).abs() / want < 1e-3,
            "{} vs {want}",
            got.mean_velocity_m_s
        );
        assert!(
            (got.flight_fraction - flight / period).abs() < 1e-3,
            "{got:?}"
        );
    }
}
