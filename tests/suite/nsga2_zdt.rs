//! Contract: NSGA-II approximates the known fronts of ZDT1 and ZDT2 (30 variables,
//! population 100, 250 generations) with hypervolume against (1, 1) of at least 0.65
//! and 0.32; the true fronts give 2/3 and 1/3.

use flipflow::optimize::test_problems::{Zdt, ZdtKind};
use flipflow::optimize::{Crossover, Mutation, Nsga2, Nsga2Builder, hypervolume_2d};

const POPULATION: usize = 100;
const GENERATIONS: usize = 250;
const VARS: usize = 30;

/// Deb et al. (2002)'s real-coded NSGA-II: SBX (η_c = 15) then polynomial mutation
/// (η_m = 20, p = 1/n) on every child, no Pareto-fraction limit.
fn classic() -> Nsga2Builder {
    Nsga2::builder()
        .population_size(POPULATION)
        .max_generations(GENERATIONS)
        .function_tolerance(0.0)
        .pareto_fraction(1.0)
        .crossover_fraction(1.0)
        .mutate_crossover_children(true)
        .crossover(Crossover::Sbx { eta: 15.0 })
        .mutation(Mutation::Polynomial {
            eta: 20.0,
            probability: None,
        })
}

/// SBX crossover at fraction 0.8 with the adaptive-feasible mutants of Table 5.
fn sbx_adaptive() -> Nsga2Builder {
    Nsga2::builder()
        .population_size(POPULATION)
        .max_generations(GENERATIONS)
        .function_tolerance(0.0)
        .pareto_fraction(1.0)
        .crossover(Crossover::Sbx { eta: 15.0 })
}

fn hypervolume(kind: ZdtKind, settings: Nsga2Builder) -> f64 {
    let problem = Zdt { kind, n_vars: VARS };
    let result = settings.seed(11).build().unwrap().run(&problem).unwrap();
    assert_eq!(result.generations, GENERATIONS);
    let points: Vec<[f64; 2]> = result
        .pareto
        .iter()
        .map(|i| [i.objectives()[0], i.objectives()[1]])
        .collect();
    for p in &points {
        // No point can beat the true front f2 = h(f1) (g ≥ 1).
        assert!(
            p[1] >= problem.front(p[0]) - 1e-12,
            "{p:?} beats the true front"
        );
    }
    hypervolume_2d(&points, [1.0, 1.0])
}

#[test]
fn zdt1_classic_nsga2_reaches_hypervolume_0_65() {
    let hv = hypervolume(ZdtKind::Zdt1, classic());
    assert!((0.65..=2.0 / 3.0).contains(&hv), "hypervolume {hv}");
}

#[test]
fn zdt2_classic_nsga2_reaches_hypervolume_0_32() {
    let hv = hypervolume(ZdtKind::Zdt2, classic());
    assert!((0.32..=1.0 / 3.0).contains(&hv), "hypervolume {hv}");
}

#[test]
fn zdt1_sbx_with_adaptive_feasible_mutation_reaches_hypervolume_0_65() {
    let hv = hypervolume(ZdtKind::Zdt1, sbx_adaptive());
    assert!((0.65..=2.0 / 3.0).contains(&hv), "hypervolume {hv}");
}
