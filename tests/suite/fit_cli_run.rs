//! `flipflow fit` end to end: outputs on good data, a non-zero exit and no output
//! file on bad data.

use crate::common;

use std::path::Path;
use std::process::Output;

/// `flipflow fit ARGS --out OUT`; `@name` in ARGS stands for the sample file
/// `assets/materials/name`.
fn fit(args: &[&str], out: &Path) -> Output {
    let samples = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/materials");
    let args: Vec<std::ffi::OsString> = args
        .iter()
        .map(|a| match a.strip_prefix('@') {
            Some(name) => samples.join(name).into_os_string(),
            None => a.into(),
        })
        .collect();
    std::process::Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .arg("fit")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// The command failed, said `expect` on stderr, and wrote no output folder.
fn refused(o: &Output, expect: &str, out: &Path) {
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(expect), "`{expect}` missing from {err}");
    assert!(!out.exists(), "no output folder on bad input");
}

/// The command succeeded and printed one JSON document.
fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("stdout is one JSON document")
}

#[test]
fn hyperelastic_json_ranks_ogden3_first_and_writes_outputs() {
    let out = common::scratch("fit", "ok").join("out");
    let v = json(&fit(
        &[
            "hyperelastic",
            "--json",
            "--uniaxial",
            "@uniaxial.csv",
            "--compression",
            "@compression.csv",
            "--planar",
            "@planar.csv",
        ],
        &out,
    ));
    assert_eq!(v["models"][0]["model"], "ogden3");
    assert_eq!(v["models"].as_array().unwrap().len(), 5);
    assert_eq!(v["data"].as_array().unwrap().len(), 3);
    let png = std::fs::read(out.join("hyperelastic.png")).unwrap();
    assert_eq!(&png[..4], b"\x89PNG");
    for f in ["hyperelastic.csv", "hyperelastic.json", "hyperelastic.ron"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left");
    let _ = std::fs::remove_dir_all(out.parent().unwrap());
}

#[test]
fn bad_hyperelastic_input_fails_without_output() {
    let dir = common::scratch("fit", "bad");
    let bad = dir.join("u.csv");
    std::fs::write(&bad, "strain,nominal_stress_mpa\n0.1,1.0\n0.2,NaN\n").unwrap();
    let out = dir.join("out");
    let o = fit(&["hyperelastic", "--uniaxial", bad.to_str().unwrap()], &out);
    refused(&o, "u.csv:3:2:", &out);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn prony_fails_on_unsorted_times_and_succeeds_on_the_sample() {
    let dir = common::scratch("fit", "prony");
    let bad = dir.join("r.csv");
    std::fs::write(&bad, "time_s,force_n\n0,100\n20,90\n10,95\n").unwrap();
    let out = dir.join("out");
    let o = fit(&["prony", "--relaxation", bad.to_str().unwrap()], &out);
    refused(&o, "r.csv:4:1:", &out);

    let v = json(&fit(
        &[
            "prony",
            "--json",
            "--terms",
            "1..3",
            "--relaxation",
            "@relaxation.csv",
        ],
        &out,
    ));
    assert_eq!(v["recommended_order"], 2);
    assert_eq!(v["fits"].as_array().unwrap().len(), 3);
    assert!(out.join("prony.png").is_file() && out.join("prony.ron").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_terms_are_rejected() {
    let out = common::scratch("fit", "terms").join("out");
    let o = fit(
        &[
            "prony",
            "--terms",
            "0..5",
            "--relaxation",
            "@relaxation.csv",
        ],
        &out,
    );
    refused(&o, "--terms", &out);
}

#[test]
fn equibiaxial_file_is_used_directly_and_conflicts_with_compression() {
    let out = common::scratch("fit", "equi").join("out");
    let v = json(&fit(
        &[
            "hyperelastic",
            "--json",
            "--models",
            "nh,ogden1",
            "--uniaxial",
            "@uniaxial.csv",
            "--equibiaxial",
            "@equibiaxial.csv",
        ],
        &out,
    ));
    assert_eq!(v["data"][1]["mode"], "equibiaxial");
    assert_eq!(v["data"][1]["points"], 20);
    assert_eq!(v["models"].as_array().unwrap().len(), 2);

    let out2 = common::scratch("fit", "conflict").join("out");
    let o = fit(
        &[
            "hyperelastic",
            "--uniaxial",
            "@uniaxial.csv",
            "--equibiaxial",
            "@equibiaxial.csv",
            "--compression",
            "@compression.csv",
        ],
        &out2,
    );
    refused(&o, "compression", &out2);
}
