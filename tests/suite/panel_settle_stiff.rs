//! With `dem`'s stiff (Hertz-frequency) contacts, no particle of the paper's sizes
//! (9 mm and larger, against 8 mm apertures) goes through the panel while a bed of 400
//! settles on it, none leaves the walls, and the counter of particles below the panel
//! does see one that is put there.

use flipflow::dem::{
    DEFAULT_MAX_SPEED_M_S, PAPER_RADII_M, ParticlesConfig, particle_integration_parameters,
};
use flipflow::panel::{IdentificationRig, IdentifyConfig, PanelChainConfig};
use rapier3d_f64::prelude::Vector;

#[test]
fn no_particle_passes_the_panel_while_a_bed_settles() {
    let panel = PanelChainConfig::taut();
    let cfg = IdentifyConfig::default();
    let particles = ParticlesConfig {
        count: 400,
        ..Default::default()
    };
    let mut rig = IdentificationRig::new(&panel, &cfg, &particles, 11).expect("rig");
    // The rig runs with dem's parameters: length unit = smallest diameter, Hertz
    // contact softness.
    let want = particle_integration_parameters(cfg.dt_s, PAPER_RADII_M[0], DEFAULT_MAX_SPEED_M_S);
    let ip = &rig.world.integration_parameters;
    assert_eq!(ip.length_unit, 2.0 * PAPER_RADII_M[0]);
    assert_eq!(
        ip.contact_softness.natural_frequency,
        want.contact_softness.natural_frequency
    );
    assert!(ip.contact_softness.natural_frequency > 1000.0);
    // Long enough for the whole spawned bed (~15 cm tall) to land and load the panel.
    rig.settle(0.45, cfg.dt_s);
    let mid = rig.deck.chain.segments[rig.deck.chain.segments.len() / 2];
    let sag = -rig.world.bodies[mid].translation().y;
    eprintln!("sag {:.2} mm", sag * 1e3);
    assert!(sag > 2e-3, "the bed has not loaded the panel: sag {sag}");
    assert_eq!(rig.deck.particles_below_panel(&rig.world), 0);
    assert_eq!(rig.deck.particles_lost(&rig.world), 0);
    // The counter is not blind: a particle put 2 cm under the mid segment counts.
    let p = rig.deck.bed.bodies[0];
    let at = rig.world.bodies[mid].translation() - Vector::Y * 0.02;
    rig.world.bodies[p].set_translation(at, true);
    assert_eq!(rig.deck.particles_below_panel(&rig.world), 1);
}
