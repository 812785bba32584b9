//! Screening analysis: what a screen's users judge it by, independent of any engine.
//!
//! - [`feed`]: feed size distributions (classes, Gates–Gaudin–Schuhmann,
//!   Rosin–Rammler) discretised into size classes;
//! - [`partition`]: the partition curve, d50 and Ep, undersize recovery, oversize
//!   contamination, and Gaudin's single-aperture passage probability;
//! - [`feeder`]: the feed box delivering a size distribution at a mass rate, seeded
//!   and non-overlapping;
//! - [`ledger`]: every fed particle's fate (deck, oversize, undersize) with its class,
//!   mass and times: mass balance, products, residence time, steady state;
//! - [`throw_model`]: the point-mass throw model of a vibrated inclined deck, the
//!   reference for the DEM deck's conveying velocity.

pub mod feed;
pub mod feeder;
pub mod ledger;
pub mod partition;
pub mod throw_model;

pub use feed::{FeedDistribution, FeedError, SizeClass, count_fractions};
pub use feeder::{FeedBox, Feeder, Placement};
pub use ledger::{ClassBalance, Fate, Ledger, LedgerError, steady_from};
pub use partition::{ClassProducts, Separation, gaudin_passage, separation, size_at};
pub use throw_model::{Conveying, ThrowDeck};
