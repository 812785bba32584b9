//! Property: Berg friction is odd. Driven through the mirrored displacement history
//! (x → −x at every step, with the same parameter changes between loops), the element
//! gives the negated force and the same tangent at every committed step and at every
//! trial point — exactly, since mirroring only flips signs in its arithmetic.

use crate::common;

use flipflow::spring::BergFriction;
use proptest::collection::vec;
use proptest::prelude::*;

/// Cases (each a history of up to 80 steps).
const CASES: u32 = 1500;

#[derive(Debug, Clone)]
enum Step {
    /// Commit displacement x (m).
    Commit(f64),
    /// Evaluate a trial at x (m), memory unchanged.
    Trial(f64),
    /// New loop parameters (F_fmax N, a2 m), as a new x0 gives.
    Parameters(f64, f64),
}

fn step() -> impl Strategy<Value = Step> {
    // Displacements of the springs' range (±30 mm), with repeats of the last value and
    // exact zeros to hit the no-motion branch.
    let x = prop_oneof![8 => -0.03..0.03f64, 1 => Just(0.0), 1 => -1e-9..1e-9f64];
    prop_oneof![
        6 => x.clone().prop_map(Step::Commit),
        3 => x.prop_map(Step::Trial),
        1 => (1.0..500.0f64, 1e-4..1e-2f64).prop_map(|(f, a)| Step::Parameters(f, a)),
    ]
}

#[test]
fn mirrored_history_gives_the_negated_force() {
    common::check(
        "berg_symmetry",
        CASES,
        (1.0..500.0f64, 1e-4..1e-2f64, vec(step(), 1..80)),
        |(fm, a2, steps)| {
            let mut a = BergFriction::new(fm, a2);
            let mut b = BergFriction::new(fm, a2);
            for (i, st) in steps.iter().enumerate() {
                let (fa, fb) = match *st {
                    Step::Commit(x) => (a.commit(x), b.commit(-x)),
                    Step::Trial(x) => (a.trial(x), b.trial(-x)),
                    Step::Parameters(f, s) => {
                        a.set_parameters(f, s);
                        b.set_parameters(f, s);
                        continue;
                    }
                };
                prop_assert!(
                    fb.force_n == -fa.force_n && fb.tangent_n_per_m == fa.tangent_n_per_m,
                    "step {i} {st:?}: {fa:?} vs mirrored {fb:?}"
                );
                // And the hyperbola stays inside ±F_fmax with a positive slope.
                prop_assert!(fa.force_n.abs() <= a.max_force_n() && fa.tangent_n_per_m > 0.0);
            }
            Ok(())
        },
    );
}
