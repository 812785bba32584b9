//! Contract: the same scenario gives bitwise-identical traces, and a parallel sweep
//! gives the same numbers as the points run one by one.

use flipflow::engine::RunOptions;
use flipflow::lumped::simulate;
use flipflow::lumped::sweep::sweep;
use flipflow::numeric::linspace;
use flipflow::scenario::Scenario;

#[test]
fn same_scenario_same_bits() {
    let s = Scenario::default();
    let a = simulate(&s, RunOptions::default()).unwrap();
    let b = simulate(&s, RunOptions::default()).unwrap();
    assert_eq!(a.trace, b.trace);
    assert_eq!(a.steady, b.steady);
}

#[test]
fn parallel_sweep_equals_serial_runs() {
    let s = Scenario::default();
    let omegas = linspace(60.0, 80.0, 4);
    let points = sweep(&s, &omegas, &|| {}).unwrap();
    for (p, &w) in points.iter().zip(&omegas) {
        let mut t = s.clone();
        t.machine.exciter.omega_rad_s = w;
        let r = simulate(&t, RunOptions::motion()).unwrap();
        assert_eq!(p.x2_m.to_bits(), r.steady.x2.steady_mean.to_bits());
        assert_eq!(p.x1_m.to_bits(), r.steady.x1.steady_mean.to_bits());
    }
}
