//! Contract: γ of the baseline spring from the design problem equals the γ computed
//! from `flipflow lumped` runs of the same cases (library and command line), and the
//! §4.1 "all three" case of `flipflow paper`.

use flipflow::engine::RunOptions;
use std::path::Path;
use std::process::Command;

use flipflow::lumped::{self, cases::gamma_pct, paper_cases};
use flipflow::optimize::spring_design::SpringDesign;
use flipflow::optimize::study::Study;
use flipflow::scenario::Scenario;

fn baseline_design() -> SpringDesign {
    Study::load(Path::new("worlds/optimize.ron"), &[])
        .unwrap()
        .problem
}

#[test]
fn baseline_gamma_equals_lumped_runs_of_the_same_cases() {
    let design = baseline_design();
    let poly = design.scenario().machine.shear_springs.elastic_poly.clone();
    let from_optimize = design.assess(&poly).unwrap().gamma_pct;

    // The same two runs as `flipflow lumped worlds/baseline.ron [--set …]` makes.
    let world = Path::new("worlds/baseline.ron");
    let nominal = lumped::simulate(&Scenario::load(world).unwrap(), RunOptions::default()).unwrap();
    let changed = lumped::simulate(
        &Scenario::load_with(world, design.changed_overrides()).unwrap(),
        RunOptions::default(),
    )
    .unwrap();
    let from_lumped = gamma_pct(nominal.steady.x2.steady_mean, changed.steady.x2.steady_mean);
    assert!(from_optimize > 0.0);
    assert!(
        (from_optimize - from_lumped).abs() < 1e-12,
        "{from_optimize} vs {from_lumped}"
    );

    // And `flipflow paper`'s combined case is the same change.
    let paper = paper_cases(&Scenario::load(world).unwrap()).unwrap();
    let all = paper
        .cases
        .iter()
        .find(|c| c.overrides.len() == design.changed_overrides().len())
        .expect("combined case");
    assert_eq!(all.overrides, design.changed_overrides());
    assert!((all.change_pct - from_optimize).abs() < 1e-12);
}

fn lumped_x2_mm(sets: &[String]) -> f64 {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_flipflow"));
    cmd.args(["lumped", "worlds/baseline.ron", "--json", "--no-files"]);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    v["x2_mm"].as_f64().unwrap()
}

#[test]
fn baseline_gamma_equals_the_command_line_lumped_runs() {
    let design = baseline_design();
    let poly = design.scenario().machine.shear_springs.elastic_poly.clone();
    let from_optimize = design.assess(&poly).unwrap().gamma_pct;
    let a = lumped_x2_mm(&[]);
    let b = lumped_x2_mm(design.changed_overrides());
    // JSON carries millimetres (m × 1e3), so agreement is to rounding, not bits.
    assert!((gamma_pct(a, b) - from_optimize).abs() < 1e-9 * from_optimize);
}
