//! Panel material identification (§2 of the paper): hyperelastic strain energies and
//! their nominal stresses in uniaxial, equibiaxial and planar tension of an
//! incompressible material, the conversion of uniaxial compression to equibiaxial
//! tension (Eq. 6), the Prony series of the generalized Maxwell model (Eq. 7) and the
//! reduction of a shear relaxation test to g_R(t) (Eqs. 8–9), least-squares fitting of
//! all of them to test data, the test-data CSV format, and synthetic sample data.
//!
//! Models (Eqs. 2–5): [`MooneyRivlin`], [`NeoHooke`], [`Yeoh`], [`Ogden`] (any order),
//! [`ArrudaBoyce`], all behind the [`HyperelasticModel`] trait, so fitting is generic
//! and the panel chain can call e.g. `Ogden::table1().planar_nominal_stress_pa(1.2)`
//! and `planar_tangent_pa`. SI inside: moduli and stresses in Pa, times in s; the CSV
//! files carry MPa, converted on reading. [`PanelMaterial`] is the RON block a
//! scenario takes. This module owns no plotting and no command-line code
//! (`cli::fit` does that).
//!
//! ## References
//! - The paper, §2, Eqs. 1–9, Tables 1–2, Figs. 3 and 5.
//! - Ogden, R.W., *Non-linear Elastic Deformations*, Dover 1997.
//! - Abaqus Theory Guide, §4.6.1 (hyperelasticity) and §4.8.2 (Prony series).

pub mod arruda_boyce;
pub mod conversion;
pub mod data;
pub mod error;
pub mod fit;
pub mod invariants;
pub mod kind;
pub mod least_squares;
pub mod mode_data;
pub mod model;
pub mod mooney_rivlin;
pub mod neo_hooke;
pub mod ogden;
pub mod prony;
pub mod prony_fit;
pub mod report;
pub mod spec;
pub mod synthetic;
pub mod yeoh;

pub use arruda_boyce::ArrudaBoyce;
pub use conversion::{compression_strain_to_equibiaxial, compression_to_equibiaxial};
pub use data::{CurveKind, RelaxationCurve, StressCurve};
pub use error::{DataError, FitError};
pub use fit::{FitOptions, FitResult, ModeError, fit_model, fit_models};
pub use kind::ModelKind;
pub use mode_data::{ModeData, Stability, drucker_check};
pub use model::{HyperelasticModel, Mode, ParamKind};
pub use mooney_rivlin::MooneyRivlin;
pub use neo_hooke::NeoHooke;
pub use ogden::Ogden;
pub use prony::PronySeries;
pub use prony_fit::{PronyFit, fit_prony, fit_prony_orders};
pub use spec::{HyperelasticSpec, OgdenTerm, PanelMaterial, PronyTerm};
pub use yeoh::Yeoh;

use std::path::Path;

/// The synthetic three-mode data set (uniaxial, compression → equibiaxial by Eq. 6,
/// planar) of `assets/materials/`, built in memory.
pub fn synthetic_three_modes() -> Vec<ModeData> {
    let files = synthetic::sample_files();
    let get = |name: &str, kind| {
        let text = &files.iter().find(|f| f.0 == name).expect("sample file").1;
        data::parse_stress_curve(text, Path::new(name), kind).expect("synthetic data parse")
    };
    vec![
        ModeData::from_curve(Mode::Uniaxial, &get("uniaxial.csv", CurveKind::Tension)),
        ModeData::from_compression(&get("compression.csv", CurveKind::Compression)),
        ModeData::from_curve(Mode::Planar, &get("planar.csv", CurveKind::Tension)),
    ]
}

/// Speed figures for `flipflow bench`: fitting the three synthetic modes with the
/// paper's five models and with all seven (target < 1 s each), and Prony orders 1–4.
pub fn bench_figures() -> Vec<crate::bench::Figure> {
    let data = synthetic_three_modes();
    let opts = FitOptions::default();
    let five = crate::bench::median_seconds(3, || {
        fit_models(&ModelKind::PAPER, &data, &opts).expect("fit");
    });
    let seven = crate::bench::median_seconds(3, || {
        fit_models(&ModelKind::ALL, &data, &opts).expect("fit");
    });
    let files = synthetic::sample_files();
    let text = &files
        .iter()
        .find(|f| f.0 == "relaxation.csv")
        .expect("sample")
        .1;
    let curve = data::parse_relaxation(text, Path::new("relaxation.csv")).expect("parse");
    let prony = crate::bench::median_seconds(3, || {
        fit_prony_orders(&curve, 1..=4, &opts).expect("fit");
    });
    vec![
        crate::bench::Figure::new(
            "material: fit 3 modes, 5 paper models",
            five * 1e3,
            "ms",
            "< 1000 ms",
        ),
        crate::bench::Figure::new(
            "material: fit 3 modes, 7 models (Ogden 1-3)",
            seven * 1e3,
            "ms",
            "< 1000 ms",
        ),
        crate::bench::Figure::new("material: Prony fit, orders 1-4", prony * 1e3, "ms", ""),
    ]
}
