//! Helpers shared by the integration tests (each test file that needs them declares
//! `mod common;`; not every file uses every helper).
#![allow(dead_code)]

use std::path::PathBuf;

/// A fresh, empty scratch folder for test `name` of test file `file`, unique to this
/// process (removed first if an earlier run left it behind).
pub fn scratch(file: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flipflow-{file}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The loaded machine's time step with a panel, s (the loaded worlds').
pub const DECK_DT_S: f64 = 4e-4;

/// The two (time step s, solver substeps) the DEM contact tests run at: the DEM
/// module's default, and the loaded machine deck's for spheres of `min_radius_m` (its
/// substeps derived as `machine::install` derives them).
pub fn dem_steppings(min_radius_m: f64) -> [(f64, usize); 2] {
    let f = flipflow::dem::particle_integration_parameters(DECK_DT_S, min_radius_m, 15.0)
        .contact_softness
        .natural_frequency;
    [
        (
            flipflow::dem::DEFAULT_DT_S,
            flipflow::dem::DEFAULT_SOLVER_SUBSTEPS,
        ),
        (
            DECK_DT_S,
            flipflow::machine::deck_substeps(DECK_DT_S, f, None) as usize,
        ),
    ]
}

/// Assert that traces `a` and `b` hold the same samples bit for bit, channel by
/// channel (`what` names them in the message).
pub fn assert_bit_equal(a: &flipflow::trace::Trace, b: &flipflow::trace::Trace, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: sample counts differ");
    for (x, y) in a.channels.iter().zip(&b.channels) {
        assert!(
            x.values
                .iter()
                .zip(&y.values)
                .all(|(p, q)| p.to_bits() == q.to_bits()),
            "{what} channel {} differs between runs",
            x.name
        );
    }
}
