//! A whole [`Trace`] as one MCAP file, and back.

use std::path::Path;

use super::{
    ChunkCompression, McapRecorder, Metadata, RecordError, RecordingSummary, ScalarSchema,
    TraceTopics,
};
use crate::trace::Trace;

/// Topic of trace samples written by [`write_trace_mcap`] (and by the testbed's
/// recorder): one message per sample, one `double` field per trace channel.
pub const TRACE_TOPIC: &str = "/trace";
/// Message name (schema `flipflow.Trace`) of [`TRACE_TOPIC`].
pub const TRACE_MESSAGE: &str = "Trace";

/// The longest record [`read_trace_mcap`] accepts, bytes, if the file is shorter.
const RECORD_LIMIT_FLOOR_BYTES: usize = 64 << 20;

/// Write every channel of `trace` to an MCAP file at `path` (atomically) as fields of
/// [`TRACE_TOPIC`], and in plot units on [`PLOT_TOPIC`](super::PLOT_TOPIC), so
/// Foxglove's Plot panel draws `/plot.x1_mm` (and `/trace.x1_m`) against time.
/// Chunks are stored uncompressed ([`ChunkCompression::None`]).
pub fn write_trace_mcap(
    trace: &Trace,
    path: &Path,
    meta: &Metadata,
) -> Result<RecordingSummary, RecordError> {
    write_trace_mcap_with_end(trace, path, meta, None)
}

/// [`write_trace_mcap`], with the further metadata record `end` (name, key/values:
/// how the run ended, [`super::RUN_END_RECORD_NAME`]) written last.
pub fn write_trace_mcap_with_end(
    trace: &Trace,
    path: &Path,
    meta: &Metadata,
    end: Option<(&str, std::collections::BTreeMap<String, String>)>,
) -> Result<RecordingSummary, RecordError> {
    let fields: Vec<(&str, &str)> = trace
        .channels
        .iter()
        .map(|c| (c.name.as_str(), c.unit.as_str()))
        .collect();
    let mut w = TraceMcap::create(path, meta, &fields)?;
    let mut row = vec![0.0; trace.channels.len()];
    for (i, &t) in trace.time_s.iter().enumerate() {
        for (r, c) in row.iter_mut().zip(&trace.channels) {
            *r = c.values[i];
        }
        w.row(t, &row)?;
    }
    w.finish(end)
}

/// A trace's MCAP written sample by sample (what [`write_trace_mcap_with_end`]
/// writes, for a caller that has the samples one at a time): stored chunks, under a
/// temporary name until [`finish`](Self::finish); dropped unfinished, it leaves no
/// file.
pub struct TraceMcap {
    rec: McapRecorder,
    topics: TraceTopics,
}

impl TraceMcap {
    /// Start the recording at `path` with the `(name, unit)` fields of the trace.
    pub fn create(
        path: &Path,
        meta: &Metadata,
        fields: &[(&str, &str)],
    ) -> Result<Self, RecordError> {
        let mut rec = McapRecorder::create_with(path, meta, ChunkCompression::None)?;
        let topics = TraceTopics::add(&mut rec, TRACE_MESSAGE, fields)?;
        Ok(Self { rec, topics })
    }

    /// One sample at simulation time `t_s`, one value per field.
    pub fn row(&mut self, t_s: f64, values: &[f64]) -> Result<(), RecordError> {
        self.topics.log(&mut self.rec, t_s, values)
    }

    /// Write the `end` metadata record (how the run ended), if any, then the summary,
    /// and rename the file into place.
    pub fn finish(
        mut self,
        end: Option<(&str, std::collections::BTreeMap<String, String>)>,
    ) -> Result<RecordingSummary, RecordError> {
        if let Some((name, map)) = end {
            self.rec.write_metadata(name, map)?;
        }
        self.rec.finish()
    }
}

/// Read the [`TRACE_TOPIC`] channel of an MCAP file back into a [`Trace`] (times in
/// seconds from the log times, units from the channel metadata).
pub fn read_trace_mcap(path: &Path) -> Result<Trace, RecordError> {
    let io_err = |source| RecordError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io_err)?;
    let len = file.metadata().map_err(io_err)?.len();
    let mcap_err = |source| RecordError::Mcap {
        path: path.to_path_buf(),
        source,
    };
    // Every record length is read from the file: bound them, so a damaged length field
    // is an error instead of an allocation of its value (up to 2^64 bytes). A record is
    // no longer than the file, and a message decompressed from a chunk no longer than
    // RECORD_LIMIT_FLOOR_BYTES (a trace message is a few hundred bytes).
    let limit = usize::try_from(len)
        .unwrap_or(usize::MAX)
        .max(RECORD_LIMIT_FLOOR_BYTES);
    let options = mcap::sans_io::LinearReaderOptions::default().with_record_length_limit(limit);
    let reader = mcap::io::MessageReader::new_with_options(std::io::BufReader::new(file), options);
    let mut trace: Option<(ScalarSchema, Trace)> = None;
    for msg in reader {
        let msg = msg.map_err(mcap_err)?;
        if msg.channel.topic != TRACE_TOPIC {
            continue;
        }
        if trace.is_none() {
            let schema = msg
                .channel
                .schema
                .as_ref()
                .ok_or_else(|| RecordError::Decode {
                    topic: TRACE_TOPIC.into(),
                    reason: "channel has no schema".into(),
                })?;
            let fields = super::scalar_schema::fields_of_descriptor_set(&schema.name, &schema.data)
                .map_err(|reason| RecordError::Decode {
                    topic: TRACE_TOPIC.into(),
                    reason,
                })?;
            let units: Vec<String> = fields
                .iter()
                .map(|f| {
                    msg.channel
                        .metadata
                        .get(&format!("unit.{f}"))
                        .cloned()
                        .unwrap_or_default()
                })
                .collect();
            let pairs: Vec<(&str, &str)> = fields
                .iter()
                .map(String::as_str)
                .zip(units.iter().map(String::as_str))
                .collect();
            let s = ScalarSchema::new(TRACE_TOPIC, TRACE_MESSAGE, &pairs)?;
            let t = Trace::new(&pairs);
            trace = Some((s, t));
        }
        let (s, t) = trace.as_mut().expect("set above");
        let (t_ns, values) = s.decode(TRACE_TOPIC, &msg.data)?;
        debug_assert_eq!(t_ns, msg.log_time);
        t.push(msg.log_time as f64 / super::time::NS_PER_S, &values);
    }
    Ok(trace.map(|(_, t)| t).unwrap_or_default())
}
