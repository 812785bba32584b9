//! Contract: bad input gets a one-line error naming the file and the field (with
//! line:column for syntax), a non-zero exit, and no output file.

use crate::common;

use std::path::Path;
use std::process::Command;

/// Run `flipflow lumped FILE --out DIR ARGS…`; assert failure, a single stderr line
/// containing every `expect` fragment, and an empty output folder.
fn fails(name: &str, ron: Option<&str>, args: &[&str], expect: &[&str]) {
    let dir = common::scratch("bad", name);
    let default = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/baseline.ron");
    let file = crate::cli_support::case_file(&dir, name, ron, &default);
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .arg("lumped")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(args)
        .output()
        .unwrap();
    crate::cli_support::one_line_failure(name, &o, expect);
    assert!(
        !out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(),
        "{name}: output written"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unknown_field() {
    fails(
        "unknown",
        Some("(\n  machine: (bogus: 1.0),\n)\n"),
        &[],
        &["unknown.ron:2:", "bogus"],
    );
}

#[test]
fn wrong_type() {
    fails(
        "wrongtype",
        Some("(machine: (main_frame: (mass_kg: \"heavy\")))\n"),
        &[],
        &["wrongtype.ron:1:", "float"],
    );
}

#[test]
fn syntax_error() {
    fails(
        "syntax",
        Some("(machine: (main_frame: (mass_kg: 1.0)\n"),
        &[],
        &["syntax.ron:1:"],
    );
}

#[test]
fn negative_mass() {
    fails(
        "negmass",
        Some("(machine: (floating_frame: (mass_kg: -1309.0)))\n"),
        &[],
        &["negmass.ron", "machine.floating_frame.mass_kg", "positive"],
    );
}

#[test]
fn zero_mass() {
    fails(
        "zeromass",
        None,
        &["--set", "machine.main_frame.mass_kg=0"],
        &["baseline.ron", "machine.main_frame.mass_kg"],
    );
}

#[test]
fn non_positive_dt() {
    fails(
        "dt0",
        None,
        &["--set", "solver.dt_s=0"],
        &["baseline.ron", "solver.dt_s"],
    );
    fails(
        "dtneg",
        None,
        &["--set", "solver.dt_s=-1e-4"],
        &["baseline.ron", "solver.dt_s"],
    );
}

#[test]
fn too_few_steps_per_period() {
    fails(
        "steps",
        None,
        &["--set", "solver.steps_per_period=49"],
        &["solver.steps_per_period", "50"],
    );
    fails(
        "coarsedt",
        None,
        &["--set", "solver.dt_s=0.002"],
        &["solver.dt_s", "steps per excitation period"],
    );
}

#[test]
fn no_output_samples() {
    fails(
        "nosamples",
        None,
        &["--set", "solver.output_samples_per_period=0"],
        &["solver.output_samples_per_period", "at least 1"],
    );
}

#[test]
fn non_positive_omega() {
    fails(
        "omega0",
        None,
        &["--set", "machine.exciter.omega_rad_s=0"],
        &["machine.exciter.omega_rad_s"],
    );
    fails(
        "omeganeg",
        None,
        &["--set", "machine.exciter.omega_rad_s=-70"],
        &["machine.exciter.omega_rad_s"],
    );
}

#[test]
fn set_path_that_does_not_exist() {
    fails(
        "setpath",
        None,
        &["--set", "machine.exciter.omegaa=70"],
        &["baseline.ron", "omegaa", "omega_rad_s"],
    );
    fails(
        "settype",
        None,
        &["--set", "machine.exciter.omega_rad_s=fast"],
        &["omega_rad_s", "fast"],
    );
}

#[test]
fn unreadable_file() {
    let dir = common::scratch("bad", "unreadable");
    let missing = dir.join("missing.ron");
    let o = Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .args(["lumped"])
        .arg(&missing)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("missing.ron") && err.contains("cannot read"),
        "{err}"
    );
    assert!(!dir.join("out").exists());
}
