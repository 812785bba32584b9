//! Contract: the `x_only` frames world reproduces the lumped model (Eq. 18, Newmark)
//! at ω = 50, 70 and 90 rad/s — steady-state x1 and x2 amplitudes within 0.05 %,
//! 0.5 % and 0.06 %, phases within 0.01°, 0.18° and 0.025° (twice the differences
//! measured; they were 1 % and 2°). Both engines run the same scenario and the same
//! `spring` code; what differs is their time discretisation (lumped 512, testbed 2048
//! steps per period), largest at 70 rad/s next to the x2 resonance, where most of it
//! is the lumped model's own step (docs/testbed.md).

use flipflow::scenario::Scenario;

/// (ω rad/s, amplitude tolerance %, phase tolerance °): twice the largest of x1's and
/// x2's measured differences (testbed − lumped) —
/// 50 rad/s: x1 +0.0224 % −0.0045°, x2 +0.0195 % +0.0037°;
/// 70 rad/s: x1 −0.2434 % −0.0705°, x2 −0.1912 % −0.0886°;
/// 90 rad/s: x1 +0.0262 % −0.0073°, x2 +0.0258 % −0.0111°.
const TOLERANCES: [(f64, f64, f64); 3] =
    [(50.0, 0.05, 0.01), (70.0, 0.5, 0.18), (90.0, 0.06, 0.025)];

fn frames_at(omega: f64) -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/frames.ron");
    Scenario::load_with(
        std::path::Path::new(path),
        &[format!("machine.exciter.omega_rad_s={omega}")],
    )
    .unwrap()
}

fn check(omega: f64) {
    let (_, tolerance_pct, tolerance_deg) = *TOLERANCES.iter().find(|t| t.0 == omega).unwrap();
    let s = frames_at(omega);
    let c = flipflow::compare::compare(&s).unwrap();
    eprintln!("{c:#?}");
    assert!(c.steady_cycles >= 8, "too few steady cycles: {c:?}");
    for (name, sig) in [("x1", c.x1), ("x2", c.x2)] {
        assert!(
            sig.amplitude_diff_pct().abs() <= tolerance_pct,
            "ω = {omega}: {name} amplitude differs by {:.3} % ({sig:?})",
            sig.amplitude_diff_pct()
        );
        assert!(
            sig.phase_diff_deg().abs() <= tolerance_deg,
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
