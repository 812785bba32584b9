//! MCAP recordings that Foxglove opens: the run's provenance, a 3D scene, transforms
//! and numeric topics for the Plot panel.
//!
//! Owns the file format only; engines (testbed, lumped) decide what to log and when.
//! - [`McapRecorder`]: chunked MCAP (zstd level [`ZSTD_LEVEL`] for 3D scenes, stored
//!   chunks for whole traces: [`ChunkCompression`]) written under a temporary name and
//!   renamed on [`McapRecorder::finish`]. A run interrupted by Ctrl-C calls `finish`
//!   too, so the partial recording is complete up to its last message; a run killed
//!   without warning leaves the temporary file readable up to its last whole chunk.
//! - Foxglove well-known schemas (`foxglove.SceneUpdate`, `foxglove.FrameTransforms`)
//!   come from the `foxglove` crate's generated protobuf types (built with
//!   `default-features = false`: no tokio, no websocket), written with the `mcap`
//!   crate's `Writer`, so chunking, metadata and attachments stay under our control.
//! - Numeric topics use a schema generated at run time ([`ScalarSchema`]): one message
//!   per sample with a `timestamp` and one `double` per channel. A trace goes to
//!   `/trace` in SI units and, for Foxglove's plots, to `/plot` in mm and kN
//!   ([`TraceTopics`]).
//! - Log time, publish time and every message's `timestamp` are the simulation time
//!   (Foxglove's 3D panel places entities by the message timestamp).
//! - The scenario RON, seed, dt and version go into the metadata record `flipflow`
//!   ([`Metadata`]); the RON is also attached as `scenario.ron`.
//!
//! ## References
//! - MCAP format: <https://mcap.dev/spec>
//! - Foxglove schemas: <https://docs.foxglove.dev/docs/visualization/message-schemas>

mod error;
mod metadata;
mod plot_units;
mod recorder;
mod scalar_schema;
mod time;
mod trace_mcap;

pub use error::RecordError;
pub use metadata::{METADATA_RECORD_NAME, Metadata, RUN_END_RECORD_NAME, SCENARIO_ATTACHMENT_NAME};
pub use plot_units::{PLOT_MESSAGE, PLOT_TOPIC, PlotField, TraceTopics, plot_field};
pub use recorder::{
    CHUNK_SIZE_BYTES, ChunkCompression, McapRecorder, MessageChannel, RecordingSummary,
    ScalarChannel, ZSTD_LEVEL,
};
pub use scalar_schema::{PACKAGE, ScalarSchema, fields_of_descriptor_set, is_identifier};
pub use time::{NS_PER_S, foxglove_timestamp, sim_time_ns};
pub use trace_mcap::{
    TRACE_MESSAGE, TRACE_TOPIC, TraceMcap, read_trace_mcap, write_trace_mcap,
    write_trace_mcap_with_end,
};
