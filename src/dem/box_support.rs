//! [`BoxSupports`]: the panel deck's supports — the panel segments' apertured plates
//! (compounds of cuboids, [`super::AperturePlate`]), the baffles and the end walls
//! (cuboids) — as [`super::OwnPairs`] solves them: every cuboid of every support
//! collider at its present pose, and the closest point of each to a sphere.
//!
//! A sphere of centre `p` against a cuboid: `p` in the cuboid's frame, clamped to its
//! half extents, is the closest point of the solid; outside, the contact normal runs
//! from it to `p`, and the gap is the distance less the radius. With `p` inside (a
//! sphere sunk past its centre) the normal is the nearest face's, the gap the depth to
//! it (negative) less the radius, as rapier's sphere–cuboid contact gives it. A sphere
//! meets each cuboid of a compound on its own, as rapier's contact manifolds do (one per
//! sub-shape): the pieces of an apertured plate do not overlap, so a sphere on a web
//! between two holes touches one piece, a sphere on a hole's edge up to three.

use rapier3d_f64::prelude::{ColliderHandle, PhysicsWorld, Pose, RigidBodyHandle, Vector};

use super::{DemError, MaterialTable, MaterialTag};

/// One support collider: its cuboids in the collider's frame.
#[derive(Debug, Clone)]
struct SupportCollider {
    handle: ColliderHandle,
    body: Option<RigidBodyHandle>,
    /// Pose in the collider's frame and half extents of each cuboid, m.
    pieces: Vec<(Pose, Vector)>,
    /// Friction of a particle on it (the bed's pairwise table).
    friction: f64,
}

/// A cuboid at its world pose in the present step.
#[derive(Debug, Clone, Copy)]
struct WorldBox {
    pose: Pose,
    half: Vector,
    lo: Vector,
    hi: Vector,
}

/// A sphere's contact with one cuboid of a support.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct BoxContact {
    /// The support collider's index (the order of [`BoxSupports::from_world`]).
    pub collider: u32,
    /// The cuboid's index within the collider.
    pub piece: u32,
    /// The body carrying the collider (none: fixed to the world).
    pub body: Option<RigidBodyHandle>,
    /// The closest point of the cuboid to the sphere's centre, m.
    pub q: [f64; 3],
    /// Unit normal out of the cuboid, towards the centre.
    pub n: [f64; 3],
    /// The centre's distance from the surface along `n`, m (negative: inside).
    pub centre_gap: f64,
    pub friction: f64,
}

/// The support colliders of a world, their cuboids posed once per step.
#[derive(Debug, Clone)]
pub(super) struct BoxSupports {
    colliders: Vec<SupportCollider>,
    boxes: Vec<WorldBox>,
    /// Per collider: its cuboids' range in `boxes` and their bounding box, grown (as
    /// each cuboid's) by `travel`.
    spans: Vec<(usize, usize, Vector, Vector)>,
    /// Per collider: how far its surface may move in the coming step, m.
    travel: Vec<f64>,
    /// The colliders by x for `near` ([`BoxSupports::index`]): per bin, in ascending
    /// order, those whose span widened by `bin_pad` reaches into it.
    bins: Vec<Vec<u32>>,
    /// Lower x of the first bin, m, and the bins per metre.
    bin_x0: f64,
    bin_per_m: f64,
    /// The widening the bins were made with, m (0: no bins).
    bin_pad: f64,
}

/// Bins of [`BoxSupports::index`] (the paper's panel has 16 segments).
const X_BINS: usize = 64;

impl BoxSupports {
    /// Every collider of `world` but `particles` that a particle collider of the
    /// groups `particle_groups` would touch, as supports: each must be a cuboid or a
    /// compound of cuboids. Friction from `table` by the collider's material tag.
    pub fn from_world(
        world: &PhysicsWorld,
        particles: &[ColliderHandle],
        particle_groups: rapier3d_f64::prelude::InteractionGroups,
        table: &MaterialTable,
    ) -> Result<Self, DemError> {
        let mine: std::collections::HashSet<ColliderHandle> = particles.iter().copied().collect();
        let mut colliders = Vec::new();
        let mut handles: Vec<(ColliderHandle, _)> = world
            .colliders
            .iter()
            .filter(|(h, c)| !mine.contains(h) && c.collision_groups().test(particle_groups))
            .collect();
        // The arena's order, made explicit: the warm start keys on it.
        handles.sort_by_key(|(h, _)| h.into_raw_parts());
        for (handle, co) in handles {
            let shape = co.shape();
            let pieces = if let Some(c) = shape.as_cuboid() {
                vec![(Pose::IDENTITY, c.half_extents)]
            } else if let Some(compound) = shape.as_compound() {
                let mut out = Vec::with_capacity(compound.shapes().len());
                for (pose, s) in compound.shapes() {
                    let Some(c) = s.as_cuboid() else {
                        return Err(unsupported(co.user_data));
                    };
                    out.push((*pose, c.half_extents));
                }
                out
            } else {
                return Err(unsupported(co.user_data));
            };
            colliders.push(SupportCollider {
                handle,
                body: co.parent(),
                pieces,
                friction: table.friction_of(
                    MaterialTag::Particle,
                    MaterialTag::from_user_data(co.user_data),
                ),
            });
        }
        Ok(Self {
            colliders,
            boxes: Vec::new(),
            spans: Vec::new(),
            travel: Vec::new(),
            bins: vec![Vec::new(); X_BINS],
            bin_x0: 0.0,
            bin_per_m: 0.0,
            bin_pad: 0.0,
        })
    }

    /// Pose every cuboid at its collider's present pose in `world`, and bound how far
    /// each collider's surface moves in a step of `dt` at its body's present velocity.
    pub fn update(&mut self, world: &PhysicsWorld, dt: f64) {
        self.bin_pad = 0.0;
        self.boxes.clear();
        self.spans.clear();
        self.travel.clear();
        for c in &self.colliders {
            let Some(co) = world.colliders.get(c.handle) else {
                self.spans.push((0, 0, Vector::ZERO, Vector::ZERO));
                self.travel.push(0.0);
                continue;
            };
            let at = *co.position();
            let first = self.boxes.len();
            let (mut lo, mut hi) = (
                Vector::splat(f64::INFINITY),
                Vector::splat(f64::NEG_INFINITY),
            );
            for (local, half) in &c.pieces {
                let pose = at * *local;
                // The cuboid's world bounding box: |R| times the half extents.
                let r = pose.rotation;
                let reach = (r * Vector::X * half.x).abs()
                    + (r * Vector::Y * half.y).abs()
                    + (r * Vector::Z * half.z).abs();
                let (l, h) = (pose.translation - reach, pose.translation + reach);
                lo = lo.min(l);
                hi = hi.max(h);
                self.boxes.push(WorldBox {
                    pose,
                    half: *half,
                    lo: l,
                    hi: h,
                });
            }
            // The body's speed, and its spin times the farthest corner of the
            // collider's bounding box from its centre of mass.
            let travel = c.body.and_then(|b| world.bodies.get(b)).map_or(0.0, |b| {
                let com = b.center_of_mass();
                let far = (lo - com).abs().max((hi - com).abs()).length();
                (b.linvel().length() + b.angvel().length() * far) * dt
            });
            self.travel.push(travel);
            // The bounding boxes grown by that travel, for `near`'s quick rejection.
            let grow = Vector::splat(travel);
            for bx in &mut self.boxes[first..] {
                bx.lo -= grow;
                bx.hi += grow;
            }
            self.spans
                .push((first, self.boxes.len(), lo - grow, hi + grow));
        }
    }

    /// Sort the colliders posed by the last [`update`](Self::update) into bins along x
    /// for queries of [`near`](Self::near) within up to `pad` (m): a sphere then
    /// tests the few colliders of its bin, the panel's plates under it, the baffles
    /// and an end wall, instead of all twenty (the same cuboids in the same order).
    pub fn index(&mut self, pad: f64) {
        // A hair wider than `pad`, so that rounding never leaves out a collider the
        // test in `near` would take.
        let pad = pad * (1.0 + 1e-9) + 1e-9;
        let live = || self.spans.iter().filter(|s| s.0 != s.1);
        let x0 = live().map(|s| s.2.x).fold(f64::INFINITY, f64::min) - pad;
        let x1 = live().map(|s| s.3.x).fold(f64::NEG_INFINITY, f64::max) + pad;
        self.bin_pad = 0.0;
        let usable = x0.is_finite() && x1.is_finite() && x1 > x0;
        if !usable {
            return;
        }
        self.bin_x0 = x0;
        self.bin_per_m = X_BINS as f64 / (x1 - x0);
        for bin in &mut self.bins {
            bin.clear();
        }
        for (ci, &(a, b, lo, hi)) in self.spans.iter().enumerate() {
            if a == b {
                continue;
            }
            let (first, last) = (self.bin_of(lo.x - pad), self.bin_of(hi.x + pad));
            for bin in &mut self.bins[first..=last] {
                bin.push(ci as u32);
            }
        }
        self.bin_pad = pad;
    }

    /// The bin of `x`, clamped to the bins.
    fn bin_of(&self, x: f64) -> usize {
        (((x - self.bin_x0) * self.bin_per_m).floor().max(0.0) as usize).min(X_BINS - 1)
    }

    /// Each cuboid (posed by the last [`update`](Self::update)) whose surface lies
    /// within `within` of the centre `p` plus what its collider may move in the step,
    /// in collider then piece order.
    pub fn near(&self, p: [f64; 3], within: f64, mut each: impl FnMut(BoxContact)) {
        if within <= self.bin_pad {
            let x = (p[0] - self.bin_x0) * self.bin_per_m;
            // Outside the bins no collider is within `within`.
            if x >= 0.0 && x < X_BINS as f64 {
                for &ci in &self.bins[self.bin_of(p[0])] {
                    self.near_in(ci as usize, p, within, &mut each);
                }
            }
            return;
        }
        for ci in 0..self.spans.len() {
            self.near_in(ci, p, within, &mut each);
        }
    }

    /// [`near`](Self::near) for collider `ci`.
    fn near_in(&self, ci: usize, p: [f64; 3], within: f64, each: &mut impl FnMut(BoxContact)) {
        let p = Vector::new(p[0], p[1], p[2]);
        let (plo, phi) = (p - Vector::splat(within), p + Vector::splat(within));
        let overlaps = |lo: Vector, hi: Vector| plo.cmple(hi).all() && phi.cmpge(lo).all();
        let (a, b, lo, hi) = self.spans[ci];
        if a == b || !overlaps(lo, hi) {
            return;
        }
        let within = within + self.travel[ci];
        let c = &self.colliders[ci];
        for (pi, bx) in self.boxes[a..b].iter().enumerate() {
            if !overlaps(bx.lo, bx.hi) {
                continue;
            }
            let (q, n, centre_gap) = closest(&bx.pose, bx.half, p);
            if centre_gap >= within {
                continue;
            }
            each(BoxContact {
                collider: ci as u32,
                piece: pi as u32,
                body: c.body,
                q: [q.x, q.y, q.z],
                n: [n.x, n.y, n.z],
                centre_gap,
                friction: c.friction,
            });
        }
    }
}

fn unsupported(user_data: u128) -> DemError {
    DemError::invalid(
        "particles.pair_contacts",
        MaterialTag::index_of(user_data) as f64,
        &format!(
            "our own pair solve supports particles on cuboids and compounds of cuboids \
             only, and a {:?} collider of this world is neither: use pair_contacts: Rapier",
            MaterialTag::from_user_data(user_data)
        ),
    )
}

/// The closest point of the cuboid `half` at `pose` to `p`, the unit normal out of it
/// towards `p`, and `p`'s distance along it (negative inside: the nearest face's).
fn closest(pose: &Pose, half: Vector, p: Vector) -> (Vector, Vector, f64) {
    let l = pose.inverse_transform_point(p);
    let c = l.clamp(-half, half);
    let d = l - c;
    let dist2 = d.length_squared();
    if dist2 > 0.0 {
        let dist = dist2.sqrt();
        return (pose.transform_point(c), pose.rotation * (d / dist), dist);
    }
    // Inside: out through the nearest face.
    let depth = half - l.abs();
    let a = if depth.x <= depth.y && depth.x <= depth.z {
        0
    } else if depth.y <= depth.z {
        1
    } else {
        2
    };
    let sign = if l[a] < 0.0 { -1.0 } else { 1.0 };
    let mut q = l;
    q[a] = sign * half[a];
    let mut n = Vector::ZERO;
    n[a] = sign;
    (pose.transform_point(q), pose.rotation * n, -depth[a])
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d_f64::prelude::Rotation;

    fn close(a: Vector, b: Vector) -> bool {
        (a - b).length() < 1e-12
    }

    /// A world with the paper's segment plate (fixed) and, if `ball`, a ball collider.
    fn plate_world(ball: bool) -> (PhysicsWorld, super::super::AperturePlate) {
        use rapier3d_f64::prelude::{ColliderBuilder, RigidBodyBuilder};
        let mut world = PhysicsWorld::default();
        let plate = super::super::AperturePlate::paper_segment(16);
        let body = world.insert_body(RigidBodyBuilder::fixed().translation(Vector::Y));
        let c = super::super::aperture_plate(&plate)
            .unwrap()
            .user_data(MaterialTag::Panel.user_data(0));
        world.insert_collider(c, Some(body));
        if ball {
            world.insert_collider(ColliderBuilder::ball(0.01), None);
        }
        (world, plate)
    }

    #[test]
    fn a_sphere_on_the_apertured_plate_meets_the_web_and_not_the_hole() {
        let (world, plate) = plate_world(false);
        let table = MaterialTable::from_config(&crate::dem::ParticlesConfig::default());
        let groups = rapier3d_f64::prelude::InteractionGroups::all();
        let mut s = BoxSupports::from_world(&world, &[], groups, &table).unwrap();
        s.update(&world, 1e-3);
        let top = 1.0 + 0.5 * plate.thickness_m;
        let r = 4.5e-3;
        let found = |p: [f64; 3], r: f64| {
            let mut out = Vec::new();
            s.near(p, r + 1e-4, |c| out.push(c));
            out
        };
        // Over a web between two holes (the holes sit at z = 0, ±30, ±60 mm): one
        // piece, straight below, the panel's friction.
        let on_web = found([0.0, top + r + 5e-5, 0.015], r);
        assert_eq!(on_web.len(), 1, "{on_web:?}");
        let c = on_web[0];
        assert!((c.n[1] - 1.0).abs() < 1e-12 && (c.centre_gap - r - 5e-5).abs() < 1e-12);
        assert_eq!(
            c.friction,
            table.friction_of(MaterialTag::Particle, MaterialTag::Panel)
        );
        // In the middle of a hole (8 × 25 mm) at the face's height: a 3 mm sphere is
        // clear of every piece, a 4.5 mm one (wider than the hole) rests on its two
        // long edges.
        assert!(found([0.0, top, 0.0], 3e-3).is_empty());
        let wedged = found([0.0, top, 0.0], r);
        assert_eq!(wedged.len(), 2, "{wedged:?}");
        assert!(
            wedged
                .iter()
                .all(|c| c.n[0].abs() == 1.0 && (c.centre_gap - 4e-3).abs() < 1e-12)
        );
        // A ball collider is no support the solve can take.
        let (world, _) = plate_world(true);
        let e = BoxSupports::from_world(&world, &[], groups, &table).unwrap_err();
        assert!(e.to_string().contains("particles.pair_contacts"), "{e}");
    }

    #[test]
    fn the_x_bins_find_what_the_whole_search_finds() {
        use rapier3d_f64::prelude::{ColliderBuilder, RigidBodyBuilder};
        // Six apertured plates in a row along x, turned a little each, and two long
        // cuboids beside them (a deck and its baffles, as on the panel deck).
        let mut world = PhysicsWorld::default();
        let plate = super::super::AperturePlate::paper_segment(16);
        for i in 0..6 {
            let body = world.insert_body(
                RigidBodyBuilder::fixed()
                    .translation(Vector::new(0.13 * i as f64, 0.01 * i as f64, 0.0))
                    .rotation(Vector::Z * 0.05 * (i as f64 - 2.5)),
            );
            let c = super::super::aperture_plate(&plate).unwrap();
            world.insert_collider(c, Some(body));
        }
        for z in [-0.2, 0.2] {
            let c =
                ColliderBuilder::cuboid(0.4, 0.05, 0.002).translation(Vector::new(0.33, 0.02, z));
            world.insert_collider(c, None);
        }
        let table = MaterialTable::from_config(&crate::dem::ParticlesConfig::default());
        let groups = rapier3d_f64::prelude::InteractionGroups::all();
        let mut s = BoxSupports::from_world(&world, &[], groups, &table).unwrap();
        s.update(&world, 1e-3);
        let pad = 6e-3;
        let mut points = Vec::new();
        // A grid over and beyond the row, at the plates' height and above and below,
        // finer in x than a plate's pad (the bins' edges are in x).
        for ix in -30..=820 {
            for iy in -3..=3 {
                for iz in -12..=12 {
                    points.push([ix as f64 * 1e-3, iy as f64 * 4e-3, iz as f64 * 17e-3]);
                }
            }
        }
        let search = |s: &BoxSupports, p: [f64; 3], within: f64| {
            let mut out = Vec::new();
            s.near(p, within, |c| out.push(c));
            out
        };
        let whole: Vec<_> = points.iter().map(|&p| search(&s, p, pad)).collect();
        s.index(pad);
        let (mut met, mut fewer) = (0, 0);
        for (p, w) in points.iter().zip(&whole) {
            assert_eq!(&search(&s, *p, pad), w, "at {p:?}");
            assert_eq!(search(&s, *p, 0.5 * pad), {
                let mut half = s.clone();
                half.bin_pad = 0.0;
                search(&half, *p, 0.5 * pad)
            });
            met += usize::from(!w.is_empty());
            fewer += s.bins[s.bin_of(p[0])].len();
        }
        // The grid meets the supports, and the bins test fewer colliders than all 8.
        assert!(met > 1000, "{met}");
        assert!(fewer < 5 * points.len(), "{fewer}");
        // A query wider than the bins were made for searches everything.
        let far = [0.4, 0.0, 0.0];
        let mut unbinned = s.clone();
        unbinned.bin_pad = 0.0;
        assert_eq!(search(&s, far, 0.3), search(&unbinned, far, 0.3));
        assert!(!search(&s, far, 0.3).is_empty());
    }

    #[test]
    fn the_closest_point_of_a_turned_cuboid() {
        // A 2 × 0.4 × 1 cuboid at (1, 2, 3), turned 90° about z: its long side along y.
        let pose = Pose::from_parts(
            Vector::new(1.0, 2.0, 3.0),
            Rotation::from_rotation_z(std::f64::consts::FRAC_PI_2),
        );
        let half = Vector::new(1.0, 0.2, 0.5);
        // Beside the long face (local −y is world +x).
        let (q, n, g) = closest(&pose, half, Vector::new(1.5, 2.3, 3.1));
        assert!(close(q, Vector::new(1.2, 2.3, 3.1)), "{q}");
        assert!(close(n, Vector::X), "{n}");
        assert!((g - 0.3).abs() < 1e-12);
        // Off a corner: the normal along the diagonal.
        let (q, n, g) = closest(&pose, half, Vector::new(1.2 + 0.3, 3.0 + 0.4, 3.0));
        assert!(close(q, Vector::new(1.2, 3.0, 3.0)), "{q}");
        assert!(close(n, Vector::new(0.6, 0.8, 0.0)), "{n}");
        assert!((g - 0.5).abs() < 1e-12);
        // Inside, nearer the +z face than any other: out through it.
        let (q, n, g) = closest(&pose, half, Vector::new(1.0, 2.0, 3.45));
        assert!(close(q, Vector::new(1.0, 2.0, 3.5)), "{q}");
        assert!(close(n, Vector::Z), "{n}");
        assert!((g + 0.05).abs() < 1e-12);
    }
}
