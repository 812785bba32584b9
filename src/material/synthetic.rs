//! Reproducible synthetic test data from the paper's Tables 1 and 2, labelled
//! synthetic, for the sample files in `assets/materials/` and for tests.
//!
//! Noise model: stress–strain points carry multiplicative Gaussian noise,
//! P = P_model(λ)(1 + η·n) with n ~ N(0, 1) and η = [`STRESS_NOISE_REL`]; strains are
//! exact. Relaxation forces carry additive Gaussian noise of standard deviation
//! [`FORCE_NOISE_REL`]·F(0), every row including t = 0. Normal deviates come from a
//! Box–Muller transform of a ChaCha8 stream seeded with [`SYNTHETIC_SEED`] plus the
//! file's index (0 uniaxial, 1 compression, 2 planar, 3 equibiaxial, 4 relaxation).
//!
//! ## References
//! - Box, G.E.P., Muller, M.E., A note on the generation of random normal deviates,
//!   Ann. Math. Stat. 29 (1958) 610.

use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::model::{HyperelasticModel, Mode};
use super::ogden::{Ogden, PA_PER_MPA};
use super::prony::PronySeries;
use crate::numeric::{linspace, standard_normal};

/// Base seed of the sample data.
pub const SYNTHETIC_SEED: u64 = 20_240_601;
/// Relative standard deviation of stress noise (0.5 %).
pub const STRESS_NOISE_REL: f64 = 0.005;
/// Standard deviation of force noise relative to F(0) (0.1 %).
pub const FORCE_NOISE_REL: f64 = 0.001;
/// Uniaxial tension strains: 0.05 to 2.00 in steps of 0.05.
pub const UNIAXIAL_STRAINS: (f64, f64, usize) = (0.05, 2.0, 40);
/// Uniaxial compression strains: −0.02 to −0.50 in steps of 0.02.
pub const COMPRESSION_STRAINS: (f64, f64, usize) = (-0.02, -0.5, 25);
/// Planar tension strains: 0.04 to 1.00 in steps of 0.04.
pub const PLANAR_STRAINS: (f64, f64, usize) = (0.04, 1.0, 25);
/// Equibiaxial tension strains: 0.02 to 0.40 in steps of 0.02.
pub const EQUIBIAXIAL_STRAINS: (f64, f64, usize) = (0.02, 0.4, 20);
/// Shear relaxation sample, Eq. 8: faces a × b = 20 mm × 20 mm (the paper's §2.2).
pub const RELAXATION_FACE_M: (f64, f64) = (0.020, 0.020);
/// Shear strain of the synthetic relaxation test.
pub const RELAXATION_SHEAR_STRAIN: f64 = 0.2;
/// Relaxation record: t = 0, then this many log-spaced times from 0.5 s to 3 h.
pub const RELAXATION_TIMES: (f64, f64, usize) = (0.5, 10_800.0, 80);

/// The grid of a `(from, to, points)` constant above.
fn grid((a, b, n): (f64, f64, usize)) -> Vec<f64> {
    linspace(a, b, n)
}

/// CSV text of `model`'s nominal stress in `mode` at engineering `strains`, with
/// multiplicative noise η (see the module doc).
pub fn stress_csv(
    model: &dyn HyperelasticModel,
    mode: Mode,
    strains: &[f64],
    eta: f64,
    seed: u64,
    what: &str,
) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut s = format!(
        "# SYNTHETIC {what} data from {} (paper Table 1, mu in MPa), not a measurement.\n\
         # Noise: stress x (1 + {eta} n), n ~ N(0,1), ChaCha8 seed {seed}; see README.md.\n\
         strain,nominal_stress_mpa\n",
        model.name()
    );
    for &e in strains {
        let p = model.nominal_stress_pa(mode, 1.0 + e) / PA_PER_MPA;
        s += &format!(
            "{e:.4},{:.6}\n",
            p * (1.0 + eta * standard_normal(&mut rng))
        );
    }
    s
}

/// CSV text of a shear relaxation test, force F(t) = F0·g_R(t) + noise.
pub fn relaxation_csv(
    series: &PronySeries,
    f0_n: f64,
    times_s: &[f64],
    rel_noise: f64,
    seed: u64,
) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut s = format!(
        "# SYNTHETIC shear relaxation from paper Table 2 (Prony), F0 = {f0_n:.3} N, not a measurement.\n\
         # Noise: force + {rel_noise} F0 n, n ~ N(0,1), ChaCha8 seed {seed}; see README.md.\n\
         time_s,force_n\n"
    );
    for &t in times_s {
        let f = f0_n * (series.g_r(t) + rel_noise * standard_normal(&mut rng));
        s += &format!("{t:.4},{f:.5}\n");
    }
    s
}

/// Times of the synthetic relaxation record.
pub fn relaxation_times() -> Vec<f64> {
    let (a, b, n) = RELAXATION_TIMES;
    std::iter::once(0.0)
        .chain(linspace(a.ln(), b.ln(), n).into_iter().map(f64::exp))
        .collect()
}

/// The five sample files: (file name, CSV text).
pub fn sample_files() -> Vec<(&'static str, String)> {
    let m = Ogden::table1();
    let comp: Vec<f64> = grid(COMPRESSION_STRAINS);
    // Eq. 8 read backwards: F0 = G0·2ab·γ with G0 = μ0 of Table 1.
    let (a, b) = RELAXATION_FACE_M;
    let f0 = m.initial_shear_modulus_pa() * 2.0 * a * b * RELAXATION_SHEAR_STRAIN;
    vec![
        (
            "uniaxial.csv",
            stress_csv(
                &m,
                Mode::Uniaxial,
                &grid(UNIAXIAL_STRAINS),
                STRESS_NOISE_REL,
                SYNTHETIC_SEED,
                "uniaxial tension",
            ),
        ),
        (
            "compression.csv",
            stress_csv(
                &m,
                Mode::Uniaxial,
                &comp,
                STRESS_NOISE_REL,
                SYNTHETIC_SEED + 1,
                "uniaxial compression",
            ),
        ),
        (
            "planar.csv",
            stress_csv(
                &m,
                Mode::Planar,
                &grid(PLANAR_STRAINS),
                STRESS_NOISE_REL,
                SYNTHETIC_SEED + 2,
                "planar tension",
            ),
        ),
        (
            "equibiaxial.csv",
            stress_csv(
                &m,
                Mode::Equibiaxial,
                &grid(EQUIBIAXIAL_STRAINS),
                STRESS_NOISE_REL,
                SYNTHETIC_SEED + 3,
                "equibiaxial tension",
            ),
        ),
        (
            "relaxation.csv",
            relaxation_csv(
                &PronySeries::table2(),
                f0,
                &relaxation_times(),
                FORCE_NOISE_REL,
                SYNTHETIC_SEED + 4,
            ),
        ),
    ]
}

/// Write the sample files into `dir` (atomically); returns their paths.
pub fn write_samples(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    sample_files()
        .into_iter()
        .map(|(name, text)| {
            let p = dir.join(name);
            crate::output::write_atomic(&p, text.as_bytes()).map(|_| p)
        })
        .collect()
}
