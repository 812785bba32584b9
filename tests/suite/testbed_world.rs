//! Contracts of the testbed world: masses and box inertia, locked axes, the linear
//! machine against the closed-form steady state of Eq. 18, convergence in dt, and
//! bitwise determinism.

use crate::common;
use flipflow::engine::RunOptions;

use flipflow::analysis::cycles::harmonic;
use flipflow::scenario::{Scenario, X0Policy};
use flipflow::testbed::{self, Testbed, components::FrameRole};

fn frames() -> Scenario {
    Scenario::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/frames.ron"
    )))
    .unwrap()
}

#[test]
fn bodies_carry_the_paper_masses_and_box_inertia() {
    let s = frames();
    let mut tb = Testbed::new(&s).unwrap();
    for (role, mass, size) in [
        (
            FrameRole::MainFrame,
            s.machine.main_frame.mass_kg,
            s.testbed.main_frame_size_m,
        ),
        (
            FrameRole::FloatingFrame,
            s.machine.floating_frame.mass_kg,
            s.testbed.floating_frame_size_m,
        ),
    ] {
        let h = tb.body_handle(role).unwrap();
        let rb = &tb.physics().bodies[h];
        assert!(
            (rb.mass() - mass).abs() < 1e-9 * mass,
            "{role:?}: {}",
            rb.mass()
        );
        // Solid box: I_x = m(b² + c²)/12 etc.
        let [a, b, c] = size;
        let expected = [b * b + c * c, a * a + c * c, a * a + b * b].map(|q| mass * q / 12.0);
        let got = rb.mass_properties().local_mprops.principal_inertia();
        let mut got = [got.x, got.y, got.z];
        let mut exp = expected;
        got.sort_by(f64::total_cmp);
        exp.sort_by(f64::total_cmp);
        for (g, e) in got.iter().zip(exp) {
            assert!((g - e).abs() < 1e-9 * e, "{role:?}: inertia {g} vs {e}");
        }
    }
}

#[test]
fn x_only_keeps_every_other_degree_of_freedom_at_rest() {
    let s = frames();
    let mut tb = Testbed::new(&s).unwrap();
    let h = tb.body_handle(FrameRole::FloatingFrame).unwrap();
    let p0 = tb.physics().bodies[h].translation();
    for _ in 0..2000 {
        tb.step().unwrap();
    }
    let rb = &tb.physics().bodies[h];
    let p = rb.translation();
    assert!(p.x != p0.x, "x moves");
    assert_eq!(
        (p.y, p.z),
        (p0.y, p0.z),
        "gravity and forces do not move y, z"
    );
    assert_eq!(rb.angvel().length(), 0.0);
}

/// The machine made linear (no friction, no fractional force, fixed x0) has the
/// closed-form steady state of Eq. 18: Z·[X1, X2] = [F0, 0] with
/// Z = [[k1 − ω²(m1+m2) + iωc1, −ω²m2], [−ω²m2, ks − ω²m2 + iωcs]].
fn linear_scenario(omega: f64, panel_damping: f64) -> Scenario {
    let mut s = frames();
    s.machine.exciter.omega_rad_s = omega;
    s.machine.shear_springs.friction.enabled = false;
    s.machine.shear_springs.viscous.enabled = false;
    s.machine.shear_springs.x0_policy = X0Policy::Fixed { x0_mm: 5.0 };
    // Enough damping for the transient to die within the run (ζ ≈ 0.04 on x2).
    s.machine.panel.damping_n_s_per_m = panel_damping;
    s
}

fn closed_form(s: &Scenario) -> [(f64, f64); 2] {
    let m = &s.machine;
    let k_e = flipflow::spring::polynomial::stiffness_n_per_m(&m.shear_springs.elastic_poly, 5e-3);
    common::linear_two_dof(s, k_e)
        .response(m.exciter.force_amplitude_n(), m.exciter.omega_rad_s)
        .map(|h| (h.amplitude, h.lag_deg))
}

/// An angle difference wrapped to (−180°, 180°].
fn wrap_deg(d: f64) -> f64 {
    let d = d.rem_euclid(360.0);
    if d > 180.0 { d - 360.0 } else { d }
}

fn steady_fit(s: &Scenario, dt: Option<f64>) -> [(f64, f64); 2] {
    let mut s = s.clone();
    s.testbed.dt_s = dt;
    let tr = testbed::simulate(&s, RunOptions::for_duration(4.0))
        .unwrap()
        .trace;
    let w = s.machine.exciter.omega_rad_s;
    let period = s.period_s();
    // The last 20 whole periods.
    let t_end = tr.time_s[tr.len() - 1];
    let start = t_end - 20.0 * period;
    let i0 = tr.time_s.iter().position(|&t| t >= start).unwrap();
    let i1 = i0 + (20.0 * period / (tr.time_s[1] - tr.time_s[0])).round() as usize;
    let fit = |name| harmonic(&tr.time_s[i0..i1], &tr.channel(name).unwrap()[i0..i1], w);
    [fit("x1_m"), fit("x2_m")]
}

#[test]
fn linear_machine_matches_the_closed_form_steady_state() {
    for omega in [50.0, 90.0] {
        let s = linear_scenario(omega, 5000.0);
        let exact = closed_form(&s);
        let got = steady_fit(&s, None);
        for (name, (e, g)) in ["x1", "x2"].iter().zip(exact.iter().zip(&got)) {
            let rel = (g.0 - e.0) / e.0;
            assert!(
                rel.abs() < 2e-3,
                "ω={omega} {name}: amplitude {} vs {} ({rel:e})",
                g.0,
                e.0
            );
            assert!(
                wrap_deg(g.1 - e.1).abs() < 0.3,
                "ω={omega} {name}: phase {} vs {}",
                g.1,
                e.1
            );
        }
    }
}

#[test]
fn error_against_closed_form_shrinks_with_dt() {
    let s = linear_scenario(70.0, 5000.0);
    let exact = closed_form(&s);
    let err = |dt: f64| {
        let g = steady_fit(&s, Some(dt));
        wrap_deg(g[1].1 - exact[1].1).abs()
    };
    let (coarse, fine) = (err(4e-4), err(1e-4));
    // Symplectic Euler with explicit forces is first order: a 4× smaller dt cuts the
    // phase error about 4×; demand at least 2.5×.
    assert!(
        fine < coarse / 2.5,
        "phase error {coarse}° at 4e-4 s, {fine}° at 1e-4 s"
    );
}

#[test]
fn same_scenario_twice_gives_bitwise_identical_traces() {
    let s = frames();
    let a = testbed::simulate(&s, RunOptions::for_duration(0.5))
        .unwrap()
        .trace;
    let b = testbed::simulate(&s, RunOptions::for_duration(0.5))
        .unwrap()
        .trace;
    common::assert_bit_equal(&a, &b, "frames");
}

#[test]
fn same_scenario_twice_gives_byte_identical_recordings() {
    // Nothing in a recording depends on the wall clock: same scenario, same bytes.
    let s = frames();
    let dir = std::env::temp_dir().join(format!("flipflow-det-{}", std::process::id()));
    let record = |name: &str| {
        let path = dir.join(name);
        let mut tb = Testbed::new(&s).unwrap();
        let meta = flipflow::record::Metadata::new("testbed", &s.to_ron(), s.seed, tb.dt_s());
        tb.start_recording(&path, &meta).unwrap();
        for _ in 0..5000 {
            tb.step().unwrap();
        }
        tb.finish_recording().unwrap();
        std::fs::read(&path).unwrap()
    };
    let (a, b) = (record("a.mcap"), record("b.mcap"));
    assert!(a.len() > 1000);
    assert!(a == b, "recordings differ");
    std::fs::remove_dir_all(&dir).unwrap();
}
