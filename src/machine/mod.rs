//! The loaded machine: the testbed's frames with a panel chain and
//! its material group between them, coupled in a staggered way.
//!
//! Files: `state.rs` (the [`DeckState`] resource), `install.rs` (validation, the
//! deck's world, the systems added to the testbed's schedule), `coupling.rs` (the
//! staggered coupling's systems), `screening.rs` (passing and removal of particles),
//! `recording.rs` (the deck's trace and topics), `scene.rs` (its 3D entities),
//! `run.rs` ([`simulate`]).
//!
//! Owns the coupling of a [`PanelDeck`](crate::panel::deck::PanelDeck) to the frames
//! of a [`Testbed`](crate::testbed::Testbed): the ECS resource [`DeckState`], the
//! systems that move the clamps with the frames and feed the deck's forces back, the
//! screening counter of the run, the deck's trace, and its 3D scene entities. It does
//! not own the panel chain, the particles or the frames.
//!
//! ## Staggered coupling
//! A 15 g segment jointed to a 1.3 t frame is an extreme mass ratio for an iterative
//! solver, so the frames and the deck are not jointed. Each step n:
//! 1. the frames receive the deck's forces measured in step n − 1 (explicit, one step
//!    late, like every other force generator of the testbed);
//! 2. clamp A and the walls (baffles, end walls) are moved kinematically to where the
//!    main frame will be at t_{n+1} (x1 + v1·dt), clamp B to where the floating frame
//!    will be (x1 + x2 + (v1 + v2)·dt);
//! 3. rapier steps the frames' world and the deck's world (panel and particles), each
//!    from t_n to t_{n+1};
//! 4. the deck's forces on the frames are measured for step n + 1.
//!
//! The force on the floating frame is the panel's pull on clamp B (its joint reaction,
//! [`PanelChain::anchor_force_n`](crate::panel::PanelChain::anchor_force_n)). The force
//! on the main frame follows from the momentum of everything on the deck: the frames
//! are the only bodies that push the deck's contents along x (gravity is along −y), so
//! the contents' x momentum P = Σ m·v_x (segments and the particles still on the deck)
//! changes by what the frames give it, and the frames receive −ΔP/dt in total:
//!
//! `F_main = −ΔP/dt − F_B`, `F_floating = F_B`.
//!
//! The end walls' and baffles' pushes on the particles (carried by the main frame) are
//! in ΔP, so x momentum is conserved exactly and no contact impulse has to be read back.
//! A particle that passes an aperture (screening) or leaves the deck is removed from the
//! world once it is clear of the deck.
//!
//! ## On the 3D frames
//! With `testbed.x_only: false` ([`frames3d`], written once for this deck and the
//! deck of panels of [`crate::screen_deck`]) the deck's world has the machine's axes
//! and its inclined gravity g·(sin α, −cos α, 0); clamp A and the walls follow the main
//! frame's full pose (translation and rotation, predicted to t_{n+1} from its linear
//! and angular velocity), clamp B the floating frame's; the floating frame receives
//! clamp B's whole joint reaction (force at the clamp and the end link's torque), the
//! main frame the rest of the force F = ΔP/dt − m·g and torque T = ΔL/dt − Σ r × m·g
//! that the contents received (both vectors, L about a fixed point). The frames start
//! at the static equilibrium that holds the deck's weight and the panel's pretension
//! (docs/machine_3d.md).
//!
//! ## Two rapier worlds
//! The frames stay in the testbed's world with one solver substep; the deck has its
//! own world with the particles' parameters (length unit = smallest diameter, stiff
//! contacts) and its own substeps (`testbed.deck_solver_substeps`, by default the fewest
//! that sample the contacts twice per period, `deck_substeps`). Rapier applies a constant external force in
//! every substep and integrates positions after each, so with N substeps an explicit
//! force generator gives x_{n+1} = x_n + v_n·dt + (N+1)/(2N)·a_n·dt², v_{n+1} = v_n +
//! a_n·dt: for N = 1 that is symplectic Euler (amplification determinant 1), for N = 4
//! the determinant is 1 + (3/8)(ω dt)² per step — negative damping. Measured on the
//! frames alone at dt = 2e-4 s: 4 substeps raise x1 by 12 % and x2 by 10 % over the
//! lumped model, 1 substep is within 0.4 %. Nothing but the kinematic clamps and the
//! measured forces connects the two worlds, so splitting them costs nothing in
//! coupling accuracy.
//!
//! ## References
//! - The paper, §3.2 (panel and particles), §3.5 (Eq. 18 with the panel element).
//! - docs/machine.md (the coupling, measured) and docs/architecture.md (two worlds).

pub mod bench;
mod coupling;
pub mod frames3d;
mod install;
mod recording;
mod run;
pub(crate) mod scene;
mod screening;
mod state;

pub use bench::bench_figures;
pub(crate) use coupling::push_frames_x;
pub use install::{MAX_DECK_DT_S, deck_substeps, install};
pub use recording::DECK_SCENE_TOPIC;
pub use run::{MachineRun, simulate};
pub use scene::{TAUT_STRESS_PA, tension_colour};
pub use state::{DECK_CHANNELS, DeckState};
