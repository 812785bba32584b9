//! [`McapRecorder`]: an MCAP file under construction.

use std::collections::BTreeMap;
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use foxglove::Encode;

use super::metadata::{METADATA_RECORD_NAME, SCENARIO_ATTACHMENT_NAME};
use super::scalar_schema::ScalarSchema;
use super::time::sim_time_ns;
use super::{Metadata, RecordError};
use crate::output::temp_path_for;

/// Target uncompressed chunk size. Small enough that a run killed without warning
/// loses well under a second of display-rate data, large enough for good compression.
pub const CHUNK_SIZE_BYTES: u64 = 256 * 1024;

/// zstd level of compressed chunks: 1, the fastest; higher levels buy a few per cent
/// of size for several times the time.
pub const ZSTD_LEVEL: u32 = 1;

/// How an [`McapRecorder`] stores its chunks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChunkCompression {
    /// zstd at [`ZSTD_LEVEL`]: for 3D scenes, which repeat themselves and pack well.
    Zstd,
    /// Stored as they are: for numeric samples (trace doubles shrink by only about a
    /// quarter under zstd, at a cost several times that of writing them).
    None,
}

/// Handle of a scalar channel made by [`McapRecorder::add_scalar_channel`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScalarChannel(usize);

/// Handle of a channel of Foxglove messages `T` (e.g. `SceneUpdate`,
/// `FrameTransforms`) made by [`McapRecorder::add_channel`].
#[derive(Debug)]
pub struct MessageChannel<T> {
    id: u16,
    topic: String,
    sequence: u32,
    _message: PhantomData<fn(&T)>,
}

/// What [`McapRecorder::finish`] reports.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingSummary {
    /// Final path of the recording.
    pub path: PathBuf,
    /// Messages written, all channels.
    pub message_count: u64,
    /// Chunks written.
    pub chunk_count: usize,
    /// Log time of the last message, seconds (0 when empty).
    pub end_time_s: f64,
}

struct Scalar {
    id: u16,
    topic: String,
    schema: ScalarSchema,
    sequence: u32,
}

/// An MCAP recording being written: chunked (zstd), under a temporary name beside
/// `dest` until [`finish`](Self::finish) renames it into place. Dropping it without
/// `finish` removes the temporary file (an error path: no half-written output).
///
/// Every message's log time and publish time are the simulation time, and Foxglove
/// messages should carry the same time in their own `timestamp` fields (see
/// [`foxglove_timestamp`](super::foxglove_timestamp)).
pub struct McapRecorder {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    tmp: PathBuf,
    dest: PathBuf,
    scalars: Vec<Scalar>,
    buf: Vec<u8>,
    message_count: u64,
    last_ns: u64,
}

impl McapRecorder {
    /// Start a recording at `dest` (its folder is created), writing `meta` as the
    /// metadata record and the scenario RON as an attachment; chunks zstd-compressed.
    pub fn create(dest: &Path, meta: &Metadata) -> Result<Self, RecordError> {
        Self::create_with(dest, meta, ChunkCompression::Zstd)
    }

    /// As [`McapRecorder::create`], with the chunks stored as `compression` says.
    pub fn create_with(
        dest: &Path,
        meta: &Metadata,
        compression: ChunkCompression,
    ) -> Result<Self, RecordError> {
        let io = |source| RecordError::Io {
            path: dest.to_path_buf(),
            source,
        };
        if let Some(dir) = dest.parent().filter(|d| !d.as_os_str().is_empty()) {
            fs::create_dir_all(dir).map_err(io)?;
        }
        let tmp = temp_path_for(dest);
        let file = File::create(&tmp).map_err(io)?;
        let mut rec = Self {
            writer: None,
            tmp,
            dest: dest.to_path_buf(),
            scalars: Vec::new(),
            buf: Vec::new(),
            message_count: 0,
            last_ns: 0,
        };
        let writer = mcap::WriteOptions::new()
            .profile("")
            .library(format!("flipflow {}", meta.version))
            .chunk_size(Some(CHUNK_SIZE_BYTES))
            .compression(match compression {
                ChunkCompression::Zstd => Some(mcap::Compression::Zstd),
                ChunkCompression::None => None,
            })
            .compression_level(ZSTD_LEVEL)
            .compression_threads(0)
            .create(BufWriter::with_capacity(CHUNK_SIZE_BYTES as usize, file))
            .map_err(|e| rec.mcap(e))?;
        rec.writer = Some(writer);
        let metadata = mcap::records::Metadata {
            name: METADATA_RECORD_NAME.to_string(),
            metadata: meta.to_map(),
        };
        let attachment = mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: SCENARIO_ATTACHMENT_NAME.to_string(),
            media_type: "text/plain".to_string(),
            data: std::borrow::Cow::Borrowed(meta.scenario_ron.as_bytes()),
        };
        let w = rec.writer_mut();
        let r = w
            .write_metadata(&metadata)
            .and_then(|_| w.attach(&attachment));
        r.map_err(|e| rec.mcap(e))?;
        Ok(rec)
    }

    fn mcap(&self, source: mcap::McapError) -> RecordError {
        RecordError::Mcap {
            path: self.dest.clone(),
            source,
        }
    }

    fn writer_mut(&mut self) -> &mut mcap::Writer<BufWriter<File>> {
        self.writer.as_mut().expect("writer present until finish")
    }

    /// The final path of the recording.
    pub fn path(&self) -> &Path {
        &self.dest
    }

    /// Add a channel on `topic` whose messages carry one `double` per `(name, unit)`
    /// field (schema `flipflow.<message_name>`). Units go into the channel metadata as
    /// `unit.<name>`; Foxglove plots them as `<topic>.<name>`.
    pub fn add_scalar_channel(
        &mut self,
        topic: &str,
        message_name: &str,
        fields: &[(&str, &str)],
    ) -> Result<ScalarChannel, RecordError> {
        let schema = ScalarSchema::new(topic, message_name, fields)?;
        let mut meta = BTreeMap::new();
        for (f, u) in schema.fields().iter().zip(schema.units()) {
            meta.insert(format!("unit.{f}"), u.clone());
        }
        let w = self.writer_mut();
        let r = w
            .add_schema(&schema.full_name(), "protobuf", &schema.descriptor_set())
            .and_then(|sid| w.add_channel(sid, topic, "protobuf", &meta));
        let id = r.map_err(|e| self.mcap(e))?;
        self.scalars.push(Scalar {
            id,
            topic: topic.to_string(),
            schema,
            sequence: 0,
        });
        Ok(ScalarChannel(self.scalars.len() - 1))
    }

    /// Add a channel of Foxglove well-known messages `T` on `topic`, with the schema
    /// that `T` carries (protobuf `FileDescriptorSet`).
    pub fn add_channel<T: Encode>(
        &mut self,
        topic: &str,
    ) -> Result<MessageChannel<T>, RecordError> {
        let w = self.writer_mut();
        let r = match T::get_schema() {
            Some(s) => w.add_schema(&s.name, &s.encoding, &s.data).map(Some),
            None => Ok(None),
        }
        .and_then(|sid| {
            w.add_channel(
                sid.unwrap_or(0),
                topic,
                &T::get_message_encoding(),
                &BTreeMap::new(),
            )
        });
        let id = r.map_err(|e| self.mcap(e))?;
        Ok(MessageChannel {
            id,
            topic: topic.to_string(),
            sequence: 0,
            _message: PhantomData,
        })
    }

    fn write(&mut self, id: u16, sequence: u32, t_ns: u64) -> Result<(), RecordError> {
        let header = mcap::records::MessageHeader {
            channel_id: id,
            sequence,
            log_time: t_ns,
            publish_time: t_ns,
        };
        let w = self.writer.as_mut().expect("writer present until finish");
        let r = w.write_to_known_channel(&header, &self.buf);
        r.map_err(|e| self.mcap(e))?;
        self.message_count += 1;
        self.last_ns = self.last_ns.max(t_ns);
        Ok(())
    }

    /// Log one sample of a scalar channel at simulation time `t_s`.
    pub fn log_scalars(
        &mut self,
        ch: ScalarChannel,
        t_s: f64,
        values: &[f64],
    ) -> Result<(), RecordError> {
        let s = &mut self.scalars[ch.0];
        if values.len() != s.schema.fields().len() {
            return Err(RecordError::FieldCount {
                topic: s.topic.clone(),
                expected: s.schema.fields().len(),
                got: values.len(),
            });
        }
        let t_ns = sim_time_ns(t_s).ok_or_else(|| RecordError::BadTime {
            topic: s.topic.clone(),
            t_s,
        })?;
        self.buf.clear();
        s.schema.encode(t_ns, values, &mut self.buf);
        let (id, seq) = (s.id, s.sequence);
        s.sequence = s.sequence.wrapping_add(1);
        self.write(id, seq, t_ns)
    }

    /// Log a Foxglove message at simulation time `t_s` (set the message's own
    /// `timestamp` fields to the same time).
    pub fn log<T: Encode>(
        &mut self,
        ch: &mut MessageChannel<T>,
        t_s: f64,
        msg: &T,
    ) -> Result<(), RecordError> {
        let t_ns = sim_time_ns(t_s).ok_or_else(|| RecordError::BadTime {
            topic: ch.topic.clone(),
            t_s,
        })?;
        self.buf.clear();
        msg.encode(&mut self.buf).map_err(|e| RecordError::Encode {
            topic: ch.topic.clone(),
            message: e.to_string(),
        })?;
        let seq = ch.sequence;
        ch.sequence = ch.sequence.wrapping_add(1);
        self.write(ch.id, seq, t_ns)
    }

    /// Write a further metadata record `name` (e.g. how the run ended, written just
    /// before [`finish`](Self::finish)).
    pub fn write_metadata(
        &mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<(), RecordError> {
        let record = mcap::records::Metadata {
            name: name.to_string(),
            metadata,
        };
        let r = self.writer_mut().write_metadata(&record);
        r.map_err(|e| self.mcap(e))
    }

    /// Write the summary and footer and rename the file into place (no `fsync`, as
    /// every output: see `crate::output`).
    pub fn finish(mut self) -> Result<RecordingSummary, RecordError> {
        let mut w = self.writer.take().expect("finish once");
        let summary = w.finish().map_err(|e| self.mcap(e))?;
        let io = |source| RecordError::Io {
            path: self.dest.clone(),
            source,
        };
        let mut buffered = w.into_inner();
        buffered.flush().map_err(io)?;
        let file = buffered.into_inner().map_err(|e| io(e.into_error()))?;
        drop(file);
        crate::output::move_into_place(&self.tmp, &self.dest).map_err(io)?;
        Ok(RecordingSummary {
            path: self.dest.clone(),
            message_count: self.message_count,
            chunk_count: summary.chunk_indexes.len(),
            end_time_s: self.last_ns as f64 / super::time::NS_PER_S,
        })
    }
}

impl Drop for McapRecorder {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}
