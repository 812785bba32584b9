//! The systems of the fixed step schedule, in order:
//!
//! ```text
//! StepSet::Forces:   clear_forces → exciters → kelvin_voigt_elements → shear_spring_banks
//! StepSet::Coupling: (worlds attached to the frames: the loaded machine's deck)
//! StepSet::Physics:  physics_step
//! StepSet::Sense:    sensors (and attached worlds' sensing)
//! StepSet::Record:   record
//! StepSet::RecordAttached: (attached worlds' recording)
//! StepSet::Advance:  advance_clock
//! ```
//!
//! The sets are chained; a module that attaches systems to the testbed (the loaded
//! machine) puts them in a set instead of naming this module's functions.
//!
//! Force generators read each body's [`Kinematics`] at t_n and apply their forces
//! explicitly with `add_force` (rapier then integrates them with symplectic Euler).
//! Rapier accumulates user forces until reset, and `reset_forces` leaves torques, so
//! `clear_forces` resets both on every body each step.

use bevy_ecs::prelude::*;
use rapier3d_f64::prelude::Vector;

use super::TestbedError;
use super::channels;
use super::components::*;
use super::resources::{Physics, RecordingSlot, StepClock, TraceSink, WatchdogBounds};
use crate::spring::SpringForce;

/// The phases of one step of the testbed's schedule, run in this order.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StepSet {
    /// Force generators on the frames at t_n.
    Forces,
    /// Attached worlds: their forces on the frames and their own step.
    Coupling,
    /// The frames' rapier step.
    Physics,
    /// Sensors read the state at t_{n+1}.
    Sense,
    /// The frames' trace sample and recording.
    Record,
    /// Attached worlds' trace and recording, after the frames'.
    RecordAttached,
    /// The step clock advances.
    Advance,
}

/// Reset the user forces and torques of every body.
pub fn clear_forces(mut phys: ResMut<Physics>, bodies: Query<&BodyLink>) {
    for link in &bodies {
        if let Some(rb) = phys.0.bodies.get_mut(link.0) {
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
    }
}

fn add_x_force(phys: &mut Physics, links: &Query<&BodyLink>, body: Entity, force_n: f64) {
    if let Ok(link) = links.get(body)
        && let Some(rb) = phys.0.bodies.get_mut(link.0)
    {
        rb.add_force(Vector::new(force_n, 0.0, 0.0), false);
    }
}

/// Relative x displacement and velocity of `pair.b` with respect to `pair.a`.
fn relative(kin: &Query<&Kinematics>, pair: &BodyPair) -> (f64, f64) {
    match (kin.get(pair.a), kin.get(pair.b)) {
        (Ok(a), Ok(b)) => (b.x_m - a.x_m, b.v_m_s - a.v_m_s),
        _ => (0.0, 0.0),
    }
}

/// Apply each exciter's F0·cos(ωt_n) to its body.
pub fn exciters(
    clock: Res<StepClock>,
    mut phys: ResMut<Physics>,
    mut q: Query<(&Exciter, &mut ElementForce)>,
    links: Query<&BodyLink>,
) {
    let t = clock.time_s();
    for (ex, mut f) in &mut q {
        f.0 = ex.force_amplitude_n * (ex.omega_rad_s * t).cos();
        add_x_force(&mut phys, &links, ex.body, f.0);
    }
}

/// Apply every Kelvin–Voigt element (support springs, panel element):
/// F = k·x + c·ẋ of the pair's relative motion, +F on `a`, −F on `b`.
pub fn kelvin_voigt_elements(
    mut phys: ResMut<Physics>,
    mut q: Query<(&KelvinVoigt, &BodyPair, &mut ElementForce)>,
    kin: Query<&Kinematics>,
    links: Query<&BodyLink>,
) {
    for (kv, pair, mut f) in &mut q {
        let (x, v) = relative(&kin, pair);
        f.0 = kv.stiffness_n_per_m * x + kv.damping_n_s_per_m * v;
        add_x_force(&mut phys, &links, pair.a, f.0);
        add_x_force(&mut phys, &links, pair.b, -f.0);
    }
}

/// Apply every shear-spring bank: F = count·F_spring(x2), +F on the main frame, −F
/// on the floating frame.
///
/// The spring is committed at x_n for n ≥ 1 and only evaluated (trial) at the rest
/// state x_0: the same sequence of accepted states x_1, x_2, … as the lumped model's
/// Newmark steps, so the friction reversal memory, the fractional history and the
/// x0 period windows line up step for step.
pub fn shear_spring_banks(
    clock: Res<StepClock>,
    mut phys: ResMut<Physics>,
    mut q: Query<(&mut ShearSpringBank, &BodyPair, &mut ElementForce)>,
    kin: Query<&Kinematics>,
    links: Query<&BodyLink>,
) {
    for (mut bank, pair, mut f) in &mut q {
        let (x, _) = relative(&kin, pair);
        let one = if clock.step == 0 {
            bank.spring.trial(x)
        } else {
            bank.spring.commit(x)
        };
        let n = bank.count as f64;
        bank.force = SpringForce {
            elastic_n: n * one.elastic_n,
            friction_n: n * one.friction_n,
            viscous_n: n * one.viscous_n,
            tangent_n_per_m: n * one.tangent_n_per_m,
        };
        f.0 = bank.force.total_n();
        add_x_force(&mut phys, &links, pair.a, f.0);
        add_x_force(&mut phys, &links, pair.b, -f.0);
    }
}

/// Advance rapier by one step.
pub fn physics_step(mut phys: ResMut<Physics>) {
    phys.0.step();
}

/// Measure every body after the step (time t_{n+1}); a non-finite state or a frame
/// beyond the watchdog's displacement bound stops the run.
pub fn sensors(
    clock: Res<StepClock>,
    phys: Res<Physics>,
    bounds: Res<WatchdogBounds>,
    mut q: Query<(&BodyLink, &FrameRole, &Kinematics, &mut Measured)>,
    mut slot: NonSendMut<RecordingSlot>,
) {
    for (link, role, kin, mut m) in &mut q {
        let Some(rb) = phys.0.bodies.get(link.0) else {
            continue;
        };
        let p = rb.translation();
        let v = rb.linvel();
        m.0 = Kinematics {
            rest_m: kin.rest_m,
            x_m: p.x - kin.rest_m.x,
            v_m_s: v.x,
            position_m: p,
            rotation: *rb.rotation(),
        };
        if slot.error.is_some() {
            continue;
        }
        let (t, step) = (clock.time_s() + clock.dt_s, clock.step + 1);
        let found = crate::watchdog::check_value(
            m.0.x_m,
            Some(bounds.frame_displacement_m),
            role.name(),
            "x displacement from rest (m)",
            t,
            step,
        )
        .or_else(|| {
            crate::watchdog::check_value(m.0.v_m_s, None, role.name(), "x velocity (m/s)", t, step)
        });
        if let Some(d) = found {
            slot.error = Some(TestbedError::Diverged(d.with_hint(
                "reduce testbed.dt_s (or raise testbed.steps_per_period), or check the \
                 masses, stiffnesses and the excitation",
            )));
        }
    }
}

fn force_of<F: bevy_ecs::query::QueryFilter>(q: &Query<&ElementForce, F>) -> f64 {
    q.iter().map(|f| f.0).sum()
}

/// Append the sample of t_n (state at t_n and the forces applied at t_n) to the
/// trace at its decimation, and to the recording at its rates.
#[allow(clippy::too_many_arguments)]
pub fn record(
    clock: Res<StepClock>,
    frames: Query<(&FrameRole, &Kinematics, &BoxGeometry)>,
    exciter: Query<&ElementForce, With<Exciter>>,
    support: Query<&ElementForce, With<SupportSpring>>,
    shear: Query<&ShearSpringBank>,
    panel: Query<&ElementForce, With<PanelElement>>,
    frames_3d: Option<Res<super::resources::Frames3dState>>,
    mut sink: ResMut<TraceSink>,
    mut slot: NonSendMut<RecordingSlot>,
) {
    let find = |role| {
        frames
            .iter()
            .find(|(r, _, _)| **r == role)
            .map(|(_, k, _)| *k)
    };
    let (Some(main), Some(float)) = (find(FrameRole::MainFrame), find(FrameRole::FloatingFrame))
    else {
        return;
    };
    let bank = shear
        .iter()
        .fold((SpringForce::default(), 0.0), |(acc, _), b| {
            let f = SpringForce {
                elastic_n: acc.elastic_n + b.force.elastic_n,
                friction_n: acc.friction_n + b.force.friction_n,
                viscous_n: acc.viscous_n + b.force.viscous_n,
                tangent_n_per_m: acc.tangent_n_per_m + b.force.tangent_n_per_m,
            };
            (f, b.spring.x0_m())
        });
    // The order of `channels::ALL`.
    let mut sample = [
        main.x_m,
        float.x_m - main.x_m,
        main.v_m_s,
        float.v_m_s - main.v_m_s,
        force_of(&exciter),
        bank.0.elastic_n,
        bank.0.friction_n,
        bank.0.viscous_n,
        force_of(&panel),
        force_of(&support),
        bank.1,
    ];
    debug_assert_eq!(sample.len(), channels::ALL.len());
    if let Some(f3) = &frames_3d {
        sample[4..].copy_from_slice(&f3.forces);
    }
    let t = clock.time_s();
    if clock.step.is_multiple_of(sink.every) {
        match &frames_3d {
            Some(f3) => {
                let mut all = sample.to_vec();
                all.extend_from_slice(&f3.extra);
                sink.trace.push(t, &all);
            }
            None => sink.trace.push(t, &sample),
        }
    }
    let slot = &mut *slot;
    if let Some(rec) = slot.recording.as_mut() {
        let mut r = rec.log_numeric(clock.step, t, &sample);
        if let (true, Some(pair), Some(f3)) = (r.is_ok(), slot.frames_3d.as_mut(), &frames_3d)
            && rec.wants_numeric(clock.step)
        {
            r = rec.log_scalar_pair(pair, t, &f3.extra);
        }
        if r.is_ok() && rec.wants_display(clock.step) {
            let bodies: Vec<_> = frames.iter().collect();
            r = rec.log_display(t, &bodies);
        }
        if let Err(e) = r {
            slot.error.get_or_insert(e.into());
        }
    }
}

/// Latch the measured state as the state of the next step and advance the clock.
pub fn advance_clock(mut clock: ResMut<StepClock>, mut q: Query<(&mut Kinematics, &Measured)>) {
    for (mut k, m) in &mut q {
        *k = m.0;
    }
    clock.step += 1;
}

fn vec3(v: Vector) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(v.x, v.y, v.z)
}

fn glam3(v: nalgebra::Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// The 3D frames' states at t_n, read from their rapier bodies.
pub fn frames_3d_states(
    phys: &Physics,
    handles: &[rapier3d_f64::prelude::RigidBodyHandle; 2],
) -> [super::machine3d::BodyState; 2] {
    handles.map(|h| {
        let rb = &phys.0.bodies[h];
        let q = rb.rotation();
        super::machine3d::BodyState {
            com_m: vec3(rb.center_of_mass()),
            rotation: nalgebra::UnitQuaternion::new_normalize(nalgebra::Quaternion::new(
                q.w, q.x, q.y, q.z,
            )),
            velocity_m_s: vec3(rb.linvel()),
            angvel_rad_s: vec3(rb.angvel()),
        }
    })
}

/// The 3D machine's forces (`testbed.x_only: false`): every element at its mount
/// points and the exciter, as forces and torques about the frames' centres of mass
/// ([`super::machine3d::Machine3d::forces`]); each shear spring's RSS is committed at
/// its dynamic deflection like the x-only bank's (trial at step 0). Also stores the
/// step's trace values.
pub fn frames_3d_forces(
    clock: Res<StepClock>,
    mut phys: ResMut<Physics>,
    mut state: ResMut<super::resources::Frames3dState>,
    sink: Res<TraceSink>,
    slot: NonSend<RecordingSlot>,
) {
    let st = &mut *state;
    let states = frames_3d_states(&phys, &st.handles);
    let mut x = std::mem::take(&mut st.deflections);
    st.machine.shear_deflections_into(&states, &mut x);
    let mut sum = SpringForce::default();
    let mut rss = std::mem::take(&mut st.rss);
    rss.clear();
    for (spring, xi) in st.springs.iter_mut().zip(&x) {
        let f = if clock.step == 0 {
            spring.trial(*xi)
        } else {
            spring.commit(*xi)
        };
        sum.elastic_n += f.elastic_n;
        sum.friction_n += f.friction_n;
        sum.viscous_n += f.viscous_n;
        rss.push(f.total_n());
    }
    let t = clock.time_s();
    let f = st.machine.forces(&states, t, &rss);
    st.deflections = x;
    st.rss = rss;
    for (i, h) in st.handles.iter().enumerate() {
        if let Some(rb) = phys.0.bodies.get_mut(*h) {
            rb.add_force(glam3(f.force_n[i]), false);
            rb.add_torque(glam3(f.torque_n_m[i]), false);
        }
    }
    let (mut support, mut panel) = (0.0, 0.0);
    for (e, on_b) in st.machine.elements.iter().zip(&f.element_on_b_n) {
        match e.kind {
            super::machine3d::ElementKind::Support => support -= on_b.x,
            super::machine3d::ElementKind::Panel => panel -= on_b.x,
            super::machine3d::ElementKind::Shear(_) => {}
        }
    }
    let ex = &st.machine.exciter;
    st.forces = [
        f.exciter_n.dot(&ex.direction),
        sum.elastic_n,
        sum.friction_n,
        sum.viscous_n,
        panel - st.static_x_n.1,
        support - st.static_x_n.0,
        st.springs.first().map(|s| s.x0_m()).unwrap_or(0.0),
    ];
    // The 12 displacements and the points only on the steps the trace or the
    // recording samples.
    let wanted = clock.step.is_multiple_of(sink.every)
        || slot
            .recording
            .as_ref()
            .is_some_and(|r| r.wants_numeric(clock.step));
    if !wanted {
        return;
    }
    st.extra.clear();
    st.extra
        .extend_from_slice(&st.machine.displacements(&states));
    for p in &st.machine.points {
        let u = st.machine.point_displacement(&states, p);
        st.extra.extend_from_slice(&[u.x, u.y, u.z]);
    }
}
