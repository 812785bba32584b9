//! Robustness: the MCAP readers never panic. `read_trace_mcap` on arbitrary bytes and
//! on recordings damaged at random (bytes flipped, inserted or cut, length fields set
//! to extremes, the file truncated) returns the trace or an error naming the file or
//! the topic; `ScalarSchema::decode` on arbitrary payloads returns values or an error
//! naming the topic, and a timestamp beyond the u64-nanosecond range is an error, not
//! a wrapped time.

use crate::common;

use flipflow::record::{Metadata, ScalarSchema, read_trace_mcap, write_trace_mcap};
use flipflow::trace::Trace;
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::Index;

/// Cases of arbitrary bytes as a file.
const BYTES_CASES: u32 = 400;
/// Cases of damaged recordings.
const DAMAGE_CASES: u32 = 1500;
/// Cases of arbitrary scalar payloads.
const PAYLOAD_CASES: u32 = 5000;
/// Cases of timestamps.
const TIME_CASES: u32 = 3000;

fn one_line_naming(msg: &str, places: &[&str]) -> Result<(), String> {
    if msg.contains('\n') || !places.iter().any(|p| msg.contains(p)) {
        Err(format!(
            "error not one line naming one of {places:?}: {msg:?}"
        ))
    } else {
        Ok(())
    }
}

/// A small valid recording of the trace topic.
fn recording(path: &std::path::Path) -> Vec<u8> {
    let mut t = Trace::new(&[("x1_m", "m"), ("x2_m", "m"), ("f_n", "N")]);
    for i in 0..200 {
        let x = i as f64 * 1e-3;
        t.push(x, &[x.sin(), x.cos(), -x]);
    }
    write_trace_mcap(&t, path, &Metadata::new("fuzz", "()", 1, 1e-3)).unwrap();
    std::fs::read(path).unwrap()
}

fn read_is_located(path: &std::path::Path) -> Result<(), String> {
    match read_trace_mcap(path) {
        Ok(t) => {
            if t.channels.iter().any(|c| c.values.len() != t.time_s.len()) {
                return Err("ragged trace".into());
            }
            Ok(())
        }
        Err(e) => one_line_naming(&e.to_string(), &[&path.display().to_string(), "/trace"]),
    }
}

#[test]
fn arbitrary_bytes_give_an_error_naming_the_file() {
    let dir = common::scratch("fuzzmcap", "bytes");
    let path = dir.join("x.mcap");
    let magic = b"\x89MCAP0\r\n".to_vec();
    common::check(
        "mcap_bytes",
        BYTES_CASES,
        (any::<bool>(), vec(any::<u8>(), 0..2000)),
        |(with_magic, mut bytes)| {
            if with_magic {
                // Past the magic, into the record parser.
                let mut b = magic.clone();
                b.append(&mut bytes);
                bytes = b;
            }
            std::fs::write(&path, &bytes).unwrap();
            read_is_located(&path).map_err(TestCaseError::fail)
        },
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[derive(Debug, Clone)]
enum Damage {
    Flip(Index, u8),
    Insert(Index, Vec<u8>),
    Cut(Index, usize),
    /// A little-endian u32 / u64 (MCAP's length and count fields) set to an extreme.
    Word(Index, bool, u64),
    Truncate(Index),
}

fn damage() -> impl Strategy<Value = Damage> {
    let extreme = prop::sample::select(vec![0u64, 1, 0x7fff_ffff, 0xffff_ffff, 1 << 40, u64::MAX]);
    prop_oneof![
        4 => (any::<Index>(), 1u8..=255).prop_map(|(i, b)| Damage::Flip(i, b)),
        1 => (any::<Index>(), vec(any::<u8>(), 1..16)).prop_map(|(i, b)| Damage::Insert(i, b)),
        1 => (any::<Index>(), 1usize..64).prop_map(|(i, n)| Damage::Cut(i, n)),
        2 => (any::<Index>(), any::<bool>(), extreme).prop_map(|(i, w, v)| Damage::Word(i, w, v)),
        1 => any::<Index>().prop_map(Damage::Truncate),
    ]
}

fn apply(b: &mut Vec<u8>, d: &Damage) {
    if b.is_empty() {
        return;
    }
    match d {
        Damage::Flip(i, x) => {
            let k = i.index(b.len());
            b[k] ^= x;
        }
        Damage::Insert(i, x) => {
            let k = i.index(b.len() + 1);
            b.splice(k..k, x.iter().copied());
        }
        Damage::Cut(i, n) => {
            let k = i.index(b.len());
            let e = (k + n).min(b.len());
            b.drain(k..e);
        }
        Damage::Word(i, wide, v) => {
            let w = if *wide { 8 } else { 4 };
            if b.len() >= w {
                let k = i.index(b.len() - w + 1);
                b[k..k + w].copy_from_slice(&v.to_le_bytes()[..w]);
            }
        }
        Damage::Truncate(i) => b.truncate(i.index(b.len())),
    }
}

#[test]
fn damaged_recordings_give_the_trace_or_an_error_naming_the_file() {
    let dir = common::scratch("fuzzmcap", "damage");
    let good = recording(&dir.join("good.mcap"));
    let path = dir.join("x.mcap");
    common::check("mcap_damage", DAMAGE_CASES, vec(damage(), 1..4), |ds| {
        let mut b = good.clone();
        for d in &ds {
            apply(&mut b, d);
        }
        std::fs::write(&path, &b).unwrap();
        read_is_located(&path).map_err(TestCaseError::fail)
    });
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn arbitrary_payloads_decode_or_give_an_error_naming_the_topic() {
    let schema = ScalarSchema::new("/fuzz", "F", &[("a", "m"), ("b", "m"), ("c", "N")]).unwrap();
    // Raw bytes, and sequences of well-formed keys with arbitrary contents.
    let key = prop::sample::select(vec![
        0x0au8, 0x08, 0x10, 0x11, 0x19, 0x21, 0x29, 0x12, 0xff, 0x80,
    ]);
    let payload = prop_oneof![
        vec(any::<u8>(), 0..64),
        vec((key, vec(any::<u8>(), 0..12)), 0..8).prop_map(|v| v
            .into_iter()
            .flat_map(|(k, b)| std::iter::once(k).chain(b))
            .collect()),
    ];
    common::check("scalar_payload", PAYLOAD_CASES, payload, |bytes| {
        match schema.decode("/fuzz", &bytes) {
            Ok((_, v)) => prop_assert_eq!(v.len(), 3),
            Err(e) => one_line_naming(&e.to_string(), &["/fuzz"]).map_err(TestCaseError::fail)?,
        }
        Ok(())
    });
}

fn varint(mut v: u64, out: &mut Vec<u8>) {
    while v >= 0x80 {
        out.push(v as u8 | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

#[test]
fn timestamps_decode_exactly_or_give_an_error() {
    let schema = ScalarSchema::new("/fuzz", "F", &[("a", "m")]).unwrap();
    let part = prop_oneof![
        0u64..2_000_000_000,
        any::<u64>(),
        (0u64..=18_446_744_073u64)
    ];
    common::check(
        "scalar_timestamp",
        TIME_CASES,
        (part.clone(), part),
        |(sec, nsec)| {
            let mut ts = Vec::new();
            ts.push(0x08);
            varint(sec, &mut ts);
            ts.push(0x10);
            varint(nsec, &mut ts);
            let mut msg = vec![0x0a];
            varint(ts.len() as u64, &mut msg);
            msg.extend(&ts);
            let exact = sec as u128 * 1_000_000_000 + nsec as u128;
            match schema.decode("/fuzz", &msg) {
                Ok((t, _)) => prop_assert_eq!(t as u128, exact, "sec {} nsec {}", sec, nsec),
                Err(e) => {
                    prop_assert!(exact > u64::MAX as u128, "in range but refused: {}", e);
                    one_line_naming(&e.to_string(), &["/fuzz"]).map_err(TestCaseError::fail)?;
                }
            }
            Ok(())
        },
    );
}
