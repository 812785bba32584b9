//! Screening with 2 and with 4 solver substeps over several seeds (does the
//! cheaper substep count change the screening result?). The world of
//! `tests/suite/dem_screening.rs`: 240 spheres, half 5 % below and half 5 % above the
//! aperture's half-width, on the paper's apertured panel vibrated at 9.58 mm /
//! 70 rad/s for 0.6 s.
//!
//! `cargo run --release --example dem_screen_ab -- SEEDS`

use flipflow::dem::{
    AperturePlate, PAPER_APERTURE_M, ParticlesConfig, SizeClass, Tray, TrayConfig,
};

fn main() {
    let seeds: u64 = std::env::args().nth(1).map_or(4, |s| s.parse().unwrap());
    let plate = AperturePlate::paper_panel();
    let limit = 0.5 * PAPER_APERTURE_M[0];
    let mut particles = ParticlesConfig::paper();
    particles.count = 240;
    particles.size_classes = [0.95 * limit, 1.05 * limit]
        .iter()
        .map(|&radius_m| SizeClass {
            radius_m,
            fraction: 1.0,
        })
        .collect();
    particles.cut_size_m = PAPER_APERTURE_M[0];
    let tray = TrayConfig {
        apertures: Some((plate.aperture_m, plate.pitch_m)),
        ..TrayConfig::default()
    };
    for substeps in [2usize, 4] {
        let mut passed = Vec::new();
        for seed in 0..seeds {
            let mut t = Tray::new(&particles, &tray, seed).unwrap();
            t.world.integration_parameters.num_solver_iterations = substeps;
            t.run(3000, 50);
            let s = t.screening.summary();
            assert_eq!(s.oversize_passed, 0);
            passed.push(s.classes[0].passed);
        }
        let total: usize = passed.iter().sum();
        println!(
            "{substeps} substeps: undersize passed per seed {passed:?} (of 120 each), mean recovery {:.3}",
            total as f64 / (120 * seeds as usize) as f64
        );
    }
}
