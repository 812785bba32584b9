//! [`PanelChain`]: the panel as N rigid segments joined by N + 1 links, two of them to
//! kinematic clamp bodies (the anchors) that follow a prescribed motion.
//!
//! Each link is a rapier generic joint with shear (y, z) and twist and in-plane rotation
//! (about x and y) locked, the axial direction (x) free and a force-based motor about z:
//!
//! - **axial** (x): before every step the tension law ([`LinkLaw`]) is advanced to the
//!   current extension e_n, giving the tension T_n and stiffness k_n, and the whole
//!   chain's end-of-step tensions are solved implicitly ([`AxialSolve`], one tridiagonal
//!   system). Each link's axial motor then applies exactly that tension: a velocity
//!   motor driving the link shut far faster than it can move, bounded by |T'|,
//!   saturates at the bound in every substep, along the link's current axis. Before,
//!   the motor was a spring (stiffness k_n, target e_n − T_n/k_n) left to rapier's
//!   Gauss–Seidel solve, which passes a change of tension one link per pass, so the
//!   chain's stiffness on the frames depended on the solver substeps (2: x1 +8 %, 4:
//!   +0.3 %; now −0.23 % for 1, 2 and 4, docs/machine.md). Applying the tensions as
//!   external forces instead was tried and fails: a force held constant over the
//!   substeps fixes its direction for the step, an explicit geometric stiffness that
//!   the substeps turn into negative damping (a bare panel's sway grew, and its
//!   stiffness on the frames came out 25 % low with 4 substeps).
//! - **bending** (about z): a linear rotational spring M = D w κ with the plate stiffness
//!   D = E t³ / (12 (1 − ν²)), E = 3μ0, ν = 1/2 (incompressible), and curvature
//!   κ = Δφ / l over the link's reference length l, as a joint motor.
//!
//! Both carry a small damping, `damping_ratio` of critical for one segment on
//! the link's stiffness: numerical damping of the chain's kHz axial and bending modes
//! that the Prony terms (τ ≥ 49 s) cannot damp. At 70 rad/s its loss factor is of order
//! ζ·ω/ω_link ≈ 1e-4, far below what the particles add.
//!
//! Interior links carry the material between two segment midpoints (l = s, the segment
//! length); the two clamp links half a segment (l = s/2), so Σl = L.
//!
//! Reactions: rapier stores each joint's impulse of the last substep (locked axes in
//! `impulses`, motors in `data.motors[axis].impulse`), in the frame of the joint's first
//! body; the force is impulse × substeps / dt (checked by the weight-balance test).
//!
//! ## References
//! - The paper, §3.2 (panel model), Tables 1–2.
//! - Timoshenko, S., Woinowsky-Krieger, S., *Theory of Plates and Shells*, 1959, §1
//!   (flexural rigidity D).

use rapier3d_f64::prelude::*;

use super::axial::{AxialSolve, AxialStep};
use super::tension::LinkLaw;
use crate::dem::{AperturePlate, DemError, MaterialTable, MaterialTag, aperture_plate};
use crate::scenario::PanelChainConfig;

/// Collision group of panel segments (they touch particles only: never the walls, the
/// other segments or the frames).
pub const GROUP_PANEL: Group = Group::GROUP_1;
/// Collision group of walls (baffles, end walls; they touch particles only). Particles
/// keep rapier's default groups (member of all, touching all).
pub const GROUP_WALL: Group = Group::GROUP_3;
/// Every group but the panel's and the walls': what a particle is, as seen by the
/// panel's and walls' filters.
pub const GROUP_PARTICLE: Group = Group::ALL.difference(GROUP_PANEL.union(GROUP_WALL));
/// Poisson's ratio of the incompressible panel material.
pub const POISSON_RATIO: f64 = 0.5;
/// Young's modulus over the initial shear modulus of an incompressible material.
pub const YOUNG_OVER_SHEAR: f64 = 3.0;

/// Target speed of the axial motors, m/s: far above any link's extension rate, so the
/// motor always runs at its force bound (the solved tension).
const SATURATING_SPEED_M_S: f64 = 1.0e3;
/// Damping of the axial motors, N·s/m: stiff enough that the speed error saturates
/// the force bound within one solver pass.
const SATURATING_DAMPING_N_S_PER_M: f64 = 1.0e9;

/// Which clamp.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// The clamp at x = 0 (fixed in the identification rig).
    A,
    /// The clamp at x = L·λ_mount (driven in the identification rig).
    B,
}

/// One link: its joint, its bodies and its tension law.
#[derive(Debug, Clone)]
pub struct Link {
    /// The joint.
    pub joint: ImpulseJointHandle,
    /// First body (left), second body (right).
    pub bodies: (RigidBodyHandle, RigidBodyHandle),
    /// Anchor points in each body's frame.
    pub anchors: (Vector, Vector),
    /// The tension law with its history.
    pub law: LinkLaw,
    /// The last tension applied, N.
    pub tension_n: f64,
}

/// The panel chain inside a [`PhysicsWorld`].
#[derive(Debug, Clone)]
pub struct PanelChain {
    /// The settings it was built from.
    pub config: PanelChainConfig,
    /// Segment bodies from clamp A to clamp B.
    pub segments: Vec<RigidBodyHandle>,
    /// Links: clamp A–segment 0, segment i–segment i+1, last segment–clamp B.
    pub links: Vec<Link>,
    /// Clamp bodies (kinematic, no collider).
    pub anchor_a: RigidBodyHandle,
    /// See `anchor_a`.
    pub anchor_b: RigidBodyHandle,
    /// Rest position of clamp A, m.
    pub origin_m: Vector,
    /// Mass of the whole panel, kg.
    pub mass_kg: f64,
    /// Mass of one segment, kg.
    pub segment_mass_kg: f64,
    /// Where `set_anchor_offset` moves each clamp in the coming step (A, B).
    anchor_next_m: [Option<Vector>; 2],
    axial: AxialSolve,
}

fn joint_frame_point(world: &PhysicsWorld, body: RigidBodyHandle, local: Vector) -> Vector {
    world.bodies[body].position().transform_point(local)
}

impl PanelChain {
    /// Build the chain in `world`, clamp A at `origin_m`, the panel along +x and its
    /// upper face normal +y. Each segment's collider is the apertured plate of
    /// [`segment_plate`](Self::segment_plate), tagged [`MaterialTag::Panel`] with its
    /// index in `table` (pairwise friction with particles); segments collide with
    /// particles only.
    pub fn build(
        world: &mut PhysicsWorld,
        cfg: &PanelChainConfig,
        origin_m: Vector,
        table: &MaterialTable,
    ) -> Result<Self, DemError> {
        let n = cfg.segments as usize;
        let s = cfg.segment_length_m();
        let plate = Self::segment_plate(cfg);
        let shape = aperture_plate(&plate)?;
        let model = cfg.material.hyperelastic.build();
        let mu0 = model.initial_shear_modulus_pa();
        let plate_d = YOUNG_OVER_SHEAR * mu0 * cfg.thickness_m.powi(3)
            / (12.0 * (1.0 - POISSON_RATIO * POISSON_RATIO));
        let lam = cfg.mount_stretch;
        let rest: Vec<f64> = (0..=n)
            .map(|j| if j == 0 || j == n { 0.5 * s } else { s })
            .collect();
        let anchor = |x: f64| {
            RigidBodyBuilder::kinematic_position_based().translation(origin_m + Vector::X * x)
        };
        let anchor_a = world.insert_body(anchor(0.0));
        let anchor_b = world.insert_body(anchor(lam * cfg.length_m));
        let groups = InteractionGroups::new(GROUP_PANEL, GROUP_PARTICLE, InteractionTestMode::And);
        let mut segments = Vec::with_capacity(n);
        let mut x = 0.0;
        let mut mass_kg = 0.0;
        for (i, l) in rest.iter().enumerate().take(n) {
            x += (lam - 1.0) * l;
            let centre = origin_m + Vector::X * (x + 0.5 * s);
            x += s;
            let body = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .translation(centre)
                    .can_sleep(false)
                    .user_data(i as u128),
            );
            let c = table
                .collider(shape.clone(), MaterialTag::Panel, i as u64)
                .density(cfg.density_kg_m3)
                .collision_groups(groups);
            world.insert_collider(c, Some(body));
            mass_kg += world.bodies[body].mass();
            segments.push(body);
        }
        let mut links = Vec::with_capacity(n + 1);
        let h = 0.5 * s;
        for (j, &l) in rest.iter().enumerate() {
            let (b1, a1) = if j == 0 {
                (anchor_a, Vector::ZERO)
            } else {
                (segments[j - 1], Vector::X * h)
            };
            let (b2, a2) = if j == n {
                (anchor_b, Vector::ZERO)
            } else {
                (segments[j], -Vector::X * h)
            };
            let mut law = LinkLaw::new(
                model.clone(),
                &cfg.material.prony,
                cfg.cross_section_m2(),
                l,
                cfg.slack_stiffness_ratio,
            );
            let e0 = (lam - 1.0) * l;
            law.initialise(e0, true);
            let bend = if cfg.bending {
                plate_d * cfg.width_m / l
            } else {
                0.0
            };
            let inertia = world.bodies[segments[0]]
                .mass_properties()
                .local_mprops
                .principal_inertia()
                .z;
            let bend_c = 2.0 * cfg.damping_ratio * (bend * inertia).sqrt();
            let joint = GenericJointBuilder::new(
                JointAxesMask::LIN_Y
                    | JointAxesMask::LIN_Z
                    | JointAxesMask::ANG_X
                    | JointAxesMask::ANG_Y,
            )
            .local_anchor1(a1)
            .local_anchor2(a2)
            .contacts_enabled(false)
            .motor_model(JointAxis::LinX, MotorModel::ForceBased)
            .motor_model(JointAxis::AngZ, MotorModel::ForceBased)
            .motor_position(JointAxis::AngZ, 0.0, bend, bend_c)
            .build();
            let handle = world.insert_impulse_joint(b1, b2, joint);
            links.push(Link {
                joint: handle,
                bodies: (b1, b2),
                anchors: (a1, a2),
                law,
                tension_n: 0.0,
            });
        }
        Ok(Self {
            config: cfg.clone(),
            segments,
            links,
            anchor_a,
            anchor_b,
            origin_m,
            mass_kg,
            segment_mass_kg: mass_kg / n as f64,
            anchor_next_m: [None, None],
            axial: AxialSolve::default(),
        })
    }

    /// The apertured plate of one segment: `length_m / segments` long, one row of
    /// `aperture_length_m × aperture_width_m` holes (real gaps), pitch across the width
    /// `aperture_width_m + rib_width_m`, as many holes as fit, centred (the default:
    /// four 8 × 25 mm holes, 6 mm ribs, 16 mm side margins).
    pub fn segment_plate(cfg: &PanelChainConfig) -> AperturePlate {
        let s = cfg.segment_length_m();
        AperturePlate {
            length_m: s,
            width_m: cfg.width_m,
            thickness_m: cfg.thickness_m,
            aperture_m: [cfg.aperture_length_m, cfg.aperture_width_m],
            pitch_m: [s, cfg.aperture_width_m + cfg.rib_width_m],
        }
    }

    /// Extension of link `j` (gap along the first body's axis), m.
    pub fn extension_m(&self, world: &PhysicsWorld, j: usize) -> f64 {
        let l = &self.links[j];
        let p1 = joint_frame_point(world, l.bodies.0, l.anchors.0);
        let p2 = joint_frame_point(world, l.bodies.1, l.anchors.1);
        let axis = world.bodies[l.bodies.0].rotation() * Vector::X;
        (p2 - p1).dot(axis)
    }

    /// Advance every link's tension law to the current state, solve the chain's
    /// end-of-step tensions and set each link's axial motor to apply its tension; call
    /// once before each `world.step()`, after moving the clamps. Clears any force and
    /// torque left on the segments first (the chain acts through its joints' motors
    /// only, and rapier keeps user forces from one step to the next).
    pub fn pre_step(&mut self, world: &mut PhysicsWorld) {
        for s in &self.segments {
            let b = &mut world.bodies[*s];
            b.reset_forces(false);
            b.reset_torques(false);
        }
        let dt = world.integration_parameters.dt;
        let n = self.segments.len();
        let mut tension = Vec::with_capacity(n + 1);
        let mut kappa = Vec::with_capacity(n + 1);
        for j in 0..self.links.len() {
            let e = self.extension_m(world, j);
            let (t, k) = self.links[j].law.advance(e, dt);
            let c = 2.0 * self.config.damping_ratio * (k.max(0.0) * self.segment_mass_kg).sqrt();
            tension.push(t);
            kappa.push(k.max(0.0) * dt + c);
        }
        let mass: Vec<f64> = self
            .segments
            .iter()
            .map(|h| world.bodies[*h].mass())
            .collect();
        let velocity: Vec<f64> = self
            .segments
            .iter()
            .map(|h| world.bodies[*h].linvel().x)
            .collect();
        let clamp_velocity = |body: RigidBodyHandle, next: Option<Vector>| {
            next.map_or(0.0, |p| (p.x - world.bodies[body].translation().x) / dt)
        };
        let clamps = (
            clamp_velocity(self.anchor_a, self.anchor_next_m[0].take()),
            clamp_velocity(self.anchor_b, self.anchor_next_m[1].take()),
        );
        let applied = self.axial.tensions(&AxialStep {
            dt_s: dt,
            mass_kg: &mass,
            velocity_m_s: &velocity,
            tension_n: &tension,
            kappa_n_s_per_m: &kappa,
            clamp_velocity_m_s: clamps,
        });
        for (link, &t) in self.links.iter_mut().zip(applied) {
            link.tension_n = t;
            // A velocity motor driving the link shut (or open, for a compressed slack
            // link) far faster than it can move saturates at its force bound every
            // substep: the solver applies exactly |T'| along the link's current axis.
            if let Some(joint) = world.impulse_joints.get_mut(link.joint, false) {
                let closing = -t.signum() * SATURATING_SPEED_M_S;
                joint
                    .data
                    .set_motor(
                        JointAxis::LinX,
                        0.0,
                        closing,
                        0.0,
                        SATURATING_DAMPING_N_S_PER_M,
                    )
                    .set_motor_max_force(JointAxis::LinX, t.abs());
            }
        }
    }

    /// Move clamp `end` to x offset `x_m` (from its rest position) at the end of the
    /// next step.
    pub fn set_anchor_offset(&mut self, world: &mut PhysicsWorld, end: End, offset_m: Vector) {
        let (body, rest) = match end {
            End::A => (self.anchor_a, self.origin_m),
            End::B => (
                self.anchor_b,
                self.origin_m + Vector::X * (self.config.mount_stretch * self.config.length_m),
            ),
        };
        world.bodies[body].set_next_kinematic_translation(rest + offset_m);
        self.anchor_next_m[end as usize] = Some(rest + offset_m);
    }

    /// Rest position of clamp `end`, m.
    pub fn anchor_rest_m(&self, end: End) -> Vector {
        match end {
            End::A => self.origin_m,
            End::B => {
                self.origin_m + Vector::X * (self.config.mount_stretch * self.config.length_m)
            }
        }
    }

    /// Move clamp `end` to the pose `pose` (its rest orientation is the identity) at
    /// the end of the next step: the 3D frames' clamps, which turn with their frame.
    pub fn set_anchor_pose(&mut self, world: &mut PhysicsWorld, end: End, pose: Pose) {
        let body = match end {
            End::A => self.anchor_a,
            End::B => self.anchor_b,
        };
        world.bodies[body].set_next_kinematic_position(pose);
        self.anchor_next_m[end as usize] = Some(pose.translation);
    }

    /// The torque the panel exerts on clamp `end` over the last step, N·m (world
    /// frame): the reactions of the end link's locked rotations and its bending motor.
    /// With [`anchor_force_n`](Self::anchor_force_n) acting at the clamp's origin (the
    /// joint's anchor on the clamp, where rapier applies the link's linear reactions to
    /// both bodies), the whole wrench.
    pub fn anchor_torque_n_m(&self, world: &PhysicsWorld, end: End) -> Vector {
        self.end_reaction(world, end, |impulses, motors| {
            Vector::new(impulses[3], impulses[4], impulses[5] + motors[5])
        })
    }

    /// Force the panel exerts on clamp `end` over the last step, N (world frame).
    pub fn anchor_force_n(&self, world: &PhysicsWorld, end: End) -> Vector {
        self.end_reaction(world, end, |impulses, motors| {
            Vector::new(impulses[0] + motors[0], impulses[1], impulses[2])
        })
    }

    /// The end link's joint reaction on clamp `end` over the last step, in the world
    /// frame: `pick` takes the joint's six impulses and six motor impulses (the link's
    /// local axes) to the three of interest; the impulse per step is turned into a
    /// force (× solver substeps / dt). Zero if the joint is gone.
    fn end_reaction(
        &self,
        world: &PhysicsWorld,
        end: End,
        pick: impl Fn(&[f64; 6], &[f64; 6]) -> Vector,
    ) -> Vector {
        let j = match end {
            End::A => 0,
            End::B => self.links.len() - 1,
        };
        let link = &self.links[j];
        let Some(joint) = world.impulse_joints.get(link.joint) else {
            return Vector::ZERO;
        };
        let ip = &world.integration_parameters;
        let scale = ip.num_solver_iterations as f64 / ip.dt;
        let impulses: [f64; 6] = std::array::from_fn(|k| joint.impulses[k]);
        let motors: [f64; 6] = std::array::from_fn(|k| joint.data.motors[k].impulse);
        let world_impulse =
            world.bodies[link.bodies.0].rotation() * (pick(&impulses, &motors) * scale);
        // The stored impulse is the one applied to body 1 (checked by the stretch test).
        match end {
            End::A => world_impulse,
            End::B => -world_impulse,
        }
    }

    /// Tension of each link applied in the last step (solved by `pre_step`), N.
    pub fn tensions_n(&self) -> Vec<f64> {
        self.links.iter().map(|l| l.tension_n).collect()
    }
}
