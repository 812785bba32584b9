//! The screen at work: a deck of N flip-flow panels in series on the testbed's frames,
//! fed continuously at its upper end, discharging its oversize over the lower end and
//! its undersize through the panels' apertures (`flipflow screen`, docs/screen.md).
//!
//! Files: `build.rs` (the deck's world: N panel chains, baffles, back wall, feed box;
//! [`DeckGeometry`]), `state.rs` (the [`ScreenDeckState`] resource), `systems.rs` (the
//! staggered coupling, the feed, the products), `scene.rs` (3D entities), `run.rs`
//! ([`simulate`], [`ScreenRun`]) and `report.rs` (steady state and the screen's figures
//! from the ledger, [`ScreenReport`]).
//!
//! ## Geometry
//! Panel i is a copy of the scenario's `panel_chain`: clamp A (upstream) on a crossbeam
//! of the main frame, clamp B (downstream) on a crossbeam of the floating frame. Every
//! panel therefore stretches when the floating frame moves downstream of the main frame
//! (x2 > 0) and slackens when it moves back: all panels slacken and snap together. The
//! crossbeams of the two frames alternate along the deck (M F M F …); panel i + 1
//! starts `screen.overlap_m` upstream of panel i's clamp B and `screen.step_m` below it
//! (a cascade), so no gap opens between two panels whatever x2. Pitch along the deck:
//! span − overlap. Side baffles along the whole deck and a back wall at the feed end
//! are on one kinematic body that follows the main frame; the discharge end is open.
//!
//! ## Inclination and the coupling
//! The deck's world has the deck's axes (x along it) and gravity tilted by α:
//! g = g·(sin α, −cos α, 0), so the deck falls towards the discharge end; the frames'
//! world stays x-only. As in [`crate::machine`] the frames get the deck's forces one
//! step late: on the floating frame the sum of the panels' pulls on their clamps B, on
//! the main frame the rest of what the deck's contents needed to change their momentum.
//! With gravity along the deck that momentum change includes gravity's impulse, which
//! is no frame force:
//!
//! `F_main = −(ΔP/dt − M·g_x) − Σ F_B`, P = Σ m·v_x and M = Σ m over the panels'
//! segments and the particles in the world (the same bodies before and after the step:
//! particles are fed before P is taken and removed after).
//!
//! On the 3D frames (`testbed.x_only: false`) the deck uses the loaded machine's 3D
//! coupling ([`crate::machine::frames3d`]): the deck's world has the machine's axes and
//! gravity (so `screen.inclination_deg` must equal
//! `testbed.frames_3d.deck_inclination_deg`), every clamp and the walls follow their
//! frame's full pose, and the frames receive the deck's force and torque from the
//! contents' linear and angular momenta.
//!
//! ## Feed and products
//! A [`crate::screen::Feeder`] puts particles of the feed's classes into a box over the
//! first panel at the feed rate; each is recorded in a [`crate::screen::Ledger`]. A
//! particle a radius below the lower face of the panel under it has passed that panel
//! (undersize); one beyond the discharge lip (the last clamp B's rest position plus the
//! stroke allowance) has left as oversize. Either is recorded with its time (and
//! panel) and removed from the world at once, so the live count stays bounded. One
//! that leaves otherwise (over a baffle, behind the back wall) is removed and counted
//! as lost.

pub mod bench;
mod build;
mod report;
mod run;
mod scene;
mod state;
mod systems;

pub use build::{DeckGeometry, install};
pub use report::{PanelFigures, ReportSettings, ScreenReport, SteadyWindow};
pub use run::{ScreenRun, simulate};
pub use state::{SCREEN_CHANNELS, ScreenDeckState, StepMomentum};

/// Topic of the deck's 3D scene in a recording.
pub const SCREEN_SCENE_TOPIC: &str = "/deck_scene";
/// Topic of the deck's numbers in a recording ([`SCREEN_CHANNELS`]).
pub const SCREEN_TOPIC: &str = "/screen";
