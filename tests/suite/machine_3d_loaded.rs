//! Contracts of the loaded machine on the 3D frames (`testbed.x_only: false` with a
//! `panel_chain`, `flipflow::machine::frames3d`):
//! - the staggered coupling conserves linear momentum in three dimensions: frames and
//!   deck contents together change momentum by gravity, the supports and the exciter
//!   only (up to the deck wrench of the first step, the static loads, and of the last,
//!   not yet applied);
//! - with a bare panel the main frame's wrench from the contents' momenta is clamp
//!   A's joint reaction, force and torque (the angular bookkeeping, independently);
//! - at rest (exciter off, the bed landed) the deck's force on the frames is its weight
//!   on the inclined deck, and its torque about the fixed point is the weight's through
//!   the contents' centre of mass; the frames start at the equilibrium that already
//!   holds that weight, so they do not sag;
//! - the clamps and walls follow the frames' full poses: each clamp ends every step at
//!   its frame's material point (translation normal to the deck and rotation included),
//!   which moves normal to the deck by a large fraction of its motion along it;
//! - in the symmetric limit (both centres of mass on the clamps' line, β = 0, level
//!   deck) x1 and x2 equal the x-only loaded machine's within 0.5 % (the panel's
//!   pretension, held in the 3D equilibrium, is the difference) and the rotations stay
//!   below 5 % of x1;
//! - the deck of panels on the 3D frames uses the same coupling: its clamps follow the
//!   frames' poses and the frames get exactly the deck's force.

use flipflow::analysis::{SteadySettings, steady_state};
use flipflow::engine::RunOptions;
use flipflow::machine::{self, DeckState};
use flipflow::scenario::Scenario;
use flipflow::testbed::Testbed;
use flipflow::testbed::machine3d::Body;
use flipflow::testbed::resources::{Frames3dState, Physics};
use nalgebra::Vector3;

fn loaded_3d(particles: usize) -> Scenario {
    let mut s = Scenario {
        name: "loaded_3d_test".into(),
        seed: 3,
        ..Default::default()
    };
    s.testbed.x_only = false;
    s.testbed.dt_s = Some(4e-4);
    s.testbed.trace_samples_per_period = 1_000_000; // every step
    s.testbed.panel_chain_copies = 10;
    s.testbed.frames_3d.deck_inclination_deg = 15.0;
    s.testbed.frames_3d.exciter.angle_deg = 45.0;
    s.panel_chain = Some(flipflow::panel::PanelChainConfig::taut());
    s.particles.count = particles;
    s
}

fn states(tb: &Testbed) -> [flipflow::testbed::machine3d::BodyState; 2] {
    let f3 = tb.world().resource::<Frames3dState>();
    flipflow::testbed::systems::frames_3d_states(tb.world().resource::<Physics>(), &f3.handles)
}

fn frames_momentum(tb: &Testbed) -> Vector3<f64> {
    let f3 = tb.world().resource::<Frames3dState>();
    let s = states(tb);
    (0..2).fold(Vector3::zeros(), |p, i| {
        p + s[i].velocity_m_s * f3.machine.frames[i].mass_kg
    })
}

#[test]
fn frames_and_deck_change_momentum_by_the_external_forces_only() {
    let s = loaded_3d(40);
    let mut tb = Testbed::new(&s).unwrap();
    machine::install(&mut tb, &s).unwrap();
    let copies = s.testbed.panel_chain_copies as f64;
    let dt = tb.dt_s();
    let o = tb
        .world()
        .resource::<DeckState>()
        .frames_3d
        .as_ref()
        .unwrap()
        .o_m;
    let first = {
        let c = tb.world().resource::<DeckState>();
        c.frames_3d.as_ref().unwrap().wrenches.total_force_n()
    };
    let total = |tb: &Testbed| {
        let d = tb.world().resource::<DeckState>();
        let c = d.contents_momenta(o);
        (frames_momentum(tb) + c.momentum * copies, c.mass_kg)
    };
    let (p0, _) = total(&tb);
    let steps = 1000; // 0.4 s: the particles land and the deck is driven
    let mut external = Vector3::zeros();
    let mut scale = 0.0;
    let mut contents_moved = 0.0f64;
    for _ in 0..steps {
        // The forces at t_n on the frames from outside the machine: supports and
        // exciter (the shear springs act between the frames and cancel), gravity on
        // the frames and on every copy of the contents.
        let (ext, g, m_frames) = {
            let f3 = tb.world().resource::<Frames3dState>();
            let m3 = &f3.machine;
            let st = states(&tb);
            let f = m3.forces(&st, tb.time_s(), &vec![0.0; m3.shear_count()]);
            let m: f64 = m3.frames.iter().map(|f| f.mass_kg).sum();
            (f.force_n[0] + f.force_n[1], m3.gravity_m_s2, m)
        };
        let (_, m_contents) = total(&tb);
        let e = ext + g * (m_frames + copies * m_contents);
        external += e * dt;
        scale += (ext.norm() + g.norm() * m_frames) * dt;
        tb.step().unwrap();
        let d = tb.world().resource::<DeckState>();
        contents_moved = contents_moved.max(d.contents_momenta(o).momentum.norm());
    }
    let last = {
        let d = tb.world().resource::<DeckState>();
        d.frames_3d.as_ref().unwrap().wrenches.total_force_n()
    };
    let (p1, _) = total(&tb);
    // The frames received the first step's static loads (measured nowhere) and not yet
    // the last step's measurement: the sum over the steps telescopes to these two.
    let residual = p1 - p0 - external - (first - last) * (copies * dt);
    assert!(contents_moved > 1e-3, "the deck's contents moved");
    assert!(
        residual.norm() < 1e-9 * scale,
        "momentum residual {residual:?} kg·m/s against impulses of {scale:e}"
    );
    eprintln!(
        "3D momentum residual {:.3e} of the impulses {scale:.3e} kg·m/s",
        residual.norm() / scale
    );
}

#[test]
fn at_rest_the_deck_loads_the_frames_with_its_weight_and_they_do_not_sag() {
    let mut s = loaded_3d(120);
    s.machine.exciter.unbalance_mass_kg = 0.0;
    let mut tb = Testbed::new(&s).unwrap();
    machine::install(&mut tb, &s).unwrap();
    let copies = s.testbed.panel_chain_copies as f64;
    let (o, g) = {
        let c = tb.world().resource::<DeckState>();
        let f = c.frames_3d.as_ref().unwrap();
        (f.o_m, f.gravity_m_s2)
    };
    let steps = 2000; // 0.8 s: landed at about 0.1 s, then at rest
    let window = 250; // the last 0.1 s
    let (mut force, mut torque, mut moment, mut mass) =
        (Vector3::zeros(), Vector3::zeros(), Vector3::zeros(), 0.0);
    let mut floating = Vector3::zeros();
    let static_floating = {
        let c = tb.world().resource::<DeckState>();
        c.frames_3d.as_ref().unwrap().wrenches.force_n[1]
    };
    let mut mean_q = [0.0f64; 12];
    for n in 0..steps {
        tb.step().unwrap();
        let d = tb.world().resource::<DeckState>();
        let f3 = tb.world().resource::<Frames3dState>();
        let q = f3.machine.displacements(&states(&tb));
        if n >= steps - window {
            for (m, v) in mean_q.iter_mut().zip(q) {
                *m += v / window as f64;
            }
            let w = d.frames_3d.as_ref().unwrap().wrenches;
            let c = d.contents_momenta(o);
            force += w.total_force_n();
            floating += w.force_n[1];
            torque += w.torque_about_o_n_m[0] + w.torque_about_o_n_m[1];
            moment += c.first_moment;
            mass += c.mass_kg;
        }
    }
    let worst_displacement = mean_q[..3]
        .iter()
        .chain(&mean_q[6..9])
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let k = window as f64;
    let (force, torque, moment, mass) = (force / k, torque / k, moment / k, mass / k);
    let weight = g * mass;
    let err = (force - weight).norm() / weight.norm();
    let torque_want = moment.cross(&g);
    let terr = (torque - torque_want).norm() / torque_want.norm();
    eprintln!(
        "at rest: deck force {force:?} N vs weight {weight:?} N (rel {err:.2e}); torque about O \
         {torque:?} vs {torque_want:?} N·m (rel {terr:.2e}); frames within {worst_displacement:.2e} m \
         of the equilibrium"
    );
    assert!(err < 2e-3, "force {force:?} vs weight {weight:?}");
    assert!(terr < 2e-3, "torque {torque:?} vs {torque_want:?}");
    // Without the deck's weight in the equilibrium the frames would come to rest
    // copies·W/k1 lower (and start with that transient); with it they come to rest
    // near the equilibrium they started from. What is left is the share: the
    // equilibrium puts half the weight on each clamp, while at rest on the 15° deck
    // the bed gathers downhill and clamp B carries about two thirds of it normal to
    // the deck (measured: the frames rest within 15 % of the sag).
    let floating = floating / k;
    eprintln!(
        "floating frame's share at rest {floating:?} N, in the equilibrium {static_floating:?} N"
    );
    let sag = copies * weight.norm() / s.machine.support.stiffness_n_per_m;
    assert!(
        worst_displacement < 0.25 * sag,
        "frames moved {worst_displacement:e} m against a sag of {sag:e} m"
    );
}

#[test]
fn clamps_follow_the_frames_full_poses() {
    let s = loaded_3d(40);
    let mut tb = Testbed::new(&s).unwrap();
    machine::install(&mut tb, &s).unwrap();
    let (rest, eq) = {
        let d = tb.world().resource::<DeckState>();
        let c = &d.deck.chain;
        let f3 = tb.world().resource::<Frames3dState>();
        let eq = f3.machine.equilibrium;
        (
            [
                (
                    Body::Main,
                    c.anchor_a,
                    flipflow::machine::frames3d::na(c.anchor_rest_m(flipflow::panel::End::A)),
                ),
                (
                    Body::Floating,
                    c.anchor_b,
                    flipflow::machine::frames3d::na(c.anchor_rest_m(flipflow::panel::End::B)),
                ),
            ],
            eq,
        )
    };
    let unloaded: Vec<_> = {
        let f3 = tb.world().resource::<Frames3dState>();
        rest.iter()
            .map(|(b, _, p)| f3.machine.unloaded_point(&eq, *b, p))
            .collect()
    };
    let steps = 750; // 0.3 s
    let (mut worst_gap, mut worst_turn) = (0.0f64, 0.0f64);
    let mut span = [[f64::INFINITY, f64::NEG_INFINITY]; 2]; // clamp A's x and y range
    let mut max_rot = 0.0f64;
    for _ in 0..steps {
        tb.step().unwrap();
        let st = states(&tb);
        let d = tb.world().resource::<DeckState>();
        let f3 = tb.world().resource::<Frames3dState>();
        for ((body, handle, _), p0) in rest.iter().zip(&unloaded) {
            let (want, _) = f3.machine.material_point(&st, *body, p0);
            let kb = &d.world.bodies[*handle];
            let at = flipflow::machine::frames3d::na(kb.translation());
            worst_gap = worst_gap.max((at - want).norm());
            let i = body.index().unwrap();
            let dr = st[i].rotation * eq[i].rotation.inverse();
            let r = kb.rotation();
            let q = nalgebra::UnitQuaternion::new_normalize(nalgebra::Quaternion::new(
                r.w, r.x, r.y, r.z,
            ));
            worst_turn = worst_turn.max(q.angle_to(&dr));
            max_rot = max_rot.max(dr.angle());
            if *body == Body::Main {
                span[0] = [span[0][0].min(at.x), span[0][1].max(at.x)];
                span[1] = [span[1][0].min(at.y), span[1][1].max(at.y)];
            }
        }
    }
    let (ax, ay) = (span[0][1] - span[0][0], span[1][1] - span[1][0]);
    let omega_dt = s.machine.exciter.omega_rad_s * tb.dt_s();
    eprintln!(
        "clamps: worst distance from the frame's material point {worst_gap:.2e} m, worst \
         rotation difference {worst_turn:.2e} rad (frames turned up to {max_rot:.2e} rad); \
         clamp A moved {ax:.3e} m along the deck and {ay:.3e} m normal to it"
    );
    // The clamps are placed at the predicted pose (v_n·dt, ω_n·dt), the frames end at
    // v_{n+1}·dt: the difference is a·dt², of order (ω·dt)² times the motion's range
    // (measured 3.3e-6 m, 1.9 (ω·dt)² of the larger peak-to-peak range); a clamp that
    // followed x only would be off by the whole motion normal to the deck.
    assert!(
        ay > 0.3 * ax,
        "clamp A moves normal to the deck: {ay:e} vs {ax:e}"
    );
    assert!(max_rot > 1e-5, "the frames pitch");
    let bound = 4.0 * omega_dt * omega_dt * ax.max(ay);
    assert!(
        worst_gap < bound,
        "{worst_gap:e} against the (ω·dt)² bound {bound:e}"
    );
    assert!(
        worst_turn < 1e-2 * max_rot,
        "{worst_turn:e} against {max_rot:e}"
    );
}

#[test]
fn symmetric_loaded_3d_machine_reduces_to_the_x_only_one() {
    let duration = 3.0;
    let mut x_only = loaded_3d(40);
    x_only.testbed.x_only = true;
    x_only.testbed.trace_samples_per_period = 64;
    let mut free = x_only.clone();
    free.testbed.x_only = false;
    free.testbed.floating_frame_offset_m = [0.0; 3];
    free.testbed.frames_3d.deck_inclination_deg = 0.0;
    free.testbed.frames_3d.exciter.angle_deg = 0.0;
    // Both centres of mass on the clamps' line (the panel 0.2 m above the box centres:
    // half the floating frame's 0.3 m and the 0.05 m clearance), and with them the
    // exciter, the supports' and the shear springs' default mount points: every force
    // along x then acts on one line, as on the x-only frames. (With the centres of
    // mass at the box centres the panel's pull, 0.2 m above them, pitches the frames:
    // measured x1 −0.42 %, x2 −0.25 %, the floating frame's pitch × half-length 27 %
    // of x1.)
    let line = 0.5 * free.testbed.floating_frame_size_m[1] + 0.05;
    free.testbed.frames_3d.main_frame_com_m = [0.0, line, 0.0];
    free.testbed.frames_3d.floating_frame_com_m = [0.0, line, 0.0];
    x_only.testbed.floating_frame_offset_m = [0.0; 3];
    let a = machine::simulate(&x_only, RunOptions::for_duration(duration))
        .unwrap()
        .completed()
        .unwrap();
    let b = machine::simulate(&free, RunOptions::for_duration(duration))
        .unwrap()
        .completed()
        .unwrap();
    let sa = steady_state(&SteadySettings::of(&x_only), &a.trace).unwrap();
    let sb = steady_state(&SteadySettings::of(&free), &b.trace).unwrap();
    // What differs is the panel's pretension (10 × 300 N between clamp A and clamp
    // B): the 3D machine holds it in its static equilibrium, so its shear springs' RSS
    // sees only the dynamic deflection about it (the static one is carried by k_s0),
    // while on the x-only frames it shifts the working point of the nonlinear RSS.
    // Measured: here x1 +0.29 %, x2 +0.17 %; with a bare panel +0.50 % and +0.23 %,
    // and with the pretension left out of the equilibrium (a transient instead) 1e-4
    // and 2e-5; with one panel instead of ten 0.06 % and 0.04 %.
    for (name, x, y) in [
        ("x1", sa.x1.steady_mean, sb.x1.steady_mean),
        ("x2", sa.x2.steady_mean, sb.x2.steady_mean),
    ] {
        let rel = (y - x).abs() / x;
        eprintln!("loaded {name}: x_only {x:.6e} m, 3D {y:.6e} m, rel {rel:.3e}");
        assert!(rel < 5e-3, "{name}: {y:e} vs {x:e} (rel {rel:e})");
    }
    let x1 = b.trace.channel("x1_m").unwrap();
    let x_max = x1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let half_length = 0.5 * free.testbed.main_frame_size_m[0];
    let mut worst = (0.0f64, String::new());
    for frame in ["main", "floating"] {
        for (dof, scale) in [
            ("z_m", 1.0),
            ("rx_rad", half_length),
            ("ry_rad", half_length),
            ("rz_rad", half_length),
        ] {
            let name = format!("{frame}_{dof}");
            let c = b.trace.channel(&name).unwrap();
            let m = c.iter().fold(0.0f64, |m, v| m.max(v.abs())) * scale;
            if m / x_max > worst.0 {
                worst = (m / x_max, name.clone());
            }
        }
    }
    eprintln!(
        "largest other degree of freedom / max |x1|: {:.3e} ({})",
        worst.0, worst.1
    );
    assert!(worst.0 < 5e-2, "{}: {:e} of max |x1|", worst.1, worst.0);
}

/// Two slack panels fed 20 t/(h·m) on the 3D frames, deck inclined 15°.
fn screen_3d() -> Scenario {
    let mut s = Scenario {
        name: "screen_3d_test".into(),
        seed: 1,
        ..Default::default()
    };
    s.machine.exciter.omega_rad_s = 70.0;
    s.testbed.x_only = false;
    s.testbed.dt_s = Some(4e-4);
    s.testbed.panel_chain_copies = 10;
    s.testbed.frames_3d.deck_inclination_deg = 15.0;
    s.testbed.frames_3d.exciter.angle_deg = 45.0;
    s.panel_chain = Some(flipflow::panel::PanelChainConfig {
        mount_stretch: 0.98,
        ..Default::default()
    });
    s.screen = Some(flipflow::scenario::ScreenConfig {
        panels: 2,
        inclination_deg: 15.0,
        feed_rate_t_h_per_m: 20.0,
        ..Default::default()
    });
    s.validate().unwrap();
    s
}

/// The deck of panels on the 3D frames uses the same coupling: every step the frames
/// receive exactly the external forces and the deck wrench measured the step before
/// (× copies, nothing else: no x-only push besides), every panel's clamps end each
/// step at their frame's material points, and particles fed at the top pass the
/// apertures.
#[test]
fn the_screen_deck_on_the_3d_frames_follows_the_poses_and_screens() {
    use flipflow::screen_deck::{self, ScreenDeckState};
    let s = screen_3d();
    let mut tb = Testbed::new(&s).unwrap();
    screen_deck::install(&mut tb, &s).unwrap();
    let copies = s.testbed.panel_chain_copies as f64;
    let dt = tb.dt_s();
    let eq = tb.world().resource::<Frames3dState>().machine.equilibrium;
    // Every clamp: its frame, its body, its point in the unloaded geometry.
    let clamps: Vec<_> = {
        let d = tb.world().resource::<ScreenDeckState>();
        let m3 = &tb.world().resource::<Frames3dState>().machine;
        let na = flipflow::machine::frames3d::na;
        d.chains
            .iter()
            .flat_map(|c| {
                [
                    (
                        Body::Main,
                        c.anchor_a,
                        c.anchor_rest_m(flipflow::panel::End::A),
                    ),
                    (
                        Body::Floating,
                        c.anchor_b,
                        c.anchor_rest_m(flipflow::panel::End::B),
                    ),
                ]
            })
            .map(|(b, h, p)| (b, h, m3.unloaded_point(&eq, b, &na(p))))
            .collect()
    };
    assert_eq!(clamps.len(), 4);
    let (mut worst_momentum, mut worst_gap, mut range_y) =
        (0.0f64, 0.0f64, [f64::INFINITY, f64::NEG_INFINITY]);
    let steps = 2000; // 0.8 s: the feed reaches the deck and particles pass
    for _ in 0..steps {
        let (ext, g, m_frames) = {
            let m3 = &tb.world().resource::<Frames3dState>().machine;
            let st = states(&tb);
            let f = m3.forces(&st, tb.time_s(), &vec![0.0; m3.shear_count()]);
            let m: f64 = m3.frames.iter().map(|f| f.mass_kg).sum();
            (f.force_n[0] + f.force_n[1], m3.gravity_m_s2, m)
        };
        let applied = {
            let d = tb.world().resource::<ScreenDeckState>();
            d.frames_3d.as_ref().unwrap().wrenches.total_force_n()
        };
        let p_frames = frames_momentum(&tb);
        tb.step().unwrap();
        let change = frames_momentum(&tb) - p_frames;
        let want = (ext + g * m_frames + applied * copies) * dt;
        let scale = (ext.norm() + g.norm() * m_frames) * dt;
        worst_momentum = worst_momentum.max((change - want).norm() / scale);
        let st = states(&tb);
        let d = tb.world().resource::<ScreenDeckState>();
        let m3 = &tb.world().resource::<Frames3dState>().machine;
        for (k, (b, h, p0)) in clamps.iter().enumerate() {
            let (want, _) = m3.material_point(&st, *b, p0);
            let at = flipflow::machine::frames3d::na(d.world.bodies[*h].translation());
            worst_gap = worst_gap.max((at - want).norm());
            if k == 0 {
                range_y = [range_y[0].min(at.y), range_y[1].max(at.y)];
            }
        }
    }
    let d = tb.world().resource::<ScreenDeckState>();
    let under: usize = d
        .ledger
        .balance(tb.time_s())
        .iter()
        .map(|b| b.undersize)
        .sum();
    let omega_dt = s.machine.exciter.omega_rad_s * dt;
    let ay = range_y[1] - range_y[0];
    eprintln!(
        "screen deck on the 3D frames: frames' momentum against external + applied deck \
         force {worst_momentum:.2e}; clamps within {worst_gap:.2e} m of their material points \
         (the first clamp A moved {ay:.3e} m normal to the deck); {under} particles passed, \
         {} on the deck",
        d.on_deck()
    );
    assert!(worst_momentum < 1e-9, "{worst_momentum:e}");
    // As for the loaded machine: the prediction's a·dt², against the whole motion a
    // clamp that followed x only would miss.
    assert!(
        worst_gap < 4.0 * omega_dt * omega_dt * 5e-3,
        "{worst_gap:e}"
    );
    assert!(under > 0, "particles pass the apertures");
}

/// Independently of the momentum bookkeeping: with a bare panel (no particles, no
/// walls in contact) and one deck substep (0.3 s at dt 1e-4 s, so rapier's stored
/// joint impulse is the step's whole impulse), the main frame's wrench from the
/// contents' linear and angular momenta equals clamp A's joint reaction — its force,
/// and its torque about O (the force at the clamp's origin and the end link's torque)
/// — at every step, to the precision rapier reports a joint reaction with (2.9e-4 for
/// the x-only machine's clamps, tests/suite/machine_coupling.rs).
#[test]
fn with_a_bare_panel_the_main_frame_gets_clamp_a_reaction() {
    let mut s = loaded_3d(0);
    // One substep samples the particles' contacts twice per period up to 1.4e-4 s.
    s.testbed.dt_s = Some(1e-4);
    s.testbed.deck_solver_substeps = Some(1);
    let mut tb = Testbed::new(&s).unwrap();
    machine::install(&mut tb, &s).unwrap();
    let span = {
        let c = &tb.world().resource::<DeckState>().deck.chain.config;
        c.mount_stretch * c.length_m
    };
    let (mut worst_f, mut worst_t, mut scale_t) = (0.0f64, 0.0f64, 0.0f64);
    let na = flipflow::machine::frames3d::na;
    for _ in 0..3000 {
        tb.step().unwrap();
        let d = tb.world().resource::<DeckState>();
        let c = d.frames_3d.as_ref().unwrap();
        let chain = &d.deck.chain;
        let a = flipflow::panel::End::A;
        let fa = na(chain.anchor_force_n(&d.world, a));
        let ma = na(chain.anchor_torque_n_m(&d.world, a));
        let pa = na(d.world.bodies[chain.anchor_a].translation()) - c.o_m;
        let ta = pa.cross(&fa) + ma;
        let w = &c.wrenches;
        worst_f = worst_f.max((w.force_n[0] - fa).norm() / fa.norm());
        worst_t = worst_t.max((w.torque_about_o_n_m[0] - ta).norm());
        // A force error at the panel's far end turns into this torque error.
        scale_t = scale_t.max(fa.norm() * span);
    }
    let rel_t = worst_t / scale_t;
    eprintln!(
        "bare panel: main frame's wrench against clamp A's reaction: force {worst_f:.2e}, \
         torque {rel_t:.2e} of |F_A|·span ({worst_t:.2e} N·m)"
    );
    assert!(worst_f < 3e-4, "force {worst_f:e}");
    assert!(rel_t < 3e-4, "torque {worst_t:e} N·m against {scale_t:e}");
}
