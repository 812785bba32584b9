//! The full §3.3 identification of `worlds/panel_identify.ron` with 0, 100, 400, 600
//! and 800 particles (several minutes on two cores, so `#[ignore]`d; run with
//! `cargo test --release --test identify_full -- --ignored`): θ rises with the particle
//! count from the bare panel to 800 particles (driving-point and transfer force), every
//! loaded K is above the bare panel's, no particle goes through the panel, and the
//! quadratic k_ez(n) reproduces every measured K within 5 %.

use flipflow::panel::{EndForce, identify};
use flipflow::scenario::Scenario;

#[test]
#[ignore]
fn full_identification_of_the_world_file() {
    let s = Scenario::load(std::path::Path::new("worlds/panel_identify.ron")).expect("world");
    let panel = s.panel_chain.clone().expect("panel_chain");
    let cfg = s.identify.clone().expect("identify");
    let id = identify(
        &panel,
        &cfg,
        &s.particles,
        &[0, 100, 400, 600, 800],
        s.seed,
        2,
        EndForce::DrivingPoint,
        None,
        &|_| {},
    )
    .expect("rig");
    let rows = &id.rows;
    for w in rows.windows(2) {
        assert!(w[1].loss_angle_deg > w[0].loss_angle_deg, "θ: {:?}", w);
        assert!(w[1].transfer.loss_angle_deg > w[0].transfer.loss_angle_deg);
    }
    for r in &rows[1..] {
        assert!(
            r.stiffness_n_per_m > rows[0].stiffness_n_per_m,
            "K at {}",
            r.particles
        );
        assert!(r.transfer.stiffness_n_per_m > rows[0].transfer.stiffness_n_per_m);
        assert_eq!(r.particles_below_panel, 0);
    }
    for r in rows {
        let err = (r.fitted_stiffness_n_per_m - r.stiffness_n_per_m).abs();
        assert!(err < 0.05 * r.stiffness_n_per_m, "n {}", r.particles);
    }
}
