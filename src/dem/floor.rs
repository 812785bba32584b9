//! Rapier's floor: what rapier's own step costs per particle when it has nothing to
//! solve, the part of a tray step with our own particle contacts (`pair_contacts: Own`)
//! that no contact code of ours can take away while rapier steps the particles.
//!
//! The bodies are set up as [`OwnPairs`](super::OwnPairs) leaves the tray's particles:
//! dynamic, never sleeping, no collider (mass properties of a 3 mm sphere given
//! directly), one solver substep, no CCD. Each step reads every body's velocity and
//! writes it back (our gather and write-back) and steps the world. Three layouts:
//! - `dynamic`: one world of `n` dynamic bodies, as the tray has them;
//! - `kinematic`: one world of `n` velocity-based kinematic bodies, gravity added in
//!   the write-back (rapier moves them but solves nothing for them);
//! - `dynamic, worlds of 800`: the `n` dynamic bodies cut into worlds of at most
//!   [`CHUNK`] bodies, each written back, stepped and read in turn, so that a world's
//!   bodies stay in the cache through its step (the slabs' lever without the halos:
//!   with our own contacts rapier couples no two particles).
//!
//! `flipflow bench --only rapier-floor` prints nanoseconds per body-step and each
//! count's over the first count's (docs/dem.md, "Rapier's floor").

use rapier3d_f64::prelude::{
    MassProperties, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle, Vector,
};

use super::{particle_body, particle_world};
use crate::bench::Figure;

/// Bodies per world of the cut layout: the tray's smallest benchmark count.
pub const CHUNK: usize = 800;
/// Body-steps timed per layout and count (about a second of CPU each).
pub const TIMED_BODY_STEPS: usize = 4_000_000;
/// Time step, s: the tray's.
const DT_S: f64 = 2e-4;
/// Radius of the bodies' sphere, m (the paper's middle size class).
const RADIUS_M: f64 = 3e-3;
/// Density, kg/m³ (the paper's particles).
const DENSITY_KG_M3: f64 = 2600.0;
/// Every this many steps each body gets an upward kick of [`KICK_M_S`], so the bodies
/// keep moving up and down like a thrown bed instead of falling away for ever.
const KICK_EVERY: u64 = 50;
/// The kick, m/s: what gravity takes off in [`KICK_EVERY`] steps.
const KICK_M_S: f64 = crate::constants::GRAVITY_M_S2 * DT_S * KICK_EVERY as f64;

/// How the floor's bodies are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// One world of dynamic bodies.
    Dynamic,
    /// One world of velocity-based kinematic bodies.
    Kinematic,
    /// Dynamic bodies in worlds of at most [`CHUNK`].
    Chunked,
}

impl Layout {
    /// The figure's label.
    pub fn label(self) -> String {
        match self {
            Layout::Dynamic => "dynamic".to_string(),
            Layout::Kinematic => "kinematic".to_string(),
            Layout::Chunked => format!("dynamic, worlds of {CHUNK}"),
        }
    }
}

/// `n` free bodies in one or more rapier worlds, stepped as the tray's particles are.
pub struct Floor {
    layout: Layout,
    worlds: Vec<PhysicsWorld>,
    /// Bodies per world: body `i` is in world `i / per_world`.
    per_world: usize,
    /// Each body's handle in its world.
    bodies: Vec<RigidBodyHandle>,
    /// The velocities read back, m/s (our compact array).
    vel: Vec<[f64; 3]>,
    step: u64,
}

impl Floor {
    /// `n` bodies on a 10 mm grid, at rest.
    pub fn new(n: usize, layout: Layout) -> Self {
        let per_world = if layout == Layout::Chunked {
            CHUNK
        } else {
            n.max(1)
        };
        let mut worlds: Vec<PhysicsWorld> = (0..n.div_ceil(per_world).max(1))
            .map(|_| {
                let mut w = particle_world(DT_S, RADIUS_M, super::DEFAULT_MAX_SPEED_M_S);
                w.integration_parameters.num_solver_iterations = 1;
                w.integration_parameters.max_ccd_substeps = 0;
                w
            })
            .collect();
        let side = (n as f64).cbrt().ceil().max(1.0) as usize;
        let props = MassProperties::from_ball(DENSITY_KG_M3, RADIUS_M);
        let bodies = (0..n)
            .map(|i| {
                let c = [i % side, (i / side) % side, i / (side * side)].map(|k| k as f64 * 0.01);
                let b = match layout {
                    Layout::Kinematic => RigidBodyBuilder::kinematic_velocity_based()
                        .translation(Vector::new(c[0], c[1], c[2])),
                    Layout::Dynamic | Layout::Chunked => particle_body(c),
                };
                worlds[i / per_world].insert_body(b.additional_mass_properties(props))
            })
            .collect();
        Self {
            layout,
            worlds,
            per_world,
            bodies,
            vel: vec![[0.0; 3]; n],
            step: 0,
        }
    }

    /// The bodies' centres, m.
    pub fn centers_m(&self) -> Vec<[f64; 3]> {
        self.bodies
            .iter()
            .enumerate()
            .map(|(i, &h)| {
                let p = self.worlds[i / self.per_world].bodies[h].translation();
                [p.x, p.y, p.z]
            })
            .collect()
    }

    /// One step: write every velocity back (with the kick, and for kinematic bodies
    /// gravity), step, read every velocity. The cut layout does the three per world.
    pub fn step(&mut self) {
        let kick = if self.step.is_multiple_of(KICK_EVERY) {
            KICK_M_S
        } else {
            0.0
        };
        let gravity = if self.layout == Layout::Kinematic {
            -crate::constants::GRAVITY_M_S2 * DT_S
        } else {
            0.0
        };
        let dv = kick + gravity;
        let write = |w: &mut PhysicsWorld, h: RigidBodyHandle, v: [f64; 3]| {
            w.bodies[h].set_linvel(Vector::new(v[0], v[1] + dv, v[2]), false);
        };
        // Body `i` lives in world `i / per_world`: each world is written back, stepped
        // and read in turn (one world holds them all but in the cut layout).
        let n = self.bodies.len();
        for (k, w) in self.worlds.iter_mut().enumerate() {
            let range = k * self.per_world..((k + 1) * self.per_world).min(n);
            for i in range.clone() {
                write(w, self.bodies[i], self.vel[i]);
            }
            w.step();
            for i in range {
                let v = w.bodies[self.bodies[i]].linvel();
                self.vel[i] = [v.x, v.y, v.z];
            }
        }
        self.step += 1;
    }
}

/// CPU nanoseconds per body-step of `n` bodies in `layout`: a fifth of the timed steps
/// as a warm-up, then about `body_steps` body-steps on the calling thread's clock.
pub fn ns_per_body_step(n: usize, layout: Layout, body_steps: usize) -> f64 {
    let mut f = Floor::new(n, layout);
    let steps = (body_steps / n.max(1)).max(1);
    for _ in 0..steps / 5 {
        f.step();
    }
    let t0 = super::bench::thread_cpu_s();
    for _ in 0..steps {
        f.step();
    }
    (super::bench::thread_cpu_s() - t0) / (steps * n.max(1)) as f64 * 1e9
}

/// The floor's figures at `counts`: per layout and count, ns per body-step and its
/// ratio to the first count's of the same layout.
pub fn floor_figures(counts: &[usize], body_steps: usize) -> Vec<Figure> {
    let mut out = Vec::new();
    for layout in [Layout::Dynamic, Layout::Kinematic, Layout::Chunked] {
        let mut first = None;
        for &n in counts {
            let ns = ns_per_body_step(n, layout, body_steps);
            let base = *first.get_or_insert(ns);
            let tag = format!("rapier's floor, {n} free bodies, {}", layout.label());
            out.push(Figure::new(
                format!("{tag}: CPU per body-step"),
                ns,
                "ns",
                "",
            ));
            out.push(Figure::new(
                format!("{tag}: CPU per body-step over the first count's"),
                ns / base,
                "×",
                "",
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every layout steps its bodies as rapier's symplectic Euler does under gravity
    /// (the kinematic ones through the write-back's gravity), with the kicks: after
    /// `k` steps each body has fallen by the same height, whichever world holds it.
    #[test]
    fn every_layout_moves_its_bodies_alike() {
        let n = CHUNK + 37;
        let steps = 120;
        let mut drops = Vec::new();
        for layout in [Layout::Dynamic, Layout::Kinematic, Layout::Chunked] {
            let mut f = Floor::new(n, layout);
            let start = f.centers_m();
            for _ in 0..steps {
                f.step();
            }
            let c = f.centers_m();
            assert_eq!(
                f.worlds.len(),
                if layout == Layout::Chunked { 2 } else { 1 }
            );
            let drop: Vec<f64> = c.iter().zip(&start).map(|(c, s)| s[1] - c[1]).collect();
            // Every body falls by the same height; x and z do not move.
            for ((d, c), s) in drop.iter().zip(&c).zip(&start) {
                assert!(
                    (d - drop[0]).abs() < 1e-12,
                    "{layout:?}: {d} against {}",
                    drop[0]
                );
                assert_eq!([c[0], c[2]], [s[0], s[2]], "{layout:?}");
            }
            drops.push(drop[0]);
        }
        // Symplectic Euler with a kick at steps 0, 50, 100: v_k = kicks·K − g·dt·(k+1)
        // after step k, and the body moves by v_k·dt.
        let g = crate::constants::GRAVITY_M_S2;
        let mut v = 0.0;
        let mut y = 0.0;
        for k in 0..steps as u64 {
            if k.is_multiple_of(KICK_EVERY) {
                v += KICK_M_S;
            }
            v -= g * DT_S;
            y += v * DT_S;
        }
        for d in &drops {
            assert!((d + y).abs() < 1e-9, "drop {d} m against {} m", -y);
        }
        assert!(y.abs() > 1e-5, "the bodies moved: {y} m");
    }

    /// The figures: two rows per layout and count, the first count's ratio exactly 1.
    #[test]
    fn the_floor_figures_relate_each_count_to_the_first() {
        let f = floor_figures(&[40, 90], 20_000);
        assert_eq!(f.len(), 3 * 2 * 2);
        for row in f
            .iter()
            .filter(|r| r.name.ends_with("over the first count's"))
        {
            if row.name.contains(" 40 free") {
                assert_eq!(row.value, 1.0, "{}", row.name);
            }
            assert!(row.value.is_finite() && row.value > 0.0, "{}", row.name);
        }
        assert!(f.iter().all(|r| r.value.is_finite() && r.value > 0.0));
    }
}
