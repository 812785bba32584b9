//! flipflow: dynamics of vibrating flip-flow screens (VFFS).
//!
//! docs/architecture.md is the map: scenarios are read from RON files
//! (`scenario`), run by an engine (`lumped` or `testbed`), produce a [`trace::Trace`],
//! which `analysis` reduces and `record`/`plot` write out.
#![warn(missing_docs)]
// Index loops over 2×2 and 3×3 matrices read like the equations they implement.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod bench;
pub mod budget;
pub mod channels;
pub mod cli;
pub mod compare;
pub mod constants;
pub mod dem;
pub mod engine;
pub mod lumped;
pub mod machine;
pub mod material;
pub mod modes;
pub mod numeric;
pub mod optimize;
pub mod output;
pub mod panel;
pub mod panel_load;
pub mod plot;
pub mod record;
pub mod reference;
pub mod scenario;
pub mod screen;
pub mod screen_deck;
pub mod special;
pub mod spring;
pub mod testbed;
pub mod trace;
pub mod trace_files;
pub mod watchdog;
