//! The RON material block: defaults are the paper's Tables 1–2, snippets printed by
//! `flipflow fit` parse back, and the sample data in `assets/materials/` is exactly
//! what the generator writes.

use std::path::Path;

use flipflow::material::fit::FitOptions;
use flipflow::material::report::{hyperelastic_ron, prony_ron};
use flipflow::material::spec::to_ron_snippet;
use flipflow::material::{
    HyperelasticSpec, Mode, ModelKind, PanelMaterial, PronySeries, fit_models, fit_prony,
    ogden::TABLE1_OGDEN, prony::TABLE2_PRONY, synthetic, synthetic_three_modes,
};

#[test]
fn default_material_is_tables_1_and_2_in_si() {
    let m = PanelMaterial::default();
    let HyperelasticSpec::Ogden { terms } = &m.hyperelastic else {
        panic!("default is Ogden")
    };
    for (t, (alpha, mu_mpa)) in terms.iter().zip(TABLE1_OGDEN) {
        assert_eq!(t.alpha, alpha);
        assert!((t.mu_pa - mu_mpa * 1e6).abs() < 1e-6);
    }
    assert_eq!(m.prony, TABLE2_PRONY.to_vec());
    let back: PanelMaterial = ron::from_str(&to_ron_snippet(&m, 3)).unwrap();
    assert_eq!(back, m);
}

#[test]
fn printed_snippets_paste_into_a_material_block() {
    let data = synthetic_three_modes();
    let fits = fit_models(
        &[ModelKind::Ogden(3), ModelKind::MooneyRivlin],
        &data,
        &FitOptions::default(),
    )
    .unwrap();
    let curve = flipflow::material::data::read_relaxation(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/materials/relaxation.csv"),
    )
    .unwrap();
    let pf = fit_prony(&curve, 2, &FitOptions::default()).unwrap();
    let block = format!("(\n{}{})", hyperelastic_ron(&fits), prony_ron(&pf));
    let m: PanelMaterial = ron::from_str(&block).unwrap_or_else(|e| panic!("{e}\n{block}"));
    let model = m.hyperelastic.build();
    for l in [1.1, 1.5, 2.0] {
        let (a, b) = (
            model.planar_nominal_stress_pa(l),
            fits[0].model.nominal_stress_pa(Mode::Planar, l),
        );
        assert!((a - b).abs() <= 1e-9 * b.abs());
    }
    assert_eq!(PronySeries::new(m.prony).g_r(100.0), pf.series.g_r(100.0));
}

#[test]
fn unknown_fields_are_rejected() {
    let e = ron::from_str::<PanelMaterial>(
        "(hyperelastic: NeoHooke(c10_pa: 1.0, c20_pa: 2.0), prony: [])",
    );
    assert!(e.is_err());
}

#[test]
fn sample_assets_are_reproducible() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/materials");
    for (name, text) in synthetic::sample_files() {
        let on_disk = std::fs::read_to_string(dir.join(name)).unwrap();
        assert_eq!(on_disk, text, "{name} differs from `flipflow fit synth`");
        assert!(
            on_disk.starts_with("# SYNTHETIC"),
            "{name} is labelled synthetic"
        );
    }
}
