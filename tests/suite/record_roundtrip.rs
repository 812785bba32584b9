//! Contract: a trace written with `record::write_trace_mcap` reads back with the `mcap`
//! crate's reader — channels, schema names, message counts, monotonic log times,
//! metadata, and values decoded (by an independent prost decoder) equal to the trace.

use flipflow::record::{self, Metadata, TRACE_TOPIC};
use flipflow::trace::Trace;

/// The `flipflow.Trace` message for a trace with channels `x_m`, `v_m_s`, decoded by
/// prost's derive (independent of the recorder's hand-written encoder).
#[derive(Clone, PartialEq, prost::Message)]
struct TraceMsg {
    #[prost(message, optional, tag = "1")]
    timestamp: Option<prost_types::Timestamp>,
    #[prost(double, tag = "2")]
    x_m: f64,
    #[prost(double, tag = "3")]
    v_m_s: f64,
}

fn sample_trace() -> Trace {
    // A harmonic oscillation: x = A sin(ωt), v = Aω cos(ωt), sampled at 1 kHz.
    let (a_m, omega) = (0.01, 70.0);
    let mut tr = Trace::new(&[("x_m", "m"), ("v_m_s", "m/s")]);
    for i in 0..1500 {
        let t = i as f64 * 1e-3;
        tr.push(
            t,
            &[a_m * (omega * t).sin(), a_m * omega * (omega * t).cos()],
        );
    }
    tr
}

#[test]
fn trace_round_trips_through_mcap() {
    use prost::Message as _;
    let dir = std::env::temp_dir().join(format!("flipflow-record-rt-{}", std::process::id()));
    let path = dir.join("trace.mcap");
    let tr = sample_trace();
    let meta = Metadata::new("test", "(seed: 7)", 7, 1e-3);
    let summary = record::write_trace_mcap(&tr, &path, &meta).unwrap();
    // Each sample on /trace and on its plot-unit copy /plot.
    assert_eq!(summary.message_count, 2 * tr.len() as u64);
    assert!(
        flipflow::output::temp_files_in(&dir).is_empty(),
        "temp file renamed away"
    );

    let bytes = std::fs::read(&path).unwrap();
    let s = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("summary section present");
    let stats = s.stats.as_ref().unwrap();
    assert_eq!(stats.message_count, 2 * tr.len() as u64);
    assert_eq!(s.channels.len(), 2);
    let ch = s
        .channels
        .values()
        .find(|c| c.topic == TRACE_TOPIC)
        .unwrap();
    assert_eq!(ch.topic, TRACE_TOPIC);
    assert_eq!(ch.message_encoding, "protobuf");
    let schema = ch.schema.as_ref().unwrap();
    assert_eq!(schema.name, "flipflow.Trace");
    assert_eq!(schema.encoding, "protobuf");
    assert_eq!(
        ch.metadata.get("unit.v_m_s").map(String::as_str),
        Some("m/s")
    );
    assert_eq!(
        stats.channel_message_counts.get(&ch.id),
        Some(&(tr.len() as u64))
    );

    let mut last = 0u64;
    let mut n = 0usize;
    let trace_msgs = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == TRACE_TOPIC);
    for (i, m) in trace_msgs.enumerate() {
        assert!(m.log_time >= last, "log times monotonic");
        last = m.log_time;
        let expected_ns = (tr.time_s[i] * 1e9).round() as u64;
        assert_eq!(m.log_time, expected_ns);
        assert_eq!(m.publish_time, expected_ns);
        let d = TraceMsg::decode(&m.data[..]).unwrap();
        let ts = d.timestamp.unwrap();
        assert_eq!(
            ts.seconds as u64 * 1_000_000_000 + ts.nanos as u64,
            expected_ns
        );
        assert_eq!(d.x_m.to_bits(), tr.channels[0].values[i].to_bits());
        assert_eq!(d.v_m_s.to_bits(), tr.channels[1].values[i].to_bits());
        n += 1;
    }
    assert_eq!(n, tr.len());

    // Provenance: metadata record and scenario attachment.
    let mut found_meta = false;
    let mut found_att = false;
    for r in mcap::read::LinearReader::new(&bytes).unwrap() {
        match r.unwrap() {
            mcap::records::Record::Metadata(md) if md.name == record::METADATA_RECORD_NAME => {
                assert_eq!(md.metadata["seed"], "7");
                assert_eq!(md.metadata["dt_s"].parse::<f64>().unwrap(), 1e-3);
                assert_eq!(md.metadata["version"], env!("CARGO_PKG_VERSION"));
                assert_eq!(md.metadata["scenario_ron"], "(seed: 7)");
                found_meta = true;
            }
            mcap::records::Record::Attachment { header, data, .. } => {
                assert_eq!(header.name, record::SCENARIO_ATTACHMENT_NAME);
                assert_eq!(&data[..], b"(seed: 7)");
                found_att = true;
            }
            _ => {}
        }
    }
    assert!(found_meta && found_att);

    // The library's own reader gives the same trace back (times within 1 ns rounding).
    let back = record::read_trace_mcap(&path).unwrap();
    assert_eq!(back.channels, tr.channels);
    for (a, b) in back.time_s.iter().zip(&tr.time_s) {
        assert!((a - b).abs() <= 1e-9);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn dropped_recorder_leaves_no_file() {
    let dir = std::env::temp_dir().join(format!("flipflow-record-drop-{}", std::process::id()));
    let path = dir.join("x.mcap");
    {
        let mut rec =
            record::McapRecorder::create(&path, &Metadata::new("test", "()", 0, 1e-3)).unwrap();
        let ch = rec.add_scalar_channel("/s", "S", &[("a", "m")]).unwrap();
        rec.log_scalars(ch, 0.0, &[1.0]).unwrap();
        assert!(
            rec.log_scalars(ch, 0.1, &[1.0, 2.0]).is_err(),
            "wrong field count"
        );
        assert!(rec.log_scalars(ch, -1.0, &[1.0]).is_err(), "negative time");
    }
    assert!(!path.exists());
    assert!(flipflow::output::temp_files_in(&dir).is_empty());
    std::fs::remove_dir_all(&dir).ok();
}
