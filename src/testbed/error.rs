//! Errors of the testbed.

use crate::record::RecordError;
use crate::spring::SpringError;

/// What can stop a testbed from being built or run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TestbedError {
    /// A testbed setting is out of range.
    #[error("{file}: testbed field {field} = {value}: {reason}")]
    Invalid {
        /// The scenario file.
        file: String,
        /// The field path, e.g. `testbed.dt_s`.
        field: String,
        /// The offending value.
        value: String,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// The shear-spring model rejected the scenario's polynomials.
    #[error(transparent)]
    Spring(#[from] SpringError),
    /// The lumped model failed (in a comparison).
    #[error(transparent)]
    Lumped(#[from] crate::lumped::LumpedError),
    /// The material group could not be built (spawning, apertures).
    #[error(transparent)]
    Dem(#[from] crate::dem::DemError),
    /// Writing the recording failed.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// The divergence watchdog stopped the run ([`crate::watchdog`]): a state that is
    /// not finite or a frame beyond its displacement bound. [`Testbed::run`] reports
    /// it as [`RunEnd::Diverged`](crate::engine::RunEnd::Diverged);
    /// `TestbedRun::completed` turns it back into this error.
    ///
    /// [`Testbed::run`]: super::Testbed::run
    #[error("{0}")]
    Diverged(crate::watchdog::Divergence),
}

impl TestbedError {
    /// A [`TestbedError::Invalid`] for `field` of the scenario file `file`, with
    /// `value` and what is wrong with it and how to fix it (`reason`).
    pub fn invalid(file: &str, field: &str, value: f64, reason: &str) -> Self {
        Self::Invalid {
            file: file.to_string(),
            field: field.to_string(),
            value: format!("{value}"),
            reason: reason.to_string(),
        }
    }
}
