//! Contract: the linear 3D machine. With constant k_e (fixed x0) and the RSS friction
//! and fractional terms off, the testbed's 3D frames (`testbed.x_only: false`, rapier,
//! explicit forces at the mount points) and the 12-DOF linearisation behind
//! `flipflow modes` are the same system:
//! - free decay (damping and excitation off, two impulses, one on each frame): each
//!   modal coordinate oscillates at the frequency `flipflow modes` prints within 0.5 %,
//!   for all twelve modes;
//! - energy (damping and excitation off): kinetic + elastic + gravitational energy is
//!   conserved within 0.1 % of the vibration energy over 10 s;
//! - forced response (damping on, a linear exciter at β = 35° through a point offset
//!   from the centre of mass, and a circular one through the same point): the steady
//!   amplitudes of three points in three directions equal the frequency-domain
//!   solution (K − ω²M + iωC)X = F within 1 %.
//!
//! The world is `worlds/frames.ron` with its default geometry: the floating frame sits
//! 0.75 m above the main frame, so x couples with pitch and every mode is a mixture.

use flipflow::modes::{linear_machine, undamped_modes};
use flipflow::scenario::{Scenario, X0Policy};
use flipflow::testbed::Testbed;
use flipflow::testbed::machine3d::{BodyState, DOF, Machine3d};
use flipflow::testbed::resources::{Frames3dState, Physics};
use flipflow::testbed::systems::frames_3d_states;
use nalgebra::{DMatrix, DVector, Vector3};

fn linear_world(damped: bool, excited: bool) -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/frames.ron");
    let mut s =
        Scenario::load_with(std::path::Path::new(path), &["testbed.x_only=false".into()]).unwrap();
    let m = &mut s.machine;
    m.shear_springs.friction.enabled = false;
    m.shear_springs.viscous.enabled = false;
    m.shear_springs.x0_policy = X0Policy::Fixed { x0_mm: 9.58 };
    let f3 = &mut s.testbed.frames_3d;
    if damped {
        m.panel.damping_n_s_per_m = 20_000.0;
        f3.rss_across_damping_n_s_per_m = 2_000.0;
        f3.rss_compression_damping_n_s_per_m = 2_000.0;
    } else {
        m.support.damping_n_s_per_m = 0.0;
        m.panel.damping_n_s_per_m = 0.0;
    }
    if !excited {
        m.exciter.unbalance_mass_kg = 0.0;
    }
    f3.exciter.angle_deg = 35.0;
    f3.exciter.point_m = Some([0.8, 0.3, 0.4]);
    s.validate().unwrap();
    s
}

/// Generalized impulse (12) of an impulse `j` (N·s) at point `p` of frame `i`.
fn impulse(m3: &Machine3d, i: usize, p: Vector3<f64>, j: Vector3<f64>) -> DVector<f64> {
    let r = p - m3.equilibrium[i].com_m;
    let t = r.cross(&j);
    let mut g = DVector::zeros(DOF);
    for k in 0..3 {
        g[6 * i + k] = j[k];
        g[6 * i + 3 + k] = t[k];
    }
    g
}

/// Start the testbed's frames with the velocities `qdot` (12).
fn kick(tb: &mut Testbed, qdot: &DVector<f64>) {
    let handles = tb.world().resource::<Frames3dState>().handles;
    let mut phys = tb.world_mut().resource_mut::<Physics>();
    for (i, h) in handles.iter().enumerate() {
        let rb = &mut phys.0.bodies[*h];
        let o = 6 * i;
        rb.set_linvel(
            rapier3d_f64::prelude::Vector::new(qdot[o], qdot[o + 1], qdot[o + 2]),
            true,
        );
        rb.set_angvel(
            rapier3d_f64::prelude::Vector::new(qdot[o + 3], qdot[o + 4], qdot[o + 5]),
            true,
        );
    }
}

fn two_impulses(m3: &Machine3d, mass: &DMatrix<f64>) -> DVector<f64> {
    let p = impulse(
        m3,
        0,
        Vector3::new(1.6, 0.5, 1.1),
        Vector3::new(4.0, 2.4, 1.2),
    ) + impulse(
        m3,
        1,
        Vector3::new(-1.5, 0.9, -1.0),
        Vector3::new(1.6, 4.0, 2.8),
    );
    mass.clone().lu().solve(&p).unwrap()
}

/// Frequency of `y` sampled at `t` from its zero crossings (linear interpolation), Hz.
fn zero_crossing_hz(t: &[f64], y: &[f64]) -> (f64, usize) {
    let mut times = Vec::new();
    for i in 1..y.len() {
        if (y[i - 1] < 0.0) != (y[i] < 0.0) {
            let f = y[i - 1] / (y[i - 1] - y[i]);
            times.push(t[i - 1] + f * (t[i] - t[i - 1]));
        }
    }
    let n = times.len();
    ((n - 1) as f64 / (2.0 * (times[n - 1] - times[0])), n)
}

#[test]
fn free_decay_shows_every_printed_mode_frequency() {
    let s = linear_world(false, false);
    let (m3, lin, _, _, _) = linear_machine(&s).unwrap();
    let modes = undamped_modes(&lin).unwrap();
    let report = flipflow::modes::analyse(&s).unwrap();
    let qdot = two_impulses(&m3, &lin.mass);
    let mut tb = Testbed::new(&s).unwrap();
    kick(&mut tb, &qdot);
    tb.run(&mut flipflow::engine::RunOptions::for_duration(4.0))
        .unwrap();
    let tr = tb.trace();
    let cols: Vec<&[f64]> = flipflow::channels::FRAMES_3D
        .iter()
        .map(|(n, _)| tr.channel(n).unwrap())
        .collect();
    let mut worst = 0.0f64;
    for (k, (w, phi)) in modes.iter().enumerate() {
        let phi = DVector::from_column_slice(phi);
        let mphi = &lin.mass * &phi;
        let excited = mphi.dot(&qdot).abs();
        let eta: Vec<f64> = (0..tr.len())
            .map(|n| (0..DOF).map(|i| mphi[i] * cols[i][n]).sum())
            .collect();
        let (f, crossings) = zero_crossing_hz(&tr.time_s, &eta);
        let printed = report.modes[k].frequency_hz;
        let rel = (f - printed).abs() / printed;
        worst = worst.max(rel);
        eprintln!(
            "mode {:>2}: printed {printed:.5} Hz, free decay {f:.5} Hz ({crossings} crossings), rel {rel:.2e}, modal velocity {excited:.2e}",
            k + 1
        );
        assert!((w / std::f64::consts::TAU - printed).abs() < 1e-9 * printed);
        assert!(excited > 1e-4, "mode {} is not excited", k + 1);
        assert!(crossings >= 20, "mode {}: {crossings} crossings", k + 1);
        assert!(rel < 5e-3, "mode {}: {f} Hz vs printed {printed} Hz", k + 1);
    }
    eprintln!("worst relative frequency difference: {worst:.3e}");
}

#[test]
fn energy_is_conserved_without_damping_and_excitation() {
    let s = linear_world(false, false);
    let (m3, lin, _, k_dyn, _) = linear_machine(&s).unwrap();
    let qdot = two_impulses(&m3, &lin.mass);
    let mut tb = Testbed::new(&s).unwrap();
    kick(&mut tb, &qdot);
    let handles = tb.world().resource::<Frames3dState>().handles;
    let v_eq = m3.potential_energy_j(&m3.equilibrium, k_dyn);
    let read = |tb: &Testbed| frames_3d_states(tb.world().resource::<Physics>(), &handles);
    // rapier steps v_{n+1} = v_n + a_n dt, then x_{n+1} = x_n + v_{n+1} dt: after a step
    // the world holds (x_n, v_n), v_n the velocity that arrived at x_n; the velocity at
    // x_n is the mean of v_n and the next step's v_{n+1} (the leapfrog's synchronised
    // velocity, whose energy error is of order (ω dt)², not ω dt).
    let energy = |at: &[BodyState; 2], after: &[BodyState; 2]| {
        let mut mid = *at;
        for i in 0..2 {
            mid[i].velocity_m_s = 0.5 * (at[i].velocity_m_s + after[i].velocity_m_s);
            mid[i].angvel_rad_s = 0.5 * (at[i].angvel_rad_s + after[i].angvel_rad_s);
        }
        m3.kinetic_energy_j(&mid) + m3.potential_energy_j(&mid, k_dyn) - v_eq
    };
    tb.step().unwrap();
    let mut cur = read(&tb);
    let steps = (10.0 / tb.dt_s()).round() as u64;
    let (mut e0, mut worst) = (None, 0.0f64);
    for _ in 0..steps {
        tb.step().unwrap();
        let next = read(&tb);
        let e = energy(&cur, &next);
        let e0 = *e0.get_or_insert(e);
        worst = worst.max((e - e0).abs() / e0);
        cur = next;
    }
    let e0 = e0.unwrap();
    eprintln!("vibration energy {e0:.4e} J; largest relative change over 10 s {worst:.3e}");
    assert!(e0 > 1e-3, "too little energy to test: {e0}");
    assert!(worst < 1e-3, "energy changed by {worst:e} of {e0} J");
}

#[test]
fn forced_response_matches_the_frequency_domain_solution() {
    forced_response(linear_world(true, true));
}

#[test]
fn circular_exciter_response_matches_the_frequency_domain_solution() {
    let mut s = linear_world(true, true);
    s.testbed.frames_3d.exciter.kind = flipflow::scenario::ExciterKind::Circular;
    forced_response(s);
}

/// The steady amplitudes of the traced points in x, y, z against the frequency-domain
/// solution, within 1 %.
fn forced_response(s: Scenario) {
    let (m3, lin, _, _, _) = linear_machine(&s).unwrap();
    let omega = s.machine.exciter.omega_rad_s;
    let x = lin.response(omega).unwrap();
    let mut tb = Testbed::new(&s).unwrap();
    tb.run(&mut flipflow::engine::RunOptions::for_duration(3.0))
        .unwrap();
    let tr = tb.trace();
    let per_period = (std::f64::consts::TAU / omega / tb.dt_s()).round() as usize
        / tb.config().trace_decimation(omega) as usize;
    let n = 4 * per_period;
    let start = tr.len() - n - 1;
    let mut worst = 0.0f64;
    for p in &m3.points {
        let eq = m3.material_point(&m3.equilibrium, p.body, &p.position_m).0;
        let b = if p.body == flipflow::testbed::machine3d::Body::Main {
            0
        } else {
            1
        };
        let r = (eq - m3.equilibrium[b].com_m).map(|c| nalgebra::Complex::new(c, 0.0));
        let u = Vector3::new(x[6 * b], x[6 * b + 1], x[6 * b + 2]);
        let th = Vector3::new(x[6 * b + 3], x[6 * b + 4], x[6 * b + 5]);
        let want = u + th.cross(&r);
        for (k, dir) in ["x", "y", "z"].iter().enumerate() {
            let c = tr.channel(&format!("{}_{dir}_m", p.name)).unwrap();
            let (mut a, mut bs) = (0.0, 0.0);
            for (ci, ti) in c[start..start + n].iter().zip(&tr.time_s[start..start + n]) {
                let wt = omega * ti;
                a += ci * wt.cos();
                bs += ci * wt.sin();
            }
            let got = (2.0 / n as f64) * a.hypot(bs);
            let w = want[k].norm();
            let rel = (got - w).abs() / w;
            worst = worst.max(rel);
            eprintln!(
                "{} {dir}: testbed {got:.5e} m, frequency domain {w:.5e} m, rel {rel:.2e}",
                p.name
            );
            assert!(rel < 1e-2, "{} {dir}: {got:e} vs {w:e}", p.name);
        }
    }
    eprintln!("worst relative amplitude difference: {worst:.3e}");
}
