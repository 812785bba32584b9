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
    DEFAULT_MAX_SPEED_M_S, DemError, PAPER_RADII_M, PairwiseMaterials, ParticlesConfig,
    particle_integration_parameters,
};
use crate::scenario::{IdentifyConfig, PanelChainConfig};
use crate::trace::Trace;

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
}

impl IdentificationRig {
    /// Build the rig with the particles of `particles` (its `count`) spawned with
    /// `seed`.
    pub fn new(
        panel: &PanelChainConfig,
        cfg: &IdentifyConfig,
        particles: &ParticlesConfig,
        seed: u64,
    ) -> Result<Self, DemError> {
        let min_r = particles.min_radius_m();
        let min_r = if min_r.is_finite() {
            min_r
        } else {
            PAPER_RADII_M[0]
        };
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
        Ok(Self {
            world,
            deck,
            config: cfg.clone(),
            hooks,
        })
    }

    /// One step with clamp B at offset `x_b_m` at its end.
    pub fn step(&mut self, x_b_m: f64) {
        let chain = &mut self.deck.chain;
        for s in &chain.segments {
            let b = &mut self.world.bodies[*s];
            b.reset_forces(false);
            b.reset_torques(false);
        }
        chain.set_anchor_offset(&mut self.world, End::B, Vector::X * x_b_m);
        chain.pre_step(&mut self.world);
        match &self.hooks {
            Some(h) => self.world.step_with_events(h, &()),
            None => self.world.step(),
        }
    }

    /// Run the settle phase and return the mean vertical force the panel puts on both
    /// clamps over its last `average_s` seconds, N (positive downwards).
    pub fn settle(&mut self, duration_s: f64, average_s: f64) -> f64 {
        let dt = self.config.dt_s;
        self.set_segment_damping(self.config.settle_damping_per_s);
        let steps = (duration_s / dt).round() as u64;
        let avg = ((average_s / dt).round() as u64).clamp(1, steps.max(1));
        let mut sum = 0.0;
        for i in 0..steps {
            self.step(0.0);
            if i >= steps - avg {
                let fa = self.deck.chain.anchor_force_n(&self.world, End::A);
                let fb = self.deck.chain.anchor_force_n(&self.world, End::B);
                sum += -(fa.y + fb.y);
            }
        }
        self.set_segment_damping(0.0);
        sum / avg as f64
    }

    fn set_segment_damping(&mut self, per_s: f64) {
        for s in &self.deck.chain.segments {
            let b = &mut self.world.bodies[*s];
            b.set_linear_damping(per_s);
            b.set_angular_damping(per_s);
        }
    }

    /// The whole identification run: settle, ramp, drive, analyse.
    pub fn run(mut self) -> RigRun {
        let start = Instant::now();
        let cfg = self.config.clone();
        let dt = cfg.dt_s;
        let period = cfg.period_s();
        self.settle(cfg.settle_s, dt);
        let mut steps = (cfg.settle_s / dt).round() as u64;
        let drive_s = (cfg.ramp_cycles + cfg.drive_cycles) as f64 * period;
        let n_steps = (drive_s / dt).round() as u64;
        let per_sample = ((period / dt / cfg.samples_per_period as f64).round() as u64).max(1);
        let mut trace = Trace::new(&CHANNELS);
        let ramp_s = cfg.ramp_cycles as f64 * period;
        let mut acc = [0.0; CHANNELS.len()];
        let mut t_acc = 0.0;
        let mid = self.deck.chain.links.len() / 2;
        for i in 1..=n_steps {
            let t = i as f64 * dt;
            let r = if ramp_s > 0.0 {
                (t / ramp_s).min(1.0)
            } else {
                1.0
            };
            let x = cfg.amplitude_m * r * (cfg.omega_rad_s * t).sin();
            self.step(x);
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
        }
        steps += n_steps;
        let t_start = drive_s - cfg.steady_cycles as f64 * period;
        // Loop k spans [t_start + kT, t_start + (k+1)T]; sample times are interval
        // midpoints, so boundaries snap to the nearest sample.
        let half = 0.5 * per_sample as f64 * dt;
        let at = |t: f64| trace.time_s.partition_point(|&s| s < t - half);
        let first = at(t_start);
        let bounds: Vec<(usize, usize)> = (0..cfg.steady_cycles as usize)
            .map(|k| {
                let a = at(t_start + k as f64 * period) - first;
                let b =
                    (at(t_start + (k + 1) as f64 * period) - first).min(trace.len() - 1 - first);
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
            steady_range: (first, end),
            steps,
            wall_s: start.elapsed().as_secs_f64(),
        }
    }
}
