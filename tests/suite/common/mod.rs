//! Helpers shared by the integration tests (each test file that needs them declares
//! `mod common;`; not every file uses every helper).
#![allow(dead_code)]

pub mod scenario_check;

use std::path::PathBuf;

/// A fresh, empty scratch folder for test `name` of test file `file`, unique to this
/// process (removed first if an earlier run left it behind).
pub fn scratch(file: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flipflow-{file}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Record `world` (with `particles` particles if it has a deck) in the testbed for
/// `steps(dt)` steps; gives the MCAP bytes, the time step and the steps run.
pub fn record_testbed(
    world: &str,
    particles: Option<usize>,
    steps: impl FnOnce(f64) -> u64,
) -> (Vec<u8>, f64, u64) {
    static RUN: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let run = RUN.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = scratch("record", &format!("{run}-{}", world.replace('/', "_")));
    let file = dir.join("run.mcap");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(world);
    let mut s = flipflow::scenario::Scenario::load(&path).unwrap();
    if let Some(n) = particles {
        s.particles.count = n;
    }
    let mut tb = flipflow::testbed::Testbed::new(&s).unwrap();
    flipflow::machine::install(&mut tb, &s).unwrap();
    let meta = flipflow::record::Metadata::new("testbed", &s.to_ron(), s.seed, tb.dt_s());
    tb.start_recording(&file, &meta).unwrap();
    let steps = steps(tb.dt_s());
    for _ in 0..steps {
        tb.step().unwrap();
    }
    tb.finish_recording().unwrap();
    let bytes = std::fs::read(&file).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    (bytes, tb.dt_s(), steps)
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

/// Eq. 18 of scenario `s` made linear with each shear spring's stiffness fixed at
/// `k_e_n_per_m` (friction and fractional force off): the closed-form reference.
pub fn linear_two_dof(
    s: &flipflow::scenario::Scenario,
    k_e_n_per_m: f64,
) -> flipflow::reference::LinearTwoDof {
    let m = &s.machine;
    flipflow::reference::LinearTwoDof {
        m1_kg: m.main_frame.mass_kg,
        m2_kg: m.floating_frame.mass_kg,
        k1_n_per_m: m.support.stiffness_n_per_m,
        c1_n_s_per_m: m.support.damping_n_s_per_m,
        k2_n_per_m: m.panel.stiffness_n_per_m + m.shear_springs.count as f64 * k_e_n_per_m,
        c2_n_s_per_m: m.panel.damping_n_s_per_m,
    }
}

/// Run a property over `cases` inputs drawn from `strategy` with a fixed seed (derived
/// from `name`, so every run tries the same inputs) and no failure files. A failing or
/// panicking case fails the test with the shrunk input; on success the number of cases
/// run is printed (`--nocapture` shows it) and returned.
pub fn check<S: proptest::strategy::Strategy>(
    name: &str,
    cases: u32,
    strategy: S,
    test: impl Fn(S::Value) -> Result<(), proptest::test_runner::TestCaseError>,
) -> u32 {
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 2000,
        ..Config::default()
    };
    // FNV-1a of the name: a fixed, per-property seed.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
    }
    let mut seed = [0u8; 32];
    for (i, chunk) in seed.chunks_mut(8).enumerate() {
        chunk.copy_from_slice(&(h.rotate_left(i as u32 * 16)).to_le_bytes());
    }
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &seed);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let ran = std::sync::atomic::AtomicU32::new(0);
    let result = runner.run(&strategy, |v| {
        ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        test(v)
    });
    if let Err(e) = result {
        panic!("property {name} failed: {e}");
    }
    let n = ran.into_inner();
    assert!(n >= cases, "property {name}: only {n} of {cases} cases ran");
    eprintln!("property {name}: {n} cases, none failed or panicked");
    n
}

/// Overlaps of the sphere pairs with centres `c` and radii `r` (brute force): the mean
/// and largest overlap of the overlapping pairs, m, their number, and the number of
/// pairs whose gap is below `near_m`.
pub fn pair_overlaps(c: &[[f64; 3]], r: &[f64], near_m: f64) -> (f64, f64, usize, usize) {
    let (mut sum, mut max, mut n, mut near) = (0.0, 0.0f64, 0usize, 0usize);
    for i in 0..c.len() {
        for j in i + 1..c.len() {
            let d = ((c[i][0] - c[j][0]).powi(2)
                + (c[i][1] - c[j][1]).powi(2)
                + (c[i][2] - c[j][2]).powi(2))
            .sqrt();
            let o = r[i] + r[j] - d;
            if o > 0.0 {
                sum += o;
                max = max.max(o);
                n += 1;
            }
            if -o < near_m {
                near += 1;
            }
        }
    }
    (sum / n.max(1) as f64, max, n, near)
}
