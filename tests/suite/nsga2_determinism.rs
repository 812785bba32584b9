//! Contract: same seed, same Pareto set — bit for bit, whatever the number of rayon
//! threads evaluating the population; another seed gives another run.

use flipflow::optimize::test_problems::{Srn, Zdt, ZdtKind};
use flipflow::optimize::{Crossover, Mutation, Nsga2, Nsga2Builder, Nsga2Result, Problem};

fn run_on<P: Problem>(threads: usize, settings: Nsga2Builder, problem: &P) -> Nsga2Result {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| settings.build().unwrap().run(problem).unwrap())
}

fn bits(r: &Nsga2Result) -> Vec<u64> {
    r.pareto
        .iter()
        .flat_map(|i| i.x.iter().chain(i.objectives()))
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn same_seed_same_pareto_set_on_one_and_two_threads() {
    let zdt = Zdt {
        kind: ZdtKind::Zdt1,
        n_vars: 10,
    };
    let settings = Nsga2::builder()
        .population_size(40)
        .max_generations(30)
        .seed(42);
    let a = run_on(1, settings.clone(), &zdt);
    let b = run_on(2, settings.clone(), &zdt);
    let c = run_on(2, settings, &zdt);
    assert!(!a.pareto.is_empty());
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(bits(&b), bits(&c));
    assert_eq!(a.history, b.history);
}

#[test]
fn same_seed_same_pareto_set_with_sbx_polynomial_and_constraints() {
    let settings = Nsga2::builder()
        .population_size(30)
        .max_generations(20)
        .crossover(Crossover::Sbx { eta: 15.0 })
        .mutation(Mutation::Polynomial {
            eta: 20.0,
            probability: None,
        })
        .seed(7);
    let a = run_on(1, settings.clone(), &Srn);
    let b = run_on(2, settings, &Srn);
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn another_seed_gives_another_pareto_set() {
    let zdt = Zdt {
        kind: ZdtKind::Zdt1,
        n_vars: 10,
    };
    let settings = Nsga2::builder().population_size(40).max_generations(30);
    let a = run_on(2, settings.clone().seed(1), &zdt);
    let b = run_on(2, settings.seed(2), &zdt);
    assert_ne!(bits(&a), bits(&b));
}
