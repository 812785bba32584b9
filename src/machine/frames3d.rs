//! A deck on the 3D frames (`testbed.x_only: false`): the coupling's geometry and
//! bookkeeping in six degrees of freedom, written once for every deck world (the loaded
//! machine's; see the module docs of [`crate::machine`] for the staggered scheme).
//!
//! - **Kinematic parts follow the frames' poses.** A clamp or the walls body rests,
//!   unrotated, at P while the frames are at their static equilibrium (centre of mass
//!   c_eq, rotation R_eq); it is the frame's material point, so at the end of the step it
//!   is at c' + ΔR·(P − c_eq) with orientation ΔR = R'·R_eq⁻¹, where the frame's pose at
//!   t_{n+1} is predicted from t_n as the x-only coupling predicts x + v·dt:
//!   c' = c + v·dt, R' = exp(ω·dt)·R.
//! - **The deck's wrench on the frames from the contents' momenta.** The frames are the
//!   only bodies besides gravity that act on the deck's contents (segments and
//!   particles), so over a step they gave them the force F = ΔP/dt − m·g and, about a
//!   fixed point O, the torque T = ΔL/dt − (Σ m·r̄) × g, r̄ the mean of a body's
//!   positions before and after the step (L = Σ r × m·v + I·ω). The floating frame
//!   receives clamp B's joint reaction (force F_B at the clamp's origin p_B and the
//!   end link's torque M_B); the main frame the rest: −F − F_B and, about O,
//!   −T − (p_B × F_B + M_B). Both are stored about O and turned into a force and a
//!   torque about each frame's centre of mass when they are applied, one step later.

use nalgebra::{UnitQuaternion, Vector3};
use rapier3d_f64::prelude::{PhysicsWorld, Pose, RigidBodyHandle, Rotation, Vector};

use crate::panel::{End, PanelChain};
use crate::testbed::machine3d::BodyState;

/// A nalgebra vector from rapier's.
pub fn na(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// Rapier's vector from nalgebra's.
pub fn gl(v: Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// The frames' poses predicted for the end of the step, relative to their equilibrium.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Predicted {
    /// Per frame: centre of mass at t_{n+1}, its equilibrium centre of mass, and the
    /// rotation from the equilibrium orientation.
    frames: [(Vector3<f64>, Vector3<f64>, UnitQuaternion<f64>); 2],
}

impl Predicted {
    /// Predict both frames from their states at t_n `states` over `dt_s`, relative to
    /// the equilibrium `equilibrium`.
    pub(crate) fn new(states: &[BodyState; 2], equilibrium: &[BodyState; 2], dt_s: f64) -> Self {
        let frames = [0, 1].map(|i| {
            let s = &states[i];
            let c = s.com_m + s.velocity_m_s * dt_s;
            let r = UnitQuaternion::from_scaled_axis(s.angvel_rad_s * dt_s) * s.rotation;
            let eq = &equilibrium[i];
            (c, eq.com_m, r * eq.rotation.inverse())
        });
        Self { frames }
    }

    /// The pose at t_{n+1} of a kinematic body of frame `i` (0 main, 1 floating) that
    /// rests unrotated at `rest_m` while the frames are at their equilibrium.
    pub(crate) fn pose(&self, i: usize, rest_m: Vector) -> Pose {
        let (c, c_eq, dr) = &self.frames[i];
        let p = c + dr * (na(rest_m) - c_eq);
        let q = dr.quaternion();
        Pose::from_parts(gl(p), Rotation::from_xyzw(q.i, q.j, q.k, q.w))
    }
}

/// What the coupling needs of the deck's contents at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContentsMomenta {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Linear momentum Σ m·v, kg·m/s.
    pub momentum: Vector3<f64>,
    /// Angular momentum about the coupling's fixed point O, Σ (r − O) × m·v + I·ω,
    /// kg·m²/s.
    pub angular_momentum: Vector3<f64>,
    /// First moment Σ m·(r − O), kg·m.
    pub first_moment: Vector3<f64>,
}

impl ContentsMomenta {
    /// The momenta of `bodies` in `world` about `o`.
    pub fn of<'a>(
        world: &PhysicsWorld,
        bodies: impl Iterator<Item = &'a RigidBodyHandle>,
        o: Vector3<f64>,
    ) -> Self {
        let mut out = Self::default();
        for h in bodies {
            let b = &world.bodies[*h];
            let m = b.mass();
            let r = na(b.center_of_mass()) - o;
            let v = na(b.linvel());
            let mp = &b.mass_properties().local_mprops;
            // I·ω in world axes: the principal moments in the body's principal frame.
            let frame = *b.rotation() * mp.principal_inertia_local_frame;
            let w_local = frame.inverse() * b.angvel();
            let spin = frame * (mp.principal_inertia() * w_local);
            out.mass_kg += m;
            out.momentum += v * m;
            out.first_moment += r * m;
            out.angular_momentum += r.cross(&(v * m)) + na(spin);
        }
        out
    }
}

/// The deck's forces on the frames of one step, about the fixed point O (one deck).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrameWrenches {
    /// Force on the main frame (0) and the floating frame (1), N.
    pub force_n: [Vector3<f64>; 2],
    /// Torque about O on each frame, N·m.
    pub torque_about_o_n_m: [Vector3<f64>; 2],
}

impl FrameWrenches {
    /// The wrenches from the contents' momenta `before` and `after` a step of `dt_s`
    /// under gravity `g`, and the clamps B's reaction on the floating frame: force
    /// `f_b` and torque `t_b` about O ([`clamps_b_wrench`]).
    pub fn from_momenta(
        before: &ContentsMomenta,
        after: &ContentsMomenta,
        dt_s: f64,
        g: Vector3<f64>,
        (f_b, t_b): (Vector3<f64>, Vector3<f64>),
    ) -> Self {
        let on_contents = (after.momentum - before.momentum) / dt_s - g * after.mass_kg;
        let mean_moment = (before.first_moment + after.first_moment) * 0.5;
        let torque_on_contents =
            (after.angular_momentum - before.angular_momentum) / dt_s - mean_moment.cross(&g);
        Self {
            force_n: [-on_contents - f_b, f_b],
            torque_about_o_n_m: [-torque_on_contents - t_b, t_b],
        }
    }

    /// The total force on the frames, N.
    pub fn total_force_n(&self) -> Vector3<f64> {
        self.force_n[0] + self.force_n[1]
    }

    /// Push the frames `handles` of `phys` (at their state now) by `copies` × these
    /// wrenches, O at `o`.
    pub fn apply(
        &self,
        phys: &mut PhysicsWorld,
        handles: &[RigidBodyHandle; 2],
        copies: f64,
        o: Vector3<f64>,
    ) {
        for (i, h) in handles.iter().enumerate() {
            if let Some(rb) = phys.bodies.get_mut(*h) {
                let f = self.force_n[i] * copies;
                let c = na(rb.center_of_mass()) - o;
                let t = self.torque_about_o_n_m[i] * copies - c.cross(&f);
                rb.add_force(gl(f), false);
                rb.add_torque(gl(t), false);
            }
        }
    }
}

/// The panels' pull on their clamps B over the last step (on the floating frame): the
/// total force and its torque about `o` (each clamp's joint reaction at its origin,
/// and the end link's torque).
pub fn clamps_b_wrench(
    world: &PhysicsWorld,
    chains: &[PanelChain],
    o: Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    chains
        .iter()
        .fold((Vector3::zeros(), Vector3::zeros()), |(f, t), c| {
            let fb = na(c.anchor_force_n(world, End::B));
            let mb = na(c.anchor_torque_n_m(world, End::B));
            let pb = na(world.bodies[c.anchor_b].translation()) - o;
            (f + fb, t + pb.cross(&fb) + mb)
        })
}

/// Drive the clamps of `chains` (A with the main frame, B with the floating frame) and
/// the walls body `walls` (with the main frame, resting unrotated at `walls_rest_m`) to
/// the frames' poses `pred` at the end of the step, then advance the panels' tension
/// laws: the 3D frames' counterpart of the x-only drive.
pub(crate) fn drive_chains(
    world: &mut PhysicsWorld,
    chains: &mut [PanelChain],
    (walls, walls_rest_m): (RigidBodyHandle, Vector),
    pred: &Predicted,
) {
    for chain in chains.iter_mut() {
        let (rest_a, rest_b) = (chain.anchor_rest_m(End::A), chain.anchor_rest_m(End::B));
        chain.set_anchor_pose(world, End::A, pred.pose(0, rest_a));
        chain.set_anchor_pose(world, End::B, pred.pose(1, rest_b));
        chain.pre_step(world);
    }
    world.bodies[walls].set_next_kinematic_position(pred.pose(0, walls_rest_m));
}

/// Couple a deck of `chains` (and `bed_mass_kg` of particles on them) to the 3D frames
/// of `tb`, × `copies`: put the deck's static loads into the machine's equilibrium,
/// remove the machine's lumped panel element (the chains replace it), start the frames
/// at rest at the new equilibrium, and return the coupling (O at `o`, gravity `g` in
/// the deck's world).
///
/// The loads: each panel's and the bed's weight m·g (g in the deck's axes) shared
/// equally between the clamps A (main frame) and the clamps B (floating frame) — the
/// bed lies on the panels, which hang between their clamps — and each panel's
/// pretension T pulling its clamp A towards +x and its clamp B towards −x. The walls
/// carry what the particles press on them; on an inclined deck the bed gathers
/// downhill and the clamps B carry more than half (measured about two thirds normal to
/// a 15° deck, docs/machine_3d.md), which the equal share leaves as a small settling
/// offset. Particles spawned above a panel (or fed) reach it after a fall, so the real
/// force on the frames reaches these loads once the bed has landed.
pub fn couple(
    tb: &mut crate::testbed::Testbed,
    chains: &[PanelChain],
    bed_mass_kg: f64,
    o: Vector,
    g: Vector3<f64>,
    copies: f64,
) -> Result<Frames3dCoupling, crate::testbed::TestbedError> {
    use crate::testbed::machine3d::{Body, PointLoad};
    let panels: f64 = chains.iter().map(|c| c.mass_kg).sum();
    let share = |c: &PanelChain| {
        // This panel's weight and its part of the bed's (by mass), halved.
        let m = c.mass_kg + bed_mass_kg * c.mass_kg / panels;
        g * (0.5 * m * copies)
    };
    let mut loads = Vec::new();
    for c in chains {
        let last = c.links.len() - 1;
        let (ta, tb_) = (c.links[0].law.tension_n(), c.links[last].law.tension_n());
        let x = Vector3::x();
        loads.push((
            Body::Main,
            na(c.anchor_rest_m(End::A)),
            share(c) + x * (ta * copies),
        ));
        loads.push((
            Body::Floating,
            na(c.anchor_rest_m(End::B)),
            share(c) - x * (tb_ * copies),
        ));
    }
    let mut equilibrium = None;
    tb.remake_machine_3d(|m3| {
        let eq = m3.equilibrium;
        let points = loads
            .iter()
            .map(|(b, p, f)| PointLoad {
                body: *b,
                point_m: m3.unloaded_point(&eq, *b, p),
                force_n: *f,
            })
            .collect();
        let m3 = m3.with_point_loads(points, true)?;
        equilibrium = Some(m3.equilibrium);
        Ok(m3)
    })?;
    let handles = tb
        .world()
        .resource::<crate::testbed::resources::Frames3dState>()
        .handles;
    let o = na(o);
    // The wrenches of the first step: the static loads (they hold the equilibrium).
    let mut wrenches = FrameWrenches::default();
    for (b, p, f) in &loads {
        let i = b.index().expect("a frame");
        wrenches.force_n[i] += f / copies;
        wrenches.torque_about_o_n_m[i] += (p - o).cross(&(f / copies));
    }
    Ok(Frames3dCoupling {
        handles,
        equilibrium: equilibrium.expect("made above"),
        o_m: o,
        gravity_m_s2: g,
        before: ContentsMomenta::default(),
        static_floating_x_n: wrenches.force_n[1].x * copies,
        wrenches,
    })
}

/// A deck's coupling to the 3D frames: where they rest, the fixed point O, gravity in
/// the deck's world, the contents' momenta before the step and the wrenches measured.
#[derive(Debug, Clone)]
pub struct Frames3dCoupling {
    /// Main and floating frame bodies (the testbed's world).
    pub handles: [RigidBodyHandle; 2],
    /// The frames' static equilibrium (with the deck's loads).
    pub equilibrium: [BodyState; 2],
    /// The fixed point angular momenta and torques are taken about, m.
    pub o_m: Vector3<f64>,
    /// Gravity in the deck's world, m/s².
    pub gravity_m_s2: Vector3<f64>,
    /// The contents' momenta before the current step.
    pub before: ContentsMomenta,
    /// The wrenches of the last step (one deck), to apply in the next; at the start the
    /// static loads the equilibrium holds.
    pub wrenches: FrameWrenches,
    /// The deck's x force on the floating frame at the equilibrium (× copies), N: the
    /// panel channel is about it.
    pub static_floating_x_n: f64,
}

impl Frames3dCoupling {
    /// The predicted poses of the frames at the end of the step from `phys` now.
    pub(crate) fn predict(
        &self,
        phys: &crate::testbed::resources::Physics,
        dt_s: f64,
    ) -> Predicted {
        let states = crate::testbed::systems::frames_3d_states(phys, &self.handles);
        Predicted::new(&states, &self.equilibrium, dt_s)
    }

    /// The step's wrenches from the contents' momenta `after` it (against
    /// [`before`](Self::before)) and clamp B's reaction `on_floating`; returns their x
    /// forces on the (main, floating) frame, N.
    pub(crate) fn measure(
        &mut self,
        after: &ContentsMomenta,
        dt_s: f64,
        on_floating: (Vector3<f64>, Vector3<f64>),
    ) -> (f64, f64) {
        self.wrenches =
            FrameWrenches::from_momenta(&self.before, after, dt_s, self.gravity_m_s2, on_floating);
        (self.wrenches.force_n[0].x, self.wrenches.force_n[1].x)
    }
}
