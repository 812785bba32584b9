//! Contract: a single particle (rotation locked) on a rigid deck inclined at α and
//! vibrated linearly at β is conveyed by rapier at the mean velocity of the
//! independent point-mass throw model (`screen::throw_model`: Coulomb friction,
//! plastic impact), in the sliding regime (Γ < 1) and in two throwing regimes. The
//! bound asked for is 10 %; measured is at most 0.2 % (0.1646 vs 0.1647, 0.1017 vs
//! 0.1015, 0.2054 vs 0.2054 m/s), so the test holds 1 %.
//!
//! The deck is a kinematic cuboid moving as A sin(ωt)·(cos β, sin β) in its own axes;
//! the incline is in the gravity vector, (g sin α, −g cos α), so the deck's axes are the
//! world's. Restitution 0 is the plastic impact; both colliders carry μ, which rapier's
//! default (average) rule combines to μ.

use flipflow::dem::{DEFAULT_MAX_SPEED_M_S, particle_body, particle_integration_parameters};
use flipflow::screen::ThrowDeck;
use rapier3d_f64::prelude::*;

const RADIUS_M: f64 = 0.005;

/// Mean velocity along the deck in rapier over `periods` after `settle` periods.
fn rapier_velocity(d: &ThrowDeck, settle: u32, periods: u32) -> f64 {
    let period = std::f64::consts::TAU / d.omega_rad_s;
    let steps_per_period = 512u32;
    let dt = period / steps_per_period as f64;
    let g = 9.81;
    let mut world = PhysicsWorld {
        integration_parameters: particle_integration_parameters(
            dt,
            RADIUS_M,
            DEFAULT_MAX_SPEED_M_S,
        ),
        gravity: Vector::new(
            g * d.inclination_rad.sin(),
            -g * d.inclination_rad.cos(),
            0.0,
        ),
        ..PhysicsWorld::default()
    };
    let deck = world.insert_body(RigidBodyBuilder::kinematic_position_based());
    world.insert_collider(
        ColliderBuilder::cuboid(50.0, 0.01, 0.5)
            .translation(Vector::new(0.0, -0.01, 0.0))
            .friction(d.friction)
            .restitution(0.0),
        Some(deck),
    );
    let ball = world.insert_body(particle_body([0.0, RADIUS_M, 0.0]).lock_rotations());
    world.insert_collider(
        ColliderBuilder::ball(RADIUS_M)
            .density(2860.0)
            .friction(d.friction)
            .restitution(0.0),
        Some(ball),
    );
    let (c, s) = (d.throw_angle_rad.cos(), d.throw_angle_rad.sin());
    let mut x_start = 0.0;
    let total = (settle + periods) * steps_per_period;
    for k in 1..=total {
        let phase = (d.omega_rad_s * k as f64 * dt).sin() * d.amplitude_m;
        world.bodies[deck].set_next_kinematic_translation(Vector::new(phase * c, phase * s, 0.0));
        world.step();
        if k == settle * steps_per_period {
            x_start = world.bodies[ball].translation().x;
        }
    }
    (world.bodies[ball].translation().x - x_start) / (periods as f64 * period)
}

fn check(alpha_deg: f64, beta_deg: f64, amplitude_mm: f64, omega: f64, mu: f64) {
    let d = ThrowDeck {
        inclination_rad: alpha_deg.to_radians(),
        throw_angle_rad: beta_deg.to_radians(),
        amplitude_m: amplitude_mm * 1e-3,
        omega_rad_s: omega,
        friction: mu,
    };
    let model = d.convey(10, 30, 8000);
    let got = rapier_velocity(&d, 10, 30);
    eprintln!(
        "α {alpha_deg}°, β {beta_deg}°, Γ = {:.2}: rapier {got:.4} m/s, throw model {:.4} m/s (flight {:.2})",
        model.throw_number, model.mean_velocity_m_s, model.flight_fraction
    );
    assert!(model.mean_velocity_m_s > 0.01, "{model:?}");
    assert!(
        (got - model.mean_velocity_m_s).abs() / model.mean_velocity_m_s < 0.01,
        "α {alpha_deg}°, β {beta_deg}°: rapier {got} vs throw model {model:?}"
    );
}

#[test]
fn sliding_conveying_matches_the_throw_model() {
    check(5.0, 20.0, 3.0, 70.0, 0.5);
}

#[test]
fn throwing_conveying_matches_the_throw_model() {
    check(0.0, 45.0, 3.0, 90.0, 0.5);
    check(10.0, 35.0, 4.0, 70.0, 0.5);
}
