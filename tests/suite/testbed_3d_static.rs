//! Contract: the 3D machine starts from its solved static equilibrium under gravity.
//! On an inclined deck (α = 10°, so gravity also loads the supports across their axis
//! and the shear springs in shear) with the main frame's centre of mass off its box
//! centre (so the equilibrium is rotated), the element deflections balance gravity: the
//! support springs' K·d carry the whole machine's weight and the floating frame's
//! springs its own, within 0.1 % (computed from each element's stiffness and
//! deflection, not from the solver's residual); and with the exciter off the testbed
//! stays at rest (every degree of freedom below 1e-9 m or rad over 1 s).

use flipflow::scenario::Scenario;
use flipflow::testbed::machine3d::{Body, Machine3d};
use nalgebra::Vector3;

fn inclined() -> Scenario {
    let mut s = Scenario::default();
    s.testbed.x_only = false;
    let f3 = &mut s.testbed.frames_3d;
    f3.deck_inclination_deg = 10.0;
    f3.exciter.angle_deg = 45.0;
    f3.main_frame_com_m = [0.2, -0.1, 0.05];
    s.machine.exciter.unbalance_mass_kg = 0.0;
    s.validate().unwrap();
    s
}

#[test]
fn element_deflections_balance_gravity() {
    let s = inclined();
    let m3 = Machine3d::new(&s).unwrap();
    let eq = &m3.equilibrium;
    let g = m3.gravity_m_s2;
    let (mut on_main_from_ground, mut on_floating) = (Vector3::zeros(), Vector3::zeros());
    for e in &m3.elements {
        let d = m3.deflection(eq, e).0;
        let mut f = e.stiffness * d;
        if let Some(sh) = e.shear {
            f += sh.direction * (sh.static_stiffness_n_per_m * sh.direction.dot(&d));
        }
        match (e.a, e.b) {
            (Body::Ground, Body::Main) => on_main_from_ground -= f,
            (Body::Main, Body::Floating) => on_floating -= f,
            other => panic!("unexpected pair {other:?}"),
        }
    }
    let weight_all = g * (m3.frames[0].mass_kg + m3.frames[1].mass_kg);
    let weight_floating = g * m3.frames[1].mass_kg;
    let r1 = (on_main_from_ground + weight_all).norm() / weight_all.norm();
    let r2 = (on_floating + weight_floating).norm() / weight_floating.norm();
    eprintln!(
        "supports carry {on_main_from_ground:?} N against {weight_all:?} N (rel {r1:.2e}); shear springs and panel {on_floating:?} against {weight_floating:?} (rel {r2:.2e}); {} Newton iterations",
        m3.equilibrium_iterations
    );
    assert!(r1 < 1e-3 && r2 < 1e-3, "{r1:e} {r2:e}");
    // The solve moved the frames: a sag of millimetres and a small rotation.
    let sag = m3.frames[0].com_m.y - eq[0].com_m.y;
    assert!(sag > 1e-4 && sag < 0.1, "main frame sag {sag} m");
    assert!(
        eq[0].rotation.angle() > 1e-7,
        "the offset centre of mass rotates the frame"
    );
}

#[test]
fn without_excitation_the_machine_stays_at_rest() {
    let s = inclined();
    let run =
        flipflow::testbed::simulate(&s, flipflow::engine::RunOptions::for_duration(1.0)).unwrap();
    let mut worst = 0.0f64;
    for (name, _) in flipflow::channels::FRAMES_3D {
        let c = run.trace.channel(name).unwrap();
        let m = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        worst = worst.max(m);
        assert!(m < 1e-9, "{name} moved {m:e} from the equilibrium");
    }
    eprintln!("largest motion from the equilibrium over 1 s: {worst:.3e}");
}
