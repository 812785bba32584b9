//! Contract: over a 6 s baseline run the fast sum-of-exponentials fractional
//! derivative gives a viscoelastic force within 1e-3 (relative to its peak) of the
//! full Grünwald–Letnikov reference.

use flipflow::engine::RunOptions;
use flipflow::lumped::simulate;
use flipflow::scenario::{FractionalMethod, Scenario};

#[test]
fn fast_fractional_force_matches_full_grunwald_letnikov() {
    let fast = Scenario::default();
    let mut reference = fast.clone();
    reference.machine.shear_springs.viscous.method = FractionalMethod::GrunwaldLetnikov;
    let a = simulate(&fast, RunOptions::default()).unwrap();
    let b = simulate(&reference, RunOptions::default()).unwrap();
    let fa = a.trace.channel("rss_viscous_force_n").unwrap();
    let fb = b.trace.channel("rss_viscous_force_n").unwrap();
    assert_eq!(fa.len(), fb.len());
    let peak = fb.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(peak > 100.0, "the viscous force is active: peak {peak} N");
    let worst = fa
        .iter()
        .zip(fb)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    eprintln!(
        "fast vs GL: max difference {:.3e} of the peak {peak:.1} N",
        worst / peak
    );
    assert!(
        worst / peak < 1e-3,
        "max difference {worst} N of peak {peak} N"
    );
}
