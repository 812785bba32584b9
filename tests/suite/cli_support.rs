//! Helpers of the command-line hardening tests: run the real `flipflow` binary in a
//! scratch folder, time it, signal it, and read its outputs back with the independent
//! Python `mcap` reader (`scripts/check_mcap.py`, CRCs validated) and Python's `csv`.
#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// How long a refused or failing command may take: "within 5 s" of the acceptance,
/// measured on the real binary (a refusal takes milliseconds; the margin is for a
/// loaded 2-core machine starting the process).
pub const WITHIN: Duration = Duration::from_secs(5);

/// The binary under test.
pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_flipflow")
}

/// A world of `worlds/`, as an absolute path.
pub fn world(name: &str) -> String {
    format!("{}/worlds/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// A fresh scratch folder for test `name`.
pub fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("harden", name)
}

/// Every file under `dir`, recursively (folders are not listed).
pub fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(files_under(&p));
        } else {
            out.push(p);
        }
    }
    out
}

/// Temporary files (`output::temp_path_for` names) under `dir`, recursively.
pub fn temp_files_under(dir: &Path) -> Vec<PathBuf> {
    files_under(dir)
        .into_iter()
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| flipflow::output::is_temp_name(&n.to_string_lossy()))
        })
        .collect()
}

/// Run `flipflow ARGS` in `dir` with `env`, and how long it took.
pub fn run_in(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> (Output, Duration) {
    let started = Instant::now();
    let o = Command::new(bin())
        .args(args)
        .current_dir(dir)
        .envs(env.iter().copied())
        .output()
        .unwrap();
    (o, started.elapsed())
}

/// Assert that `flipflow ARGS` (run in a fresh scratch folder `name`, with `{out}` in
/// the arguments replaced by a path in it) fails within [`WITHIN`] with exit status
/// `code`, one line on stderr containing every fragment of `expect`, and no file left
/// in the folder. Returns the line.
pub fn refused(name: &str, args: &[&str], code: i32, expect: &[&str]) -> String {
    let dir = scratch(name);
    let out = dir.join("out");
    let out = out.to_string_lossy().into_owned();
    let args: Vec<String> = args.iter().map(|a| a.replace("{out}", &out)).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (o, took) = run_in(&dir, &args, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(code),
        "{name}: exit status, stderr: {err}"
    );
    assert!(took < WITHIN, "{name}: took {took:?}");
    let line = one_line_failure(name, &o, expect);
    let left = files_under(&dir);
    assert!(left.is_empty(), "{name}: files left: {left:?}");
    let _ = std::fs::remove_dir_all(&dir);
    line
}

/// Assert that the command of `o` (test case `name`) failed with one line on stderr
/// holding every fragment of `expect`. Returns the line.
pub fn one_line_failure(name: &str, o: &Output, expect: &[&str]) -> String {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{name}: should fail");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{name}: one line on stderr, got: {err}"
    );
    for e in expect {
        assert!(err.contains(e), "{name}: `{e}` missing from: {err}");
    }
    err.trim_end().to_string()
}

/// The scenario file of a bad-input case in `dir`: `ron` written to `NAME.ron`, or
/// `default` when there is no text.
pub fn case_file(dir: &Path, name: &str, ron: Option<&str>, default: &Path) -> PathBuf {
    match ron {
        Some(text) => {
            let f = dir.join(format!("{name}.ron"));
            std::fs::write(&f, text).unwrap();
            f
        }
        None => default.to_path_buf(),
    }
}

/// A running `flipflow` whose stderr lines arrive on a channel.
pub struct Running {
    /// The process.
    pub child: Child,
    /// Its stderr, line by line.
    pub lines: mpsc::Receiver<String>,
    /// Every stderr line read so far.
    pub seen: Vec<String>,
}

/// Start `flipflow ARGS` in `dir`, with progress lines every 0.2 s (stderr is a pipe,
/// not a terminal).
pub fn start(dir: &Path, args: &[&str]) -> Running {
    let mut child = Command::new(bin())
        .args(args)
        .current_dir(dir)
        .env(flipflow::cli::progress::INTERVAL_ENV, "0.2")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    Running {
        child,
        lines: rx,
        seen: Vec::new(),
    }
}

impl Running {
    /// Wait (up to `limit`) for a stderr line containing `fragment`; the line.
    pub fn wait_for_line(&mut self, fragment: &str, limit: Duration) -> String {
        let started = Instant::now();
        loop {
            let left = limit.saturating_sub(started.elapsed());
            match self.lines.recv_timeout(left) {
                Ok(l) => {
                    self.seen.push(l.clone());
                    if l.contains(fragment) {
                        return l;
                    }
                }
                Err(_) => panic!(
                    "no stderr line with `{fragment}` within {limit:?}; seen: {:?}",
                    self.seen
                ),
            }
        }
    }

    /// Send `signal` (`INT`, `TERM`) to the process.
    pub fn signal(&self, signal: &str) {
        let ok = Command::new("kill")
            .args([&format!("-{signal}"), &self.child.id().to_string()])
            .status()
            .unwrap()
            .success();
        assert!(ok, "kill -{signal}");
    }

    /// Wait (up to `limit`) for the exit; its status, stdout and every stderr line.
    pub fn finish(mut self, limit: Duration) -> (ExitStatus, String, Vec<String>) {
        let started = Instant::now();
        let status = loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                break s;
            }
            if started.elapsed() > limit {
                let _ = self.child.kill();
                panic!("no exit within {limit:?}; stderr so far: {:?}", self.seen);
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let mut stdout = String::new();
        if let Some(mut out) = self.child.stdout.take() {
            use std::io::Read;
            out.read_to_string(&mut stdout).unwrap();
        }
        while let Ok(l) = self.lines.recv_timeout(Duration::from_secs(2)) {
            self.seen.push(l);
        }
        (status, stdout, self.seen)
    }
}

/// Run a Python program (`-c`) with `args`; its stdout. Panics with the install line
/// when the `mcap` packages are missing.
fn python(program: &str, args: &[&Path]) -> String {
    let o = Command::new("python3")
        .arg("-c")
        .arg(program)
        .args(args)
        .output()
        .expect("python3 on PATH");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !err.contains("No module named"),
        "the independent reader needs Python's mcap packages: \
         python3 -m pip install -r scripts/requirements.txt ({err})"
    );
    assert!(o.status.success(), "python failed: {err}");
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Read `path` with `scripts/check_mcap.py` (every CRC, every message decoded, counts
/// equal to the summary), then return its run-end metadata record as JSON.
pub fn check_mcap(path: &Path) -> serde_json::Value {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/check_mcap.py");
    let o = Command::new("python3")
        .arg(script)
        .arg(path)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !err.contains("No module named"),
        "the independent reader needs Python's mcap packages: \
         python3 -m pip install -r scripts/requirements.txt ({err})"
    );
    assert!(
        o.status.success() && out.contains("check_mcap: OK"),
        "{}: {out}{err}",
        path.display()
    );
    let md = python(
        "import sys, json\n\
         from mcap.reader import make_reader\n\
         with open(sys.argv[1], 'rb') as f:\n\
         \x20   r = make_reader(f, validate_crcs=True)\n\
         \x20   md = {m.name: m.metadata for m in r.iter_metadata()}\n\
         print(json.dumps(md.get(sys.argv[2])))\n",
        &[path, Path::new(flipflow::record::RUN_END_RECORD_NAME)],
    );
    serde_json::from_str(md.trim()).unwrap()
}

/// Read the CSV `path` with Python's `csv`: every row has the header's number of
/// fields and (with `numeric`) every field parses as a float. The number of rows.
pub fn check_csv(path: &Path, numeric: bool) -> usize {
    let out = python(
        "import sys, csv\n\
         rows = list(csv.reader(open(sys.argv[1], newline='')))\n\
         head, body = rows[0], rows[1:]\n\
         assert all(len(r) == len(head) for r in body), 'ragged row'\n\
         if sys.argv[2] == 'numeric':\n\
         \x20   [float(v) for r in body for v in r]\n\
         print(len(body))\n",
        &[path, Path::new(if numeric { "numeric" } else { "text" })],
    );
    out.trim().parse().unwrap()
}
