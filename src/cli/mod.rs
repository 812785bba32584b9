//! Command implementations behind `main.rs`: argument structs (clap) and `run`
//! functions that call the library and print for a person. No physics here.
//!
//! Every command estimates what it will use before it starts (`crate::budget`), the
//! long ones report progress ([`progress`]) and stop cleanly on SIGINT and SIGTERM
//! ([`signals`]), and a run that does not complete ends as [`ending`] describes.

pub mod bench;
pub mod calibrate;
pub mod common;
pub mod compare;
pub mod ending;
pub mod fit;
pub mod identify;
pub mod lumped;
pub mod merge;
pub mod modes;
pub mod optimize;
pub mod paper;
pub mod progress;
pub mod run;
pub mod screen;
pub mod shard;
pub mod show;
pub mod signals;
pub mod sweep;
pub mod tray_run;
