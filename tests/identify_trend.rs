//! Identification (§3.3–3.4): with particles on the panel the dynamic stiffness K
//! (Eq. 10) and the loss angle θ (Eq. 11) rise above the bare panel's, as in the
//! paper's Fig. 9, and the fitted k_ez(n) (Eq. 14) reproduces each measured K within
//! 5 %. A short rig (few particles, few cycles); the full run is `flipflow identify
//! worlds/panel_identify.ron --particles 0,100,400,600,800` (see docs/panel.md).

use flipflow::dem::ParticlesConfig;
use flipflow::panel::{EndForce, IdentifyConfig, PanelChainConfig, identify};

#[test]
fn stiffness_and_loss_angle_rise_with_particles_and_the_fit_reproduces_k() {
    let panel = PanelChainConfig {
        mount_stretch: 1.04,
        ..Default::default()
    };
    let cfg = IdentifyConfig {
        settle_s: 0.5,
        ramp_cycles: 1,
        drive_cycles: 4,
        steady_cycles: 3,
        ..Default::default()
    };
    let counts = [0, 60, 120, 180];
    let particles = ParticlesConfig::default();
    let id = identify(
        &panel,
        &cfg,
        &particles,
        &counts,
        1,
        1,
        EndForce::Transfer,
        None,
        &|_| {},
    )
    .expect("rig");
    for r in &id.rows {
        eprintln!(
            "n {:4}: K {:9.1} N/m  D {:.4}  θ {:.3}°  fit {:9.1}",
            r.particles,
            r.stiffness_n_per_m,
            r.loss_factor,
            r.loss_angle_deg,
            r.fitted_stiffness_n_per_m
        );
    }
    let bare = &id.rows[0];
    let loaded = id.rows.last().expect("rows");
    assert!(loaded.stiffness_n_per_m > bare.stiffness_n_per_m);
    assert!(loaded.loss_angle_deg > bare.loss_angle_deg);
    // The bare panel's K is of the order of its small-strain axial stiffness
    // 4 μ0 w t / L (planar modulus), softened by the Ogden curve at 4 % pretension.
    let mu0: f64 = flipflow::material::Ogden::table1()
        .terms
        .iter()
        .map(|t| t.mu_pa)
        .sum();
    let k_lin = 4.0 * mu0 * panel.cross_section_m2() / panel.length_m;
    assert!(bare.stiffness_n_per_m > 0.6 * k_lin && bare.stiffness_n_per_m < k_lin);
    for r in &id.rows {
        let err = (r.fitted_stiffness_n_per_m - r.stiffness_n_per_m).abs();
        assert!(err < 0.05 * r.stiffness_n_per_m, "n {}: {err}", r.particles);
    }
}
