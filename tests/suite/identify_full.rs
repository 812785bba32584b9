//! The full §3.3 identification of `worlds/panel_identify.ron` with 0, 100, 400, 600
//! and 800 particles, three beds per loaded count (13 rig runs, a few minutes on two
//! cores, so `#[ignore]`d; run with
//! `cargo test --release --test suite identify_full -- --ignored`). It reproduces the
//! table the README and docs/panel.md publish — every K and θ, from the driving-point
//! and the transfer force, to the printed digits — and the statements made about it:
//! K and θ from the driving-point force rise strictly with the particle count; every
//! loaded K (both forces) is above the bare panel's; the transfer θ rises overall from
//! the bare panel to 800 particles but dips at 400 (below the bare and the 100-particle
//! values); no particle is lost or goes through the panel; and the quadratic k_ez(n)
//! reproduces every mean K within 1.2 %.

use flipflow::panel::{EndForce, IdentifyFit, IdentifyStudy, identify};
use flipflow::scenario::Scenario;

/// The published table (n, K_dp N/m, θ_dp °, K_tr N/m, θ_tr °): means of three beds.
const PUBLISHED: [(usize, f64, f64, f64, f64); 5] = [
    (0, 29_785.0, 0.57, 30_237.0, 0.56),
    (100, 30_671.0, 1.17, 31_147.0, 0.68),
    (400, 30_844.0, 3.11, 31_701.0, 0.48),
    (600, 30_918.0, 3.73, 32_000.0, 1.22),
    (800, 31_108.0, 5.07, 31_744.0, 1.84),
];
/// K is printed to 1 N/m and θ to 0.01°: half a digit of rounding.
const K_DIGIT_N_PER_M: f64 = 0.5;
const THETA_DIGIT_DEG: f64 = 0.005;

#[test]
#[ignore]
fn full_identification_of_the_world_file() {
    let s = Scenario::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/panel_identify.ron"),
    )
    .expect("world");
    let panel = s.panel_chain.clone().expect("panel_chain");
    let cfg = s.identify.clone().expect("identify");
    let counts: Vec<usize> = PUBLISHED.iter().map(|p| p.0).collect();
    let id = identify(
        IdentifyStudy {
            panel: &panel,
            rig: &cfg,
            particles: &s.particles,
            counts: &counts,
            seed: s.seed,
        },
        IdentifyFit {
            degree: 2,
            force: EndForce::DrivingPoint,
            connected_mass_kg: None,
        },
        &|_| {},
    )
    .expect("rig");
    let rows = &id.rows;
    for (r, &(n, k_dp, th_dp, k_tr, th_tr)) in rows.iter().zip(&PUBLISHED) {
        let got = (
            r.driving_point.stiffness_n_per_m,
            r.driving_point.loss_angle_deg,
            r.transfer.stiffness_n_per_m,
            r.transfer.loss_angle_deg,
        );
        eprintln!(
            "n {n}: K_dp {:.1} θ_dp {:.3} K_tr {:.1} θ_tr {:.3}",
            got.0, got.1, got.2, got.3
        );
        assert_eq!(r.particles, n);
        assert!(
            (got.0 - k_dp).abs() <= K_DIGIT_N_PER_M && (got.2 - k_tr).abs() <= K_DIGIT_N_PER_M,
            "n {n}: K {got:?} against the published {k_dp} / {k_tr} N/m"
        );
        assert!(
            (got.1 - th_dp).abs() <= THETA_DIGIT_DEG && (got.3 - th_tr).abs() <= THETA_DIGIT_DEG,
            "n {n}: θ {got:?} against the published {th_dp} / {th_tr}°"
        );
        assert_eq!(r.particles_lost, 0, "n {n}: lost");
        assert_eq!(r.particles_below_panel, 0, "n {n}: through the panel");
        let err = (r.fitted_stiffness_n_per_m - r.stiffness_n_per_m).abs();
        assert!(
            err < 0.012 * r.stiffness_n_per_m,
            "n {n}: k_ez fit off by {err} N/m"
        );
    }
    for w in rows.windows(2) {
        assert!(
            w[1].driving_point.loss_angle_deg > w[0].driving_point.loss_angle_deg
                && w[1].driving_point.stiffness_n_per_m > w[0].driving_point.stiffness_n_per_m,
            "driving point: K and θ rise strictly from {} to {} particles",
            w[0].particles,
            w[1].particles
        );
    }
    for r in &rows[1..] {
        assert!(r.driving_point.stiffness_n_per_m > rows[0].driving_point.stiffness_n_per_m);
        assert!(r.transfer.stiffness_n_per_m > rows[0].transfer.stiffness_n_per_m);
    }
    let th_tr: Vec<f64> = rows.iter().map(|r| r.transfer.loss_angle_deg).collect();
    assert!(
        th_tr[4] > th_tr[3] && th_tr[3] > th_tr[1] && th_tr[1] > th_tr[0],
        "{th_tr:?}"
    );
    assert!(
        th_tr[2] < th_tr[0] && th_tr[2] < th_tr[1],
        "the dip at 400: {th_tr:?}"
    );
}
