//! What a recording says about the run that produced it.

use std::collections::BTreeMap;

/// Name of the MCAP metadata record holding [`Metadata`].
pub const METADATA_RECORD_NAME: &str = "flipflow";
/// Name of the MCAP metadata record written when a run ends: `end` (`completed`,
/// `interrupted` or `diverged`), `complete` (`true`/`false`), `steps`, `simulated_s`
/// and, for an incomplete run, `reason`.
pub const RUN_END_RECORD_NAME: &str = "flipflow.run_end";
/// Name of the attachment holding the scenario RON text.
pub const SCENARIO_ATTACHMENT_NAME: &str = "scenario.ron";

/// Run provenance written into every recording: the MCAP metadata record
/// [`METADATA_RECORD_NAME`] holds every field as text, and the scenario RON is also
/// attached as [`SCENARIO_ATTACHMENT_NAME`] so Foxglove's attachment list shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct Metadata {
    /// The engine that produced the data, e.g. `testbed` or `lumped`.
    pub engine: String,
    /// The full scenario, as RON text (after `--set` overrides).
    pub scenario_ron: String,
    /// The RNG seed of the run.
    pub seed: u64,
    /// The integration time step in seconds.
    pub dt_s: f64,
    /// The flipflow version (`CARGO_PKG_VERSION`).
    pub version: String,
    /// Further key/value pairs (e.g. the command line).
    pub extra: BTreeMap<String, String>,
}

impl Metadata {
    /// Metadata for `engine` with this crate's version and no extra keys.
    pub fn new(engine: &str, scenario_ron: &str, seed: u64, dt_s: f64) -> Self {
        Self {
            engine: engine.to_string(),
            scenario_ron: scenario_ron.to_string(),
            seed,
            dt_s,
            version: env!("CARGO_PKG_VERSION").to_string(),
            extra: BTreeMap::new(),
        }
    }

    /// The key/value map of the MCAP metadata record. `dt_s` is written with Rust's
    /// shortest round-trip formatting, so parsing it back gives the same `f64`.
    pub fn to_map(&self) -> BTreeMap<String, String> {
        let mut m = self.extra.clone();
        m.insert("engine".into(), self.engine.clone());
        m.insert("scenario_ron".into(), self.scenario_ron.clone());
        m.insert("seed".into(), self.seed.to_string());
        m.insert("dt_s".into(), format!("{}", self.dt_s));
        m.insert("version".into(), self.version.clone());
        m
    }
}
