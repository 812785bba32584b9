//! A protobuf schema for a group of named `f64` values with a timestamp, built at run
//! time so any [`Trace`](crate::trace::Trace)'s channels become plottable fields.
//!
//! The message `flipflow.<Name>` has field 1 `google.protobuf.Timestamp timestamp`
//! and fields 2, 3, … `double <channel>`. The MCAP schema is the serialized
//! `FileDescriptorSet` (the well-known `protobuf` schema encoding), which Foxglove and
//! the Python `mcap-protobuf-support` decoder read. Payloads are written with a small
//! hand-rolled encoder of the protobuf wire format (every field always present, doubles
//! as little-endian fixed64), so decoded values are bit-identical to the logged ones.
//!
//! ## References
//! - Protocol Buffers encoding: <https://protobuf.dev/programming-guides/encoding/>
//! - MCAP well-known encodings: <https://mcap.dev/spec/registry>

use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};

use super::RecordError;

/// Protobuf package of every flipflow scalar message.
pub const PACKAGE: &str = "flipflow";
const TIMESTAMP_FILE: &str = "google/protobuf/timestamp.proto";
const TIMESTAMP_TAG: u32 = 1;
const FIRST_VALUE_TAG: u32 = 2;
const WIRE_VARINT: u64 = 0;
const WIRE_FIXED64: u64 = 1;
const WIRE_LEN: u64 = 2;

/// The schema of one scalar channel: message name, field names and units.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarSchema {
    message_name: String,
    fields: Vec<String>,
    units: Vec<String>,
}

/// True if `name` is a protobuf identifier (letters, digits, `_`, not digit-first).
pub fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

impl ScalarSchema {
    /// A schema `flipflow.<message_name>` with one `double` per `(name, unit)` field.
    /// `topic` only labels errors.
    pub fn new(
        topic: &str,
        message_name: &str,
        fields: &[(&str, &str)],
    ) -> Result<Self, RecordError> {
        let bad = |name: &str| RecordError::BadFieldName {
            topic: topic.to_string(),
            name: name.to_string(),
        };
        if !is_identifier(message_name) {
            return Err(bad(message_name));
        }
        let mut names: Vec<String> = Vec::with_capacity(fields.len());
        for (name, _) in fields {
            if !is_identifier(name) || *name == "timestamp" || names.iter().any(|n| n == name) {
                return Err(bad(name));
            }
            names.push(name.to_string());
        }
        Ok(Self {
            message_name: message_name.to_string(),
            fields: names,
            units: fields.iter().map(|(_, u)| u.to_string()).collect(),
        })
    }

    /// The full message name, `flipflow.<Name>`: the MCAP schema name.
    pub fn full_name(&self) -> String {
        format!("{PACKAGE}.{}", self.message_name)
    }

    /// Field names, in value order.
    pub fn fields(&self) -> &[String] {
        &self.fields
    }

    /// Units, one per field.
    pub fn units(&self) -> &[String] {
        &self.units
    }

    /// The serialized `FileDescriptorSet` (timestamp.proto + this message's file).
    pub fn descriptor_set(&self) -> Vec<u8> {
        let scalar =
            |name: &str, number: i32, ty: Type, type_name: Option<&str>| FieldDescriptorProto {
                name: Some(name.to_string()),
                number: Some(number),
                label: Some(Label::Optional as i32),
                r#type: Some(ty as i32),
                type_name: type_name.map(str::to_string),
                json_name: Some(name.to_string()),
                ..Default::default()
            };
        let timestamp_file = FileDescriptorProto {
            name: Some(TIMESTAMP_FILE.into()),
            package: Some("google.protobuf".into()),
            message_type: vec![DescriptorProto {
                name: Some("Timestamp".into()),
                field: vec![
                    scalar("seconds", 1, Type::Int64, None),
                    scalar("nanos", 2, Type::Int32, None),
                ],
                ..Default::default()
            }],
            syntax: Some("proto3".into()),
            ..Default::default()
        };
        let mut field = vec![scalar(
            "timestamp",
            TIMESTAMP_TAG as i32,
            Type::Message,
            Some(".google.protobuf.Timestamp"),
        )];
        for (i, name) in self.fields.iter().enumerate() {
            field.push(scalar(
                name,
                FIRST_VALUE_TAG as i32 + i as i32,
                Type::Double,
                None,
            ));
        }
        let own_file = FileDescriptorProto {
            name: Some(format!("{PACKAGE}/{}.proto", self.message_name)),
            package: Some(PACKAGE.into()),
            dependency: vec![TIMESTAMP_FILE.into()],
            message_type: vec![DescriptorProto {
                name: Some(self.message_name.clone()),
                field,
                ..Default::default()
            }],
            syntax: Some("proto3".into()),
            ..Default::default()
        };
        FileDescriptorSet {
            file: vec![timestamp_file, own_file],
        }
        .encode_to_vec()
    }

    /// Append the encoded message (timestamp `t_ns`, then every value) to `buf`.
    /// The caller checks `values.len() == fields().len()`.
    pub fn encode(&self, t_ns: u64, values: &[f64], buf: &mut Vec<u8>) {
        // The Timestamp submessage: two keys of one byte and two varints.
        let (secs, nanos) = (t_ns / 1_000_000_000, t_ns % 1_000_000_000);
        let ts_len = 2 + varint_len(secs) + varint_len(nanos);
        buf.reserve(ts_len + 2 + values.len() * 10);
        put_key(buf, TIMESTAMP_TAG, WIRE_LEN);
        put_varint(buf, ts_len as u64);
        put_key(buf, 1, WIRE_VARINT);
        put_varint(buf, secs);
        put_key(buf, 2, WIRE_VARINT);
        put_varint(buf, nanos);
        for (i, v) in values.iter().enumerate() {
            put_key(buf, FIRST_VALUE_TAG + i as u32, WIRE_FIXED64);
            buf.extend_from_slice(&v.to_le_bytes());
        }
    }

    /// Decode a payload back into (time in ns, values). Absent fields read as 0 (the
    /// proto3 default), unknown fields are an error. `topic` only labels errors.
    pub fn decode(&self, topic: &str, mut data: &[u8]) -> Result<(u64, Vec<f64>), RecordError> {
        let err = |reason: &str| RecordError::Decode {
            topic: topic.to_string(),
            reason: reason.to_string(),
        };
        let mut values = vec![0.0; self.fields.len()];
        let mut t_ns = 0u64;
        while !data.is_empty() {
            let key = get_varint(&mut data).ok_or_else(|| err("truncated key"))?;
            let (tag, wire) = ((key >> 3) as u32, key & 7);
            match (tag, wire) {
                (TIMESTAMP_TAG, WIRE_LEN) => {
                    let len =
                        get_varint(&mut data).ok_or_else(|| err("truncated length"))? as usize;
                    if len > data.len() {
                        return Err(err("timestamp longer than message"));
                    }
                    let (mut ts, rest) = data.split_at(len);
                    data = rest;
                    let (mut sec, mut nsec) = (0u64, 0u64);
                    while !ts.is_empty() {
                        let k = get_varint(&mut ts).ok_or_else(|| err("truncated timestamp"))?;
                        let v = get_varint(&mut ts).ok_or_else(|| err("truncated timestamp"))?;
                        match k {
                            k if k == (1 << 3) | WIRE_VARINT => sec = v,
                            k if k == (2 << 3) | WIRE_VARINT => nsec = v,
                            _ => return Err(err("unknown timestamp field")),
                        }
                    }
                    t_ns = sec
                        .checked_mul(1_000_000_000)
                        .and_then(|ns| ns.checked_add(nsec))
                        .ok_or_else(|| err("timestamp beyond the u64 nanosecond range"))?;
                }
                (t, WIRE_FIXED64)
                    if t >= FIRST_VALUE_TAG && ((t - FIRST_VALUE_TAG) as usize) < values.len() =>
                {
                    let bytes: [u8; 8] = data
                        .get(..8)
                        .and_then(|b| b.try_into().ok())
                        .ok_or_else(|| err("truncated double"))?;
                    values[(t - FIRST_VALUE_TAG) as usize] = f64::from_le_bytes(bytes);
                    data = &data[8..];
                }
                _ => return Err(err(&format!("unexpected field {tag} (wire type {wire})"))),
            }
        }
        Ok((t_ns, values))
    }
}

/// The `double` field names, in field-number order, of message `full_name` in a
/// serialized `FileDescriptorSet` written by [`ScalarSchema::descriptor_set`].
pub fn fields_of_descriptor_set(full_name: &str, data: &[u8]) -> Result<Vec<String>, String> {
    let set = FileDescriptorSet::decode(data).map_err(|e| format!("bad FileDescriptorSet: {e}"))?;
    for file in &set.file {
        for msg in &file.message_type {
            let name = format!("{}.{}", file.package(), msg.name());
            if name != full_name {
                continue;
            }
            let mut fields: Vec<(i32, String)> = msg
                .field
                .iter()
                .filter(|f| f.r#type() == Type::Double)
                .map(|f| (f.number(), f.name().to_string()))
                .collect();
            fields.sort();
            return Ok(fields.into_iter().map(|(_, n)| n).collect());
        }
    }
    Err(format!("message {full_name} not in the schema"))
}

fn put_key(buf: &mut Vec<u8>, tag: u32, wire: u64) {
    put_varint(buf, ((tag as u64) << 3) | wire);
}

fn put_varint(buf: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        buf.push((v as u8) | 0x80);
        v >>= 7;
    }
    buf.push(v as u8);
}

/// Bytes of `v` as a varint.
fn varint_len(v: u64) -> usize {
    (64 - (v | 1).leading_zeros() as usize).div_ceil(7)
}

fn get_varint(data: &mut &[u8]) -> Option<u64> {
    let mut v = 0u64;
    for shift in (0..64).step_by(7) {
        let (&b, rest) = data.split_first()?;
        *data = rest;
        v |= ((b & 0x7f) as u64) << shift;
        if b < 0x80 {
            return Some(v);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn varint_matches_protobuf_examples() {
        // The protobuf encoding guide's examples: 1 -> 01, 150 -> 96 01.
        let mut b = Vec::new();
        put_varint(&mut b, 150);
        assert_eq!(b, [0x96, 0x01]);
        let mut s: &[u8] = &b;
        assert_eq!(get_varint(&mut s), Some(150));
    }

    #[test]
    fn encode_decode_is_bit_exact() {
        let s = ScalarSchema::new("/t", "T", &[("a", "m"), ("b", "N")]).unwrap();
        let mut buf = Vec::new();
        let v = [std::f64::consts::PI, -0.0];
        s.encode(12_345_678_901, &v, &mut buf);
        let (t, back) = s.decode("/t", &buf).unwrap();
        assert_eq!(t, 12_345_678_901);
        assert_eq!(back[0].to_bits(), v[0].to_bits());
        assert_eq!(back[1].to_bits(), v[1].to_bits());
    }

    #[test]
    fn varint_len_is_the_written_length() {
        for v in [
            0,
            1,
            127,
            128,
            16_383,
            16_384,
            999_999_999,
            u32::MAX as u64,
            u64::MAX,
        ] {
            let mut buf = Vec::new();
            put_varint(&mut buf, v);
            assert_eq!(varint_len(v), buf.len(), "{v}");
        }
    }

    #[test]
    fn rejects_bad_names() {
        assert!(ScalarSchema::new("/t", "T", &[("1x", "m")]).is_err());
        assert!(ScalarSchema::new("/t", "T", &[("a", "m"), ("a", "m")]).is_err());
        assert!(ScalarSchema::new("/t", "T", &[("timestamp", "s")]).is_err());
        assert!(ScalarSchema::new("/t", "T-x", &[("a", "m")]).is_err());
    }
}
