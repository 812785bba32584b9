//! [`identify`]: the §3.3–3.4 identification — `replicates` rig runs per particle count
//! with different beds (in parallel with rayon, one run per thread: rapier's own
//! threading is slower on two cores), K, D, θ of each from both the driving-point and
//! the transfer force averaged over the replicates, and the fits k_ez(n), D(n), c_dz(n)
//! (Eqs. 14–17) of the force chosen by [`EndForce`].

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use super::fit::{PolyFit, damping_coefficient};
use super::rig::{IdentificationRig, RigRun};
use crate::analysis::hysteresis::HysteresisSummary;
use crate::dem::{DemError, ParticlesConfig};
use crate::engine::{Progress, RunEnd, RunOptions};
use crate::scenario::{IdentifyConfig, PanelChainConfig};

/// Which end force the loops (and so Eq. 10's K and Eq. 12's D) use.
#[derive(
    Debug,
    Clone,
    Copy,
    Default,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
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

impl LoopFigures {
    /// The mean of `figures` (not empty).
    fn mean(figures: &[LoopFigures]) -> Self {
        let n = figures.len() as f64;
        let avg = |f: &dyn Fn(&LoopFigures) -> f64| figures.iter().map(f).sum::<f64>() / n;
        Self {
            stiffness_n_per_m: avg(&|f| f.stiffness_n_per_m),
            loss_factor: avg(&|f| f.loss_factor),
            loss_angle_deg: avg(&|f| f.loss_angle_deg),
        }
    }
}

/// Sample standard deviation of `x` (0 for fewer than two values).
fn sample_std(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return 0.0;
    }
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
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
    /// Particle mass (of the first replicate's bed), kg.
    pub particle_mass_kg: f64,
    /// Runs averaged (beds with seeds `seed` … `seed + replicates − 1`).
    pub replicates: usize,
    /// Particles that left the bed during the runs (all replicates; should be 0).
    pub particles_lost: usize,
    /// Particles below the panel at the end (all replicates; should be 0).
    pub particles_below_panel: usize,
    /// K, D, θ from the driving-point force (clamp B), mean over the replicates.
    pub driving_point: LoopFigures,
    /// K, D, θ from the transfer force (clamp A), mean over the replicates.
    pub transfer: LoopFigures,
    /// Sample standard deviation of the chosen force's K over the replicates, N/m.
    pub stiffness_std_n_per_m: f64,
    /// Sample standard deviation of the chosen force's θ over the replicates, degrees.
    pub loss_angle_std_deg: f64,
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
    /// c = D K / ω (for small D: the Kelvin–Voigt element's loss factor), N·s/m.
    pub loop_damping_n_s_per_m: f64,
    /// Wall time of the runs (all replicates), s.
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
    /// The first replicate's run of each count (traces for the loop plots); after an
    /// interruption or a divergence, the runs that started (the ones that did not
    /// complete hold their trace up to their last step).
    #[serde(skip)]
    pub runs: Vec<RigRun>,
    /// How the identification ended: completed, interrupted (the rows and fits are
    /// those of the counts whose every run completed), or diverged (the first run the
    /// watchdog stopped; the runs not yet started were skipped).
    pub end: RunEnd,
}

impl Identification {
    /// This identification, or the divergence of its first diverged run as an error.
    pub fn completed(self) -> Result<Self, DemError> {
        match self.end {
            RunEnd::Diverged(d) => Err(DemError::Diverged(d)),
            _ => Ok(self),
        }
    }
}

/// What [`identify_with`] reports while it runs, and how it can be stopped.
#[derive(Default, Clone, Copy)]
pub struct IdentifyControl<'a> {
    /// Raised to stop every rig run between two steps.
    pub stop: Option<&'a AtomicBool>,
    /// Called with the number of rig steps made since its last call, by the run
    /// that made them (from several threads).
    pub on_steps: Option<&'a (dyn Fn(u64) + Sync)>,
}

/// The rig runs `identify` makes for `counts` with `replicates` each: (count, seed).
/// Without particles every replicate is the same run, so a count of 0 runs once.
pub fn jobs(counts: &[usize], replicates: u32, seed: u64) -> Vec<(usize, u64)> {
    let reps = replicates.max(1) as u64;
    counts
        .iter()
        .flat_map(|&n| (0..if n == 0 { 1 } else { reps }).map(move |r| (n, seed + r)))
        .collect()
}

/// Rapier steps of one rig run of `cfg` (settle, ramp and drive).
pub fn steps_per_run(cfg: &IdentifyConfig) -> u64 {
    let drive_s = (cfg.ramp_cycles + cfg.drive_cycles) as f64 * cfg.period_s();
    (cfg.settle_s / cfg.dt_s).round() as u64 + (drive_s / cfg.dt_s).round() as u64
}

/// The lumped panel element recommended for one particle count: k_ez(n) from the
/// stiffness fit (Eq. 14) and c_dz = 2 D(n) √(k_ez m) (Eq. 16).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Recommendation {
    /// The particle count, n.
    pub particles: usize,
    /// k_ez(n), N/m.
    pub stiffness_n_per_m: f64,
    /// c_dz(n), N·s/m.
    pub damping_n_s_per_m: f64,
    /// The mass m of Eq. 16 used, kg.
    pub mass_kg: f64,
}

impl Identification {
    /// The element for `particles` (default: the largest count identified), with the
    /// identification's connected mass, else the mass of that count's row, else the
    /// panel's.
    pub fn recommend(&self, particles: Option<usize>) -> Recommendation {
        let n =
            particles.unwrap_or_else(|| self.rows.iter().map(|r| r.particles).max().unwrap_or(0));
        let k = self.stiffness_fit.eval(n as f64);
        let m = self.connected_mass_kg.unwrap_or_else(|| {
            self.rows
                .iter()
                .find(|r| r.particles == n)
                .map(|r| r.connected_mass_kg)
                .unwrap_or(self.panel_mass_kg)
        });
        Recommendation {
            particles: n,
            stiffness_n_per_m: k,
            damping_n_s_per_m: damping_coefficient(self.loss_factor_fit.eval(n as f64), k, m),
            mass_kg: m,
        }
    }
}

/// What an identification runs: the rig and its particles (`particles.count` is
/// overridden by each of `counts`), and the first seed (replicate r of a count runs with
/// `seed + r`).
#[derive(Debug, Clone, Copy)]
pub struct IdentifyStudy<'a> {
    /// The panel chain in the rig.
    pub panel: &'a PanelChainConfig,
    /// The rig's drive and measurement settings (replicates included).
    pub rig: &'a IdentifyConfig,
    /// The material group.
    pub particles: &'a ParticlesConfig,
    /// The particle counts identified.
    pub counts: &'a [usize],
    /// The first seed.
    pub seed: u64,
}

/// How the rig runs are reduced to k_ez(n) and d(n).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentifyFit {
    /// Degree of the polynomials in n.
    pub degree: usize,
    /// Which end force gives K and D.
    pub force: EndForce,
    /// The m of Eq. 16; `None` takes the mass the panel carries, panel + particles of
    /// each count.
    pub connected_mass_kg: Option<f64>,
}

/// Run the rig `study.rig.replicates` times for each count of `study`, take K and D
/// from `fit.force` (means over the replicates) and fit them. `on_done` is called after
/// each run (progress).
pub fn identify(
    study: IdentifyStudy,
    fit: IdentifyFit,
    on_done: &(dyn Fn(usize) + Sync),
) -> Result<Identification, DemError> {
    identify_with(study, fit, on_done, IdentifyControl::default())
}

/// [`identify`] with a stop flag and a step counter (`control`). Every rig's stepping
/// is checked before any run starts (`rig::check_stepping`). The rig runs are
/// independent and their results are combined in job order, so the result does not
/// depend on the number of threads.
pub fn identify_with(
    study: IdentifyStudy,
    fit: IdentifyFit,
    on_done: &(dyn Fn(usize) + Sync),
    control: IdentifyControl,
) -> Result<Identification, DemError> {
    let IdentifyStudy {
        panel,
        rig: cfg,
        particles,
        counts,
        seed,
    } = study;
    let largest = counts.iter().copied().max().unwrap_or(0);
    super::rig::check_stepping(
        cfg,
        &ParticlesConfig {
            count: largest,
            ..particles.clone()
        },
    )?;
    let jobs = jobs(counts, cfg.replicates, seed);
    let all = run_jobs(panel, cfg, particles, &jobs, on_done, control)?;
    Ok(assemble(panel, cfg, counts, all, fit))
}

/// Run the rig for each of `jobs` ((count, seed), from [`jobs`]) in parallel; the
/// results are in job order, `None` for a run skipped after a stop or a divergence.
pub fn run_jobs(
    panel: &PanelChainConfig,
    cfg: &IdentifyConfig,
    particles: &ParticlesConfig,
    jobs: &[(usize, u64)],
    on_done: &(dyn Fn(usize) + Sync),
    control: IdentifyControl,
) -> Result<Vec<Option<RigRun>>, DemError> {
    // A diverged run skips the runs that have not started yet.
    let halted = AtomicBool::new(false);
    let stopped = || {
        halted.load(Ordering::Relaxed) || control.stop.is_some_and(|s| s.load(Ordering::Relaxed))
    };
    let all: Vec<Option<RigRun>> = jobs
        .par_iter()
        .map(|&(n, seed)| {
            if stopped() {
                return Ok(None);
            }
            let p = ParticlesConfig {
                count: n,
                ..particles.clone()
            };
            let rig = IdentificationRig::new(panel, cfg, &p, seed)?;
            let mut last = 0u64;
            let mut observe = |pr: &Progress| {
                if let Some(f) = control.on_steps {
                    f(pr.step - last);
                    last = pr.step;
                }
            };
            let mut options = RunOptions::default().with_observer(&mut observe);
            options.stop = control.stop;
            let run = rig.run_with(options);
            if matches!(run.end, RunEnd::Diverged(_)) {
                halted.store(true, Ordering::Relaxed);
            }
            if run.end == RunEnd::Completed {
                on_done(n);
            }
            Ok(Some(run))
        })
        .collect::<Result<_, DemError>>()?;
    Ok(all)
}
/// The identification of `counts` from the rig runs of their [`jobs`] (`all`, in job
/// order; `None` for a run that did not run): the counts whose every run completed
/// make the rows and the fits; the first run of each count keeps its trace for the
/// loop plots. [`identify_with`] is [`run_jobs`] then this; a merge of sharded runs
/// calls it on the runs of every shard.
pub fn assemble(
    panel: &PanelChainConfig,
    cfg: &IdentifyConfig,
    counts: &[usize],
    all: Vec<Option<RigRun>>,
    fit: IdentifyFit,
) -> Identification {
    let IdentifyFit {
        degree,
        force,
        connected_mass_kg,
    } = fit;
    let reps = cfg.replicates.max(1) as usize;
    let reps_of = |n: usize| if n == 0 { 1 } else { reps };
    let end = all
        .iter()
        .flatten()
        .find_map(|r| r.end.divergence().cloned())
        .map(RunEnd::Diverged)
        .unwrap_or_else(|| {
            if all
                .iter()
                .all(|r| r.as_ref().is_some_and(|r| r.end == RunEnd::Completed))
            {
                RunEnd::Completed
            } else {
                RunEnd::Interrupted
            }
        });
    // The counts whose every run completed make the rows and the fits.
    let mut groups: Vec<&[Option<RigRun>]> = Vec::with_capacity(counts.len());
    let mut start = 0;
    for &n in counts {
        groups.push(&all[start..start + reps_of(n)]);
        start += reps_of(n);
    }
    let firsts: Vec<RigRun> = groups.iter().filter_map(|g| g[0].clone()).collect();
    let complete: Vec<Vec<RigRun>> = groups
        .iter()
        .filter(|g| {
            g.iter()
                .all(|r| r.as_ref().is_some_and(|r| r.end == RunEnd::Completed))
        })
        .map(|g| g.iter().flatten().cloned().collect())
        .collect();
    let groups: Vec<&[RigRun]> = complete.iter().map(|g| g.as_slice()).collect();
    let chosen = |r: &RigRun| match force {
        EndForce::Transfer => LoopFigures::from(&r.transfer_summary),
        EndForce::DrivingPoint => LoopFigures::from(&r.summary),
    };
    let mean_of = |g: &[RigRun], f: &dyn Fn(&RigRun) -> LoopFigures| {
        LoopFigures::mean(&g.iter().map(f).collect::<Vec<_>>())
    };
    let n: Vec<f64> = groups.iter().map(|g| g[0].particles as f64).collect();
    let k: Vec<f64> = groups
        .iter()
        .map(|g| mean_of(g, &chosen).stiffness_n_per_m)
        .collect();
    let d: Vec<f64> = groups
        .iter()
        .map(|g| mean_of(g, &chosen).loss_factor)
        .collect();
    let (stiffness_fit, loss_factor_fit) = if groups.is_empty() {
        let none = PolyFit {
            coefficients: vec![f64::NAN],
        };
        (none.clone(), none)
    } else {
        (PolyFit::fit(&n, &k, degree), PolyFit::fit(&n, &d, degree))
    };
    let bare = groups
        .iter()
        .find(|g| g[0].particles == 0)
        .map(|g| mean_of(g, &chosen).stiffness_n_per_m);
    let span_m = panel.mount_stretch * panel.length_m;
    let sim_s = cfg.settle_s + (cfg.ramp_cycles + cfg.drive_cycles) as f64 * cfg.period_s();
    let rows = groups
        .iter()
        .map(|g| {
            let r = &g[0];
            let n = r.particles as f64;
            let kf = stiffness_fit.eval(n);
            let df = loss_factor_fit.eval(n);
            let m = connected_mass_kg.unwrap_or(r.panel_mass_kg + r.particle_mass_kg);
            let c = mean_of(g, &chosen);
            let mean_tension = g.iter().map(|r| r.mean_tension_n).sum::<f64>() / g.len() as f64;
            let wall_s: f64 = g.iter().map(|r| r.wall_s).sum();
            let ks: Vec<f64> = g.iter().map(|r| chosen(r).stiffness_n_per_m).collect();
            let th: Vec<f64> = g.iter().map(|r| chosen(r).loss_angle_deg).collect();
            IdentifyRow {
                particles: r.particles,
                particle_mass_kg: r.particle_mass_kg,
                replicates: g.len(),
                particles_lost: g.iter().map(|r| r.particles_lost).sum(),
                particles_below_panel: g.iter().map(|r| r.particles_below_panel).sum(),
                driving_point: mean_of(g, &|r| LoopFigures::from(&r.summary)),
                transfer: mean_of(g, &|r| LoopFigures::from(&r.transfer_summary)),
                stiffness_std_n_per_m: sample_std(&ks),
                loss_angle_std_deg: sample_std(&th),
                stiffness_n_per_m: c.stiffness_n_per_m,
                loss_factor: c.loss_factor,
                loss_angle_deg: c.loss_angle_deg,
                fitted_stiffness_n_per_m: kf,
                estimated_stiffness_n_per_m: bare.map(|k| {
                    super::estimate::sag_inertia_stiffness_n_per_m(
                        k,
                        span_m,
                        mean_tension,
                        r.particle_mass_kg,
                        crate::constants::GRAVITY_M_S2,
                        cfg.omega_rad_s,
                    )
                }),
                fitted_loss_factor: df,
                connected_mass_kg: m,
                damping_n_s_per_m: damping_coefficient(df, kf, m),
                loop_damping_n_s_per_m: c.loss_factor * c.stiffness_n_per_m / cfg.omega_rad_s,
                wall_s,
                speed: sim_s * g.len() as f64 / wall_s,
            }
        })
        .collect();
    let runs = firsts;
    Identification {
        force,
        rows,
        stiffness_fit,
        loss_factor_fit,
        connected_mass_kg,
        panel_mass_kg: runs.first().map(|r| r.panel_mass_kg).unwrap_or(0.0),
        runs,
        end,
    }
}
