//! Property: the MCAP scalar messages carry every `f64` bit pattern unchanged — NaN
//! payloads, signed zeros, subnormals and infinities included — and every log time,
//! both through `ScalarSchema::encode`/`decode` and through a whole recording
//! (`write_trace_mcap` → `read_trace_mcap`).

use crate::common;

use flipflow::record::{Metadata, ScalarSchema, read_trace_mcap, write_trace_mcap};
use flipflow::trace::Trace;
use proptest::collection::vec;
use proptest::prelude::*;

/// Cases of the in-memory encode/decode property (each a few µs).
const CODEC_CASES: u32 = 4000;
/// Cases of the whole-file property (each writes and reads a small MCAP file).
const FILE_CASES: u32 = 48;

fn names(n: usize) -> Vec<(String, String)> {
    (0..n).map(|i| (format!("c{i}"), format!("u{i}"))).collect()
}

/// Any 64-bit pattern, with the special values made frequent.
fn any_bits() -> impl Strategy<Value = u64> {
    prop_oneof![
        6 => any::<u64>(),
        1 => prop::sample::select(vec![
            0u64,
            (-0.0f64).to_bits(),
            f64::NAN.to_bits(),
            (-f64::NAN).to_bits(),
            0x7ff0_0000_0000_0001, // signalling NaN, smallest payload
            0xfff8_dead_beef_0001, // negative quiet NaN with a payload
            f64::INFINITY.to_bits(),
            f64::NEG_INFINITY.to_bits(),
            1,                     // smallest subnormal
            f64::MAX.to_bits(),
            f64::MIN_POSITIVE.to_bits(),
        ]),
    ]
}

#[test]
fn encode_then_decode_gives_the_same_bits_and_time() {
    common::check(
        "mcap_scalar_codec",
        CODEC_CASES,
        (vec(any_bits(), 1..24), any::<u64>()),
        |(bits, t_ns)| {
            let fields = names(bits.len());
            let pairs: Vec<(&str, &str)> = fields
                .iter()
                .map(|(a, b)| (a.as_str(), b.as_str()))
                .collect();
            let schema = ScalarSchema::new("/p", "P", &pairs).unwrap();
            let values: Vec<f64> = bits.iter().map(|b| f64::from_bits(*b)).collect();
            let mut buf = Vec::new();
            schema.encode(t_ns, &values, &mut buf);
            let (t, back) = schema.decode("/p", &buf).unwrap();
            prop_assert_eq!(t, t_ns);
            let back_bits: Vec<u64> = back.iter().map(|v| v.to_bits()).collect();
            prop_assert_eq!(back_bits, bits);
            Ok(())
        },
    );
}

#[test]
fn a_recording_reads_back_bit_for_bit() {
    let dir = common::scratch("propmcap", "file");
    let path = dir.join("t.mcap");
    common::check(
        "mcap_scalar_file",
        FILE_CASES,
        (1usize..6).prop_flat_map(|channels| {
            (
                Just(channels),
                vec(vec(any_bits(), channels), 1..40),
                vec(0u64..5_000_000_000, 1..40),
            )
        }),
        |(channels, rows, steps_ns)| {
            let fields = names(channels);
            let pairs: Vec<(&str, &str)> = fields
                .iter()
                .map(|(a, b)| (a.as_str(), b.as_str()))
                .collect();
            let mut trace = Trace::new(&pairs);
            // Non-decreasing times on whole nanoseconds, so they survive ns rounding.
            let mut t_ns = 0u64;
            for (row, dt) in rows.iter().zip(steps_ns.iter().cycle()) {
                t_ns += dt;
                let v: Vec<f64> = row.iter().map(|b| f64::from_bits(*b)).collect();
                trace.push(t_ns as f64 / 1e9, &v);
            }
            let meta = Metadata::new("prop", "()", 0, 1e-3);
            write_trace_mcap(&trace, &path, &meta).unwrap();
            let back = read_trace_mcap(&path).unwrap();
            prop_assert_eq!(back.len(), trace.len());
            for (a, b) in trace.time_s.iter().zip(&back.time_s) {
                prop_assert_eq!(
                    flipflow::record::sim_time_ns(*a),
                    flipflow::record::sim_time_ns(*b)
                );
            }
            for (a, b) in trace.channels.iter().zip(&back.channels) {
                prop_assert_eq!(&a.name, &b.name);
                prop_assert_eq!(&a.unit, &b.unit);
                let (x, y): (Vec<u64>, Vec<u64>) = (
                    a.values.iter().map(|v| v.to_bits()).collect(),
                    b.values.iter().map(|v| v.to_bits()).collect(),
                );
                prop_assert_eq!(x, y, "channel {}", a.name);
            }
            Ok(())
        },
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
