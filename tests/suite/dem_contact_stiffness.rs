//! Contact stiffness: the recommended parameters keep a loaded bed on the deck, where
//! rapier's default soft contacts let small spheres sink into it; the Hertz contact
//! frequency they use matches an integration of Hertz's law.

use flipflow::dem::{
    PAPER_DENSITY_KG_M3, PAPER_POISSON_RATIO, PAPER_RADII_M, PAPER_YOUNG_MODULUS_PA,
    ParticlesConfig, Tray, TrayConfig, hertz_contact_frequency_hz, sphere_volume,
};
use rapier3d_f64::prelude::IntegrationParameters;

/// Deepest penetration of a particle into the still deck after settling 800 particles
/// on the paper's panel for 0.3 s at dt 1e-3, m; and the allowed linear error, m.
fn settled_penetration(default_softness: bool) -> (f64, f64) {
    let particles = ParticlesConfig::paper();
    let tray = TrayConfig {
        amplitude_m: 0.0,
        ..TrayConfig::default()
    };
    let mut t = Tray::new(&particles, &tray, 5).unwrap();
    if default_softness {
        let d = IntegrationParameters::default();
        t.world.integration_parameters.contact_softness = d.contact_softness;
        t.world.integration_parameters.static_contact_softness = d.static_contact_softness;
    }
    t.settle(0.3, 1e-3);
    let worst = t
        .bed
        .centers_m(&t.world)
        .iter()
        .zip(&t.bed.spawned)
        .map(|(c, p)| p.radius_m - c[1])
        .fold(f64::MIN, f64::max);
    (worst, t.world.integration_parameters.allowed_linear_error())
}

#[test]
fn recommended_contacts_hold_a_loaded_bed_on_the_deck() {
    let (pen, allowed) = settled_penetration(false);
    eprintln!("recommended: deepest penetration {pen:.2e} m (allowed error {allowed:.2e} m)");
    assert!(pen < 2.0 * allowed, "penetration {pen} m");
}

#[test]
fn default_soft_contacts_let_small_spheres_sink_into_the_deck() {
    let (pen, allowed) = settled_penetration(true);
    eprintln!("rapier defaults: deepest penetration {pen:.2e} m");
    assert!(pen > 10.0 * allowed, "penetration {pen} m");
    assert!(pen > 0.1 * PAPER_RADII_M[0]);
}

#[test]
fn hertz_frequency_matches_an_integrated_hertz_impact() {
    // m* δ'' = −(4/3) E* √R* δ^{3/2}, δ(0) = 0, δ'(0) = v: the contact lasts until δ
    // returns to 0; the frequency is 1 / (2 t_c).
    let (r, v) = (PAPER_RADII_M[0], 1.0);
    let m = PAPER_DENSITY_KG_M3 * sphere_volume(r);
    let (m_eff, r_eff) = (0.5 * m, 0.5 * r);
    let e_eff = PAPER_YOUNG_MODULUS_PA / (2.0 * (1.0 - PAPER_POISSON_RATIO.powi(2)));
    let k = 4.0 / 3.0 * e_eff * r_eff.sqrt() / m_eff;
    let dt = 1e-9;
    let (mut d, mut w, mut t) = (0.0f64, v, 0.0);
    loop {
        // Velocity Verlet on δ'' = −k δ^{3/2}.
        let a = -k * d.max(0.0).powf(1.5);
        let d_new = d + w * dt + 0.5 * a * dt * dt;
        let a_new = -k * d_new.max(0.0).powf(1.5);
        w += 0.5 * (a + a_new) * dt;
        d = d_new;
        t += dt;
        if d <= 0.0 {
            break;
        }
    }
    let f = hertz_contact_frequency_hz(
        r,
        PAPER_DENSITY_KG_M3,
        PAPER_YOUNG_MODULUS_PA,
        PAPER_POISSON_RATIO,
        v,
    );
    let f_ode = 1.0 / (2.0 * t);
    assert!(
        (f / f_ode - 1.0).abs() < 2e-3,
        "closed form {f} Hz vs integrated {f_ode} Hz"
    );
}
