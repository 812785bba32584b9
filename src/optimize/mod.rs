//! Multi-objective optimisation: NSGA-II generic over a [`Problem`] trait, with the
//! operators of the paper's Table 5 (tournament selection, intermediate crossover at
//! fraction 0.8, adaptive-feasible mutation, Pareto fraction 0.2, function tolerance
//! 1e-4) and the classic SBX / polynomial-mutation options, a 2-D hypervolume, and
//! reference problems (ZDT1, ZDT2, SRN, TNK).
//!
//! The problem (paper Eq. 4, §4.2): `min F(k) = [f_1(k), …, f_m(k)]` over
//! `k ∈ Q = {k : lower ≤ k ≤ upper, g_j(k) ≤ 0}`; the Pareto set is the set of
//! non-dominated points of Q.
//!
//! ```
//! use flipflow::optimize::{Nsga2, test_problems::{Zdt, ZdtKind}};
//! let solver = Nsga2::builder().population_size(20).max_generations(5).seed(1).build()?;
//! let result = solver.run(&Zdt { kind: ZdtKind::Zdt1, n_vars: 5 })?;
//! assert!(!result.pareto.is_empty());
//! # Ok::<(), flipflow::optimize::Nsga2Error>(())
//! ```
//!
//! Owns: the solver and its operators. Does not own any physics: the shear-spring
//! design problem of Tables 4–5 implements [`Problem`] on top of the lumped model.
//!
//! ## References
//! - K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist multiobjective
//!   genetic algorithm: NSGA-II", IEEE Trans. Evol. Comput. 6(2), 182–197, 2002.
//! - MathWorks, "gamultiobj Algorithm", Global Optimization Toolbox documentation.

pub mod builder;
pub mod checkpoint;
pub mod crowding;
pub mod dominance;
pub mod dynamic_stiffness;
pub mod error;
pub mod hypervolume;
pub mod nsga2;
pub mod problem;
pub mod selection;
pub mod spread;
pub mod spring_design;
pub mod study;
pub mod test_problems;
pub mod variation;

pub use builder::Nsga2Builder;
pub use error::Nsga2Error;
pub use hypervolume::hypervolume_2d;
pub use nsga2::{
    GenerationReport, Individual, Nsga2, Nsga2Result, Nsga2State, Outcome, StopReason,
};
pub use problem::{Evaluation, Problem};
pub use variation::{Crossover, Mutation};

use crate::bench::{Figure, median_seconds};
use test_problems::{Zdt, ZdtKind};

/// The paper's settings to termination: `worlds/optimize.ron` (population 150,
/// Table 5 operators, function-tolerance stop), wall time and generations.
pub fn bench_full_figures() -> anyhow::Result<Vec<Figure>> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/optimize.ron");
    let loaded = study::Study::load(&path, &[])?;
    let start = std::time::Instant::now();
    let result = loaded.solver.run(&loaded.problem)?;
    let wall = start.elapsed().as_secs_f64();
    Ok(vec![
        Figure::new(
            "optimize: worlds/optimize.ron to termination (pop 150)",
            wall,
            "s",
            "aim < 60 s",
        ),
        Figure::new(
            "optimize: generations to termination",
            result.generations as f64,
            "",
            "",
        ),
    ])
}

/// Benchmark figures of the optimiser: ZDT1 (30 variables, population 100, 250
/// generations) with the Table 5 operators, and one evaluation of the shear-spring
/// design (two lumped runs of the default scenario, the unit cost of
/// `flipflow optimize`; a population of 150 costs 150 of them per generation, spread
/// over the cores).
pub fn bench_figures() -> Vec<Figure> {
    let problem = Zdt {
        kind: ZdtKind::Zdt1,
        n_vars: 30,
    };
    let solver = Nsga2::builder()
        .population_size(100)
        .max_generations(250)
        .function_tolerance(0.0)
        .seed(1)
        .build()
        .expect("valid settings");
    let zdt_s = median_seconds(3, || {
        let _ = solver.run(&problem);
    });
    let scenario = crate::scenario::Scenario::default();
    let design = spring_design::SpringDesign::new(
        &scenario,
        spring_design::BASE_STIFFNESS_N_PER_MM,
        [
            study::DEFAULT_UPPER_BOUNDS.a,
            study::DEFAULT_UPPER_BOUNDS.b,
            study::DEFAULT_UPPER_BOUNDS.c,
        ],
    );
    let poly = design.elastic_poly(&[10.0, 1.0, 0.1]);
    let design_s = median_seconds(5, || {
        let _ = design.assess(&poly);
    });
    vec![
        Figure::new(
            "nsga2: ZDT1, 30 vars, pop 100, 250 generations (Table 5 operators)",
            zdt_s * 1e3,
            "ms",
            "<= 200 ms",
        ),
        Figure::new(
            "optimize: one spring design evaluation (2 lumped runs, 6 s)",
            design_s * 1e3,
            "ms",
            "<= 25 ms",
        ),
    ]
}
