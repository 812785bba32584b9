//! `flipflow fit` end to end: outputs on good data, a non-zero exit and no output
//! file on bad data.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_flipflow"))
}

fn sample(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/materials")
        .join(name)
}

#[test]
fn hyperelastic_json_ranks_ogden3_first_and_writes_outputs() {
    let out = common::scratch("fit", "ok").join("out");
    let o = bin()
        .args(["fit", "hyperelastic", "--json", "--uniaxial"])
        .arg(sample("uniaxial.csv"))
        .arg("--compression")
        .arg(sample("compression.csv"))
        .arg("--planar")
        .arg(sample("planar.csv"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_slice(&o.stdout).expect("stdout is one JSON document");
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
    let o = bin()
        .args(["fit", "hyperelastic", "--uniaxial"])
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("u.csv:3:2:"), "{err}");
    assert!(!out.exists(), "no output folder on bad input");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn prony_fails_on_unsorted_times_and_succeeds_on_the_sample() {
    let dir = common::scratch("fit", "prony");
    let bad = dir.join("r.csv");
    std::fs::write(&bad, "time_s,force_n\n0,100\n20,90\n10,95\n").unwrap();
    let out = dir.join("out");
    let o = bin()
        .args(["fit", "prony", "--relaxation"])
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("r.csv:4:1:"));
    assert!(!out.exists());

    let o = bin()
        .args(["fit", "prony", "--json", "--terms", "1..3", "--relaxation"])
        .arg(sample("relaxation.csv"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["recommended_order"], 2);
    assert_eq!(v["fits"].as_array().unwrap().len(), 3);
    assert!(out.join("prony.png").is_file() && out.join("prony.ron").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_terms_are_rejected() {
    let out = common::scratch("fit", "terms").join("out");
    let o = bin()
        .args(["fit", "prony", "--terms", "0..5", "--relaxation"])
        .arg(sample("relaxation.csv"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--terms"));
    assert!(!out.exists());
}

#[test]
fn equibiaxial_file_is_used_directly_and_conflicts_with_compression() {
    let out = common::scratch("fit", "equi").join("out");
    let o = bin()
        .args([
            "fit",
            "hyperelastic",
            "--json",
            "--models",
            "nh,ogden1",
            "--uniaxial",
        ])
        .arg(sample("uniaxial.csv"))
        .arg("--equibiaxial")
        .arg(sample("equibiaxial.csv"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["data"][1]["mode"], "equibiaxial");
    assert_eq!(v["data"][1]["points"], 20);
    assert_eq!(v["models"].as_array().unwrap().len(), 2);

    let out2 = common::scratch("fit", "conflict").join("out");
    let o = bin()
        .args(["fit", "hyperelastic", "--uniaxial"])
        .arg(sample("uniaxial.csv"))
        .arg("--equibiaxial")
        .arg(sample("equibiaxial.csv"))
        .arg("--compression")
        .arg(sample("compression.csv"))
        .arg("--out")
        .arg(&out2)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(!out2.exists());
}
