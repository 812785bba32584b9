//! Identification (§3.3–3.4) on a short rig with `dem` particles: the dynamic stiffness
//! K (Eq. 10) of the loaded panel rises above the bare panel's from both the
//! driving-point and the transfer force, and the loss angle θ (Eq. 11) of the
//! driving-point loop rises with the count, as in the paper's Fig. 9; the linear k_ez(n) (Eq. 14) reproduces every measured K within 5 %; and the
//! two clamp forces differ by what the two-port identity predicts — the bare panel's
//! axial inertia m ω²/2, and for a loaded panel far less than the bed's, because the
//! bed slides on the panel instead of following it along the span (ω² X/2 > μ g).
//! The full run is `flipflow identify worlds/panel_identify.ron --particles
//! 0,100,400,600,800` (docs/panel.md).

use flipflow::constants::GRAVITY_M_S2;
use flipflow::dem::{PAPER_FRICTION_PARTICLE_PANEL, ParticlesConfig};
use flipflow::panel::estimate::axial_inertia_split_n_per_m;
use flipflow::panel::{
    EndForce, IdentifyConfig, IdentifyFit, IdentifyStudy, PanelChainConfig, identify,
};

#[test]
fn stiffness_and_loss_angle_rise_with_particles_and_the_fit_reproduces_k() {
    let panel = PanelChainConfig::taut();
    let cfg = IdentifyConfig {
        settle_s: 0.4,
        ramp_cycles: 2,
        drive_cycles: 4,
        steady_cycles: 3,
        ..Default::default()
    };
    let counts = [0, 100, 300];
    let particles = ParticlesConfig::default();
    let id = identify(
        IdentifyStudy {
            panel: &panel,
            rig: &cfg,
            particles: &particles,
            counts: &counts,
            seed: 1,
        },
        IdentifyFit {
            degree: 1,
            force: EndForce::DrivingPoint,
            connected_mass_kg: None,
        },
        &|_| {},
    )
    .expect("rig");
    for r in &id.rows {
        eprintln!(
            "n {:4}: K_dp {:8.1} θ_dp {:.3}°  K_tr {:8.1} θ_tr {:.3}°  fit {:8.1}  lost {} through {}",
            r.particles,
            r.driving_point.stiffness_n_per_m,
            r.driving_point.loss_angle_deg,
            r.transfer.stiffness_n_per_m,
            r.transfer.loss_angle_deg,
            r.fitted_stiffness_n_per_m,
            r.particles_lost,
            r.particles_below_panel
        );
    }
    let rows = &id.rows;
    for r in &rows[1..] {
        for (loaded, bare) in [
            (r.driving_point, rows[0].driving_point),
            (r.transfer, rows[0].transfer),
        ] {
            assert!(
                loaded.stiffness_n_per_m > bare.stiffness_n_per_m,
                "K at {}",
                r.particles
            );
        }
        // θ of Eq. 11 from the driving-point loop, whose area is the energy taken per
        // cycle (the transfer "loop" is a phase lag only; the full run checks it too).
        let (loaded, bare) = (r.driving_point, rows[0].driving_point);
        assert!(
            loaded.loss_angle_deg > bare.loss_angle_deg,
            "θ at {}",
            r.particles
        );
        assert_eq!(r.particles_below_panel, 0);
        assert_eq!(r.particles_lost, 0);
    }
    assert!(rows[2].driving_point.loss_angle_deg > rows[1].driving_point.loss_angle_deg);
    for r in rows {
        let err = (r.fitted_stiffness_n_per_m - r.stiffness_n_per_m).abs();
        assert!(err < 0.05 * r.stiffness_n_per_m, "n {}: {err}", r.particles);
    }
    // Two ports: the bare panel's clamp forces differ by its axial inertia m ω²/2
    // (uniform stretch: the centre of mass moves half the drive); 10 % covers the
    // transverse motion the identity leaves out.
    let split =
        |i: usize| rows[i].transfer.stiffness_n_per_m - rows[i].driving_point.stiffness_n_per_m;
    let panel_split = axial_inertia_split_n_per_m(id.panel_mass_kg, cfg.omega_rad_s);
    eprintln!("bare split {:.1} N/m, m ω²/2 = {panel_split:.1}", split(0));
    assert!((split(0) - panel_split).abs() < 0.1 * panel_split);
    // The bed cannot follow the panel along the span: that would need ω² X / 2 of
    // acceleration, above what friction gives (μ g) ...
    let needed = cfg.omega_rad_s.powi(2) * cfg.amplitude_m / 2.0;
    assert!(needed > PAPER_FRICTION_PARTICLE_PANEL * GRAVITY_M_S2);
    // ... so the loaded split stays far below the one of a bed moving with the panel.
    let with_bed =
        axial_inertia_split_n_per_m(id.panel_mass_kg + rows[2].particle_mass_kg, cfg.omega_rad_s);
    eprintln!(
        "loaded split {:.1} N/m, with the bed attached {with_bed:.1}",
        split(2)
    );
    assert!(split(2) < 0.25 * with_bed);
}
