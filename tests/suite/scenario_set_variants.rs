//! Contract: `--set` reaches enum fields. A unit variant by its name
//! (`analysis.amplitude=PeakToPeak`, `machine.shear_springs.viscous.method=…`), a
//! variant with data as a JSON object (`x0_policy={"Fixed": {"x0_mm": 9.58}}`) and a
//! field inside the variant in use (`x0_policy.min_mm=2`) change the scenario and what
//! the lumped run does with it; a wrong variant name, or a field of the variant not in
//! use, is a one-line error naming the file, the assignment and the accepted names.

use flipflow::engine::RunOptions;
use flipflow::lumped::simulate;
use flipflow::scenario::{AmplitudeConvention, FractionalMethod, Scenario, X0Policy};

const ORIGIN: &str = "worlds/baseline.ron";

fn baseline() -> Scenario {
    Scenario::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(ORIGIN)).unwrap()
}

fn set(s: &Scenario, sets: &[&str]) -> Result<Scenario, String> {
    let mut t = s.clone();
    let sets: Vec<String> = sets.iter().map(|x| x.to_string()).collect();
    t.apply_overrides(&sets).map_err(|e| e.to_string())?;
    t.validate().map_err(|e| e.to_string())?;
    Ok(t)
}

#[test]
fn unit_variants_by_name_reach_the_scenario_and_the_run() {
    let base = baseline();
    let p2p = set(&base, &["analysis.amplitude=PeakToPeak"]).unwrap();
    assert_eq!(p2p.analysis.amplitude, AmplitudeConvention::PeakToPeak);
    assert_eq!(
        set(&p2p, &["analysis.amplitude=ZeroToPeak"]).unwrap(),
        base,
        "and back"
    );
    // The same motion read peak-to-peak: exactly twice the zero-to-peak amplitude.
    let (a, b) = (
        simulate(&base, RunOptions::default()).unwrap(),
        simulate(&p2p, RunOptions::default()).unwrap(),
    );
    assert_eq!(b.steady.x2.steady_mean, 2.0 * a.steady.x2.steady_mean);
    assert_eq!(b.trace.channel("x2_m"), a.trace.channel("x2_m"));

    let gl = set(
        &base,
        &["machine.shear_springs.viscous.method=GrunwaldLetnikov"],
    )
    .unwrap();
    assert_eq!(
        gl.machine.shear_springs.viscous.method,
        FractionalMethod::GrunwaldLetnikov
    );
    // The full-memory sum gives a different (if close) viscous force.
    let short = |s: &Scenario| {
        let mut s = s.clone();
        s.solver.duration_s = 0.5;
        s.analysis.min_steady_cycles = 1;
        simulate(&s, RunOptions::default()).unwrap().trace
    };
    let (fa, fb) = (short(&base), short(&gl));
    let (va, vb) = (
        fa.channel("rss_viscous_force_n").unwrap(),
        fb.channel("rss_viscous_force_n").unwrap(),
    );
    assert!(
        va.iter().zip(vb).any(|(x, y)| x != y),
        "the method reaches the spring"
    );
}

#[test]
fn variants_with_data_switch_and_their_fields_are_reachable() {
    let base = baseline();
    let fixed = set(
        &base,
        &[r#"machine.shear_springs.x0_policy={"Fixed": {"x0_mm": 9.58}}"#],
    )
    .unwrap();
    assert_eq!(
        fixed.machine.shear_springs.x0_policy,
        X0Policy::Fixed { x0_mm: 9.58 }
    );
    // The run holds x0 at the fixed value.
    let mut short = fixed.clone();
    short.solver.duration_s = 0.5;
    let x0 = simulate(&short, RunOptions::default()).unwrap().trace;
    assert!(
        x0.channel("rss_x0_m")
            .unwrap()
            .iter()
            .all(|x| *x == 9.58e-3)
    );
    // A field of the variant in use, through the variant.
    let moved = set(&fixed, &["machine.shear_springs.x0_policy.x0_mm=5"]).unwrap();
    assert_eq!(
        moved.machine.shear_springs.x0_policy,
        X0Policy::Fixed { x0_mm: 5.0 }
    );
    let clamp = set(&base, &["machine.shear_springs.x0_policy.min_mm=1.2"]).unwrap();
    let X0Policy::PreviousPeriod { min_mm, .. } = clamp.machine.shear_springs.x0_policy else {
        panic!("still PreviousPeriod");
    };
    assert_eq!(min_mm, 1.2);
}

#[test]
fn a_wrong_variant_name_is_a_located_error() {
    let base = baseline();
    let e = set(&base, &["analysis.amplitude=PeakToPeek"]).unwrap_err();
    for part in [
        ORIGIN,
        "--set analysis.amplitude=PeakToPeek",
        "PeakToPeek",
        "ZeroToPeak",
        "PeakToPeak",
    ] {
        assert!(e.contains(part), "`{part}` missing from: {e}");
    }
    assert!(!e.contains('\n'), "one line: {e}");

    let e = set(
        &base,
        &[r#"machine.shear_springs.x0_policy={"Fixd": {"x0_mm": 9.58}}"#],
    )
    .unwrap_err();
    for part in [ORIGIN, "x0_policy", "Fixd", "PreviousPeriod", "Fixed"] {
        assert!(e.contains(part), "`{part}` missing from: {e}");
    }
    // A field of the other variant: the fields of the variant in use are listed.
    let e = set(&base, &["machine.shear_springs.x0_policy.x0_mm=5"]).unwrap_err();
    for part in [ORIGIN, "x0_mm", "min_mm", "max_mm", "initial_mm"] {
        assert!(e.contains(part), "`{part}` missing from: {e}");
    }
}
