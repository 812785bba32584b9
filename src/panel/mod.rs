//! The flexible screen panel: the panel as a chain of rigid
//! segments with the Ogden planar tension law, Prony relaxation and plate bending
//! ([`PanelChain`], [`LinkLaw`]); real apertures in each segment's compound collider
//! (`dem::AperturePlate`); kinematic clamps whose reactions are the panel's end forces;
//! the loaded panel with its walls and `dem` particles ([`PanelDeck`]); and the §3.3
//! identification rig ([`IdentificationRig`]) with the Kelvin–Voigt fits of §3.4
//! ([`PolyFit`]).
//!
//! Equations: Ogden (Eq. 4, Table 1) in planar tension, Prony (Eq. 7, Table 2) by a
//! recursive hereditary integral (see [`tension`]), K, D, θ (Eqs. 10–12) from
//! [`crate::analysis::hysteresis`], k_ez(n), c_dz = 2D√(k_ez m), D(n) (Eqs. 14–17).
//!
//! This module owns no command-line code (`cli::identify`) and no frames; the particles,
//! their materials and the apertured plates are `crate::dem`'s.
//!
//! ## References
//! - The paper, §3.2–3.4, Eqs. 4, 7, 10–17, Tables 1–2, Figs. 7–9.
//! - docs/panel.md; docs/architecture.md (the rapier behaviours relied on).

pub mod axial;
pub mod chain;
pub mod deck;
pub mod estimate;
pub mod fit;
pub mod fit_file;
pub mod identify;
pub mod rig;
pub mod tension;

pub use crate::scenario::{IdentifyConfig, POLYURETHANE_DENSITY_KG_M3, PanelChainConfig};
pub use chain::{End, PanelChain};
pub use deck::PanelDeck;
pub use fit::PolyFit;
pub use fit_file::{FIT_FILE_NAME, FitFile, FitFileError};
pub use identify::{
    EndForce, Identification, IdentifyControl, IdentifyFit, IdentifyRow, IdentifyStudy,
    LoopFigures, Recommendation, identify, identify_with,
};
pub use rig::{IdentificationRig, RigRun};
pub use tension::LinkLaw;

/// Speed figures for `flipflow bench`: the bare 16-segment panel's cost per step and
/// the identification rig's steps per second with 100 and 800 particles resting on the
/// panel (dt 1e-4 s, 4 substeps, `dem` integration parameters), world building and
/// settling excluded.
pub fn bench_figures() -> Vec<crate::bench::Figure> {
    let panel = PanelChainConfig::taut();
    let cfg = IdentifyConfig::default();
    let per_step = |particles: usize, settle_s: f64, steps: usize| {
        let p = crate::dem::ParticlesConfig {
            count: particles,
            ..Default::default()
        };
        let mut rig = IdentificationRig::new(&panel, &cfg, &p, 0).expect("default rig");
        rig.settle(settle_s, cfg.dt_s);
        let mut i = 0u64;
        crate::bench::median_seconds(3, || {
            for _ in 0..steps {
                i += 1;
                rig.step(cfg.amplitude_m * (cfg.omega_rad_s * i as f64 * cfg.dt_s).sin());
            }
        }) / steps as f64
    };
    let bare = per_step(0, 0.0, 2000);
    let loaded_100 = per_step(100, 0.3, 300);
    let loaded_800 = per_step(800, 0.6, 200);
    vec![
        crate::bench::Figure::new(
            "panel: bare 16-segment chain, per step",
            bare * 1e3,
            "ms/step",
            "< 0.1 (an early spike: 0.04 at 1 substep)",
        ),
        crate::bench::Figure::new(
            "panel: identification rig, 100 particles",
            1.0 / loaded_100,
            "steps/s",
            "",
        ),
        crate::bench::Figure::new(
            "panel: identification rig, 800 particles",
            1.0 / loaded_800,
            "steps/s",
            "≥ 750 (0.15 sim s per wall s at dt 2e-4)",
        ),
    ]
}
