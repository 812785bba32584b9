//! [`identify`]: the §3.3–3.4 identification — one rig run per particle count (in
//! parallel with rayon, one run per thread: rapier's own threading is slower on two
//! cores), K, D, θ of each from both the driving-point and the transfer force, and the
//! fits k_ez(n), D(n), c_dz(n) (Eqs. 14–17) of the force chosen by [`EndForce`].

use rayon::prelude::*;

use super::config::{IdentifyConfig, PanelChainConfig};
use super::fit::{PolyFit, damping_coefficient};
use super::rig::{IdentificationRig, RigRun};
use crate::analysis::hysteresis::HysteresisSummary;
use crate::dem::{DemError, ParticlesConfig};

/// Which end force the loops (and so Eq. 10's K and Eq. 12's D) use.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
pub enum EndForce {
    /// The force transmitted to the fixed clamp A (blocked transfer stiffness, ISO
    /// 10846): what the panel passes on to the frame it is clamped to.
    Transfer,
    /// The force the drive applies at clamp B (driving-point stiffness): the force the
    /// panel exerts on the frame that moves relative to the other, and the only one
    /// whose loop area is the energy taken per cycle. The default; see docs/panel.md.
    #[default]
    DrivingPoint,
}

/// K, D and θ of one run's steady loops for one end force.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct LoopFigures {
    /// Dynamic stiffness K (Eq. 10), N/m.
    pub stiffness_n_per_m: f64,
    /// Loss factor D (Eq. 12).
    pub loss_factor: f64,
    /// Loss angle θ (Eq. 11), degrees.
    pub loss_angle_deg: f64,
}

impl From<&HysteresisSummary> for LoopFigures {
    fn from(s: &HysteresisSummary) -> Self {
        Self {
            stiffness_n_per_m: s.stiffness_n_per_m,
            loss_factor: s.loss_factor,
            loss_angle_deg: s.loss_angle_deg,
        }
    }
}

/// One row of the identification table.
#[derive(Debug, Clone, serde::Serialize)]
pub struct IdentifyRow {
    /// Particle count n.
    pub particles: usize,
    /// Particle mass, kg.
    pub particle_mass_kg: f64,
    /// Particles that left the bed during the run (should be 0).
    pub particles_lost: usize,
    /// Particles below the panel at the end (went through it; should be 0).
    pub particles_below_panel: usize,
    /// K, D, θ from the driving-point force (clamp B).
    pub driving_point: LoopFigures,
    /// K, D, θ from the transfer force (clamp A).
    pub transfer: LoopFigures,
    /// Dynamic stiffness K (Eq. 10) of the chosen end force, N/m.
    pub stiffness_n_per_m: f64,
    /// Loss factor D (Eq. 12) of the chosen end force.
    pub loss_factor: f64,
    /// Loss angle θ (Eq. 11) of the chosen end force, degrees.
    pub loss_angle_deg: f64,
    /// Fitted k_ez(n), N/m.
    pub fitted_stiffness_n_per_m: f64,
    /// Fitted D(n).
    pub fitted_loss_factor: f64,
    /// The mass m of Eq. 16 for this row, kg.
    pub connected_mass_kg: f64,
    /// c_dz = 2 D(n) √(k_ez(n) m) (Eq. 16), N·s/m.
    pub damping_n_s_per_m: f64,
    /// The sag–bed-inertia estimate of K (`estimate::sag_inertia_stiffness_n_per_m`)
    /// from the bare panel's K (when a count of 0 was run), this run's mean tension
    /// and bed mass, N/m.
    pub estimated_stiffness_n_per_m: Option<f64>,
    /// The Kelvin–Voigt damping whose loop at ω has the measured energy:
    /// c = D K / ω (for small D; DESIGN's Kelvin–Voigt identity), N·s/m.
    pub loop_damping_n_s_per_m: f64,
    /// Wall time of the run, s.
    pub wall_s: f64,
    /// Simulated seconds per wall second.
    pub speed: f64,
}

/// The identification result.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Identification {
    /// The end force the fits use.
    pub force: EndForce,
    /// One row per particle count, in the order asked.
    pub rows: Vec<IdentifyRow>,
    /// k_ez(n) (Eq. 14), N/m.
    pub stiffness_fit: PolyFit,
    /// D(n) (Eq. 17).
    pub loss_factor_fit: PolyFit,
    /// The mass m of Eq. 16 if fixed by the caller, kg (else panel + particles).
    pub connected_mass_kg: Option<f64>,
    /// Panel mass, kg.
    pub panel_mass_kg: f64,
    /// The runs (traces for the loop plots).
    #[serde(skip)]
    pub runs: Vec<RigRun>,
}

/// Run the rig for each count in `counts` (overriding `particles.count`) with `seed`,
/// take K and D from `force`, fit with polynomials of `degree`. `connected_mass_kg` is
/// the m of Eq. 16; `None` takes the mass the panel carries, panel + particles of each
/// count. `on_done` is called after each run (progress).
#[allow(clippy::too_many_arguments)]
pub fn identify(
    panel: &PanelChainConfig,
    cfg: &IdentifyConfig,
    particles: &ParticlesConfig,
    counts: &[usize],
    seed: u64,
    degree: usize,
    force: EndForce,
    connected_mass_kg: Option<f64>,
    on_done: &(dyn Fn(usize) + Sync),
) -> Result<Identification, DemError> {
    let runs: Vec<RigRun> = counts
        .par_iter()
        .map(|&n| {
            let p = ParticlesConfig {
                count: n,
                ..particles.clone()
            };
            let run = IdentificationRig::new(panel, cfg, &p, seed)?.run();
            on_done(n);
            Ok(run)
        })
        .collect::<Result<_, DemError>>()?;
    let chosen = |r: &RigRun| match force {
        EndForce::Transfer => LoopFigures::from(&r.transfer_summary),
        EndForce::DrivingPoint => LoopFigures::from(&r.summary),
    };
    let n: Vec<f64> = runs.iter().map(|r| r.particles as f64).collect();
    let k: Vec<f64> = runs.iter().map(|r| chosen(r).stiffness_n_per_m).collect();
    let d: Vec<f64> = runs.iter().map(|r| chosen(r).loss_factor).collect();
    let stiffness_fit = PolyFit::fit(&n, &k, degree);
    let loss_factor_fit = PolyFit::fit(&n, &d, degree);
    let bare = runs
        .iter()
        .find(|r| r.particles == 0)
        .map(|r| chosen(r).stiffness_n_per_m);
    let span_m = panel.mount_stretch * panel.length_m;
    let sim_s = cfg.settle_s + (cfg.ramp_cycles + cfg.drive_cycles) as f64 * cfg.period_s();
    let rows = runs
        .iter()
        .map(|r| {
            let n = r.particles as f64;
            let kf = stiffness_fit.eval(n);
            let df = loss_factor_fit.eval(n);
            let m = connected_mass_kg.unwrap_or(r.panel_mass_kg + r.particle_mass_kg);
            let c = chosen(r);
            IdentifyRow {
                particles: r.particles,
                particle_mass_kg: r.particle_mass_kg,
                particles_lost: r.particles_lost,
                particles_below_panel: r.particles_below_panel,
                driving_point: LoopFigures::from(&r.summary),
                transfer: LoopFigures::from(&r.transfer_summary),
                stiffness_n_per_m: c.stiffness_n_per_m,
                loss_factor: c.loss_factor,
                loss_angle_deg: c.loss_angle_deg,
                fitted_stiffness_n_per_m: kf,
                estimated_stiffness_n_per_m: bare.map(|k| {
                    super::estimate::sag_inertia_stiffness_n_per_m(
                        k,
                        span_m,
                        r.mean_tension_n,
                        r.particle_mass_kg,
                        super::rig::GRAVITY_M_S2,
                        cfg.omega_rad_s,
                    )
                }),
                fitted_loss_factor: df,
                connected_mass_kg: m,
                damping_n_s_per_m: damping_coefficient(df, kf, m),
                loop_damping_n_s_per_m: c.loss_factor * c.stiffness_n_per_m / cfg.omega_rad_s,
                wall_s: r.wall_s,
                speed: sim_s / r.wall_s,
            }
        })
        .collect();
    Ok(Identification {
        force,
        rows,
        stiffness_fit,
        loss_factor_fit,
        connected_mass_kg,
        panel_mass_kg: runs.first().map(|r| r.panel_mass_kg).unwrap_or(0.0),
        runs,
    })
}
