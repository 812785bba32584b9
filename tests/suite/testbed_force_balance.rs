//! Contract: the force generators push the frames equally and oppositely, and rapier
//! integrates exactly the forces the trace reports. With symplectic Euler,
//! v_{n+1} = v_n + dt·F_n/m per body, so step by step
//!   floating frame:  m2·Δv_f = −dt·(F_E + F_F + F_V + F_panel)
//!   both frames:     m1·Δv1 + m2·Δv_f = dt·(F_exciter − F_support)
//! (the internal spring forces cancel only if they are equal and opposite).

use flipflow::engine::RunOptions;
use flipflow::scenario::Scenario;
use flipflow::testbed;

#[test]
fn momentum_changes_by_the_external_impulse_only() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/frames.ron");
    let mut s = Scenario::load(std::path::Path::new(path)).unwrap();
    s.testbed.trace_samples_per_period = s.testbed.steps_per_period; // every step
    let tr = testbed::simulate(&s, RunOptions::for_duration(0.5))
        .unwrap()
        .trace;
    let (m1, m2) = (
        s.machine.main_frame.mass_kg,
        s.machine.floating_frame.mass_kg,
    );
    let dt = s.testbed.dt_s(s.machine.exciter.omega_rad_s);
    let ch = |n| tr.channel(n).unwrap();
    let (v1, v2) = (ch("v1_m_s"), ch("v2_m_s"));
    let (fex, fsup, fpan) = (
        ch("exciter_force_n"),
        ch("support_force_n"),
        ch("panel_force_n"),
    );
    let (fe, ff, fv) = (
        ch("rss_elastic_force_n"),
        ch("rss_friction_force_n"),
        ch("rss_viscous_force_n"),
    );
    let mut worst_internal: f64 = 0.0;
    let mut worst_total: f64 = 0.0;
    for n in 0..tr.len() - 1 {
        let vf = |i: usize| v1[i] + v2[i];
        let internal = fe[n] + ff[n] + fv[n] + fpan[n];
        let scale = dt * (internal.abs() + fex[n].abs() + fsup[n].abs() + 1.0);
        let r_float = m2 * (vf(n + 1) - vf(n)) + dt * internal;
        let r_total = m1 * (v1[n + 1] - v1[n]) + m2 * (vf(n + 1) - vf(n)) - dt * (fex[n] - fsup[n]);
        worst_internal = worst_internal.max(r_float.abs() / scale);
        worst_total = worst_total.max(r_total.abs() / scale);
    }
    assert!(
        tr.channel("x2_m").unwrap().iter().any(|x| x.abs() > 1e-4),
        "the frames moved"
    );
    // Round-off of velocities ~1e-16 relative, divided by dt·F/m: allow 1e-6.
    assert!(
        worst_internal < 1e-6,
        "floating frame impulse residual {worst_internal:e}"
    );
    assert!(worst_total < 1e-6, "total impulse residual {worst_total:e}");
}
