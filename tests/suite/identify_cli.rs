//! `flipflow identify` rejects bad input with one clear line naming the file and field,
//! exits non-zero and writes no output.

use std::process::Command;

fn flipflow() -> Command {
    Command::new(env!("CARGO_BIN_EXE_flipflow"))
}

#[test]
fn bad_identify_value_names_the_field_and_writes_nothing() {
    let out = tempdir("bad_value");
    let o = flipflow()
        .args(["identify", "worlds/panel_identify.ron", "--particles", "0"])
        .args(["--set", "identify.dt_s=-1", "--out"])
        .arg(&out)
        .output()
        .expect("run");
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("worlds/panel_identify.ron"), "{err}");
    assert!(err.contains("identify.dt_s"), "{err}");
    assert!(!out.exists());
}

#[test]
fn too_few_segments_is_rejected() {
    let out = tempdir("segments");
    let o = flipflow()
        .args([
            "identify",
            "worlds/panel_identify.ron",
            "--set",
            "panel_chain.segments=1",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run");
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("panel_chain.segments"));
    assert!(!out.exists());
}

#[test]
fn world_without_identify_block_is_an_error() {
    let out = tempdir("no_block");
    let o = flipflow()
        .args(["identify", "worlds/baseline.ron", "--out"])
        .arg(&out)
        .output()
        .expect("run");
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("identify"));
    assert!(!out.exists());
}

fn tempdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!(
        "flipflow_identify_cli_{name}_{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn old_stand_in_particle_fields_are_rejected_by_name() {
    let out = tempdir("old_fields");
    let world = std::env::temp_dir().join(format!(
        "flipflow_identify_cli_old_{}.ron",
        std::process::id()
    ));
    std::fs::write(
        &world,
        "(name: \"old\", identify: (dt_s: 1.0e-4, particle_radii_m: [0.0045]))",
    )
    .expect("write");
    let o = flipflow()
        .arg("identify")
        .arg(&world)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run");
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&*world.to_string_lossy()), "{err}");
    assert!(err.contains("particle_radii_m"), "{err}");
    assert!(!out.exists());
    let _ = std::fs::remove_file(&world);
}
