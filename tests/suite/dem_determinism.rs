//! Determinism: the same scenario and seed give identical states and traces; another
//! seed gives another bed.

use flipflow::dem::{Tray, TrayConfig};
use flipflow::scenario::Scenario;

/// Final positions and velocities (as bits) and the screening trace of a short run of
/// the scenario's particles in a vibrated apertured tray.
fn run(seed: u64) -> (Vec<u64>, flipflow::trace::Trace) {
    let mut s = Scenario::default();
    s.apply_overrides(&["particles.count=150".into(), format!("seed={seed}")])
        .unwrap();
    s.validate().unwrap();
    let plate = flipflow::dem::AperturePlate::paper_panel();
    let tray = TrayConfig {
        apertures: Some((plate.aperture_m, plate.pitch_m)),
        ..TrayConfig::default()
    };
    let mut t = Tray::new(&s.particles, &tray, s.seed).unwrap();
    t.run(600, 20);
    let mut bits = Vec::new();
    for (p, v) in t
        .bed
        .centers_m(&t.world)
        .iter()
        .zip(t.bed.velocities_m_s(&t.world))
    {
        bits.extend(p.iter().chain(v.iter()).map(|x| x.to_bits()));
    }
    (bits, t.screening.trace().clone())
}

#[test]
fn same_seed_gives_bitwise_identical_states_and_traces() {
    let (a, ta) = run(42);
    let (b, tb) = run(42);
    assert_eq!(a.len(), 150 * 6);
    assert_eq!(a, b);
    assert_eq!(ta, tb);
}

#[test]
fn another_seed_gives_another_bed() {
    let (a, _) = run(42);
    let (c, _) = run(43);
    assert_ne!(a, c);
}

#[test]
fn particles_section_reads_from_ron_and_rejects_unknown_fields() {
    let s = Scenario::from_ron_str(
        "(particles: (count: 12, density_kg_m3: 2500.0, friction: (particle_panel: 0.5)))",
        "<test>",
    )
    .unwrap();
    assert_eq!(s.particles.count, 12);
    assert_eq!(s.particles.density_kg_m3, 2500.0);
    assert_eq!(s.particles.friction.particle_panel, 0.5);
    assert_eq!(s.particles.friction.particle_particle, 0.45);
    let e = Scenario::from_ron_str("(particles: (cuont: 12))", "<test>").unwrap_err();
    assert!(e.to_string().contains("cuont"), "{e}");
    let mut s = Scenario::default();
    s.apply_overrides(&["particles.restitution=1.5".into()])
        .unwrap();
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("particles.restitution"), "{e}");
}
