//! Contract: the `x_only` frames world reproduces the lumped model (Eq. 18, Newmark)
//! at ω = 50, 70 and 90 rad/s — steady-state x1 and x2 amplitudes within 1 %,
//! phases within 2°. Both engines run the same scenario and the same `spring` code.

use flipflow::scenario::Scenario;

/// The acceptance tolerances of the issue.
const TOLERANCE_PCT: f64 = 1.0;
const TOLERANCE_DEG: f64 = 2.0;

fn frames_at(omega: f64) -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/frames.ron");
    Scenario::load_with(
        std::path::Path::new(path),
        &[format!("machine.exciter.omega_rad_s={omega}")],
    )
    .unwrap()
}

fn check(omega: f64) {
    let s = frames_at(omega);
    let c = flipflow::compare::compare(&s).unwrap();
    eprintln!("{c:#?}");
    assert!(c.steady_cycles >= 8, "too few steady cycles: {c:?}");
    for (name, sig) in [("x1", c.x1), ("x2", c.x2)] {
        assert!(
            sig.amplitude_diff_pct().abs() <= TOLERANCE_PCT,
            "ω = {omega}: {name} amplitude differs by {:.3} % ({sig:?})",
            sig.amplitude_diff_pct()
        );
        assert!(
            sig.phase_diff_deg().abs() <= TOLERANCE_DEG,
            "ω = {omega}: {name} phase differs by {:.3}° ({sig:?})",
            sig.phase_diff_deg()
        );
    }
}

#[test]
fn frames_world_matches_lumped_at_50_rad_s() {
    check(50.0);
}

#[test]
fn frames_world_matches_lumped_at_70_rad_s() {
    check(70.0);
}

#[test]
fn frames_world_matches_lumped_at_90_rad_s() {
    check(90.0);
}
