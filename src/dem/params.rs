//! Rapier integration parameters for millimetre particles.
//!
//! Rapier scales its tolerances by `length_unit` (default 1 m): prediction distance
//! 0.02 L, allowed penetration 0.005 L, corrective velocity 3 L/s, velocity cap 400 L/s.
//! For 4.5–12.5 mm spheres at L = 1 m the 20 mm prediction distance makes every sphere
//! keep speculative contacts with its whole neighbourhood (~300× slower, docs/architecture.md);
//! at L ≈ the particle size the neighbourhood is the touching spheres only. The
//! velocity cap then falls to 400 L/s (3.6 m/s at L = 9 mm), below the ~7 m/s of a
//! snapping panel, so it is raised to an explicit speed.
//!
//! Contacts are soft constraints whose default natural frequency (30 Hz, 60 Hz against
//! fixed bodies) lets a small sphere under a 10 cm bed of heavy ones sink ~2 mm into
//! the deck, and ~4 mm (the whole panel thickness) while the deck is vibrated: enough
//! to push particles through an apertured panel. Real mineral contacts are far
//! stiffer: the Hertz contact duration of two of the paper's smallest spheres
//! (E = 1200 MPa, ν = 0.25, r = 4.5 mm) at 1 m/s is
//!
//! `t_c = 2.868 (m*² / (R* E*² v))^{1/5} ≈ 0.14 ms`, with `m* = m/2`, `R* = r/2`,
//! `E* = E / (2 (1 − ν²))`,
//!
//! i.e. a contact frequency `1 / (2 t_c) ≈ 3.5 kHz`. The recommended parameters use
//! that frequency for the constraint softness (still not a Hertz law: E and ν set only
//! how stiff the soft constraint is). See docs/dem.md for the measured effects.
//!
//! Rapier splits each step into `num_solver_iterations` substeps (default 4); the
//! contact constraints are re-linearised, solved and integrated per substep, while
//! the broad and narrow phases run once per step. Two substeps of 100 µs at the run's
//! dt = 2e-4 s still resolve the contact oscillation (period 1/f ≈ 0.29 ms, about three
//! substeps) and pass every physics test; one substep does not.

use rapier3d_f64::prelude::{IntegrationParameters, PhysicsWorld, RigidBodyBuilder, Vector};

/// Largest particle speed the solver must allow, m/s: the flip-flow panel's snap
/// reaches ~7 m/s (docs/architecture.md); twice that leaves room for ejected particles.
pub const DEFAULT_MAX_SPEED_M_S: f64 = 15.0;

/// Solver substeps per step (rapier's `num_solver_iterations`, default 4). At the
/// run's dt = 2e-4 s, 2 substeps (h = 100 µs, ~3 per period of the 3.5 kHz contact
/// softness) keep every physics check of the crate (pairwise friction, restitution,
/// aperture blocking, screening, deck penetration under a bed) and cost 0.78–0.91×
/// per step of 4 (docs/dem.md); 1 substep (h = 200 µs) lets a screened particle come
/// back up through an aperture (the screening counter's test fails). The loaded
/// machine's deck picks its own count by [`substeps_resolving`] (the panel chain's
/// tensions do not depend on it, docs/machine.md).
pub const DEFAULT_SOLVER_SUBSTEPS: usize = 2;

/// Longest solver substep as a fraction of the contact softness period 1/f: the
/// substep must sample the contact oscillation at least twice per period. At 0.35
/// (100 µs at the paper's 3.5 kHz) every physics check of the crate passes; at 0.69
/// (200 µs) a screened particle comes back up through an aperture.
pub const MAX_SUBSTEP_CONTACT_PERIODS: f64 = 0.5;

/// The fewest solver substeps of a step `dt_s` whose substep stays within
/// [`MAX_SUBSTEP_CONTACT_PERIODS`] of the contact period at `contact_frequency_hz`.
pub fn substeps_resolving(dt_s: f64, contact_frequency_hz: f64) -> usize {
    // The tolerance keeps an exact multiple (up to rounding) from taking one more.
    ((dt_s * contact_frequency_hz / MAX_SUBSTEP_CONTACT_PERIODS) * (1.0 - 1e-9))
        .ceil()
        .max(1.0) as usize
}

/// Particles' Young's modulus, Pa (§3.2: 1200 MPa).
pub const PAPER_YOUNG_MODULUS_PA: f64 = 1200e6;
/// Particles' Poisson's ratio (§3.2: 0.25).
pub const PAPER_POISSON_RATIO: f64 = 0.25;
/// Impact speed at which the contact frequency is evaluated, m/s (the bed's typical
/// relative speeds on a deck vibrated at 9.58 mm and 70 rad/s are ~0.7–1.5 m/s).
pub const REFERENCE_IMPACT_SPEED_M_S: f64 = 1.0;
/// Hertz's contact-duration constant (t_c = 2.868 (m*²/(R* E*² v))^{1/5}).
const HERTZ_DURATION_FACTOR: f64 = 2.868;

/// Contact frequency `1 / (2 t_c)`, Hz, of two equal spheres of `radius_m` and
/// `density_kg_m3` with Young's modulus `young_pa` and Poisson's ratio `poisson`,
/// colliding at `speed_m_s` (Hertz contact duration `t_c`).
pub fn hertz_contact_frequency_hz(
    radius_m: f64,
    density_kg_m3: f64,
    young_pa: f64,
    poisson: f64,
    speed_m_s: f64,
) -> f64 {
    let mass = density_kg_m3 * super::sphere_volume(radius_m);
    let (m_eff, r_eff) = (0.5 * mass, 0.5 * radius_m);
    let e_eff = young_pa / (2.0 * (1.0 - poisson * poisson));
    let t_c =
        HERTZ_DURATION_FACTOR * (m_eff * m_eff / (r_eff * e_eff * e_eff * speed_m_s)).powf(0.2);
    1.0 / (2.0 * t_c)
}

/// Integration parameters for spheres whose smallest radius is `min_radius_m`, with
/// time step `dt_s` and particle speeds up to `max_speed_m_s`.
///
/// - `length_unit` is the smallest diameter (the paper's 9 mm): the prediction
///   distance is then 0.18 mm and the allowed penetration 45 µm, 0.5 % of it.
/// - The velocity cap is `max_speed_m_s` whatever the length unit.
/// - Contact softness (both contact kinds): the Hertz contact frequency of the
///   smallest spheres with the paper's density, E and ν at 1 m/s (≈ 3.5 kHz).
/// - [`DEFAULT_SOLVER_SUBSTEPS`] solver substeps (rapier's default is 4): the
///   cheapest count that passes the physics tests at dt = 2e-4 s. Everything else
///   (PGS and stabilization iterations, CCD, contact recycling, friction model,
///   prediction distance) is rapier's default: none of them lowered the cost further
///   once the substeps are 2 (docs/dem.md, "Speed").
pub fn particle_integration_parameters(
    dt_s: f64,
    min_radius_m: f64,
    max_speed_m_s: f64,
) -> IntegrationParameters {
    let length_unit = 2.0 * min_radius_m;
    let f = hertz_contact_frequency_hz(
        min_radius_m,
        super::PAPER_DENSITY_KG_M3,
        PAPER_YOUNG_MODULUS_PA,
        PAPER_POISSON_RATIO,
        REFERENCE_IMPACT_SPEED_M_S,
    );
    let mut ip = IntegrationParameters {
        dt: dt_s,
        length_unit,
        normalized_max_linear_velocity: max_speed_m_s / length_unit,
        num_solver_iterations: DEFAULT_SOLVER_SUBSTEPS,
        ..IntegrationParameters::default()
    };
    ip.contact_softness.natural_frequency = f;
    ip.static_contact_softness.natural_frequency = f;
    ip
}

/// A dynamic body for a particle at `center_m`: never sleeps (a vibrated bed's
/// islands would otherwise fall asleep together between impacts).
pub fn particle_body(center_m: [f64; 3]) -> RigidBodyBuilder {
    RigidBodyBuilder::dynamic()
        .translation(Vector::new(center_m[0], center_m[1], center_m[2]))
        .can_sleep(false)
}

/// An empty world with gravity (−y) and [`particle_integration_parameters`].
pub fn particle_world(dt_s: f64, min_radius_m: f64, max_speed_m_s: f64) -> PhysicsWorld {
    PhysicsWorld {
        gravity: Vector::new(0.0, -crate::constants::GRAVITY_M_S2, 0.0),
        integration_parameters: particle_integration_parameters(dt_s, min_radius_m, max_speed_m_s),
        ..PhysicsWorld::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At the run's dt the substep samples the contact oscillation at least twice per
    /// period of the contact softness (one substep of 200 µs does not, and lets a
    /// screened particle come back up through an aperture).
    #[test]
    fn substeps_resolve_the_contact_frequency_at_the_run_dt() {
        let r = super::super::PAPER_RADII_M[0];
        let ip = particle_integration_parameters(super::super::DEFAULT_DT_S, r, 15.0);
        assert_eq!(ip.num_solver_iterations, DEFAULT_SOLVER_SUBSTEPS);
        let h = ip.dt / ip.num_solver_iterations as f64;
        let f = ip.contact_softness.natural_frequency;
        assert!(h * f < MAX_SUBSTEP_CONTACT_PERIODS, "h = {h} s, f = {f} Hz");
        assert!(substeps_resolving(ip.dt, f) <= DEFAULT_SOLVER_SUBSTEPS);
        assert_eq!(f, ip.static_contact_softness.natural_frequency);
        assert_eq!(ip.length_unit, 2.0 * r);
    }
}
