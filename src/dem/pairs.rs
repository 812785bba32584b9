//! [`OwnPairs`]: particle–particle contacts solved by flipflow instead of rapier, the
//! particles staying rapier rigid bodies (`particles.pair_contacts: Own`).
//!
//! The particles' colliders get collision groups that filter particle–particle pairs
//! ([`particle_groups`]): rapier's broad phase drops such a pair before it creates it
//! (no contact-graph edge, no manifold), so rapier keeps only the particle–wall and
//! particle–deck contacts; in the tray, whose deck and walls are planes we solve too
//! ([`Supports`]), the particles' colliders leave rapier's world (their mass stays on
//! the bodies): rapier makes no particle contact at all and keeps no particle in its
//! broad phase. Before every rapier step [`OwnPairs::apply`]:
//!
//! 1. gathers the particles' positions and velocities into compact arrays (structure of
//!    arrays, in the bed's order, which the spawn made spatial), and predicts the
//!    velocities at the end of the step under gravity alone;
//! 2. keeps a pair list (a Verlet list): every pair whose gap was below a skin
//!    ([`PAIR_SKIN_RADII`] smallest radii) at its last rebuild, sorted by `(i, j)`,
//!    `i < j`, with its impulses; rebuilt by a counting sort of the particles into a
//!    uniform grid (cell: two largest radii plus the skin) once two particles may
//!    have closed the skin since (at most the two largest displacements and step
//!    travels together); a pair takes part in a step when its gap is below rapier's
//!    prediction distance (in the tray, as rapier's narrow phase) or below it plus
//!    what its two particles may travel in the step (on the panel deck);
//! 3. warm-starts each such pair with its normal and (world-space, projected on the new
//!    tangent plane) tangential impulses of the previous step; a pair out of reach
//!    forgets them;
//! 4. solves the pairs with [`PAIR_ITERATIONS`] projected Gauss–Seidel velocity
//!    iterations: the soft normal constraint rapier uses (speculative: the gap may
//!    close but not be crossed; penetration pushed out at `erp_inv_dt` of the world's
//!    contact softness, capped at the maximum corrective velocity, the impulse
//!    softened by its CFM factor), Coulomb friction with the pairwise
//!    particle–particle coefficient (an isotropic disc of radius `μ p_n`), then
//!    rapier's end-of-step restitution on pairs new in the step that approached and
//!    took an impulse (the separating speed driven to `e` times the approach speed).
//!    The particles' supports take part in the same sweeps, with Coulomb friction and
//!    the same restitution, and their impulses stay in the particles: in the tray the
//!    deck and walls as planes ([`Supports`]), which are then the particles' only deck
//!    and wall contacts, with friction solved in the unbiased relaxation only, as
//!    rapier's solver does (`friction_in_bias_pass: false`); on the panel deck its
//!    segments, baffles and end walls as cuboids ([`BoxSupports`]);
//! 5. writes the velocity change back into the rapier bodies, which rapier then steps
//!    with gravity: on the panel deck in the substeps its joints need, the push-out
//!    set as a translation; in the tray, where rapier has nothing left to
//!    solve, in one substep without CCD, the push-out (and the finer gravity ramp of
//!    the substeps rapier no longer takes) carried through rapier's integration as
//!    extra velocity, which [`OwnPairs::after_step`] takes back after the step.
//!
//! On the panel deck (the loaded machine, the identification rig) the supports are the
//! world's other colliders, cuboids and compounds of cuboids at their present poses
//! ([`OwnPairs::on_panel_deck`]), and the particles' colliders leave rapier's world as
//! in the tray: the panel segments take the reactions as free bodies whose velocities
//! are predicted with what their joints did over the last step.
//!
//! Supports whose impulses were taken off again before the write-back (the tray's
//! first version) let a heavy sphere landing on a light one that rests on the deck be
//! stopped only as fast as the light one passes momentum on to rapier's deck contact,
//! one step at a time: overlaps up to 1.8 mm at the vibrated deck's impacts
//! (docs/dem.md).
//!
//! [`OwnPairSettings`] can split the solve into substeps, as rapier's solver splits its
//! step: each substep at `h = dt / substeps` takes gravity's share, warm-starts every
//! pair and plane with the previous substep's impulses, runs its biased iterations,
//! integrates the compact positions with those velocities, re-linearises the pairs
//! (gaps at the moved positions along the step's normals, as rapier keeps a contact's
//! normal over its substeps) and planes (the deck at its position at the substep's
//! end) there and relaxes; restitution comes once, after the last
//! substep, and a pair counts as new when it bore no impulse in any substep of the last
//! step. The push-out shift is then the substeps' biased displacement (gravity's ramp
//! taken out, rapier integrates gravity itself) less what the final velocity moves the
//! particle by over the step. One substep of four iterations
//! ([`OwnPairSettings::SINGLE`]) is the solver as first built; settling always uses it
//! ([`OwnPairs::set_settling`]).
//!
//! Spheres need no manifold: one contact point on the line of centres, whose normal
//! impulse exerts no torque and whose tangential effective mass is isotropic
//! (`1 / Σ (1/m + r²/I) = 1 / Σ 3.5/m` for solid spheres). Everything runs in index
//! order: the same input gives bit-identical output.

use rapier3d_f64::prelude::{
    Group, InteractionGroups, InteractionTestMode, MassProperties, PhysicsWorld, RigidBodyHandle,
    Vector,
};

use super::box_support::{BoxContact, BoxSupports};
use super::{DemError, MaterialTag, OwnPairSettings, ParticleBed};

/// Velocity iterations of the pair solve per step.
pub const PAIR_ITERATIONS: usize = 4;

/// Skin of the pair list, in smallest radii: the list holds the pairs whose gap was
/// below it at its last rebuild, and is rebuilt when two particles may have closed it.
/// Any skin gives the same contacts, to the last bit. At 0.5 the vibrated tray rebuilt
/// its list every ~4 steps; 1.5 took 0.94-0.96x the CPU per particle-step at 800 and
/// 0.86-0.89x at 12 800 (docs/dem.md, "Fewer passes").
pub const PAIR_SKIN_RADII: f64 = 1.5;

/// Collision groups of a particle collider whose particle–particle pairs are solved by
/// [`OwnPairs`]: member of group 2, colliding with every group but 2 (the panel chain's
/// segments are group 1 and its walls group 3, both filtering for group 2).
pub fn particle_groups() -> InteractionGroups {
    InteractionGroups::new(Group::GROUP_2, !Group::GROUP_2, InteractionTestMode::And)
}

/// The `side` of a [`WallContact`] with one of the cuboids of a [`BoxSupports`].
const BOX_CONTACT: u8 = u8::MAX;

/// Unbiased relaxation iterations after the biased ones.
pub const PAIR_RELAXATIONS: usize = 1;

/// How far from zero, m/s, a resting pair's `vn + gap / h` must be for the pair solve
/// to skip its update without the spin terms (see `OwnPairs::solve_pair`): far above
/// their rounding, far below any speed that matters.
const SPECULATIVE_MARGIN: f64 = 1e-6;

/// The soft normal constraint of one pass: step, push-out rate, CFM factor and the
/// push-out speed cap (0, 1 and 0: the unbiased relaxation), and whether the pass
/// solves friction.
#[derive(Debug, Clone, Copy)]
struct Softness {
    h: f64,
    erp_inv_dt: f64,
    cfm: f64,
    max_corr: f64,
    friction: bool,
}

/// The rules of [`OwnPairs`]'s contacts that differ between the tray (rapier's rules:
/// its planes are the particles' only contacts) and the panel deck (the rules it was
/// measured with, docs/dem.md "The panel deck's own supports"). The panel deck's
/// cuboid contacts always take part within the prediction distance plus twice the
/// fastest particle's travel (`OwnPairs::prepare_boxes`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rules {
    /// Friction in the biased pass as well as in the unbiased relaxation (the panel
    /// deck); without, in the relaxation only (rapier's `friction_in_bias_pass:
    /// false`, the tray).
    friction_in_bias: bool,
    /// A pair takes part within the prediction distance plus what its two particles
    /// may travel in the step (the panel deck); without, within the prediction
    /// distance alone, as rapier's narrow phase gives it (the tray).
    reach_with_travel: bool,
    /// The push-out shift carried through rapier's integration as extra velocity (the
    /// tray, see `OwnPairs::carry`); without, set as a translation (the panel deck:
    /// carried there, the wide 12 800-particle deck blew up at 0.23 s where
    /// translations ran on, docs/dem.md "The panel deck's own supports").
    carry: bool,
}

impl Rules {
    /// The tray's: rapier's.
    const RAPIER: Self = Self {
        friction_in_bias: false,
        reach_with_travel: false,
        carry: true,
    };
    /// The panel deck's.
    const PANEL_DECK: Self = Self {
        friction_in_bias: true,
        reach_with_travel: true,
        carry: false,
    };
}

/// A particle pair of one step.
#[derive(Debug, Clone, Copy)]
struct Pair {
    i: u32,
    j: u32,
    /// Unit normal from `i` to `j`.
    n: [f64; 3],
    /// Surface gap (negative: overlap), m.
    gap: f64,
    /// Normal effective mass, kg.
    m_n: f64,
    /// Tangential effective mass, kg.
    m_t: f64,
    /// Accumulated normal impulse on `j` along `n`, N s.
    p_n: f64,
    /// Accumulated tangential impulse on `j`, world frame, N s.
    p_t: [f64; 3],
    /// Restitution target (negative: drive the separating speed to `-seed`), m/s.
    seed: f64,
    /// Normal impulse of the step summed over its substeps, N s.
    p_sum: f64,
}

/// The tray's deck and walls as the pair solve sees them: planes that are the
/// particles' only deck and wall contacts, solved in the same sweeps as the pairs (see
/// [`OwnPairs::apply`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Supports {
    /// Inner faces of the end walls at x = ±this, m.
    pub half_length_m: f64,
    /// Inner faces of the side baffles at z = ±this, m.
    pub half_width_m: f64,
    /// Friction of a particle on the deck, the baffles and the end walls.
    pub friction: [f64; 3],
}

/// The deck's top face at the start of the coming step and its vertical speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeckMotion {
    /// Height of the top face, m.
    pub top_y_m: f64,
    /// Vertical speed over the step, m/s.
    pub speed_m_s: f64,
}

/// A particle against a support plane in one step.
#[derive(Debug, Clone, Copy)]
struct WallContact {
    k: u32,
    /// 0: deck, 1/2: baffles at −z/+z, 3/4: end walls at −x/+x; [`BOX_CONTACT`]: a
    /// cuboid of a support collider.
    side: u8,
    /// A cuboid's (support collider, piece) as one number, the key of its warm start;
    /// 0 for a plane.
    key: u64,
    /// The support's closest point at the step's start (a cuboid), m.
    q: [f64; 3],
    /// Unit normal out of the plane, into the particle.
    n: [f64; 3],
    gap: f64,
    wall_v: [f64; 3],
    mu: f64,
    p_n: f64,
    p_t: [f64; 3],
    /// The support's dynamic body (a panel segment) in [`OwnPairs`]'s support bodies,
    /// which takes the reaction; [`NO_BODY`] for a fixed or kinematic support (the
    /// tray's planes, the baffles and end walls).
    sb: u32,
    /// Restitution target, m/s (see [`Pair::seed`]).
    seed: f64,
    /// Normal impulse summed over the step's substeps, N s.
    p_sum: f64,
    /// Normal and tangential effective masses over the step, kg (see
    /// `OwnPairs::wall_masses`; set with the restitution target).
    m_n: f64,
    m_t: f64,
}

/// [`WallContact::sb`] of a support that is not a dynamic body.
const NO_BODY: u32 = u32::MAX;

/// A dynamic body the particles lean on (a panel segment), as the pair solve sees it:
/// a free rigid body whose velocity the support impulses change (its joints stay
/// rapier's).
#[derive(Debug, Clone, Copy)]
struct SupportBody {
    handle: RigidBodyHandle,
    inv_mass: f64,
    /// World inverse inertia, symmetric: xx, xy, xz, yy, yz, zz.
    inv_inertia: [f64; 6],
    com: [f64; 3],
    v: [f64; 3],
    w: [f64; 3],
    v0: [f64; 3],
    w0: [f64; 3],
}

impl SupportBody {
    /// From the centre of mass to `q`, m.
    fn arm(&self, q: [f64; 3]) -> [f64; 3] {
        [q[0] - self.com[0], q[1] - self.com[1], q[2] - self.com[2]]
    }

    fn inv_inertia_times(&self, x: [f64; 3]) -> [f64; 3] {
        let [a, b, c, d, e, f] = self.inv_inertia;
        [
            a * x[0] + b * x[1] + c * x[2],
            b * x[0] + d * x[1] + e * x[2],
            c * x[0] + e * x[1] + f * x[2],
        ]
    }

    /// Velocity of the body's material point at `q`.
    fn point_velocity(&self, q: [f64; 3]) -> [f64; 3] {
        let arm = self.arm(q);
        let spin = cross(self.w, arm);
        [
            self.v[0] + spin[0],
            self.v[1] + spin[1],
            self.v[2] + spin[2],
        ]
    }

    /// Inverse effective mass at `q` along `n`, and an upper bound of it across `n`.
    fn inv_masses(&self, q: [f64; 3], n: [f64; 3]) -> (f64, f64) {
        let arm = self.arm(q);
        let an = cross(arm, n);
        let [a, _, _, d, _, f] = self.inv_inertia;
        (
            self.inv_mass + dot(an, self.inv_inertia_times(an)),
            self.inv_mass + (a + d + f) * dot(arm, arm),
        )
    }
}

/// Particle–particle contacts of a [`ParticleBed`] solved on compact arrays.
#[derive(Debug, Clone)]
pub struct OwnPairs {
    bodies: Vec<RigidBodyHandle>,
    radius: Vec<f64>,
    inv_mass: Vec<f64>,
    /// Inverse moment of inertia `1 / (0.4 m r²)`.
    inv_inertia: Vec<f64>,
    pos: Vec<[f64; 3]>,
    vel: Vec<[f64; 3]>,
    ang: Vec<[f64; 3]>,
    vel0: Vec<[f64; 3]>,
    ang0: Vec<[f64; 3]>,
    /// Velocity of the biased solve (pair impulses only), for the push-out shift.
    shift: Vec<[f64; 3]>,
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    in_cell: Vec<u32>,
    scratch: Vec<u32>,
    /// Positions at the last rebuild of the pair list.
    anchor: Vec<[f64; 3]>,
    /// How far each particle may travel in the coming step, m, and the two largest.
    travel: Vec<f64>,
    fastest: [f64; 2],
    built: bool,
    /// The skin the list was last built with, m.
    built_skin: f64,
    skin: f64,
    /// Listed pairs, sorted by `(i, j)`, with their impulses as the last step left them
    /// (during a step the active pairs are solved in `act`).
    pairs: Vec<Pair>,
    previous: Vec<Pair>,
    /// The listed pairs within reach this step.
    active: Vec<u32>,
    /// Copies of the active pairs, in the same order: the step's sweeps read and write
    /// these, one dense run, and `apply` puts their impulses back into `pairs` at its
    /// end. Read through `active` from the whole list (some 7 MB at 12 800 particles),
    /// the load of a pair's record took 28 % of `solve_pair`'s samples at 12 800
    /// particles against 6 % at 800 (docs/dem.md, "The active pairs in a run of their
    /// own").
    act: Vec<Pair>,
    friction: f64,
    restitution: f64,
    max_radius: f64,
    supports: Option<Supports>,
    /// The panel deck's supports, solved as cuboids ([`OwnPairs::on_panel_deck`]),
    /// instead of the tray's planes.
    boxes: Option<BoxSupports>,
    /// The cuboids near one particle (scratch).
    near: Vec<BoxContact>,
    /// Where the contacts' rules differ between the tray and the panel deck.
    rules: Rules,
    /// Whether setting a particle's velocity or pose wakes it. A particle that can never
    /// sleep (`can_sleep(false)`, as the bed's are) need not be woken, and rapier's
    /// `wake_up` reads and writes the body's activation: one more cache line per body
    /// and call (docs/dem.md, "Cheaper sweeps").
    wake: bool,
    /// The solver substeps whose integration of gravity the carry reproduces while
    /// rapier steps the particles in one (the tray: rapier has no particle contact to
    /// solve, see [`OwnPairs::new`]); 1 where rapier keeps its own substeps.
    gravity_substeps: usize,
    /// The velocity each particle was given on top of its own for rapier's coming step,
    /// m/s, so that rapier's integration moves it by the push-out shift and the gravity
    /// ramp too (see [`OwnPairs::after_step`]); empty where the shift is set as a
    /// translation ([`Rules::carry`]).
    carry: Vec<[f64; 3]>,
    /// The dynamic bodies the particles lean on this step (the panel deck's segments).
    support_bodies: Vec<SupportBody>,
    /// Each support body's velocity (linear, angular) as the last write-back left it.
    support_memory: Vec<(RigidBodyHandle, [f64; 3], [f64; 3])>,
    /// Particles removed from the world ([`OwnPairs::retire`]).
    retired: Vec<bool>,
    walls: Vec<WallContact>,
    walls_previous: Vec<WallContact>,
    /// The settings asked for, and those of the present step (the defaults while
    /// settling, see [`OwnPairs::set_settling`]).
    configured: OwnPairSettings,
    settings: OwnPairSettings,
    settling: bool,
}

/// What the last [`OwnPairs::apply`] found, for tests and diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairStats {
    /// Pairs within the margin.
    pub pairs: usize,
    /// Pairs overlapping at the start of the step.
    pub touching: usize,
    /// Mean overlap of the overlapping pairs, m.
    pub mean_overlap_m: f64,
    /// Largest overlap, m.
    pub max_overlap_m: f64,
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn axpy(y: &mut [f64; 3], a: f64, x: [f64; 3]) {
    y[0] += a * x[0];
    y[1] += a * x[1];
    y[2] += a * x[2];
}

/// One friction update of a contact with normal `n`: the accumulated tangential
/// impulse `p_t` minus `m_t` times the relative velocity's tangential part `v - (v·n) n`,
/// projected back onto the Coulomb disc of radius `limit`; returns the new impulse and
/// its change.
fn coulomb(p_t: [f64; 3], m_t: f64, v: [f64; 3], n: [f64; 3], limit: f64) -> ([f64; 3], [f64; 3]) {
    let vt = tangential(v, n);
    let mut pt = [
        p_t[0] - m_t * vt[0],
        p_t[1] - m_t * vt[1],
        p_t[2] - m_t * vt[2],
    ];
    let len = dot(pt, pt).sqrt();
    if len > limit {
        pt = if len > 0.0 {
            scaled(limit / len, pt)
        } else {
            [0.0; 3]
        };
    }
    (pt, [pt[0] - p_t[0], pt[1] - p_t[1], pt[2] - p_t[2]])
}

/// The part of `v` in the plane normal to the unit vector `n` (a warm start's tangential
/// impulse carried onto this step's tangent plane).
fn tangential(v: [f64; 3], n: [f64; 3]) -> [f64; 3] {
    let along = dot(v, n);
    [
        v[0] - along * n[0],
        v[1] - along * n[1],
        v[2] - along * n[2],
    ]
}

/// The impulse of a contact: `p_n` along its normal `n` plus its tangential `p_t`.
fn contact_impulse(p_n: f64, n: [f64; 3], p_t: [f64; 3]) -> [f64; 3] {
    [
        p_n * n[0] + p_t[0],
        p_n * n[1] + p_t[1],
        p_n * n[2] + p_t[2],
    ]
}

/// Keep the two largest values seen in `top` (largest first) as `x` comes.
fn keep_two_largest(top: &mut [f64; 2], x: f64) {
    if x > top[0] {
        *top = [x, top[0]];
    } else if x > top[1] {
        top[1] = x;
    }
}

fn scaled(a: f64, x: [f64; 3]) -> [f64; 3] {
    [a * x[0], a * x[1], a * x[2]]
}

impl OwnPairs {
    /// The pair solver of `bed` in `world`; without `supports` gives the particles'
    /// colliders [`particle_groups`], so rapier stops making particle–particle
    /// contacts. `supports`: the tray's deck and walls as planes, which then become the
    /// particles' only deck and wall contacts, solved in the same sweeps as the pairs
    /// with friction in the relaxation only; the particles' colliders are then taken
    /// out of `world` (their mass properties set on the bodies instead), so rapier
    /// neither makes their contacts nor keeps them in its broad phase, and
    /// `bed.colliders` no longer name colliders of `world`. With `supports` rapier then
    /// steps the particles in one substep without CCD, and each rapier step should be
    /// followed by [`OwnPairs::after_step`], which takes back the velocity that carried
    /// the push-out through rapier's integration (without it the bodies' velocities
    /// carry it until the next [`apply`](Self::apply), which takes it back then).
    pub fn new(world: &mut PhysicsWorld, bed: &ParticleBed, supports: Option<Supports>) -> Self {
        Self::build(world, bed, supports, None)
    }

    fn build(
        world: &mut PhysicsWorld,
        bed: &ParticleBed,
        supports: Option<Supports>,
        boxes: Option<BoxSupports>,
    ) -> Self {
        let n = bed.len();
        let take_out = supports.is_some() || boxes.is_some();
        // With the planes rapier has nothing left to solve for the particles, but its
        // substeps still integrate every body, twice per step at the default: rapier
        // steps them once and the write-back adds what the substeps' finer gravity ramp
        // would have moved them by (0.93-0.97x the CPU per particle-step at 12 800,
        // docs/dem.md "Fewer passes"). A world with other dynamic bodies keeps its
        // substeps.
        // Nor has its continuous collision detection anything to sweep (the particles
        // have no collider), but it measures every dynamic body's motion after the solve
        // unless it is off.
        // On the panel deck rapier keeps its substeps for the panel's joints, and no
        // body there uses CCD either.
        let ip = &mut world.integration_parameters;
        if take_out {
            ip.max_ccd_substeps = 0;
        }
        let gravity_substeps = if supports.is_some() {
            std::mem::replace(&mut ip.num_solver_iterations, 1).max(1)
        } else {
            1
        };
        let mut radius = Vec::with_capacity(n);
        let mut inv_mass = Vec::with_capacity(n);
        let mut inv_inertia = Vec::with_capacity(n);
        for (k, (&b, &c)) in bed.bodies.iter().zip(&bed.colliders).enumerate() {
            let r = bed.spawned[k].radius_m;
            if take_out {
                let props = MassProperties::from_ball(world.colliders[c].density(), r);
                world.bodies[b].set_additional_mass_properties(props, true);
                world.remove_collider(c);
            } else {
                world.colliders[c].set_collision_groups(particle_groups());
            }
            let m = world.bodies[b].mass();
            radius.push(r);
            inv_mass.push(1.0 / m);
            inv_inertia.push(1.0 / (0.4 * m * r * r));
        }
        let wake = bed.bodies.iter().any(|&b| {
            let a = world.bodies[b].activation();
            a.sleeping || a.normalized_linear_threshold >= 0.0 || a.angular_threshold >= 0.0
        });
        let rules = if supports.is_some() {
            Rules::RAPIER
        } else {
            Rules::PANEL_DECK
        };
        let t = &bed.table;
        let p = MaterialTag::Particle;
        Self {
            bodies: bed.bodies.clone(),
            max_radius: radius.iter().copied().fold(0.0, f64::max),
            inv_mass,
            inv_inertia,
            pos: vec![[0.0; 3]; n],
            vel: vec![[0.0; 3]; n],
            ang: vec![[0.0; 3]; n],
            vel0: vec![[0.0; 3]; n],
            ang0: vec![[0.0; 3]; n],
            shift: vec![[0.0; 3]; n],
            cell_of: vec![0; n],
            cell_start: Vec::new(),
            in_cell: vec![0; n],
            scratch: Vec::new(),
            anchor: vec![[0.0; 3]; n],
            travel: vec![0.0; n],
            fastest: [0.0; 2],
            built: false,
            built_skin: 0.0,
            skin: PAIR_SKIN_RADII * radius.iter().copied().fold(f64::INFINITY, f64::min),
            pairs: Vec::new(),
            previous: Vec::new(),
            active: Vec::new(),
            act: Vec::new(),
            radius,
            friction: t.friction_of(p, p),
            restitution: t.restitution_of(p, p),
            supports,
            boxes,
            near: Vec::new(),
            rules,
            wake,
            gravity_substeps,
            carry: if rules.carry {
                vec![[0.0; 3]; n]
            } else {
                Vec::new()
            },
            support_bodies: Vec::new(),
            support_memory: Vec::new(),
            retired: vec![false; n],
            walls: Vec::new(),
            walls_previous: Vec::new(),
            configured: OwnPairSettings::default(),
            settings: OwnPairSettings::default(),
            settling: false,
        }
    }

    /// The pair solver of `bed` on the panel deck (the loaded machine, the
    /// identification rig): the particles lean on every other collider of `world` their
    /// colliders would touch — the panel segments' apertured plates, the baffles and the
    /// end walls, cuboids and compounds of cuboids ([`BoxSupports`]) — solved in the
    /// same sweeps as the pairs, at the colliders' present poses. The particles'
    /// colliders then leave `world` (their mass set on the bodies), so rapier makes no
    /// particle contact at all; `bed.colliders` no longer name colliders of `world`.
    /// The supports' impulses stay in the particles, with Coulomb friction and
    /// restitution like the pairs. A dynamic support (a panel segment) is a free body
    /// in the solve that takes the reactions, its velocity predicted with the change
    /// its joints and gravity gave it over the last step; rapier keeps its substeps for
    /// the panel's joints. Fails on a support of another shape.
    pub fn on_panel_deck(world: &mut PhysicsWorld, bed: &ParticleBed) -> Result<Self, DemError> {
        let groups = bed
            .colliders
            .first()
            .and_then(|c| world.colliders.get(*c))
            .map_or_else(InteractionGroups::all, |c| c.collision_groups());
        let boxes = BoxSupports::from_world(world, &bed.colliders, groups, &bed.table)?;
        Ok(Self::build(world, bed, None, Some(boxes)))
    }

    /// Forget particle `k`, removed from the world (passed or lost): it takes part in
    /// no pair from the next [`apply`](Self::apply) on, which rebuilds the pair list.
    pub fn retire(&mut self, k: usize) {
        if let Some(r) = self.retired.get_mut(k)
            && !*r
        {
            *r = true;
            self.built = false;
        }
    }

    /// The same solver stepping with `settings` (substeps and iterations per substep).
    pub fn with_settings(mut self, settings: OwnPairSettings) -> Self {
        self.configured = settings;
        self
    }

    /// While `settling`, solve with [`OwnPairSettings::SINGLE`] (one solve of four
    /// iterations) whatever was configured: at the settling's
    /// coarse step (1e-3 s) two substeps of one iteration leave a small sphere wedged
    /// in a corner of the walls millimetres deep in its neighbour, which the run does
    /// not free (docs/dem.md).
    pub fn set_settling(&mut self, settling: bool) {
        self.settling = settling;
    }

    /// Solve the particle pairs of the coming step of `world` (its `dt`, gravity and
    /// contact softness) and write the velocity changes into the bodies. Call it right
    /// before rapier's step. With [`Supports`] and the `deck`'s motion the deck and
    /// walls are solved in the same sweeps (same soft normal constraint, Coulomb
    /// friction with the table's coefficients in the relaxation, restitution,
    /// warm-started), and their impulses reach the bodies with the pairs': rapier makes
    /// no particle contact then.
    pub fn apply(&mut self, world: &mut PhysicsWorld, deck: Option<DeckMotion>) {
        let n = self.bodies.len();
        if n == 0 {
            return;
        }
        self.settings = if self.settling {
            OwnPairSettings::SINGLE
        } else {
            self.configured
        };
        let ip = world.integration_parameters;
        let dt = ip.dt;
        let substeps = self.settings.substeps.max(1);
        let h = dt / substeps as f64;
        let g = [world.gravity.x, world.gravity.y, world.gravity.z];
        let g_len = dot(g, g).sqrt();
        // The two largest of (displacement since the last rebuild + travel in the
        // coming step), m.
        let mut top = [0.0f64; 2];
        // The two largest travels alone.
        let mut fastest = [0.0f64; 2];
        for k in 0..n {
            if self.retired[k] {
                continue;
            }
            let b = &world.bodies[self.bodies[k]];
            let (p, mut v, w) = (b.translation(), b.linvel(), b.angvel());
            // A carry not taken back (no `after_step` since the last step) is still in
            // the body's velocity.
            if let Some(c) = self.carry.get_mut(k)
                && *c != [0.0; 3]
            {
                v -= Vector::new(c[0], c[1], c[2]);
                *c = [0.0; 3];
            }
            self.pos[k] = [p.x, p.y, p.z];
            self.vel0[k] = [v.x, v.y, v.z];
            self.ang0[k] = [w.x, w.y, w.z];
            self.vel[k] = [v.x + g[0] * h, v.y + g[1] * h, v.z + g[2] * h];
            self.ang[k] = self.ang0[k];
            // A bound of how far the particle goes in the step (gravity alone).
            let travel = (dot(self.vel0[k], self.vel0[k]).sqrt() + g_len * dt) * dt;
            self.travel[k] = travel;
            let d = [
                self.pos[k][0] - self.anchor[k][0],
                self.pos[k][1] - self.anchor[k][1],
                self.pos[k][2] - self.anchor[k][2],
            ];
            keep_two_largest(&mut top, dot(d, d).sqrt() + travel);
            keep_two_largest(&mut fastest, travel);
        }
        self.fastest = fastest;
        // A contact takes part in the step within rapier's prediction distance, as
        // rapier's narrow phase gives it (a faster pair is met a step later,
        // overlapping by what it closed beyond it), or, on the panel deck, within that
        // plus what its two bodies can travel in the step (the tray's bed came out a
        // little livelier than with rapier's pairs with it, docs/dem.md). The list
        // holds every pair within the skin of its last rebuild, so it is rebuilt once
        // a pair may have closed the skin since, less what it may close in this step:
        // at most the two largest displacements and travels together. (The fastest
        // particle's travel for every pair, as first built, made every pair of the
        // loaded machine's bed take part and its list rebuilt every step once the
        // panel threw one sphere at 9 m/s, docs/dem.md "The panel deck's supports".)
        let pd = ip.prediction_distance();
        if !self.built || pd + top[0] + top[1] > self.built_skin {
            self.built_skin = self.skin.max(2.0 * (pd + fastest[0] + fastest[1]));
            self.rebuild(self.built_skin);
        }
        let per_pair = self.rules.reach_with_travel;
        self.prepare(pd, per_pair, dt);
        if self.boxes.is_some() {
            self.prepare_boxes(world, pd, dt);
        } else {
            self.prepare_walls(pd, dt, deck);
        }
        let biased = Softness {
            h,
            erp_inv_dt: ip.contact_softness.erp_inv_dt(h),
            cfm: ip.contact_softness.cfm_factor(h),
            max_corr: ip.max_corrective_velocity(),
            friction: self.rules.friction_in_bias,
        };
        let relax = Softness {
            h,
            erp_inv_dt: 0.0,
            cfm: 1.0,
            max_corr: 0.0,
            friction: true,
        };
        for s in 0..substeps {
            if s > 0 {
                // The next substep: gravity's share, then last substep's impulses as
                // the warm start (rapier's substep: velocity increment, update, warm
                // start, solve).
                for k in 0..n {
                    axpy(&mut self.vel[k], h, g);
                }
                self.warm_start();
            }
            for _ in 0..self.settings.iterations {
                for a in 0..self.act.len() {
                    self.solve_pair(a, &biased);
                }
                for c in 0..self.walls.len() {
                    self.solve_wall(c, &biased);
                }
            }
            // What the push-out moves the particles by (the velocity of the biased
            // solve), before the unbiased relaxation takes the push-out velocity off
            // again (rapier's substep: solve, integrate, relax). Over several substeps
            // the sum of the substeps' biased velocities, gravity's ramp taken out
            // (rapier integrates gravity itself).
            if substeps == 1 {
                self.shift.copy_from_slice(&self.vel);
            } else {
                let ramp = h * (substeps - s - 1) as f64;
                for k in 0..n {
                    for a in 0..3 {
                        let v = self.vel[k][a] + g[a] * ramp;
                        self.shift[k][a] = if s == 0 { v } else { self.shift[k][a] + v };
                    }
                }
                // Integrate the compact positions with the biased velocities and
                // re-linearise the pairs and planes there: the relaxation and the next
                // substep see the moved particles.
                for k in 0..n {
                    let v = self.vel[k];
                    axpy(&mut self.pos[k], h, v);
                }
                let top = deck.map(|d| d.top_y_m + d.speed_m_s * h * (s + 1) as f64);
                self.relinearise(top, h * (s + 1) as f64);
            }
            for _ in 0..PAIR_RELAXATIONS {
                for a in 0..self.act.len() {
                    self.solve_pair(a, &relax);
                }
                for c in 0..self.walls.len() {
                    self.solve_wall(c, &relax);
                }
            }
            for pr in &mut self.act {
                pr.p_sum = if s == 0 { pr.p_n } else { pr.p_sum + pr.p_n };
            }
            for w in &mut self.walls {
                w.p_sum = if s == 0 { w.p_n } else { w.p_sum + w.p_n };
            }
        }
        for a in 0..self.act.len() {
            self.solve_restitution(a);
        }
        for c in 0..self.walls.len() {
            self.solve_wall_restitution(c);
        }
        // The active pairs' impulses back into the list (the next step's warm start;
        // the rest of a record the next step computes again).
        for (pr, &c) in self.act.iter().zip(&self.active) {
            let q = &mut self.pairs[c as usize];
            (q.p_n, q.p_t, q.p_sum) = (pr.p_n, pr.p_t, pr.p_sum);
        }
        // The reactions on the dynamic supports (panel segments): their velocity
        // changes in the solve.
        self.support_memory.clear();
        for sb in &self.support_bodies {
            let b = &mut world.bodies[sb.handle];
            let (v, w) = (b.linvel(), b.angvel());
            let dv = [0, 1, 2].map(|a| sb.v[a] - sb.v0[a]);
            let dw = [0, 1, 2].map(|a| sb.w[a] - sb.w0[a]);
            let (v, w) = (
                [v.x + dv[0], v.y + dv[1], v.z + dv[2]],
                [w.x + dw[0], w.y + dw[1], w.z + dw[2]],
            );
            self.support_memory.push((sb.handle, v, w));
            b.set_linvel(Vector::new(v[0], v[1], v[2]), true);
            b.set_angvel(Vector::new(w[0], w[1], w[2]), true);
        }
        let ns = substeps as f64;
        // The tray carries the push-out through rapier's integration (see `carry`),
        // and rapier steps its particles in one substep where its S substeps would
        // have moved a body by v dt + g dt² (S + 1) / (2 S) (each adds g h, then moves
        // by the velocity for h), one by v dt + g dt²: the carry makes up the
        // difference. Elsewhere rapier keeps its substeps and there is none.
        let carrying = !self.carry.is_empty();
        let max_speed = ip.max_linear_velocity();
        let ramp = if carrying {
            let s_g = self.gravity_substeps as f64;
            [0, 1, 2].map(|a| -g[a] * dt * dt * (s_g - 1.0) / (2.0 * s_g))
        } else {
            [0.0; 3]
        };
        for k in 0..n {
            if self.retired[k] {
                continue;
            }
            let dv = [
                self.vel[k][0] - g[0] * dt - self.vel0[k][0],
                self.vel[k][1] - g[1] * dt - self.vel0[k][1],
                self.vel[k][2] - g[2] * dt - self.vel0[k][2],
            ];
            // A particle no contact touched is left to rapier, unless it carries.
            if !carrying && dv == [0.0; 3] && self.ang[k] == self.ang0[k] {
                continue;
            }
            let b = &mut world.bodies[self.bodies[k]];
            let (v, w) = (self.vel0[k], self.ang[k]);
            let dx = if substeps == 1 {
                [
                    (self.shift[k][0] - self.vel[k][0]) * h + ramp[0],
                    (self.shift[k][1] - self.vel[k][1]) * h + ramp[1],
                    (self.shift[k][2] - self.vel[k][2]) * h + ramp[2],
                ]
            } else {
                [
                    (self.shift[k][0] - ns * self.vel[k][0]) * h + ramp[0],
                    (self.shift[k][1] - ns * self.vel[k][1]) * h + ramp[1],
                    (self.shift[k][2] - ns * self.vel[k][2]) * h + ramp[2],
                ]
            };
            if carrying {
                let c = [dx[0] / dt, dx[1] / dt, dx[2] / dt];
                let v = [
                    v[0] + dv[0] + c[0],
                    v[1] + dv[1] + c[1],
                    v[2] + dv[2] + c[2],
                ];
                // Rapier caps a body's speed in its step: a carry that would cross the
                // cap would move the particle short of its shift and then be taken
                // back whole (a 3 200-particle bed crushed on the 150 mm panel pushed
                // spheres out by up to 11 mm in a step, carried at 28 m/s, and the run
                // blew up). Such a particle takes its shift as a translation.
                if dot(v, v) <= max_speed * max_speed {
                    self.carry[k] = c;
                    b.set_linvel(Vector::new(v[0], v[1], v[2]), self.wake);
                    b.set_angvel(Vector::new(w[0], w[1], w[2]), self.wake);
                    continue;
                }
            }
            if dx != [0.0; 3] {
                let p = b.translation();
                b.set_translation(
                    Vector::new(p.x + dx[0], p.y + dx[1], p.z + dx[2]),
                    self.wake,
                );
            }
            b.set_linvel(
                Vector::new(v[0] + dv[0], v[1] + dv[1], v[2] + dv[2]),
                self.wake,
            );
            b.set_angvel(Vector::new(w[0], w[1], w[2]), self.wake);
        }
    }

    /// Right after rapier's step: take off the velocity that carried the push-out shift
    /// and the gravity ramp through rapier's integration (the tray), and give `each`
    /// particle's index and centre (m). Setting the shift as a translation instead
    /// made rapier update the body's world mass properties twice more per step and
    /// mark its pose changed: 0.91-0.96x the CPU per particle-step at 800 and 3 200
    /// (docs/dem.md, "Fewer passes").
    pub fn after_step(&mut self, world: &mut PhysicsWorld, mut each: impl FnMut(usize, [f64; 3])) {
        for (k, &h) in self.bodies.iter().enumerate() {
            if self.retired[k] {
                continue;
            }
            let b = &mut world.bodies[h];
            if let Some(c) = self.carry.get_mut(k)
                && *c != [0.0; 3]
            {
                let v = b.linvel();
                b.set_linvel(Vector::new(v.x - c[0], v.y - c[1], v.z - c[2]), self.wake);
                *c = [0.0; 3];
            }
            let p = b.translation();
            each(k, [p.x, p.y, p.z]);
        }
    }

    /// The active pairs' and the planes' gaps at the present compact positions (the
    /// deck's top face at `deck_top`, a rapier contact's support moved with its
    /// velocity for `elapsed` seconds), along the step's normals.
    fn relinearise(&mut self, deck_top: Option<f64>, elapsed: f64) {
        for a in 0..self.act.len() {
            let (i, j) = (self.act[a].i as usize, self.act[a].j as usize);
            let d = [
                self.pos[j][0] - self.pos[i][0],
                self.pos[j][1] - self.pos[i][1],
                self.pos[j][2] - self.pos[i][2],
            ];
            // The normal stays the step's (as rapier's does over its substeps): the gap
            // is the separation along it.
            let pr = &mut self.act[a];
            pr.gap = dot(d, pr.n) - self.radius[i] - self.radius[j];
        }
        if self.boxes.is_some() {
            for c in 0..self.walls.len() {
                let w = self.walls[c];
                let k = w.k as usize;
                let d = [0, 1, 2].map(|a| self.pos[k][a] - w.q[a] - w.wall_v[a] * elapsed);
                self.walls[c].gap = dot(d, w.n) - self.radius[k];
            }
            return;
        }
        let Some(s) = self.supports else {
            return;
        };
        for c in 0..self.walls.len() {
            let w = self.walls[c];
            let k = w.k as usize;
            let p = self.pos[k];
            let centre_gap = match w.side {
                0 => p[1] - deck_top.unwrap_or(p[1]),
                1 => p[2] + s.half_width_m,
                2 => s.half_width_m - p[2],
                3 => p[0] + s.half_length_m,
                _ => s.half_length_m - p[0],
            };
            self.walls[c].gap = centre_gap - self.radius[k];
        }
    }

    /// Apply the active pairs' and the planes' impulses again (the warm start of a
    /// substep after the first).
    fn warm_start(&mut self) {
        for a in 0..self.act.len() {
            let pr = self.act[a];
            let p = contact_impulse(pr.p_n, pr.n, pr.p_t);
            if p != [0.0; 3] {
                self.push(a, p);
            }
        }
        for c in 0..self.walls.len() {
            let w = self.walls[c];
            let p = contact_impulse(w.p_n, w.n, w.p_t);
            if p != [0.0; 3] {
                self.push_wall(c, p);
            }
        }
    }

    /// Pairs of the last [`apply`](Self::apply) and their overlaps at its start.
    pub fn stats(&self) -> PairStats {
        let mut s = PairStats {
            pairs: self.active.len(),
            ..PairStats::default()
        };
        let mut sum = 0.0;
        for p in &self.act {
            if p.gap < 0.0 {
                s.touching += 1;
                sum -= p.gap;
                s.max_overlap_m = s.max_overlap_m.max(-p.gap);
            }
        }
        if s.touching > 0 {
            s.mean_overlap_m = sum / s.touching as f64;
        }
        s
    }

    /// Rebuild the pair list: every pair whose gap is below `skin`, sorted by `(i, j)`,
    /// keeping the impulses of the pairs already listed.
    fn rebuild(&mut self, skin: f64) {
        self.built = true;
        self.anchor.copy_from_slice(&self.pos);
        let n = self.pos.len();
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for (p, _) in self.pos.iter().zip(&self.retired).filter(|(_, r)| !**r) {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        // Any two particles within the skin are in the same or neighbouring cells;
        // cells are grown until the grid has at most ~8 cells per particle (clamping to
        // the grid keeps that true for a particle far from the bed).
        let mut cell = 2.0 * self.max_radius + skin;
        let budget = 8 * n + 64;
        let dims = loop {
            let d = [0, 1, 2].map(|a| (((hi[a] - lo[a]) / cell).floor() as usize + 1).max(1));
            if d[0].saturating_mul(d[1]).saturating_mul(d[2]) <= budget {
                break d;
            }
            cell *= 1.5;
        };
        let cell_index = |p: [f64; 3]| -> [usize; 3] {
            [0, 1, 2].map(|a| (((p[a] - lo[a]) / cell) as usize).min(dims[a] - 1))
        };
        let cells = dims[0] * dims[1] * dims[2];
        self.cell_start.clear();
        self.cell_start.resize(cells + 1, 0);
        for k in 0..n {
            if self.retired[k] {
                continue;
            }
            let c = cell_index(self.pos[k]);
            let id = (c[2] * dims[1] + c[1]) * dims[0] + c[0];
            self.cell_of[k] = id as u32;
            self.cell_start[id + 1] += 1;
        }
        for c in 0..cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        // Fill each cell in index order (a cursor per cell).
        let mut cursor = std::mem::take(&mut self.scratch);
        cursor.clear();
        cursor.extend_from_slice(&self.cell_start[..cells]);
        for k in 0..n {
            if self.retired[k] {
                continue;
            }
            let c = self.cell_of[k] as usize;
            self.in_cell[cursor[c] as usize] = k as u32;
            cursor[c] += 1;
        }
        let mut found = cursor;
        std::mem::swap(&mut self.pairs, &mut self.previous);
        self.pairs.clear();
        let mut old = 0;
        for i in 0..n {
            if self.retired[i] {
                continue;
            }
            found.clear();
            let ci = cell_index(self.pos[i]);
            let range = |a: usize| ci[a].saturating_sub(1)..=(ci[a] + 1).min(dims[a] - 1);
            for z in range(2) {
                for y in range(1) {
                    let row = (z * dims[1] + y) * dims[0];
                    let xs = range(0);
                    let (a, b) = (
                        self.cell_start[row + xs.start()] as usize,
                        self.cell_start[row + xs.end() + 1] as usize,
                    );
                    for &j in &self.in_cell[a..b] {
                        let ju = j as usize;
                        if ju > i {
                            let d = [
                                self.pos[ju][0] - self.pos[i][0],
                                self.pos[ju][1] - self.pos[i][1],
                                self.pos[ju][2] - self.pos[i][2],
                            ];
                            let reach = self.radius[i] + self.radius[ju] + skin;
                            if dot(d, d) < reach * reach {
                                found.push(j);
                            }
                        }
                    }
                }
            }
            found.sort_unstable();
            for &j in &found {
                let key = (i as u32, j);
                while old < self.previous.len()
                    && (self.previous[old].i, self.previous[old].j) < key
                {
                    old += 1;
                }
                let (p_n, p_t, p_sum) = match self.previous.get(old) {
                    Some(q) if (q.i, q.j) == key => (q.p_n, q.p_t, q.p_sum),
                    _ => (0.0, [0.0; 3], 0.0),
                };
                let (ri, rj) = (self.radius[i], self.radius[j as usize]);
                let imsum = self.inv_mass[i] + self.inv_mass[j as usize];
                let im_t =
                    imsum + ri * ri * self.inv_inertia[i] + rj * rj * self.inv_inertia[j as usize];
                self.pairs.push(Pair {
                    i: i as u32,
                    j,
                    n: [0.0; 3],
                    gap: 0.0,
                    m_n: 1.0 / imsum,
                    m_t: 1.0 / im_t,
                    p_n,
                    p_t,
                    seed: 0.0,
                    p_sum,
                });
            }
        }
        self.scratch = found;
    }

    /// This step's geometry of every listed pair; the pairs within `reach` (plus, with
    /// `per_pair`, what the two particles may travel in the step) become the active
    /// ones, warm-started with last step's impulses (the tangential one projected onto
    /// the new tangent plane); the others forget theirs.
    fn prepare(&mut self, reach: f64, per_pair: bool, h: f64) {
        let bounce_reach = self.bounce_reach(h);
        let substeps = self.settings.substeps.max(1);
        self.active.clear();
        self.act.clear();
        for c in 0..self.pairs.len() {
            let (i, j) = (self.pairs[c].i as usize, self.pairs[c].j as usize);
            let d = [
                self.pos[j][0] - self.pos[i][0],
                self.pos[j][1] - self.pos[i][1],
                self.pos[j][2] - self.pos[i][2],
            ];
            let dist = dot(d, d).sqrt();
            let gap = dist - self.radius[i] - self.radius[j];
            let reach = if per_pair {
                reach + self.travel[i] + self.travel[j]
            } else {
                reach
            };
            let pr = &mut self.pairs[c];
            if gap >= reach || dist <= 0.0 {
                pr.p_n = 0.0;
                pr.p_t = [0.0; 3];
                pr.p_sum = 0.0;
                continue;
            }
            let nrm = scaled(1.0 / dist, d);
            pr.n = nrm;
            pr.gap = gap;
            // Restitution: a pair that took no impulse last step is new; it bounces
            // if it approaches fast enough to touch within the step.
            let vn0 = dot(
                [
                    self.vel[j][0] - self.vel[i][0],
                    self.vel[j][1] - self.vel[i][1],
                    self.vel[j][2] - self.vel[i][2],
                ],
                nrm,
            );
            // With substeps "no impulse" is over the whole last step (rapier's rule: a
            // contact is new if it bore no load), not its last substep's impulse.
            let unloaded = if substeps == 1 {
                pr.p_n == 0.0
            } else {
                pr.p_sum == 0.0
            };
            pr.seed = if unloaded && vn0 < 0.0 && gap + vn0 * bounce_reach < 0.0 {
                self.restitution * vn0
            } else {
                0.0
            };
            pr.p_t = tangential(pr.p_t, nrm);
            let (pn, pt) = (pr.p_n, pr.p_t);
            let copy = *pr;
            self.active.push(c as u32);
            self.act.push(copy);
            let p = contact_impulse(pn, nrm, pt);
            if p != [0.0; 3] {
                self.push(self.act.len() - 1, p);
            }
        }
    }

    /// This step's particle–plane contacts within `reach`, warm-started from the
    /// previous step's.
    fn prepare_walls(&mut self, reach: f64, dt: f64, deck: Option<DeckMotion>) {
        std::mem::swap(&mut self.walls, &mut self.walls_previous);
        self.walls.clear();
        let (Some(s), Some(d)) = (self.supports, deck) else {
            return;
        };
        let mut old = 0;
        for k in 0..self.pos.len() {
            if self.retired[k] {
                continue;
            }
            let (p, r) = (self.pos[k], self.radius[k]);
            let f = s.friction;
            let planes: [(u8, [f64; 3], f64, f64); 5] = [
                (0, [0.0, 1.0, 0.0], p[1] - d.top_y_m, f[0]),
                (1, [0.0, 0.0, 1.0], p[2] + s.half_width_m, f[1]),
                (2, [0.0, 0.0, -1.0], s.half_width_m - p[2], f[1]),
                (3, [1.0, 0.0, 0.0], p[0] + s.half_length_m, f[2]),
                (4, [-1.0, 0.0, 0.0], s.half_length_m - p[0], f[2]),
            ];
            let wall_v = [0.0, d.speed_m_s, 0.0];
            for (side, n, centre_gap, mu) in planes {
                let gap = centre_gap - r;
                // Only a particle whose centre is on the inner side (not one that left
                // the tray) leans on a plane.
                if gap >= reach || centre_gap <= 0.0 {
                    continue;
                }
                let key = (k as u32, side);
                while old < self.walls_previous.len()
                    && (self.walls_previous[old].k, self.walls_previous[old].side) < key
                {
                    old += 1;
                }
                let (p_n, p_t, p_sum) = match self.walls_previous.get(old) {
                    Some(q) if (q.k, q.side) == key => (q.p_n, tangential(q.p_t, n), q.p_sum),
                    _ => (0.0, [0.0; 3], 0.0),
                };
                self.walls.push(WallContact {
                    k: k as u32,
                    side,
                    key: 0,
                    q: [0.0; 3],
                    n,
                    gap,
                    wall_v,
                    mu,
                    p_n,
                    p_t,
                    sb: NO_BODY,
                    seed: 0.0,
                    p_sum,
                    m_n: 0.0,
                    m_t: 0.0,
                });
                let c = self.walls.len() - 1;
                self.wall_seed(c, dt);
                let imp = contact_impulse(p_n, n, p_t);
                if imp != [0.0; 3] {
                    self.push_wall(c, imp);
                }
            }
        }
    }

    /// This step's supports from the panel deck's cuboids (see
    /// [`OwnPairs::on_panel_deck`]) within `reach` plus what the particle and the
    /// cuboid may travel in the step, warm-started from the previous
    /// step's by (particle, collider, piece).
    fn prepare_boxes(&mut self, world: &PhysicsWorld, reach: f64, dt: f64) {
        std::mem::swap(&mut self.walls, &mut self.walls_previous);
        self.walls.clear();
        self.support_bodies.clear();
        let Some(mut boxes) = self.boxes.take() else {
            return;
        };
        boxes.update(world, dt);
        let mut near = std::mem::take(&mut self.near);
        let mut old = 0;
        // A support contact takes part within twice the fastest particle's travel in
        // the step (the old reach of every contact): within each particle's own travel
        // only, spheres kicked by the bed faster than they started escaped at the corner
        // of the end wall and a baffle of the 12 800-particle machine (docs/dem.md).
        let reach = reach + 2.0 * self.fastest[0];
        boxes.index(self.max_radius + reach);
        for k in 0..self.pos.len() {
            if self.retired[k] {
                continue;
            }
            let (p, r) = (self.pos[k], self.radius[k]);
            near.clear();
            boxes.near(p, r + reach, |c| near.push(c));
            for c in &near {
                let body = c.body.and_then(|b| world.bodies.get(b).map(|rb| (b, rb)));
                let sb = match body {
                    Some((h, b)) if b.is_dynamic() => self.support_body(h, b),
                    _ => NO_BODY,
                };
                let wall_v = if sb == NO_BODY {
                    let v = body.map_or(Vector::ZERO, |(_, b)| {
                        b.velocity_at_point(Vector::new(c.q[0], c.q[1], c.q[2]))
                    });
                    [v.x, v.y, v.z]
                } else {
                    self.support_bodies[sb as usize].point_velocity(c.q)
                };
                let key = u64::from(c.collider) << 32 | u64::from(c.piece);
                let (mut p_n, mut p_t, mut p_sum) = (0.0, [0.0; 3], 0.0);
                while old < self.walls_previous.len()
                    && (self.walls_previous[old].k, self.walls_previous[old].key) < (k as u32, key)
                {
                    old += 1;
                }
                if let Some(q) = self.walls_previous.get(old)
                    && (q.k, q.key) == (k as u32, key)
                {
                    (p_n, p_t, p_sum) = (q.p_n, tangential(q.p_t, c.n), q.p_sum);
                }
                self.walls.push(WallContact {
                    k: k as u32,
                    side: BOX_CONTACT,
                    key,
                    q: c.q,
                    n: c.n,
                    gap: c.centre_gap - r,
                    wall_v,
                    mu: c.friction,
                    p_n,
                    p_t,
                    sb,
                    seed: 0.0,
                    p_sum,
                    m_n: 0.0,
                    m_t: 0.0,
                });
                let w = self.walls.len() - 1;
                let imp = contact_impulse(p_n, c.n, p_t);
                if imp != [0.0; 3] {
                    self.push_wall(w, imp);
                }
                self.wall_seed(w, dt);
            }
        }
        self.near = near;
        self.boxes = Some(boxes);
    }

    /// How far ahead, s, a contact new in a step of `dt` is tested for touching within
    /// the step (and so for its bounce): the step, and with substeps one substep more,
    /// since the last relaxation runs at the positions the last substep moved the
    /// particles to and already holds the gap the next substep would close. Without
    /// that a pair starting up to one substep further away took its first impulse in
    /// the step unseeded and never bounced (two spheres 0.25 mm apart at 1 m/s, two
    /// substeps of 1e-4 s: rebound 0 at any restitution).
    fn bounce_reach(&self, dt: f64) -> f64 {
        let substeps = self.settings.substeps.max(1);
        if substeps > 1 {
            dt + dt / substeps as f64
        } else {
            dt
        }
    }

    /// The restitution target of support contact `c`: a contact that bore no impulse
    /// over the last step and approaches fast enough to touch within `dt` bounces
    /// (rapier's rule, as for the pairs). Also keeps the contact's effective masses for
    /// the step's sweeps (its support's inertia, the contact point and the normal stay
    /// the step's).
    fn wall_seed(&mut self, c: usize, dt: f64) {
        let (m_n, m_t) = self.wall_masses(c);
        self.walls[c].m_n = m_n;
        self.walls[c].m_t = m_t;
        let w = self.walls[c];
        let k = w.k as usize;
        let v = [0, 1, 2].map(|a| self.vel[k][a] - w.wall_v[a]);
        let vn0 = dot(v, w.n);
        let ahead = self.bounce_reach(dt);
        self.walls[c].seed = if w.p_sum == 0.0 && vn0 < 0.0 && w.gap + vn0 * ahead < 0.0 {
            self.restitution * vn0
        } else {
            0.0
        };
    }

    /// Rapier's end-of-step restitution on support contact `c`.
    fn solve_wall_restitution(&mut self, c: usize) {
        let w = self.walls[c];
        if !(w.seed < 0.0 && w.p_sum > 0.0) {
            return;
        }
        let k = w.k as usize;
        let m = w.m_n;
        let sv = self.support_velocity(c);
        let vn = dot([0, 1, 2].map(|a| self.vel[k][a] - sv[a]), w.n);
        let p_n = (w.p_n - m * (vn + w.seed)).max(0.0);
        let dp = p_n - w.p_n;
        self.walls[c].p_n = p_n;
        self.walls[c].p_sum += dp;
        if dp != 0.0 {
            self.push_wall(c, scaled(dp, w.n));
        }
    }

    /// Apply the impulse `p` on the particle of plane contact `c`, and remember it.
    fn push_wall(&mut self, c: usize, p: [f64; 3]) {
        let w = self.walls[c];
        let k = w.k as usize;
        let dv = scaled(self.inv_mass[k], p);
        let dw = scaled(-self.radius[k] * self.inv_inertia[k], cross(w.n, p));
        for a in 0..3 {
            self.vel[k][a] += dv[a];
            self.ang[k][a] += dw[a];
        }
        if w.sb != NO_BODY {
            let sb = &mut self.support_bodies[w.sb as usize];
            let dw = sb.inv_inertia_times(cross(sb.arm(w.q), p));
            for a in 0..3 {
                sb.v[a] -= sb.inv_mass * p[a];
                sb.w[a] -= dw[a];
            }
        }
    }

    /// The index of dynamic body `handle` among the support bodies of the step (added
    /// with its present velocity and mass properties on first use).
    fn support_body(
        &mut self,
        handle: RigidBodyHandle,
        b: &rapier3d_f64::prelude::RigidBody,
    ) -> u32 {
        if let Some(i) = self.support_bodies.iter().position(|s| s.handle == handle) {
            return i as u32;
        }
        let mp = b.mass_properties();
        let ii = mp.effective_world_inv_inertia;
        let (v, w, c) = (b.linvel(), b.angvel(), mp.world_com);
        let (v, w) = ([v.x, v.y, v.z], [w.x, w.y, w.z]);
        // The velocity the body will have at the step's end without the particles: its
        // joints and gravity change it as over the last step (what rapier's step did to
        // it after the last write-back), as the particles' predicted velocities carry
        // gravity. Without that the light segment sinks under the bed in the solve and
        // rapier's joints lift it back into the bed afterwards.
        let (mut vp, mut wp) = (v, w);
        if let Some(m) = self.support_memory.iter().find(|m| m.0 == handle) {
            vp = [0, 1, 2].map(|a| v[a] + (v[a] - m.1[a]));
            wp = [0, 1, 2].map(|a| w[a] + (w[a] - m.2[a]));
        }
        let inv_mass = if b.mass() > 0.0 { 1.0 / b.mass() } else { 0.0 };
        self.support_bodies.push(SupportBody {
            handle,
            inv_mass,
            inv_inertia: [ii.m11, ii.m12, ii.m13, ii.m22, ii.m23, ii.m33],
            com: [c.x, c.y, c.z],
            v: vp,
            w: wp,
            v0: vp,
            w0: wp,
        });
        (self.support_bodies.len() - 1) as u32
    }

    /// Velocity of support contact `c`'s support at the contact.
    fn support_velocity(&self, c: usize) -> [f64; 3] {
        let w = &self.walls[c];
        if w.sb == NO_BODY {
            w.wall_v
        } else {
            self.support_bodies[w.sb as usize].point_velocity(w.q)
        }
    }

    /// Normal and tangential effective masses of support contact `c`.
    fn wall_masses(&self, c: usize) -> (f64, f64) {
        let w = &self.walls[c];
        let k = w.k as usize;
        let (im, im_t) = (
            self.inv_mass[k],
            self.inv_mass[k] + self.radius[k] * self.radius[k] * self.inv_inertia[k],
        );
        if w.sb == NO_BODY {
            return (1.0 / im, 1.0 / im_t);
        }
        let (sn, st) = self.support_bodies[w.sb as usize].inv_masses(w.q, w.n);
        (1.0 / (im + sn), 1.0 / (im_t + st))
    }

    /// One projected Gauss–Seidel update of plane contact `c`: normal, then friction.
    fn solve_wall(&mut self, c: usize, soft: &Softness) {
        let Softness {
            h,
            erp_inv_dt,
            cfm,
            max_corr,
            friction,
        } = *soft;
        let w = self.walls[c];
        let k = w.k as usize;
        let (m, m_t) = (w.m_n, w.m_t);
        let vrel = |s: &Self| {
            let spin = cross(s.ang[k], scaled(-s.radius[k], w.n));
            let sv = s.support_velocity(c);
            [
                s.vel[k][0] + spin[0] - sv[0],
                s.vel[k][1] + spin[1] - sv[1],
                s.vel[k][2] + spin[2] - sv[2],
            ]
        };
        let vn = dot(vrel(self), w.n);
        let rhs = w.gap.max(0.0) / h + (w.gap * erp_inv_dt).clamp(-max_corr, 0.0);
        let soft = if w.gap <= 0.0 { cfm } else { 1.0 };
        let p_n = soft * (w.p_n - m * (vn + rhs)).max(0.0);
        let dp = p_n - w.p_n;
        self.walls[c].p_n = p_n;
        if dp != 0.0 {
            self.push_wall(c, scaled(dp, w.n));
        }
        // As for a pair: no impulse, nothing for friction to do.
        if !friction || (p_n == 0.0 && w.p_t == [0.0; 3]) {
            return;
        }
        let (pt, dpt) = coulomb(w.p_t, m_t, vrel(self), w.n, w.mu * p_n);
        self.walls[c].p_t = pt;
        if dpt != [0.0; 3] {
            self.push_wall(c, dpt);
        }
    }

    /// Apply the impulse `p` (on `j`, minus on `i`) at the contact of active pair `c`.
    fn push(&mut self, c: usize, p: [f64; 3]) {
        let pr = self.act[c];
        let (i, j) = (pr.i as usize, pr.j as usize);
        axpy(&mut self.vel[j], self.inv_mass[j], p);
        axpy(&mut self.vel[i], -self.inv_mass[i], p);
        // Arms: r_i n from i's centre, −r_j n from j's.
        let tq = cross(pr.n, p);
        axpy(&mut self.ang[j], -self.radius[j] * self.inv_inertia[j], tq);
        axpy(&mut self.ang[i], -self.radius[i] * self.inv_inertia[i], tq);
    }

    /// Velocity of `j`'s contact point relative to `i`'s, active pair `c`.
    fn relative_velocity(&self, c: usize) -> [f64; 3] {
        let pr = &self.act[c];
        let (i, j) = (pr.i as usize, pr.j as usize);
        let wi = cross(self.ang[i], scaled(self.radius[i], pr.n));
        let wj = cross(self.ang[j], scaled(-self.radius[j], pr.n));
        [
            self.vel[j][0] + wj[0] - self.vel[i][0] - wi[0],
            self.vel[j][1] + wj[1] - self.vel[i][1] - wi[1],
            self.vel[j][2] + wj[2] - self.vel[i][2] - wi[2],
        ]
    }

    /// One projected Gauss–Seidel update of active pair `c`: normal, then friction.
    fn solve_pair(&mut self, c: usize, soft: &Softness) {
        let Softness {
            h,
            erp_inv_dt,
            cfm,
            max_corr,
            friction,
        } = *soft;
        let pr = self.act[c];
        // A pair apart that bore nothing (most pairs within reach: 1.2-1.8 per
        // particle, 0.02-0.3 touching, in the tray) stays at zero while it does not
        // approach faster than it closes its gap in the substep: `vn + gap / h >= 0`.
        // The spin adds nothing to `vn` (its arms are along the normal) but rounding,
        // far below `SPECULATIVE_MARGIN` at any speed below 1e8 m/s, so the linear
        // velocities decide it without the spin's cross products, as the full update
        // would (same bits).
        if pr.p_n == 0.0 && pr.p_t == [0.0; 3] && pr.gap > 0.0 {
            let (i, j) = (pr.i as usize, pr.j as usize);
            let (vi, vj) = (self.vel[i], self.vel[j]);
            let lin = dot([vj[0] - vi[0], vj[1] - vi[1], vj[2] - vi[2]], pr.n);
            if lin * h + pr.gap >= SPECULATIVE_MARGIN * h {
                return;
            }
        }
        let vrel = self.relative_velocity(c);
        let vn = dot(vrel, pr.n);
        let rhs = pr.gap.max(0.0) / h + (pr.gap * erp_inv_dt).clamp(-max_corr, 0.0);
        let soft = if pr.gap <= 0.0 { cfm } else { 1.0 };
        let p_n = soft * (pr.p_n - pr.m_n * (vn + rhs)).max(0.0);
        let dp = p_n - pr.p_n;
        self.act[c].p_n = p_n;
        if dp != 0.0 {
            self.push(c, scaled(dp, pr.n));
        }
        // No normal impulse and none tangential: the Coulomb disc is a point and the
        // friction update would leave the impulse at zero (most listed pairs within
        // reach are not touching: 83-94 % of friction updates in the tray and on the
        // panel deck, docs/dem.md).
        if !friction || (p_n == 0.0 && pr.p_t == [0.0; 3]) {
            return;
        }
        let vrel = self.relative_velocity(c);
        let (pt, dpt) = coulomb(pr.p_t, pr.m_t, vrel, pr.n, self.friction * p_n);
        self.act[c].p_t = pt;
        if dpt != [0.0; 3] {
            self.push(c, dpt);
        }
    }

    /// Rapier's end-of-step restitution: a pair new in the step that approached and
    /// took a normal impulse leaves at `e` times its approach speed (rigidly).
    fn solve_restitution(&mut self, c: usize) {
        let pr = self.act[c];
        if !(pr.seed < 0.0 && pr.p_sum > 0.0) {
            return;
        }
        let vn = dot(self.relative_velocity(c), pr.n);
        let p_n = (pr.p_n - pr.m_n * (vn + pr.seed)).max(0.0);
        let dp = p_n - pr.p_n;
        self.act[c].p_n = p_n;
        if self.settings.substeps > 1 {
            self.act[c].p_sum += dp;
        }
        if dp != 0.0 {
            self.push(c, scaled(dp, pr.n));
        }
    }
}
