//! Contract: the design problem of Table 4 maps a, b, c onto k'_e with the bounds of
//! the study file; a Pareto spring's `--set` override reproduces it bit for bit in any
//! scenario; bad study files fail with errors naming the place; the dynamic stiffness
//! of a purely elastic spring is k_e(X).

use std::path::{Path, PathBuf};

use flipflow::optimize::dynamic_stiffness::dynamic_stiffness_curve;
use flipflow::optimize::spring_design::SpringDesign;
use flipflow::optimize::study::{Study, StudyError};
use flipflow::optimize::{Nsga2Error, Problem};
use flipflow::scenario::{InputError, Scenario, X0Policy};
use flipflow::spring::polynomial;

fn temp_study(name: &str, text: &str) -> PathBuf {
    // One folder per study file: tests run in parallel, and a shared folder let one
    // test overwrite `baseline.ron` while another was reading it.
    let dir = std::env::temp_dir().join(format!(
        "flipflow-optimize-test-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let world = std::fs::read_to_string("worlds/baseline.ron").unwrap();
    std::fs::write(dir.join("baseline.ron"), world).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn variables_map_onto_the_table4_polynomial_within_the_study_bounds() {
    let path = temp_study(
        "bounds.ron",
        r#"(scenario: "baseline.ron", design: (base_stiffness_n_per_mm: 207.77,
            upper_bounds: (a: 3.0, b: 0.5, c: 0.025)))"#,
    );
    let study = Study::load(&path, &[]).unwrap();
    let p = &study.problem;
    assert_eq!(p.bounds(), vec![(0.0, 3.0), (0.0, 0.5), (0.0, 0.025)]);
    assert_eq!((p.n_vars(), p.n_objectives(), p.n_constraints()), (3, 2, 2));
    assert_eq!(
        p.elastic_poly(&[1.0, 2.0, 3.0]),
        vec![207.77, 1.0, 2.0, 3.0]
    );
    // Defaults: Table 5.
    let s = study.solver.settings();
    assert_eq!(s.population(), 150);
}

#[test]
fn set_override_round_trips_exactly() {
    let poly = vec![207.77, 0.1 + 0.2, 1e-17, 12.345_678_901_234_567];
    let assignment = SpringDesign::set_override(&poly);
    assert!(assignment.starts_with("machine.shear_springs.elastic_poly=["));
    let s = Scenario::load_with(Path::new("worlds/baseline.ron"), &[assignment]).unwrap();
    let got = &s.machine.shear_springs.elastic_poly;
    assert_eq!(got.len(), poly.len());
    for (a, b) in got.iter().zip(&poly) {
        assert_eq!(a.to_bits(), b.to_bits(), "{got:?} vs {poly:?}");
    }
}

#[test]
fn bad_study_files_name_the_place() {
    let path = temp_study("typo.ron", "(scenario: \"baseline.ron\",\n  desing: ())");
    match Study::load(&path, &[]) {
        Err(StudyError::Input(InputError::Syntax { line, .. })) => assert_eq!(line, 2),
        other => panic!("expected Syntax, got {other:?}"),
    }
    let path = temp_study(
        "negative.ron",
        r#"(scenario: "baseline.ron", design: (upper_bounds: (a: -1.0, b: 1.0, c: 1.0)))"#,
    );
    match Study::load(&path, &[]) {
        Err(StudyError::Invalid { field, value, .. }) => {
            assert_eq!((field.as_str(), value), ("design.upper_bounds.a", -1.0));
        }
        other => panic!("expected Invalid, got {other:?}"),
    }
    let path = temp_study(
        "fraction.ron",
        r#"(scenario: "baseline.ron", nsga2: (pareto_fraction: 1.5))"#,
    );
    assert!(matches!(
        Study::load(&path, &[]),
        Err(StudyError::Nsga2 {
            error: Nsga2Error::InvalidSetting {
                field: "pareto_fraction",
                ..
            },
            ..
        })
    ));
    let path = temp_study("ok.ron", r#"(scenario: "baseline.ron")"#);
    assert!(matches!(
        Study::load_with(&path, &["nsga2.populaton_size=3".into()], &[]),
        Err(StudyError::Input(InputError::UnknownPath { .. }))
    ));
    let loaded = Study::load_with(&path, &["nsga2.population_size=12".into()], &[]).unwrap();
    assert_eq!(loaded.solver.settings().population(), 12);
    let path = temp_study("missing.ron", r#"(scenario: "nowhere.ron")"#);
    assert!(matches!(
        Study::load(&path, &[]),
        Err(StudyError::Scenario(_))
    ));
}

#[test]
fn dynamic_stiffness_of_an_elastic_spring_is_its_k_e_at_the_amplitude() {
    let mut springs = Scenario::default().machine.shear_springs;
    springs.friction.enabled = false;
    springs.viscous.enabled = false;
    springs.elastic_poly = vec![207.77, 3.0, 0.1, 0.01];
    let amplitudes = [2e-3, 5e-3, 10e-3, 15e-3];
    let curve = dynamic_stiffness_curve(&springs, 70.0, &amplitudes).unwrap();
    for p in &curve {
        // x0 = half the peak-to-peak of the previous period = X, so F = k_e(X)·x and
        // (F_max − F_min)/(X_max − X_min) = k_e(X).
        let expected = polynomial::stiffness_n_per_m(&springs.elastic_poly, p.amplitude_m);
        assert!(
            (p.stiffness_n_per_m - expected).abs() < 1e-9 * expected,
            "{p:?} vs {expected}"
        );
    }
    // With a fixed x0 the stiffness does not depend on the amplitude.
    springs.x0_policy = X0Policy::Fixed { x0_mm: 8.0 };
    let curve = dynamic_stiffness_curve(&springs, 70.0, &amplitudes).unwrap();
    let k8 = polynomial::stiffness_n_per_m(&springs.elastic_poly, 8e-3);
    for p in &curve {
        assert!((p.stiffness_n_per_m - k8).abs() < 1e-9 * k8);
    }
}

#[test]
fn working_stroke_constraint_compares_the_nominal_amplitude() {
    let path = temp_study("stroke.ron", r#"(scenario: "baseline.ron")"#);
    let free = Study::load(&path, &[]).unwrap().problem;
    let x = [0.0, 0.0, 0.0];
    let a = free.assess(&free.elastic_poly(&x)).unwrap();
    let x2_mm = a.nominal.x2.steady_mean * 1e3;
    assert_eq!(free.evaluate(&x).violation(), 0.0);
    // Just above and just below this spring's own amplitude.
    let above = format!("design.min_x2_mm={}", x2_mm * 1.01);
    let strict = Study::load_with(&path, &[above], &[]).unwrap().problem;
    let e = strict.evaluate(&x);
    assert!((e.constraints[1] - 0.01 / 1.01).abs() < 1e-9, "{e:?}");
    let below = format!("design.min_x2_mm={}", x2_mm * 0.99);
    let loose = Study::load_with(&path, &[below], &[]).unwrap().problem;
    assert_eq!(loose.evaluate(&x).violation(), 0.0);
    assert_eq!(loose.evaluate(&x).objectives, e.objectives);
}
