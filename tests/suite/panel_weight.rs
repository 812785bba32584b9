//! At rest under gravity, the vertical reactions at the two clamps balance the weight
//! of the panel, and of the `dem` particles resting on it, within 1 %: the end walls
//! and baffles are on their own body, so they do not load the clamps.

use flipflow::constants::GRAVITY_M_S2;
use flipflow::dem::ParticlesConfig;
use flipflow::panel::{IdentificationRig, IdentifyConfig, PanelChainConfig};

#[test]
fn clamp_reactions_balance_the_bare_panel_weight() {
    let panel = PanelChainConfig::default();
    let cfg = IdentifyConfig::default();
    let mut rig =
        IdentificationRig::new(&panel, &cfg, &ParticlesConfig::default(), 0).expect("rig");
    let mass = rig.deck.chain.mass_kg;
    // The panel's mass is its solid volume (gross minus the apertures that fit across
    // the width at pitch aperture + rib) times the density.
    let per_row = (panel.width_m / (panel.aperture_width_m + panel.rib_width_m)).floor();
    let holes = per_row * panel.segments as f64;
    let volume = panel.length_m * panel.width_m * panel.thickness_m
        - holes * panel.aperture_length_m * panel.aperture_width_m * panel.thickness_m;
    let want_mass = volume * panel.density_kg_m3;
    assert!(
        (mass - want_mass).abs() < 1e-9 * want_mass,
        "{mass} vs {want_mass}"
    );
    let load = rig.settle(1.0, 0.2);
    let weight = mass * GRAVITY_M_S2;
    eprintln!("reactions {load:.5} N, weight {weight:.5} N");
    assert!((load - weight).abs() < 0.01 * weight, "{load} vs {weight}");
}

#[test]
fn clamp_reactions_balance_panel_and_a_hundred_particles() {
    let panel = PanelChainConfig::taut();
    let cfg = IdentifyConfig::default();
    let particles = ParticlesConfig {
        count: 100,
        ..Default::default()
    };
    let mut rig = IdentificationRig::new(&panel, &cfg, &particles, 7).expect("rig");
    let load = rig.settle(0.8, 0.3);
    let weight = rig.deck.mass_kg() * GRAVITY_M_S2;
    eprintln!(
        "reactions {load:.4} N, weight {weight:.4} N (particles {:.4} kg)",
        rig.deck.particle_mass_kg
    );
    assert_eq!(rig.deck.bed.len(), 100);
    // The particles are most of the load, so a wall carrying part of them would show.
    assert!(rig.deck.particle_mass_kg > 4.0 * rig.deck.chain.mass_kg);
    assert_eq!(rig.deck.particles_lost(&rig.world), 0);
    assert!((load - weight).abs() < 0.01 * weight, "{load} vs {weight}");
}
