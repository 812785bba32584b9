//! Fitting: synthetic Ogden data (Table 1 + noise) is reproduced and ranks Ogden-3
//! first; noise-free data of a model is recovered exactly; the Prony fit recovers
//! Table 2; fits are deterministic; too few points is an error naming the file.

use std::path::{Path, PathBuf};

use flipflow::material::data::{parse_relaxation, read_relaxation};
use flipflow::material::{
    FitError, FitOptions, HyperelasticModel, Mode, ModeData, ModelKind, MooneyRivlin, NeoHooke,
    Ogden, OgdenTerm, PronySeries, RelaxationCurve, drucker_check, fit_model, fit_models,
    fit_prony, fit_prony_orders, prony::TABLE2_PRONY, synthetic_three_modes,
};

const MPA: f64 = 1e6;

fn exact(model: &dyn HyperelasticModel, mode: Mode, stretches: &[f64]) -> ModeData {
    ModeData {
        mode,
        stretch: stretches.to_vec(),
        stress_pa: stretches
            .iter()
            .map(|&l| model.nominal_stress_pa(mode, l))
            .collect(),
        source: format!("exact {}", mode.name()),
    }
}

fn grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// Relative RMS difference of two models over a mode's data stretches.
fn curve_difference(a: &dyn HyperelasticModel, b: &dyn HyperelasticModel, d: &ModeData) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for &l in &d.stretch {
        let (pa, pb) = (
            a.nominal_stress_pa(d.mode, l),
            b.nominal_stress_pa(d.mode, l),
        );
        num += (pa - pb).powi(2);
        den += pb * pb;
    }
    (num / den).sqrt()
}

#[test]
fn synthetic_ogden_data_is_reproduced_and_ranks_ogden3_first() {
    let data = synthetic_three_modes();
    assert_eq!(data.len(), 3);
    let results = fit_models(&ModelKind::ALL, &data, &FitOptions::default()).unwrap();
    assert_eq!(results[0].model.name(), "ogden3");
    let truth = Ogden::table1();
    for d in &data {
        let diff = curve_difference(results[0].model.as_ref(), &truth, d);
        assert!(diff < 0.01, "{:?}: fitted vs Table 1 curve {diff}", d.mode);
        // And the fit explains the data to within the noise (0.5 % relative).
        assert!(d.relative_rms_error(results[0].model.as_ref()) < 0.01);
    }
    assert!(results[0].stability.stable);
    // Ranking is by mean error, ascending.
    assert!(
        results
            .windows(2)
            .all(|w| w[0].mean_error <= w[1].mean_error)
    );
}

#[test]
fn noise_free_linear_models_are_recovered_exactly() {
    let nh = NeoHooke { c10_pa: 0.8 * MPA };
    let mr = MooneyRivlin {
        c10_pa: 0.45 * MPA,
        c01_pa: 0.12 * MPA,
    };
    for truth in [&nh as &dyn HyperelasticModel, &mr] {
        let data = vec![
            exact(truth, Mode::Uniaxial, &grid(1.05, 2.5, 20)),
            exact(truth, Mode::Planar, &grid(1.05, 2.0, 15)),
        ];
        let kind: ModelKind = truth.name().parse().unwrap();
        let r = fit_model(kind.template().as_ref(), &data, &FitOptions::default()).unwrap();
        for (p, q) in r.model.parameters().iter().zip(truth.parameters()) {
            assert!(
                (p - q).abs() < 1e-8 * q.abs(),
                "{}: {p} vs {q}",
                truth.name()
            );
        }
        assert!(r.mean_error < 1e-10);
    }
}

#[test]
fn noise_free_ogden1_is_recovered() {
    let truth = Ogden::new(vec![OgdenTerm {
        mu_pa: 1.3 * MPA,
        alpha: 3.4,
    }]);
    let data = vec![
        exact(&truth, Mode::Uniaxial, &grid(1.05, 2.5, 20)),
        exact(&truth, Mode::Equibiaxial, &grid(1.02, 1.5, 15)),
    ];
    let r = fit_model(
        ModelKind::Ogden(1).template().as_ref(),
        &data,
        &FitOptions::default(),
    )
    .unwrap();
    let p = r.model.parameters();
    assert!((p[0] - 1.3 * MPA).abs() < 1e-6 * MPA, "mu {}", p[0]);
    assert!((p[1] - 3.4).abs() < 1e-6, "alpha {}", p[1]);
}

#[test]
fn fits_are_deterministic_for_a_seed() {
    let data = synthetic_three_modes();
    let opts = FitOptions::default();
    let a = fit_model(ModelKind::Ogden(3).template().as_ref(), &data, &opts).unwrap();
    let b = fit_model(ModelKind::Ogden(3).template().as_ref(), &data, &opts).unwrap();
    assert_eq!(a.model.parameters(), b.model.parameters());
}

#[test]
fn fewer_points_than_parameters_is_an_error_naming_the_file() {
    let truth = Ogden::table1();
    let mut d = exact(&truth, Mode::Uniaxial, &[1.1, 1.5, 2.0, 2.5]);
    d.source = "few.csv (lines 2–5)".into();
    let e = fit_model(
        ModelKind::Ogden(3).template().as_ref(),
        &[d.clone()],
        &FitOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(
        e,
        FitError::TooFewPoints {
            points: 4,
            parameters: 6,
            ..
        }
    ));
    let msg = e.to_string();
    assert!(
        msg.contains("few.csv (lines 2–5)") && msg.contains("ogden3"),
        "{msg}"
    );
    // Two parameters are fine with four points.
    assert!(
        fit_model(
            ModelKind::MooneyRivlin.template().as_ref(),
            &[d],
            &FitOptions::default()
        )
        .is_ok()
    );
}

#[test]
fn drucker_check_flags_a_softening_model() {
    // A negative C10 gives a negative tangent everywhere.
    let bad = NeoHooke { c10_pa: -0.5 * MPA };
    let d = exact(
        &NeoHooke { c10_pa: 0.5 * MPA },
        Mode::Uniaxial,
        &grid(1.1, 2.0, 5),
    );
    let s = drucker_check(&bad, std::slice::from_ref(&d));
    assert!(!s.stable);
    assert_eq!(s.first_failure.map(|f| f.0), Some(Mode::Uniaxial));
    assert!(drucker_check(&Ogden::table1(), &[d]).stable);
}

fn sample(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/materials")
        .join(name)
}

#[test]
fn prony_fit_recovers_table2_from_the_sample_data() {
    let curve = read_relaxation(&sample("relaxation.csv")).unwrap();
    let (fits, pick) = fit_prony_orders(&curve, 1..=4, &FitOptions::default()).unwrap();
    assert_eq!(fits[pick].series.terms.len(), 2, "recommended order");
    let got = &fits[1].series.terms;
    for (g, t) in got.iter().zip(TABLE2_PRONY) {
        assert!((g.g - t.g).abs() < 0.005, "g {} vs {}", g.g, t.g);
        assert!(
            (g.tau_s - t.tau_s).abs() < 0.02 * t.tau_s,
            "tau {} vs {}",
            g.tau_s,
            t.tau_s
        );
    }
    // A single term cannot describe two decades of relaxation.
    assert!(fits[0].rms_error > 5.0 * fits[1].rms_error);
}

#[test]
fn prony_fit_of_noise_free_data_is_exact() {
    let s = PronySeries::table2();
    let t: Vec<f64> = std::iter::once(0.0)
        .chain((0..60).map(|i| 10f64.powf(-0.5 + 4.5 * i as f64 / 59.0)))
        .collect();
    let curve = RelaxationCurve {
        file: "exact".into(),
        g_r: t.iter().map(|&x| s.g_r(x)).collect(),
        lines: (1..=t.len()).collect(),
        time_s: t,
    };
    let f = fit_prony(&curve, 2, &FitOptions::default()).unwrap();
    assert!((f.amplitude - 1.0).abs() < 1e-8);
    for (g, e) in f.series.terms.iter().zip(TABLE2_PRONY) {
        assert!(
            (g.g - e.g).abs() < 1e-7 && (g.tau_s - e.tau_s).abs() < 1e-5 * e.tau_s,
            "{g:?}"
        );
    }
}

#[test]
fn prony_fewer_points_than_parameters_is_an_error() {
    let curve = parse_relaxation("time_s,g_r\n0,1\n10,0.9\n100,0.8\n", Path::new("r.csv")).unwrap();
    let e = fit_prony(&curve, 2, &FitOptions::default()).unwrap_err();
    assert!(e.to_string().contains("r.csv"), "{e}");
    assert!(fit_prony(&curve, 1, &FitOptions::default()).is_ok());
}

#[test]
fn ogden3_fit_is_not_seed_lucky() {
    let data = synthetic_three_modes();
    let truth = Ogden::table1();
    for seed in [1, 2, 3] {
        let opts = FitOptions {
            seed,
            ..FitOptions::default()
        };
        let r = fit_model(ModelKind::Ogden(3).template().as_ref(), &data, &opts).unwrap();
        for d in &data {
            let diff = curve_difference(r.model.as_ref(), &truth, d);
            assert!(diff < 0.01, "seed {seed} {:?}: {diff}", d.mode);
        }
    }
}

#[test]
fn noise_free_arruda_boyce_is_recovered() {
    let truth = flipflow::material::ArrudaBoyce {
        mu_pa: 0.9 * MPA,
        lambda_m: 2.5,
    };
    let data = vec![
        exact(&truth, Mode::Uniaxial, &grid(1.05, 2.2, 20)),
        exact(&truth, Mode::Planar, &grid(1.05, 1.8, 15)),
    ];
    let r = fit_model(
        ModelKind::ArrudaBoyce.template().as_ref(),
        &data,
        &FitOptions::default(),
    )
    .unwrap();
    let p = r.model.parameters();
    assert!((p[0] - 0.9 * MPA).abs() < 1e-5 * MPA, "mu {}", p[0]);
    assert!((p[1] - 2.5).abs() < 1e-5, "lambda_m {}", p[1]);
}
