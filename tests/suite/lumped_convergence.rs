//! Contract: halving the time step changes the baseline x2 amplitude by < 0.2 %.

use flipflow::engine::RunOptions;
use flipflow::lumped::simulate;
use flipflow::scenario::Scenario;

#[test]
fn halving_dt_changes_baseline_amplitude_little() {
    let coarse = Scenario::default();
    let mut fine = coarse.clone();
    fine.solver.steps_per_period = 2 * coarse.solver.steps_per_period;
    let a = simulate(&coarse, RunOptions::default())
        .unwrap()
        .steady
        .x2
        .steady_mean;
    let b = simulate(&fine, RunOptions::default())
        .unwrap()
        .steady
        .x2
        .steady_mean;
    let rel = (a - b).abs() / b;
    assert!(
        rel < 2e-3,
        "x2: {a:e} at 512 steps/period, {b:e} at 1024 (rel {rel:e})"
    );
}
