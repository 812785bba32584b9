//! Property: the first front NSGA-II returns is non-dominated — no member dominates
//! another (constrained domination), no member of the final population dominates a
//! member of it, and every feasible-first rule holds — for any problem of the suite,
//! seed, population, operators and generation count, including a problem whose
//! objectives are rounded to a coarse grid so that ties and equal points are common.

use crate::common;

use flipflow::optimize::dominance::dominates;
use flipflow::optimize::test_problems::{Srn, Tnk, Zdt, ZdtKind};
use flipflow::optimize::{Crossover, Evaluation, Mutation, Nsga2, Nsga2Result, Problem};
use proptest::prelude::*;

/// Cases (each a run of up to 40 members × 12 generations: a few ms).
const CASES: u32 = 120;

/// ZDT1 with objectives rounded to a grid of 1/`steps`: many exact ties.
struct Coarse {
    steps: f64,
}

impl Problem for Coarse {
    fn n_vars(&self) -> usize {
        3
    }
    fn n_objectives(&self) -> usize {
        2
    }
    fn bounds(&self) -> Vec<(f64, f64)> {
        vec![(0.0, 1.0); 3]
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let e = Zdt {
            kind: ZdtKind::Zdt1,
            n_vars: 3,
        }
        .evaluate(x);
        Evaluation::unconstrained(
            e.objectives
                .iter()
                .map(|f| (f * self.steps).round() / self.steps)
                .collect(),
        )
    }
}

fn run(problem: usize, solver: &Nsga2) -> Nsga2Result {
    match problem {
        0 => solver.run(&Zdt {
            kind: ZdtKind::Zdt1,
            n_vars: 4,
        }),
        1 => solver.run(&Zdt {
            kind: ZdtKind::Zdt2,
            n_vars: 4,
        }),
        2 => solver.run(&Srn),
        3 => solver.run(&Tnk),
        _ => solver.run(&Coarse { steps: 4.0 }),
    }
    .unwrap()
}

#[test]
fn no_member_of_the_first_front_dominates_another() {
    common::check(
        "nsga2_front",
        CASES,
        (
            0usize..5,
            any::<u64>(),
            2usize..40,
            1usize..12,
            any::<bool>(),
            any::<bool>(),
        ),
        |(problem, seed, population, generations, sbx, polynomial)| {
            let mut b = Nsga2::builder()
                .population_size(population)
                .max_generations(generations)
                .seed(seed);
            if sbx {
                b = b.crossover(Crossover::Sbx { eta: 15.0 });
            }
            if polynomial {
                b = b.mutation(Mutation::Polynomial {
                    eta: 20.0,
                    probability: None,
                });
            }
            let r = run(problem, &b.build().unwrap());
            prop_assert!(!r.pareto.is_empty());
            for (i, p) in r.pareto.iter().enumerate() {
                prop_assert_eq!(p.rank, 0);
                for (j, q) in r.pareto.iter().enumerate() {
                    prop_assert!(
                        i == j
                            || !dominates(p.objectives(), p.violation, q.objectives(), q.violation),
                        "front member {i} {:?} (violation {}) dominates {j} {:?} (violation {})",
                        p.objectives(),
                        p.violation,
                        q.objectives(),
                        q.violation
                    );
                }
                for q in &r.population {
                    prop_assert!(
                        !dominates(q.objectives(), q.violation, p.objectives(), p.violation),
                        "population member {:?} dominates front member {:?}",
                        q.objectives(),
                        p.objectives()
                    );
                }
            }
            // Feasible first: a front with a feasible member has only feasible ones.
            if r.pareto.iter().any(|p| p.is_feasible()) {
                prop_assert!(r.pareto.iter().all(|p| p.is_feasible()));
            }
            Ok(())
        },
    );
}
