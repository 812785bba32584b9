//! Contract: a study split with `--shard I/N` (any N, also N not dividing the items and
//! N larger than them) and put back together by `flipflow merge` gives the files of a
//! single run, bit for bit; `merge` refuses a set of shards that is not one whole
//! study, in one line, writing nothing; a complete shard is skipped on a re-run; the
//! scheduler's array index is read only when asked for.

use std::path::Path;
use std::process::Command;

use crate::common;

/// Run flipflow with `env` set and the shard variables of the caller's environment
/// removed; (success, stdout, stderr).
fn flipflow_env(args: &[&str], env: &[(&str, &str)]) -> (bool, String, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_flipflow"));
    c.current_dir(env!("CARGO_MANIFEST_DIR")).args(args);
    for k in [
        "FLIPFLOW_SHARD",
        "FLIPFLOW_SHARD_COUNT",
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_STEP",
        "JOB_COMPLETION_INDEX",
    ] {
        c.env_remove(k);
    }
    c.envs(env.iter().copied());
    let o = c.output().unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn flipflow(args: &[&str]) -> (bool, String, String) {
    flipflow_env(args, &[])
}

fn ok(args: &[&str]) -> String {
    let (ok, out, err) = flipflow(args);
    assert!(ok, "flipflow {args:?} failed: {err}");
    out
}

/// A sweep study with three curves (`--vary` with two values and `--no-material`) of
/// 5 points: 15 items.
fn sweep_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "sweep",
        "worlds/baseline.ron",
        "--omega",
        "60:80:5",
        "--vary",
        "machine.panel.stiffness_n_per_m=3600,7200",
        "--no-material",
        "--out",
        out,
    ];
    a.extend_from_slice(extra);
    a
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn sweep_shards_merge_to_the_single_run_bit_for_bit() {
    let dir = common::scratch("study_shards", "sweep");
    let single = dir.join("single");
    ok(&sweep_args(single.to_str().unwrap(), &[]));
    // 1: trivial; 2, 3: do not divide 5 points; 7: more shards than points.
    for n in [1usize, 2, 3, 7] {
        let study = dir.join(format!("n{n}"));
        let s = study.to_str().unwrap();
        for i in 0..n {
            let shard = format!("{i}/{n}");
            ok(&sweep_args(s, &["--shard", &shard]));
            assert!(study.join(format!("shard-{i}-of-{n}/shard.json")).is_file());
        }
        let out = ok(&["merge", s]);
        assert!(out.contains(&format!("merged {n} shard(s)")), "{out}");
        for f in ["sweep.csv", "sweep.png"] {
            assert!(
                read(&study.join(f)) == read(&single.join(f)),
                "{f} merged from {n} shards differs from the single run's"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A small identification: counts 0 (one run) and 6 (two replicates): 3 rig runs.
fn identify_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "identify",
        "worlds/panel_identify.ron",
        "--particles",
        "0,6",
        "--replicates",
        "2",
        "--degree",
        "1",
        "--set",
        "identify.settle_s=0.02",
        "--set",
        "identify.ramp_cycles=1",
        "--set",
        "identify.drive_cycles=3",
        "--set",
        "identify.steady_cycles=2",
        "--out",
        out,
    ];
    a.extend_from_slice(extra);
    a
}

/// identify.csv without its wall-clock column (`wall_s`, the only one that differs
/// between two runs of the same identification).
fn without_wall_clock(p: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(p).unwrap();
    let header = r.headers().unwrap().clone();
    let wall = header
        .iter()
        .position(|h| h == "wall_s")
        .expect("wall_s column");
    let mut rows = vec![header.iter().map(String::from).collect::<Vec<_>>()];
    for rec in r.records() {
        let rec = rec.unwrap();
        rows.push(
            rec.iter()
                .enumerate()
                .map(|(k, v)| if k == wall { String::new() } else { v.into() })
                .collect(),
        );
    }
    rows
}

#[test]
fn identify_shards_merge_to_the_single_run_bit_for_bit() {
    let dir = common::scratch("study_shards", "identify");
    let single = dir.join("single");
    ok(&identify_args(single.to_str().unwrap(), &[]));
    // 2 does not divide the 3 rig runs; 4 is more shards than runs.
    for n in [2usize, 4] {
        let study = dir.join(format!("n{n}"));
        let s = study.to_str().unwrap();
        for i in 0..n {
            let shard = format!("{i}/{n}");
            ok(&identify_args(s, &["--shard", &shard]));
        }
        let json: serde_json::Value =
            serde_json::from_str(&ok(&["merge", s, "--json"])).expect("merge --json");
        assert_eq!(json["command"], "identify");
        assert_eq!(json["shards"].as_u64(), Some(n as u64));
        assert_eq!(json["items"].as_u64(), Some(3));
        let wrote: Vec<&str> = json["wrote"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_str().unwrap())
            .collect();
        assert!(
            wrote.iter().any(|f| f.ends_with("identify.csv"))
                && wrote.iter().all(|f| Path::new(f).exists()),
            "{wrote:?}"
        );
        let a = without_wall_clock(&single.join("identify.csv"));
        assert_eq!(a.len(), 3, "header and two counts");
        assert_eq!(
            a,
            without_wall_clock(&study.join("identify.csv")),
            "{n} shards"
        );
        for f in [
            "identify_trace_0.csv",
            "identify_trace_6.csv",
            "identify_loops.png",
            "identify_k_theta.png",
        ] {
            assert!(
                read(&study.join(f)) == read(&single.join(f)),
                "{f} merged from {n} shards differs from the single run's"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `merge` fails with one line containing every one of `needles`, and writes no file
/// into `out`.
fn refused(args: &[&str], needles: &[&str], out: &Path) {
    let (success, _, err) = flipflow(args);
    assert!(!success, "merge {args:?} should fail");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} not in: {err}");
    }
    for f in ["sweep.csv", "sweep.png"] {
        assert!(!out.join(f).exists(), "{f} written although merge refused");
    }
}

#[test]
fn merge_refuses_what_is_not_one_whole_study() {
    let dir = common::scratch("study_shards", "refuse");
    let a = dir.join("a");
    let b = dir.join("b");
    let (sa, sb) = (a.to_str().unwrap(), b.to_str().unwrap());
    for i in [0, 2] {
        let shard = format!("{i}/3");
        ok(&sweep_args(sa, &["--shard", &shard]));
    }
    // A missing shard: named with the flag that makes it.
    refused(&["merge", sa], &["1/3", "missing", "--shard"], &a);
    // The same shard twice.
    let s0 = a.join("shard-0-of-3");
    refused(
        &["merge", s0.to_str().unwrap(), s0.to_str().unwrap()],
        &["shard-0-of-3", "twice"],
        &a,
    );
    // Shards of another study (another frequency range).
    let mut other = sweep_args(sb, &["--shard", "1/3"]);
    other[3] = "60:90:5";
    ok(&other);
    let b1 = b.join("shard-1-of-3");
    let out = dir.join("merged");
    refused(
        &[
            "merge",
            sa,
            b1.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &["another study", "shard-1-of-3"],
        &out,
    );
    // One study split two ways.
    other[10] = "0/2";
    ok(&other);
    refused(
        &[
            "merge",
            b.join("shard-0-of-2").to_str().unwrap(),
            b1.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &["split two ways"],
        &out,
    );
    // An incomplete shard (as a run stopped by a signal leaves it).
    ok(&sweep_args(sa, &["--shard", "1/3"]));
    let m = a.join("shard-1-of-3/shard.json");
    let text = std::fs::read_to_string(&m).unwrap();
    std::fs::write(
        &m,
        text.replace("\"complete\": true", "\"complete\": false"),
    )
    .unwrap();
    refused(
        &["merge", sa],
        &["shard-1-of-3", "incomplete", "--shard 1/3"],
        &a,
    );
    // A folder without shards.
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    refused(&["merge", empty.to_str().unwrap()], &["no shards"], &empty);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_complete_shard_is_skipped_on_a_rerun() {
    let dir = common::scratch("study_shards", "rerun");
    let s = dir.to_str().unwrap();
    ok(&sweep_args(s, &["--shard", "0/2"]));
    let csv = dir.join("shard-0-of-2/sweep.csv");
    let before = std::fs::metadata(&csv).unwrap().modified().unwrap();
    let out = ok(&sweep_args(s, &["--shard", "0/2"]));
    assert!(out.contains("already complete"), "{out}");
    assert_eq!(std::fs::metadata(&csv).unwrap().modified().unwrap(), before);
    // Another study into the same folder runs (and replaces the shard).
    let mut other = sweep_args(s, &["--shard", "0/2"]);
    other[3] = "60:90:5";
    let out = ok(&other);
    assert!(!out.contains("already complete"), "{out}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_array_index_is_read_only_when_asked_for() {
    let dir = common::scratch("study_shards", "env");
    let s = dir.to_str().unwrap();
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "1"),
        ("SLURM_ARRAY_TASK_COUNT", "2"),
    ];
    // Inside an array job, without --shard: the whole sweep.
    let (success, _, err) = flipflow_env(&sweep_args(s, &[]), &slurm);
    assert!(success, "{err}");
    assert!(dir.join("sweep.csv").is_file() && !dir.join("shard-1-of-2").exists());
    // --shard auto: the array's task.
    let (success, _, err) = flipflow_env(&sweep_args(s, &["--shard", "auto"]), &slurm);
    assert!(success, "{err}");
    assert!(dir.join("shard-1-of-2/shard.json").is_file());
    // FLIPFLOW_SHARD=auto with a Kubernetes index.
    let k8s = [
        ("FLIPFLOW_SHARD", "auto"),
        ("JOB_COMPLETION_INDEX", "0"),
        ("FLIPFLOW_SHARD_COUNT", "2"),
    ];
    let (success, _, err) = flipflow_env(&sweep_args(s, &[]), &k8s);
    assert!(success, "{err}");
    ok(&["merge", s]);
    // Asked for, but no index: one line naming the variables.
    let (success, _, err) = flipflow_env(&sweep_args(s, &["--shard", "auto"]), &[]);
    assert!(!success && err.contains("SLURM_ARRAY_TASK_ID"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A screen study of three inclinations, 0.2 s each, without recordings.
fn screen_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "screen",
        "worlds/screen_deck.ron",
        "--duration",
        "0.2",
        "--no-record",
        "--vary",
        "screen.inclination_deg=4,8,12",
        "--out",
        out,
    ];
    a.extend_from_slice(extra);
    a
}

/// `screen.json` without its wall-clock figures and its own output paths (which name
/// the folder the run wrote in).
fn screen_json_without_wall_clock(p: &Path) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_slice(&read(p)).unwrap();
    for k in [
        "wall_s",
        "sim_s_per_wall_s",
        "cpu_per_particle_step_us",
        "outputs",
    ] {
        assert!(v.get(k).is_some(), "{}: no {k}", p.display());
        v.as_object_mut().unwrap().remove(k);
    }
    v
}

#[test]
fn screen_study_shards_merge_to_the_single_run_bit_for_bit() {
    let dir = common::scratch("study_shards", "screen");
    let single = dir.join("single");
    ok(&screen_args(single.to_str().unwrap(), &[]));
    let runs = [
        "screen.inclination_deg=4",
        "screen.inclination_deg=8",
        "screen.inclination_deg=12",
    ];
    // 2 does not divide the 3 values; with 4 one shard has none.
    for n in [2usize, 4] {
        let study = dir.join(format!("n{n}"));
        let s = study.to_str().unwrap();
        for i in 0..n {
            let shard = format!("{i}/{n}");
            ok(&screen_args(s, &["--shard", &shard]));
        }
        // A complete shard is skipped on a re-run.
        let first = format!("0/{n}");
        let again = ok(&screen_args(s, &["--shard", &first]));
        assert!(again.contains("already complete"), "{again}");
        let merged = ok(&["merge", s]);
        assert!(merged.contains(&format!("merged {n} shard(s)")), "{merged}");
        for f in ["study.csv", "study.png"] {
            assert!(
                read(&study.join(f)) == read(&single.join(f)),
                "{f} merged from {n} shards differs from the single run's"
            );
        }
        for run in runs {
            for f in [
                "partition.csv",
                "passing_along_deck.csv",
                "screen_bins.csv",
                "partition.png",
                "passing_along_deck.png",
                "holdup_rates.png",
                "bed_depth.png",
            ] {
                let (a, b) = (single.join(run).join(f), study.join(run).join(f));
                assert!(read(&a) == read(&b), "{run}/{f}: {n} shards");
            }
            assert_eq!(
                screen_json_without_wall_clock(&single.join(run).join("screen.json")),
                screen_json_without_wall_clock(&study.join(run).join("screen.json")),
                "{run}/screen.json: {n} shards"
            );
        }
    }
    // --shard without --vary: one run, nothing to split.
    let (success, _, err) = flipflow(&[
        "screen",
        "worlds/screen_deck.ron",
        "--duration",
        "0.2",
        "--shard",
        "0/2",
        "--out",
        dir.join("none").to_str().unwrap(),
    ]);
    assert!(!success && err.contains("--vary"), "{err}");
    assert!(!dir.join("none").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
