//! Contract: with constraints, every final point is feasible and lies on the known
//! front (SRN: three analytic pieces, see `srn_front`; TNK: the boundary g1 = 0).

use flipflow::optimize::test_problems::{Srn, Tnk};
use flipflow::optimize::{Crossover, Nsga2, Problem};

/// f1 + f2 = x1² + 5·x1 + 6 has its minimum −1/4 at x1 = −2.5.
const SRN_FRONT_SUM: f64 = -0.25;

/// The SRN front in objective space, sampled densely. Three pieces, along each of
/// which f1 rises while f2 falls:
/// 1. the g2 boundary x1 = 3·x2 − 10 for x2 from 3.7 (where f1 is least:
///    d f1/d x2 = 20·x2 − 74 = 0) down to 2.5;
/// 2. the line x1 = −2.5 (where f1 + f2 = x1² + 5·x1 + 6 is least) for x2 up to
///    √(225 − 6.25), where g1 becomes active;
/// 3. the g1 circle x2 = √(225 − x1²) from x1 = −2.5 down to the x1 where f2 is least
///    along it, d f2/d x1 = 9 + 2·(x2 − 1)·x1/x2 = 0 (found by bisection).
///
/// (The usual statement "x1 = −2.5, x2 ∈ [2.5, 14.79]" is only piece 2.)
fn srn_front() -> Vec<[f64; 2]> {
    let on_circle = |x1: f64| (225.0 - x1 * x1).sqrt();
    let slope = |x1: f64| {
        let x2 = on_circle(x1);
        9.0 + 2.0 * (x2 - 1.0) * x1 / x2
    };
    let (mut a, mut b) = (-14.0, -2.5);
    assert!(slope(a) < 0.0 && slope(b) > 0.0);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if slope(m) > 0.0 { b = m } else { a = m }
    }
    let x1_end = 0.5 * (a + b);
    let samples = 20_000;
    let mut front = Vec::with_capacity(3 * samples);
    let x2_top = on_circle(-2.5);
    for k in 0..=samples {
        let t = k as f64 / samples as f64;
        let x2 = 3.7 - 1.2 * t;
        front.push(srn_f(3.0 * x2 - 10.0, x2));
        let x2 = 2.5 + (x2_top - 2.5) * t;
        front.push(srn_f(-2.5, x2));
        let x1 = -2.5 + (x1_end + 2.5) * t;
        front.push(srn_f(x1, on_circle(x1)));
    }
    front
}

fn srn_f(x1: f64, x2: f64) -> [f64; 2] {
    let e = Srn.evaluate(&[x1, x2]);
    [e.objectives[0], e.objectives[1]]
}

/// Feasible, never beyond the front, covering it; and, if `max_distance` is given,
/// every point within that normalised distance of the front.
fn check_srn(
    result: &flipflow::optimize::Nsga2Result,
    min_points: usize,
    max_distance: Option<f64>,
) {
    assert!(
        result.pareto.len() >= min_points,
        "{} points",
        result.pareto.len()
    );
    let front = srn_front();
    let range = |k: usize| {
        let (lo, hi) = front.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
            (lo.min(p[k]), hi.max(p[k]))
        });
        hi - lo
    };
    let (r1, r2) = (range(0), range(1));
    for p in &result.pareto {
        assert!(
            p.evaluation.constraints.iter().all(|&g| g <= 0.0),
            "{p:?} infeasible"
        );
        let f = p.objectives();
        // Nothing feasible beats the front: f1 + f2 = x1² + 5·x1 + 6 ≥ −1/4.
        assert!(f[0] + f[1] >= SRN_FRONT_SUM - 1e-9);
        let distance = front
            .iter()
            .map(|q| (((f[0] - q[0]) / r1).powi(2) + ((f[1] - q[1]) / r2).powi(2)).sqrt())
            .fold(f64::MAX, f64::min);
        if let Some(max) = max_distance {
            assert!(
                distance < max,
                "{p:?} is {distance} (normalised) off the front"
            );
        }
    }
    // Require 90 % of the front's f1 extent covered.
    let lo = result
        .pareto
        .iter()
        .map(|p| p.objectives()[0])
        .fold(f64::MAX, f64::min);
    let hi = result
        .pareto
        .iter()
        .map(|p| p.objectives()[0])
        .fold(f64::MIN, f64::max);
    assert!(
        hi - lo >= 0.9 * r1,
        "f1 covers [{lo}, {hi}] of a range {r1}"
    );
}

#[test]
fn srn_points_are_feasible_and_on_the_front() {
    let result = Nsga2::builder()
        .population_size(100)
        .max_generations(150)
        .pareto_fraction(1.0)
        .crossover(Crossover::Sbx { eta: 15.0 })
        .seed(5)
        .build()
        .unwrap()
        .run(&Srn)
        .unwrap();
    check_srn(&result, 50, Some(1e-2));
}

#[test]
fn srn_with_table5_settings_is_feasible_and_bounded_by_the_front() {
    // Table 5: intermediate crossover, adaptive-feasible mutation, Pareto fraction 0.2:
    // about ⌈0.2·100⌉ = 20 first-front members survive each generation, some of them
    // duplicates (children of identical parents), which the result lists once.
    let result = Nsga2::builder()
        .population_size(100)
        .max_generations(150)
        .seed(5)
        .build()
        .unwrap()
        .run(&Srn)
        .unwrap();
    // Intermediate crossover only interpolates, so this converges more slowly than SBX
    // (measured: median f1 + f2 + 1/4 of 1–3 after 150 generations); only
    // feasibility, the front as a bound, and coverage are asserted here.
    check_srn(&result, 10, None);
}

#[test]
fn tnk_points_are_feasible_and_on_the_constraint_boundary() {
    let result = Nsga2::builder()
        .population_size(100)
        .max_generations(150)
        .pareto_fraction(1.0)
        .crossover(Crossover::Sbx { eta: 15.0 })
        .seed(6)
        .build()
        .unwrap()
        .run(&Tnk)
        .unwrap();
    assert!(result.pareto.len() >= 30, "{} points", result.pareto.len());
    for p in &result.pareto {
        let e = Tnk.evaluate(&p.x);
        assert!(e.constraints.iter().all(|&g| g <= 0.0), "{p:?} infeasible");
        // Minimising x1 and x2 presses every non-dominated point against g1 = 0.
        assert!(
            Tnk::g1(p.x[0], p.x[1]) > -0.02,
            "{p:?} inside the feasible region"
        );
    }
}
