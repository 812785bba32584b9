//! [`IdentificationRig`]: the §3.3 test — a [`PanelDeck`] with clamp A fixed, clamp B
//! driven harmonically along the span and the walls (baffles, end walls) at rest,
//! particles of the scenario's `particles` section resting on the panel.
//!
//! The run: particles fall and settle for `settle_s` with both clamps at rest; then
//! x_B(t) = X r(t) sin ωt, with r ramping linearly from 0 to 1 over `ramp_cycles`, for
//! `drive_cycles` more cycles. Force and displacement are averaged over each sample
//! interval (a box filter — the paper filters its force signal too) and the last
//! `steady_cycles` loops give K, D and θ (Eqs. 10–12) twice:
//!
//! - **driving point**: the force the drive applies to clamp B, `−F_B,x`;
//! - **transfer** (blocked, ISO 10846-1): the force the panel passes on to the fixed
//!   clamp A, `F_A,x` — what a load cell on the fixed fixture reads, and what a panel
//!   between two frames transmits to the other frame.
//!
//! The two differ by the x-force that accelerates the panel and is passed to the bed
//! by friction (docs/panel.md, "Which force").
//!
//! ## References
//! - The paper, §3.3, Eqs. 10–12, Figs. 8–9.
//! - ISO 10846-1:2008, *Acoustics and vibration — Laboratory measurement of
//!   vibro-acoustic transfer properties of resilient elements*, Part 1 (driving-point
//!   and blocked transfer dynamic stiffness).

use std::time::Instant;

use rapier3d_f64::prelude::*;

use super::chain::End;
use super::deck::PanelDeck;
use crate::analysis::hysteresis::{self, HysteresisSummary};
use crate::dem::{
    DEFAULT_MAX_SPEED_M_S, DemError, MAX_SUBSTEP_CONTACT_PERIODS, PAPER_RADII_M, PairwiseMaterials,
    ParticlesConfig, particle_integration_parameters, substeps_resolving,
};
use crate::engine::{RunEnd, RunOptions, StepLoop};
use crate::scenario::{IdentifyConfig, PanelChainConfig};
use crate::trace::Trace;
use crate::watchdog::{self, Divergence};

/// Channels of the rig's trace.
pub const CHANNELS: [(&str, &str); 6] = [
    ("x_m", "m"),
    ("force_n", "N"),
    ("transfer_force_n", "N"),
    ("reaction_a_y_n", "N"),
    ("reaction_b_y_n", "N"),
    ("tension_mid_n", "N"),
];

/// The identification world: rapier sets and the loaded panel.
pub struct IdentificationRig {
    /// The rapier world.
    pub world: PhysicsWorld,
    /// The panel, walls and particles.
    pub deck: PanelDeck,
    /// The rig settings.
    pub config: IdentifyConfig,
    hooks: Option<PairwiseMaterials>,
    /// The particle–particle contacts of our own (`particles.pair_contacts: Own`).
    own_pairs: Option<crate::dem::OwnPairs>,
}

/// The result of one identification run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RigRun {
    /// Particle count.
    pub particles: usize,
    /// Panel mass, kg.
    pub panel_mass_kg: f64,
    /// Particle mass, kg.
    pub particle_mass_kg: f64,
    /// K, D, θ of the steady loops from the driving-point force (clamp B).
    pub summary: HysteresisSummary,
    /// K, D, θ of the steady loops from the transfer force (clamp A).
    pub transfer_summary: HysteresisSummary,
    /// Time since the drive started (s), displacement, forces, reactions.
    #[serde(skip)]
    pub trace: Trace,
    /// Sample range of the analysed loops in `trace`.
    pub steady_range: (usize, usize),
    /// Mean mid-span link tension over the analysed loops, N.
    pub mean_tension_n: f64,
    /// Particles that left the bed (below the baffles or outside them) by the end.
    pub particles_lost: usize,
    /// Particles below the panel (went through it) by the end.
    pub particles_below_panel: usize,
    /// Rapier steps taken.
    pub steps: u64,
    /// Wall time of the run, s.
    pub wall_s: f64,
    /// How the run ended; the loop figures are NaN unless it completed.
    pub end: RunEnd,
}

/// Check that the rig's stepping resolves the contacts of `particles` (none to
/// resolve without particles): the solver substep `identify.dt_s /
/// identify.solver_iterations` must sample the particles' contact softness frequency
/// at least twice per period ([`MAX_SUBSTEP_CONTACT_PERIODS`]), as the loaded
/// machine's deck does.
pub fn check_stepping(cfg: &IdentifyConfig, particles: &ParticlesConfig) -> Result<(), DemError> {
    if particles.count == 0 {
        return Ok(());
    }
    let ip = particle_integration_parameters(
        cfg.dt_s,
        rig_min_radius_m(particles),
        DEFAULT_MAX_SPEED_M_S,
    );
    let f = ip.contact_softness.natural_frequency;
    let substep = cfg.dt_s / cfg.solver_iterations.max(1) as f64;
    if substep * f > MAX_SUBSTEP_CONTACT_PERIODS * (1.0 + 1e-9) {
        let need = substeps_resolving(cfg.dt_s, f);
        return Err(DemError::invalid(
            "identify.solver_iterations",
            cfg.solver_iterations as f64,
            &format!(
                "the substep identify.dt_s / solver_iterations = {substep:.3e} s samples the \
                 particles' {f:.0} Hz contacts less than twice per period; set \
                 identify.solver_iterations={need} or more (or identify.dt_s <= {:.3e})",
                MAX_SUBSTEP_CONTACT_PERIODS / f * cfg.solver_iterations.max(1) as f64
            ),
        ));
    }
    Ok(())
}

/// The smallest particle radius of `particles`, or the paper's smallest without
/// size classes, m.
fn rig_min_radius_m(particles: &ParticlesConfig) -> f64 {
    let min_r = particles.min_radius_m();
    if min_r.is_finite() {
        min_r
    } else {
        PAPER_RADII_M[0]
    }
}

/// Loop figures of a run that did not complete: not a number.
fn no_loops() -> HysteresisSummary {
    HysteresisSummary {
        stiffness_n_per_m: f64::NAN,
        loss_factor: f64::NAN,
        loss_angle_deg: f64::NAN,
        loop_stiffness_n_per_m: Vec::new(),
        loop_energy_j: Vec::new(),
    }
}

impl IdentificationRig {
    /// Build the rig with the particles of `particles` (its `count`) spawned with
    /// `seed`; a stepping that does not resolve the contacts is refused
    /// ([`check_stepping`]).
    pub fn new(
        panel: &PanelChainConfig,
        cfg: &IdentifyConfig,
        particles: &ParticlesConfig,
        seed: u64,
    ) -> Result<Self, DemError> {
        check_stepping(cfg, particles)?;
        let min_r = rig_min_radius_m(particles);
        let mut ip = particle_integration_parameters(cfg.dt_s, min_r, DEFAULT_MAX_SPEED_M_S);
        ip.num_solver_iterations = cfg.solver_iterations as usize;
        let mut world = PhysicsWorld {
            gravity: Vector::new(0.0, -crate::constants::GRAVITY_M_S2, 0.0),
            integration_parameters: ip,
            ..Default::default()
        };
        let deck = PanelDeck::build(
            &mut world,
            panel,
            particles,
            Vector::ZERO,
            cfg.amplitude_m,
            seed,
        )?;
        let hooks = deck.hooks();
        // At least the world's substeps, as on the loaded machine.
        let own_pairs = if particles.pair_contacts == crate::scenario::PairContacts::Own {
            let mut s = particles.own_pairs;
            s.substeps = s.substeps.max(cfg.solver_iterations.max(1) as usize);
            Some(crate::dem::OwnPairs::on_panel_deck(&mut world, &deck.bed)?.with_settings(s))
        } else {
            None
        };
        Ok(Self {
            world,
            deck,
            config: cfg.clone(),
            hooks,
            own_pairs,
        })
    }

    /// One step with clamp B at offset `x_b_m` at its end.
    pub fn step(&mut self, x_b_m: f64) {
        let chain = &mut self.deck.chain;
        chain.set_anchor_offset(&mut self.world, End::B, Vector::X * x_b_m);
        chain.pre_step(&mut self.world);
        if let Some(own) = &mut self.own_pairs {
            own.apply(&mut self.world, None);
        }
        crate::dem::step_world(&mut self.world, self.hooks.as_ref());
    }

    /// Run the settle phase and return the mean vertical force the panel puts on both
    /// clamps over its last `average_s` seconds, N (positive downwards).
    pub fn settle(&mut self, duration_s: f64, average_s: f64) -> f64 {
        let dt = self.config.dt_s;
        let steps = (duration_s / dt).round() as u64;
        let mut options = RunOptions::default();
        let mut lp = options.step_loop(steps, dt);
        self.settle_steps(steps, average_s, &mut lp, 0).0
    }

    /// The settle phase: `steps` steps with clamp B at rest; the mean vertical clamp
    /// force over the last `average_s` seconds, and how the phase ended (the steps
    /// are counted from `done` in `lp`).
    fn settle_steps(
        &mut self,
        steps: u64,
        average_s: f64,
        lp: &mut StepLoop,
        done: u64,
    ) -> (f64, RunEnd) {
        let dt = self.config.dt_s;
        self.set_segment_damping(self.config.settle_damping_per_s);
        let avg = ((average_s / dt).round() as u64).clamp(1, steps.max(1));
        let mut sum = 0.0;
        let mut end = RunEnd::Completed;
        for i in 0..steps {
            if lp.stopped() {
                end = RunEnd::Interrupted;
                break;
            }
            self.step(0.0);
            if let Some(d) = self.watch(i as f64 * dt + dt, done + i + 1) {
                end = RunEnd::Diverged(d);
                break;
            }
            if i >= steps - avg {
                let fa = self.deck.chain.anchor_force_n(&self.world, End::A);
                let fb = self.deck.chain.anchor_force_n(&self.world, End::B);
                sum += -(fa.y + fb.y);
            }
            lp.tick(done + i + 1);
        }
        self.set_segment_damping(0.0);
        (sum / avg as f64, end)
    }

    /// The watchdog after a step at simulated time `time_s` (step `step`): clamp forces
    /// finite, every segment and particle within the rig's world
    /// ([`watchdog::particle_world_radius_m`] around clamp A).
    fn watch(&self, time_s: f64, step: u64) -> Option<Divergence> {
        let chain = &self.deck.chain;
        let fa = chain.anchor_force_n(&self.world, End::A);
        let fb = chain.anchor_force_n(&self.world, End::B);
        let forces = [
            (fa.x, "panel clamp A"),
            (fa.y, "panel clamp A"),
            (fb.x, "panel clamp B"),
            (fb.y, "panel clamp B"),
        ];
        let hint = "reduce identify.dt_s or raise identify.solver_iterations, or check the \
                    panel's and the particles' settings";
        if let Some(d) = forces
            .into_iter()
            .find_map(|(v, body)| watchdog::check_value(v, None, body, "force (N)", time_s, step))
        {
            return Some(d.with_hint(hint));
        }
        let o = chain.origin_m;
        let radius = watchdog::particle_world_radius_m(
            chain.config.mount_stretch * chain.config.length_m,
            DEFAULT_MAX_SPEED_M_S,
            crate::constants::GRAVITY_M_S2,
        );
        let bodies = &self.world.bodies;
        let at = |hs: &[RigidBodyHandle]| -> Vec<(usize, [f64; 3])> {
            hs.iter()
                .enumerate()
                .map(|(i, h)| {
                    let p = bodies[*h].translation();
                    (i, [p.x, p.y, p.z])
                })
                .collect()
        };
        let mut world = watchdog::World {
            origin_m: [o.x, o.y, o.z],
            radius_m: radius,
            floor_y_m: f64::NEG_INFINITY,
        };
        let segments =
            watchdog::check_positions(at(&chain.segments), &world, "panel segment", time_s, step);
        // A particle that fell off the bed or through the panel is counted
        // (`particles_lost`, `particles_below_panel`), not diverged.
        world.floor_y_m = o.y - chain.config.thickness_m - chain.config.baffle_height_m;
        segments
            .or_else(|| {
                watchdog::check_positions(
                    at(&self.deck.bed.bodies),
                    &world,
                    "particle",
                    time_s,
                    step,
                )
            })
            .map(|d| d.with_hint(hint))
    }

    fn set_segment_damping(&mut self, per_s: f64) {
        for s in &self.deck.chain.segments {
            let b = &mut self.world.bodies[*s];
            b.set_linear_damping(per_s);
            b.set_angular_damping(per_s);
        }
    }

    /// The whole identification run: settle, ramp, drive, analyse.
    pub fn run(self) -> RigRun {
        self.run_with(RunOptions::default())
    }

    /// [`run`](Self::run) under `options`: its observer sees the settle and drive
    /// steps together, its stop flag ends the run between two steps
    /// ([`RunEnd::Interrupted`]), and the watchdog ends a run whose clamp forces are
    /// not finite or whose bodies leave the rig ([`RunEnd::Diverged`]). A run that
    /// did not complete keeps its trace up to the last good step; its loop figures
    /// are NaN. `options.duration_s` is ignored (the rig's phases set the duration).
    pub fn run_with(mut self, mut options: RunOptions) -> RigRun {
        let start = Instant::now();
        let cfg = self.config.clone();
        let dt = cfg.dt_s;
        let period = cfg.period_s();
        let settle_steps = (cfg.settle_s / dt).round() as u64;
        let drive_s = (cfg.ramp_cycles + cfg.drive_cycles) as f64 * period;
        let n_steps = (drive_s / dt).round() as u64;
        let mut lp = options.step_loop(settle_steps + n_steps, dt);
        let (_, mut end) = self.settle_steps(settle_steps, dt, &mut lp, 0);
        let mut steps = settle_steps;
        let per_sample = ((period / dt / cfg.samples_per_period as f64).round() as u64).max(1);
        let mut trace = Trace::new(&CHANNELS);
        let ramp_s = cfg.ramp_cycles as f64 * period;
        let mut acc = [0.0; CHANNELS.len()];
        let mut t_acc = 0.0;
        let mid = self.deck.chain.links.len() / 2;
        let mut driven = 0;
        for i in 1..=n_steps {
            if end != RunEnd::Completed {
                break;
            }
            if lp.stopped() {
                end = RunEnd::Interrupted;
                break;
            }
            let t = i as f64 * dt;
            let r = if ramp_s > 0.0 {
                (t / ramp_s).min(1.0)
            } else {
                1.0
            };
            let x = cfg.amplitude_m * r * (cfg.omega_rad_s * t).sin();
            self.step(x);
            if let Some(d) = self.watch(cfg.settle_s + t, settle_steps + i) {
                end = RunEnd::Diverged(d);
                break;
            }
            driven = i;
            let chain = &self.deck.chain;
            let fa = chain.anchor_force_n(&self.world, End::A);
            let fb = chain.anchor_force_n(&self.world, End::B);
            let sample = [x, -fb.x, fa.x, -fa.y, -fb.y, chain.links[mid].tension_n];
            for (a, v) in acc.iter_mut().zip(sample) {
                *a += v;
            }
            t_acc += t;
            if i % per_sample == 0 {
                let k = per_sample as f64;
                let mean: Vec<f64> = acc.iter().map(|a| a / k).collect();
                trace.push(t_acc / k, &mean);
                acc = [0.0; CHANNELS.len()];
                t_acc = 0.0;
            }
            lp.tick(settle_steps + i);
        }
        steps += driven;
        let (summary, transfer_summary, steady_range, mean_tension_n) = if end == RunEnd::Completed
        {
            steady_loops(&trace, &cfg, drive_s, per_sample)
        } else {
            (no_loops(), no_loops(), (0, 0), f64::NAN)
        };
        RigRun {
            mean_tension_n,
            particles_lost: self.deck.particles_lost(&self.world),
            particles_below_panel: self.deck.particles_below_panel(&self.world),
            particles: self.deck.bed.len(),
            panel_mass_kg: self.deck.chain.mass_kg,
            particle_mass_kg: self.deck.particle_mass_kg,
            summary,
            transfer_summary,
            trace,
            steady_range,
            steps,
            wall_s: start.elapsed().as_secs_f64(),
            end,
        }
    }
}

/// K, D, θ of the last `steady_cycles` loops of a completed run's `trace` (both end
/// forces), their sample range and the mean mid-span tension over them.
fn steady_loops(
    trace: &Trace,
    cfg: &IdentifyConfig,
    drive_s: f64,
    per_sample: u64,
) -> (HysteresisSummary, HysteresisSummary, (usize, usize), f64) {
    let (dt, period) = (cfg.dt_s, cfg.period_s());
    let t_start = drive_s - cfg.steady_cycles as f64 * period;
    // Loop k spans [t_start + kT, t_start + (k+1)T]; sample times are interval
    // midpoints, so boundaries snap to the nearest sample.
    let half = 0.5 * per_sample as f64 * dt;
    let at = |t: f64| trace.time_s.partition_point(|&s| s < t - half);
    let first = at(t_start);
    let bounds: Vec<(usize, usize)> = (0..cfg.steady_cycles as usize)
        .map(|k| {
            let a = at(t_start + k as f64 * period) - first;
            let b = (at(t_start + (k + 1) as f64 * period) - first).min(trace.len() - 1 - first);
            (a, b)
        })
        .collect();
    let x = &trace.channel("x_m").expect("channel")[first..];
    let f = &trace.channel("force_n").expect("channel")[first..];
    let f_a = &trace.channel("transfer_force_n").expect("channel")[first..];
    let summary = hysteresis::analyse(x, f, &bounds);
    let transfer_summary = hysteresis::analyse(x, f_a, &bounds);
    let end = first + bounds.last().map(|b| b.1).unwrap_or(0);
    let tension = &trace.channel("tension_mid_n").expect("channel")[first..=end];
    let mean_tension_n = tension.iter().sum::<f64>() / tension.len().max(1) as f64;
    (summary, transfer_summary, (first, end), mean_tension_n)
}
