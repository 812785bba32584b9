//! Contract: the builder rejects impossible settings with an error naming the setting
//! and value; a run rejects malformed problems and non-finite objectives; the stop
//! rules and the progress callback behave as documented.

use flipflow::optimize::test_problems::{Zdt, ZdtKind};
use flipflow::optimize::{Crossover, Evaluation, Mutation, Nsga2, Nsga2Error, Problem, StopReason};

#[test]
fn invalid_settings_are_rejected_with_their_name_and_value() {
    let cases = [
        (Nsga2::builder().population_size(1), "population_size", 1.0),
        (
            Nsga2::builder().crossover_fraction(1.5),
            "crossover_fraction",
            1.5,
        ),
        (
            Nsga2::builder().pareto_fraction(0.0),
            "pareto_fraction",
            0.0,
        ),
        (
            Nsga2::builder().function_tolerance(-1.0),
            "function_tolerance",
            -1.0,
        ),
        (
            Nsga2::builder().stall_generations(0),
            "stall_generations",
            0.0,
        ),
        (Nsga2::builder().max_generations(0), "max_generations", 0.0),
        (
            Nsga2::builder().crossover(Crossover::Intermediate { ratio: 0.0 }),
            "crossover.ratio",
            0.0,
        ),
        (
            Nsga2::builder().mutation(Mutation::AdaptiveFeasible { initial_step: 2.0 }),
            "mutation.initial_step",
            2.0,
        ),
        (
            Nsga2::builder().mutation(Mutation::Polynomial {
                eta: 20.0,
                probability: Some(-0.1),
            }),
            "mutation.probability",
            -0.1,
        ),
    ];
    for (builder, name, bad) in cases {
        match builder.build() {
            Err(Nsga2Error::InvalidSetting { field, value, .. }) => {
                assert_eq!((field, value), (name, bad));
            }
            other => panic!("{name}: expected InvalidSetting, got {other:?}"),
        }
    }
    assert!(
        Nsga2::builder().build().is_ok(),
        "Table 5 defaults are valid"
    );
}

struct Broken {
    bounds: Vec<(f64, f64)>,
    nan_above: f64,
}

impl Problem for Broken {
    fn n_vars(&self) -> usize {
        1
    }
    fn n_objectives(&self) -> usize {
        2
    }
    fn bounds(&self) -> Vec<(f64, f64)> {
        self.bounds.clone()
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let f = if x[0] > self.nan_above {
            f64::NAN
        } else {
            x[0]
        };
        Evaluation::unconstrained(vec![f, -f])
    }
}

#[test]
fn malformed_problems_are_rejected() {
    let solver = Nsga2::builder()
        .population_size(10)
        .max_generations(3)
        .build()
        .unwrap();
    let wrong_length = Broken {
        bounds: vec![(0.0, 1.0); 2],
        nan_above: 2.0,
    };
    assert!(matches!(
        solver.run(&wrong_length),
        Err(Nsga2Error::BoundsLength {
            n_vars: 1,
            n_bounds: 2
        })
    ));
    let reversed = Broken {
        bounds: vec![(1.0, 0.0)],
        nan_above: 2.0,
    };
    assert!(matches!(
        solver.run(&reversed),
        Err(Nsga2Error::InvalidBounds { index: 0, .. })
    ));
    let nan = Broken {
        bounds: vec![(0.0, 1.0)],
        nan_above: 0.5,
    };
    match solver.run(&nan) {
        Err(Nsga2Error::NonFinite { generation, x, .. }) => {
            assert_eq!(generation, 0);
            assert!(x[0] > 0.5);
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
}

#[test]
fn generation_limit_and_progress_callback() {
    let zdt = Zdt {
        kind: ZdtKind::Zdt1,
        n_vars: 5,
    };
    let solver = Nsga2::builder()
        .population_size(20)
        .max_generations(7)
        .function_tolerance(0.0)
        .build()
        .unwrap();
    let mut seen = Vec::new();
    let result = solver
        .run_with_progress(&zdt, |r| seen.push(r.generation))
        .unwrap();
    assert_eq!(seen, (1..=7).collect::<Vec<_>>());
    assert_eq!(result.stop, StopReason::MaxGenerations);
    assert_eq!(result.evaluations, 20 * 8);
    assert_eq!(result.population.len(), 20);
}

#[test]
fn a_front_that_stops_moving_ends_the_run_on_function_tolerance() {
    // A problem whose two objectives are constants: the front never moves, its spread
    // is constant, so the mean change is 0 after the stall window.
    struct Flat;
    impl Problem for Flat {
        fn n_vars(&self) -> usize {
            2
        }
        fn n_objectives(&self) -> usize {
            2
        }
        fn bounds(&self) -> Vec<(f64, f64)> {
            vec![(0.0, 1.0); 2]
        }
        fn evaluate(&self, _x: &[f64]) -> Evaluation {
            Evaluation::unconstrained(vec![1.0, 1.0])
        }
    }
    let solver = Nsga2::builder()
        .population_size(10)
        .stall_generations(5)
        .max_generations(100)
        .build()
        .unwrap();
    let result = solver.run(&Flat).unwrap();
    assert_eq!(result.stop, StopReason::FunctionTolerance);
    // The window needs 5 changes, i.e. 6 spreads: generations 1–6.
    assert_eq!(result.generations, 6);
}
