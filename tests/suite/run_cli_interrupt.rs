//! Contract: SIGINT during `flipflow run` leaves a complete, readable MCAP up to the
//! last written step and the process exits cleanly (status 130, no temp file left).
//! The test sends the signal to a real `flipflow` process.

use flipflow::engine::RunOptions;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use flipflow::record::{ScalarSchema, TRACE_TOPIC};
use flipflow::scenario::Scenario;
use flipflow::testbed::{self, channels};

const FRAMES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/frames.ron");

#[test]
fn sigint_leaves_a_complete_recording() {
    let dir = std::env::temp_dir().join(format!("flipflow-sigint-{}", std::process::id()));
    let out = dir.join("interrupted.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_flipflow"))
        .args(["run", FRAMES, "--duration", "3600", "--out"])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the recording is open (the Ctrl-C handler is installed before it)
    // and has been written to for a while.
    let start = Instant::now();
    while flipflow::output::temp_files_in(&dir).is_empty() {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "recording never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(700));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no exit after SIGINT"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(status.code(), Some(130), "stderr: {stderr}");
    assert!(stderr.contains("stopped by SIGINT"), "{stderr}");
    assert!(
        out.exists() && flipflow::output::temp_files_in(&dir).is_empty(),
        "finished and renamed"
    );

    // A complete file: summary with statistics, every message decodes, and the
    // /trace samples are the first steps of an uninterrupted run, bit for bit.
    let bytes = std::fs::read(&out).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("summary section");
    let stats = summary.stats.unwrap();
    assert!(stats.message_count > 10);
    let fields: Vec<(&str, &str)> = channels::ALL.to_vec();
    let schema = ScalarSchema::new(TRACE_TOPIC, "Trace", &fields).unwrap();
    let mut samples = Vec::new();
    let mut count = 0u64;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        count += 1;
        if m.channel.topic == TRACE_TOPIC {
            samples.push(schema.decode(TRACE_TOPIC, &m.data).unwrap());
        }
    }
    assert_eq!(count, stats.message_count);
    assert!(samples.len() > 10, "{} trace samples", samples.len());

    let mut s = Scenario::load(Path::new(FRAMES)).unwrap();
    // Keep every step in the reference trace, to index it by recorded step.
    s.testbed.trace_samples_per_period = s.testbed.steps_per_period;
    let dt = s.testbed.dt_s(s.machine.exciter.omega_rad_s);
    let last_ns = samples.last().unwrap().0;
    let steps = (last_ns as f64 * 1e-9 / dt).round() as u64 + 1;
    let reference = testbed::simulate(&s, RunOptions::for_duration(steps as f64 * dt))
        .unwrap()
        .trace;
    for (k, (t_ns, values)) in samples.iter().enumerate() {
        // The step recorded (on the numeric rate's time grid) is the one at its time.
        let i = (*t_ns as f64 * 1e-9 / dt).round() as usize;
        assert_eq!(
            *t_ns,
            (reference.time_s[i] * 1e9).round() as u64,
            "sample {k}"
        );
        for (c, v) in reference.channels.iter().zip(values) {
            assert_eq!(
                c.values[i].to_bits(),
                v.to_bits(),
                "sample {k} channel {}",
                c.name
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
