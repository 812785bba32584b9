//! Contract: a testbed recording holds its topics at the documented rates (the k-th
//! message the first step at or after k / rate), `/plot` is `/trace` in mm and kN
//! (and the 3D machine's `/plot_3d` its `/frames_3d` in mm and mrad)
//! sample for sample, and every topic has at most one message per time, so the last
//! message of each topic before a seek shows the whole scene: frames, panel and
//! particles together.

use std::collections::{BTreeMap, BTreeSet};

use flipflow::record;
use foxglove::messages::SceneUpdate;
use prost::Message as _;

/// Record `duration_s` of `world` (with `particles` particles if it has a deck);
/// returns the MCAP bytes, the time step and the steps run.
fn record_world(world: &str, particles: Option<usize>, duration_s: f64) -> (Vec<u8>, f64, u64) {
    crate::common::record_testbed(world, particles, |dt| (duration_s / dt).round() as u64)
}

/// Log times (ns) of each topic, in file order.
fn times(bytes: &[u8]) -> BTreeMap<String, Vec<u64>> {
    let mut out: BTreeMap<String, Vec<u64>> = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        out.entry(m.channel.topic.clone())
            .or_default()
            .push(m.log_time);
    }
    out
}

/// Messages of a topic at `rate_hz` over steps 0..steps of `dt_s`: one per grid time
/// k / rate_hz up to the last step's time.
fn expected(rate_hz: f64, dt_s: f64, steps: u64) -> usize {
    let x = (steps - 1) as f64 * dt_s * rate_hz;
    (x + 1e-9 * x.max(1.0)).floor() as usize + 1
}

/// Check the count of each topic's messages, that no two share a time, and that each
/// lies on its grid: within one step after k / rate.
fn check_rates(bytes: &[u8], dt_s: f64, steps: u64, rates: &[(&str, f64)]) {
    let t = times(bytes);
    for (topic, ns) in &t {
        let distinct: BTreeSet<u64> = ns.iter().copied().collect();
        assert_eq!(
            distinct.len(),
            ns.len(),
            "{topic}: two messages at one time"
        );
    }
    for &(topic, rate) in rates {
        let ns = &t[topic];
        assert_eq!(
            ns.len(),
            expected(rate, dt_s, steps),
            "{topic} at {rate} Hz, dt {dt_s:e}, {steps} steps"
        );
        for (k, &n) in ns.iter().enumerate() {
            let late_s = n as f64 * 1e-9 - k as f64 / rate;
            assert!(
                (-1e-9..dt_s).contains(&late_s),
                "{topic} message {k} is {late_s:e} s after its grid time"
            );
        }
    }
}

#[test]
fn the_frames_recording_keeps_its_rates_and_plot_units() {
    // dt = 2π/(70·2048) ≈ 43.8 µs: 1 kHz is 22.8 steps, not a whole number.
    let (bytes, dt, steps) = record_world("worlds/frames.ron", None, 0.5);
    check_rates(
        &bytes,
        dt,
        steps,
        &[
            ("/trace", 1000.0),
            ("/plot", 1000.0),
            ("/scene", 100.0),
            ("/tf", 100.0),
        ],
    );
    // /plot is /trace scaled, field by field.
    let checked = plot_copy_checked(&bytes, "/trace", "/plot", &[1e3, 1e-3, 1.0]);
    assert_eq!(checked, expected(1000.0, dt, steps));
}

#[test]
fn the_3d_recording_plots_its_points_and_rotations_in_mm_and_mrad() {
    let (bytes, dt, steps) = record_world("worlds/machine_3d.ron", None, 0.2);
    check_rates(
        &bytes,
        dt,
        steps,
        &[
            ("/frames_3d", 1000.0),
            ("/plot_3d", 1000.0),
            ("/plot", 1000.0),
        ],
    );
    // /plot_3d is /frames_3d scaled: metres to mm, radians to mrad.
    let checked = plot_copy_checked(&bytes, "/frames_3d", "/plot_3d", &[1e3]);
    assert_eq!(checked, expected(1000.0, dt, steps));
}

/// Check that every message of `plot_topic` is the message of `si_topic` at the same
/// time, field by field times `record::plot_field`'s scale, bit for bit, and that the
/// scales include each of `scales`; returns the number of messages checked.
fn plot_copy_checked(bytes: &[u8], si_topic: &str, plot_topic: &str, scales_seen: &[f64]) -> usize {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let schema = |topic: &str| {
        let ch = summary
            .channels
            .values()
            .find(|c| c.topic == topic)
            .unwrap_or_else(|| panic!("no {topic}"));
        let s = ch.schema.as_ref().unwrap();
        let fields = record::fields_of_descriptor_set(&s.name, &s.data).unwrap();
        let pairs: Vec<(String, String)> = fields
            .iter()
            .map(|f| (f.clone(), ch.metadata[&format!("unit.{f}")].clone()))
            .collect();
        pairs
    };
    let (trace_fields, plot_fields) = (schema(si_topic), schema(plot_topic));
    for ((tf, tu), (pf, pu)) in trace_fields.iter().zip(&plot_fields) {
        let want = record::plot_field(tf, tu);
        assert_eq!(
            (pf, pu),
            (&want.name, &want.unit),
            "{plot_topic} field of {tf}"
        );
        assert_ne!(pu, "m", "{plot_topic}.{pf} in metres");
        assert_ne!(pu, "rad", "{plot_topic}.{pf} in radians");
    }
    assert_eq!(trace_fields.len(), plot_fields.len());
    let decode = |fields: &[(String, String)], data: &[u8]| {
        let pairs: Vec<(&str, &str)> = fields
            .iter()
            .map(|(f, u)| (f.as_str(), u.as_str()))
            .collect();
        let s = record::ScalarSchema::new("/t", "T", &pairs).unwrap();
        s.decode("/t", data).unwrap()
    };
    let mut rows: BTreeMap<u64, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        let e = rows.entry(m.log_time).or_default();
        if m.channel.topic == si_topic {
            e.0 = decode(&trace_fields, &m.data).1;
        } else if m.channel.topic == plot_topic {
            e.1 = decode(&plot_fields, &m.data).1;
        }
    }
    let scales: Vec<f64> = trace_fields
        .iter()
        .map(|(f, u)| record::plot_field(f, u).scale)
        .collect();
    for s in scales_seen {
        assert!(scales.contains(s), "no field scaled by {s} in {scales:?}");
    }
    let mut checked = 0;
    for (trace, plot) in rows.values().filter(|(t, _)| !t.is_empty()) {
        assert_eq!(trace.len(), plot.len());
        for ((t, p), s) in trace.iter().zip(plot).zip(&scales) {
            assert_eq!(p.to_bits(), (t * s).to_bits());
        }
        checked += 1;
    }
    checked
}

#[test]
fn a_seek_into_a_loaded_recording_shows_frames_panel_and_particles() {
    // dt 4e-4 s: 1 kHz alternates 2 and 3 steps, 50 Hz is every 50th step.
    let (bytes, dt, steps) = record_world("worlds/loaded_800.ron", Some(30), 0.2);
    check_rates(
        &bytes,
        dt,
        steps,
        &[
            ("/trace", 1000.0),
            ("/plot", 1000.0),
            ("/deck", 1000.0),
            ("/scene", 50.0),
            ("/tf", 50.0),
            (flipflow::machine::DECK_SCENE_TOPIC, 50.0),
        ],
    );
    // What Foxglove replays after a seek to 0.13 s while paused: the last message of
    // each topic at or before it.
    let seek_ns = 130_000_000;
    let mut last: BTreeMap<String, SceneUpdate> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let is_scene = m.channel.schema.as_ref().unwrap().name == "foxglove.SceneUpdate";
        if is_scene && m.log_time <= seek_ns {
            last.insert(
                m.channel.topic.clone(),
                SceneUpdate::decode(&m.data[..]).unwrap(),
            );
        }
    }
    let shown: BTreeSet<&str> = last
        .values()
        .flat_map(|u| u.entities.iter().map(|e| e.id.as_str()))
        .collect();
    for id in [
        "ground",
        "main_frame",
        "floating_frame",
        "springs",
        "panel",
        "deck_walls",
        "particles",
    ] {
        assert!(shown.contains(id), "{id} missing after a seek: {shown:?}");
    }
    // Every entity of a message carries the message's time (the 3D panel places it by
    // that), and the scene at the seek is the one of 0.12 s.
    for u in last.values() {
        for e in &u.entities {
            let ts = e.timestamp.as_ref().unwrap();
            assert_eq!(
                ts.sec() as u64 * 1_000_000_000 + ts.nsec() as u64,
                120_000_000,
                "{}",
                e.id
            );
        }
    }
}
