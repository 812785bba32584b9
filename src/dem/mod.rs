//! The material group: DEM particles as rapier rigid spheres, the materials of their
//! contacts, apertured decks, and screening.
//!
//! Owns: the `particles` scenario section ([`ParticlesConfig`]); the material tags of
//! colliders and the pairwise friction/restitution table enforced by combine rules or
//! a contact-modification hook ([`MaterialTable`], [`PairwiseMaterials`]); seeded
//! non-overlapping spawning ([`spawn_particles`]); the apertured-plate compound
//! collider and side baffles the panel segments use ([`AperturePlate`],
//! [`side_baffles`]); the screening counter ([`ScreeningCounter`]); integration
//! parameters for millimetre spheres ([`particle_integration_parameters`]); and a
//! vibrated tray for benchmarks and screening rigs ([`Tray`], and `Tray32` (feature `f32-tray`) in
//! rapier's f32 build). It does not own the
//! panel chain, the frames or the recorder.
//!
//! Particle data (§3.2, Figure 7b): density 2860 kg/m³, radii 4.5, 7.5, 12.5 mm,
//! friction 0.45 particle–particle, 0.48 particle–panel, 0.63 particle–baffle, 800
//! particles on a 150 × 328 × 4 mm panel with 8 × 25 mm apertures. The paper's
//! E = 1200 MPa and ν = 0.25 do not enter: rapier's contacts are soft velocity
//! constraints, not a Hertz law (docs/architecture.md).
//!
//! A sphere sliding on a surface with friction μ decelerates at `μ g` while it slips
//! (Coulomb); a free sphere slips until `v = 5/7 v₀` and then rolls. Screening
//! efficiency is undersize recovery `E_u = passed undersize / total undersize`.
//!
//! ## References
//! - The paper, §3.2 (particle parameters, ref. [26]) and §3.6 (operating point).
//! - P. A. Cundall, O. D. L. Strack, "A discrete numerical model for granular
//!   assemblies", Géotechnique 29 (1979) 47–65.
//! - Rapier 0.36 sources: `CoefficientCombineRule`, `PhysicsHooks`,
//!   `IntegrationParameters`.

mod aperture;
mod bed;
pub mod bench;
mod box_support;
mod error;
pub mod floor;
mod material;
mod observables;
mod pairs;
mod params;
mod profile;
mod screening;
mod slabs;
mod spawn;
mod tray;
#[cfg(feature = "f32-tray")]
mod tray32;
mod world;

pub use crate::scenario::{
    DEFAULT_RESTITUTION, FrictionPairs, OwnPairSettings, PAPER_APERTURE_SHORT_M,
    PAPER_DENSITY_KG_M3, PAPER_FRICTION_PARTICLE_BAFFLE, PAPER_FRICTION_PARTICLE_PANEL,
    PAPER_FRICTION_PARTICLE_PARTICLE, PAPER_PANEL_SPAN_M, PAPER_PANEL_WIDTH_M,
    PAPER_PARTICLE_COUNT, PAPER_RADII_M, PairContacts, ParticlesConfig, SizeClass, SpawnRegion,
};
pub use aperture::{
    AperturePlate, DEFAULT_PITCH_Z_M, DEFAULT_SEGMENTS, PAPER_APERTURE_M, PAPER_PANEL_THICKNESS_M,
    aperture_plate, side_baffles,
};
pub use bed::ParticleBed;
pub use bench::bench_figures;
pub use error::DemError;
pub use material::{
    MaterialTable, MaterialTag, PairwiseMaterials, PairwiseMode, TAG_COUNT, step_world,
};
pub use observables::{BedObservables, bed_observables};
pub use pairs::{
    DeckMotion, OwnPairs, PAIR_ITERATIONS, PAIR_SKIN_RADII, PairStats, Supports, particle_groups,
};
pub use params::{
    DEFAULT_MAX_SPEED_M_S, DEFAULT_SOLVER_SUBSTEPS, MAX_SUBSTEP_CONTACT_PERIODS,
    PAPER_POISSON_RATIO, PAPER_YOUNG_MODULUS_PA, REFERENCE_IMPACT_SPEED_M_S,
    hertz_contact_frequency_hz, particle_body, particle_integration_parameters, particle_world,
    substeps_resolving,
};
pub use profile::STAGE_TIMES_ENABLED;
pub use screening::{ClassTally, ScreeningCounter, ScreeningSummary};
pub use slabs::{OwnedState, SlabTray, default_halo_m};
pub use spawn::{MAX_TRIES, SpawnedParticle, class_counts, spawn_particles, sphere_volume};
pub use tray::{DEFAULT_AMPLITUDE_M, DEFAULT_DT_S, DEFAULT_OMEGA_RAD_S, Tray, TrayConfig};
#[cfg(feature = "f32-tray")]
pub use tray32::{Tray32, integration_parameters_f32};
pub use world::{
    Precision, SteadyTiming, TRAY_CHANNELS, TrayRun, TraySection, VibratedBed, process_cpu_s,
    run_tray, tray_sample, vibrated_bed,
};
