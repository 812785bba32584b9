//! Screening analysis: what a screen's users judge it by, independent of any engine.
//!
//! - [`feed`]: feed size distributions (classes, Gates–Gaudin–Schuhmann,
//!   Rosin–Rammler) discretised into size classes;
//! - [`partition`]: the partition curve, d50 and Ep, undersize recovery, oversize
//!   contamination, and Gaudin's single-aperture passage probability;
//! - [`throw_model`]: the point-mass throw model of a vibrated inclined deck, the
//!   reference for the DEM deck's conveying velocity.

pub mod feed;
pub mod partition;
pub mod throw_model;

pub use feed::{FeedDistribution, FeedError, SizeClass, count_fractions};
pub use partition::{ClassProducts, Separation, gaudin_passage, separation, size_at};
pub use throw_model::{Conveying, ThrowDeck};
