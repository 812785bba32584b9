//! Errors of building particle beds, apertured plates and screening counters.

/// What went wrong while building DEM geometry or particles; every variant carries the
/// offending field and value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DemError {
    /// A value that is physically impossible or unusable.
    #[error("{field} = {value}: {reason}")]
    Invalid {
        /// Dotted field path, e.g. `particles.density_kg_m3`.
        field: String,
        /// The offending value.
        value: String,
        /// Why, and what to do instead.
        reason: String,
    },
    /// The divergence watchdog stopped a run ([`crate::watchdog`]).
    #[error("{0}")]
    Diverged(crate::watchdog::Divergence),
    /// The apertures do not fit the plate with the given pitch.
    #[error(
        "aperture plate: aperture {aperture_m:?} m does not fit pitch {pitch_m:?} m inside a \
         {length_m} × {width_m} m plate: make the pitch larger than the aperture and the plate \
         at least one pitch long and wide"
    )]
    ApertureDoesNotFit {
        /// Aperture size along x and z, m.
        aperture_m: [f64; 2],
        /// Hole pitch along x and z, m.
        pitch_m: [f64; 2],
        /// Plate length along x, m.
        length_m: f64,
        /// Plate width along z, m.
        width_m: f64,
    },
}

impl DemError {
    /// An [`DemError::Invalid`] for `field` with `value`.
    pub fn invalid(field: &str, value: f64, reason: &str) -> Self {
        Self::Invalid {
            field: field.to_string(),
            value: format!("{value}"),
            reason: reason.to_string(),
        }
    }
}
