//! Contract: when stderr is not a terminal (a batch job's log), a long command prints
//! plain progress lines (simulated time, rate, time left) every few seconds, a short
//! one prints none, and the first line of a run longer than the interval is its
//! estimate.

use std::time::Duration;

use crate::cli_support::{run_in, scratch, start, world};

#[test]
fn a_run_logs_plain_progress_lines() {
    let dir = scratch("progress-run");
    let out = dir.join("frames.mcap");
    let p = start(
        &dir,
        &[
            "run",
            &world("frames.ron"),
            "--duration",
            "12",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let (status, _, stderr) = p.finish(Duration::from_secs(120));
    assert!(status.success(), "{stderr:?}");
    let lines: Vec<&String> = stderr
        .iter()
        .filter(|l| l.starts_with("flipflow run: t = "))
        .collect();
    assert!(lines.len() >= 2, "{stderr:?}");
    // Plain text, no terminal control characters, and the time advances.
    let mut last = -1.0;
    for l in &lines {
        assert!(!l.contains('\u{1b}') && !l.contains('\r'), "{l:?}");
        for part in ["s simulated (", "× real time", "steps/s", "elapsed", "eta"] {
            assert!(l.contains(part), "`{part}` missing from {l}");
        }
        let t: f64 = l["flipflow run: t = ".len()..]
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(t > last && t <= 12.0, "{l}");
        last = t;
    }
    assert!(
        stderr[0].starts_with("flipflow run: estimate: "),
        "{stderr:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_short_run_logs_nothing() {
    let dir = scratch("progress-short");
    let (o, _) = run_in(
        &dir,
        &[
            "run",
            &world("frames.ron"),
            "--duration",
            "0.05",
            "--no-record",
        ],
        &[],
    );
    assert!(o.status.success());
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
