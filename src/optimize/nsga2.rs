//! [`Nsga2`]: the generation loop. Made by [`Nsga2Builder`]; run on any [`Problem`].
//!
//! One generation: N parents are picked by binary tournament (rank, then crowding);
//! `round(crossover_fraction·N)` children are made by crossover and the rest by
//! mutation of one parent (MATLAB's scheme; optionally every crossover child is
//! mutated too); the children are evaluated in parallel; parents and children are
//! cut back to N by elitist environmental selection with the Pareto fraction. The
//! run stops on the function-tolerance test of the first front's spread or on the
//! generation limit.
//!
//! Determinism: every random number is drawn, in a fixed order, from one ChaCha8
//! generator seeded by the builder's seed, before the generation's evaluations; the
//! evaluations run on rayon but are collected in index order and do not touch the
//! generator. The same seed therefore gives the same run on any number of threads.
//!
//! Resuming: after each generation [`Nsga2::run_resumable`] hands its caller the
//! [`Nsga2State`] (population, generator position, mutation step, stall history); a
//! run started from that state draws the same numbers in the same order, so it ends
//! exactly where the uninterrupted run ends.
//!
//! ## References
//! - K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist multiobjective
//!   genetic algorithm: NSGA-II", IEEE Trans. Evol. Comput. 6(2), 182–197, 2002.
//! - MathWorks, "gamultiobj Algorithm", Global Optimization Toolbox documentation.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::builder::Nsga2Builder;
use super::crowding::crowding_distance;
use super::dominance::non_dominated_sort;
use super::error::Nsga2Error;
use super::problem::{Evaluation, Problem};
use super::selection::{environmental_selection, tournament};
use super::spread::{StallTest, extremes, extremes_movement, spread};
use super::variation::{self, Crossover, Mutation};

/// The NSGA-II solver with checked settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Nsga2 {
    pub(crate) settings: Nsga2Builder,
}

/// One member of a population.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Individual {
    /// Decision variables.
    pub x: Vec<f64>,
    /// Objectives and constraint values.
    pub evaluation: Evaluation,
    /// Total constraint violation (0 = feasible).
    pub violation: f64,
    /// Front number (0 = non-dominated) in the set it was selected from: parents and
    /// children of the generation that kept it.
    pub rank: usize,
    /// Crowding distance within its front.
    pub crowding: f64,
}

impl Individual {
    /// The objective values.
    pub fn objectives(&self) -> &[f64] {
        &self.evaluation.objectives
    }

    /// Whether all constraints hold.
    pub fn is_feasible(&self) -> bool {
        self.violation == 0.0
    }
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum StopReason {
    /// The mean change of the spread fell below the function tolerance.
    FunctionTolerance,
    /// The generation limit was reached.
    MaxGenerations,
}

/// What the progress callback sees after each generation.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GenerationReport {
    /// Generation number (1 = first generation of children).
    pub generation: usize,
    /// The generation limit of the run.
    pub max_generations: usize,
    /// Objective evaluations so far, including the initial population.
    pub evaluations: usize,
    /// Rank-0 members of the population.
    pub front_size: usize,
    /// Feasible members of the population.
    pub feasible: usize,
    /// Spread of the first front.
    pub spread: f64,
    /// Mean relative change of the spread over the stall window, once available.
    pub mean_spread_change: Option<f64>,
    /// Current adaptive mutation step (fraction of range), for adaptive mutation.
    pub mutation_step: Option<f64>,
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Nsga2Result {
    /// The rank-0 members of the final population (non-dominated among the last
    /// parents and children), duplicates (same `x`) removed, sorted by the first
    /// objective.
    pub pareto: Vec<Individual>,
    /// The whole final population.
    pub population: Vec<Individual>,
    /// Generations run.
    pub generations: usize,
    /// Objective evaluations, including the initial population.
    pub evaluations: usize,
    /// Why the run stopped.
    pub stop: StopReason,
    /// One report per generation.
    pub history: Vec<GenerationReport>,
}

/// A run between two generations: everything the next generation depends on.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Nsga2State {
    /// Generations done (0: the initial population only).
    pub generation: usize,
    /// The population after `generation` generations.
    pub population: Vec<Individual>,
    /// The ChaCha8 generator's position (its word position, decimal) in the stream of
    /// the settings' seed.
    pub rng_word_pos: String,
    /// The adaptive mutation step, for adaptive mutation.
    pub step: Option<f64>,
    /// The spreads of the generations so far (the stall test's history).
    pub spreads: Vec<f64>,
    /// The first front's extreme members after the last generation.
    pub previous_extremes: Vec<Vec<f64>>,
    /// One report per generation so far.
    pub history: Vec<GenerationReport>,
    /// Objective evaluations so far.
    pub evaluations: usize,
    /// Why the run stopped, once it has.
    pub stop: Option<StopReason>,
}

/// How [`Nsga2::run_resumable`] ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The run reached its stopping rule.
    Finished(Nsga2Result),
    /// The caller stopped it after a generation; the state continues it.
    Paused(Box<Nsga2State>),
}

impl Nsga2 {
    /// A builder with the paper's Table 5 settings.
    pub fn builder() -> Nsga2Builder {
        Nsga2Builder::new()
    }

    /// The settings.
    pub fn settings(&self) -> &Nsga2Builder {
        &self.settings
    }

    /// Run on `problem` to termination.
    pub fn run<P: Problem>(&self, problem: &P) -> Result<Nsga2Result, Nsga2Error> {
        self.run_with_progress(problem, |_| {})
    }

    /// Run on `problem`, calling `progress` after each generation.
    pub fn run_with_progress<P: Problem>(
        &self,
        problem: &P,
        mut progress: impl FnMut(&GenerationReport),
    ) -> Result<Nsga2Result, Nsga2Error> {
        match self.run_resumable(problem, None, |r, _| {
            progress(r);
            true
        })? {
            Outcome::Finished(r) => Ok(r),
            Outcome::Paused(_) => unreachable!("never paused"),
        }
    }

    /// Run on `problem` from `resume` (a state an earlier run of the same settings and
    /// problem handed out) or from the start; after each generation `after` sees the
    /// report and the state, and returns whether to go on. A run resumed from a state
    /// gives the result of the uninterrupted run, bit for bit.
    pub fn run_resumable<P: Problem>(
        &self,
        problem: &P,
        resume: Option<Nsga2State>,
        mut after: impl FnMut(&GenerationReport, &Nsga2State) -> bool,
    ) -> Result<Outcome, Nsga2Error> {
        let s = &self.settings;
        let bounds = checked_bounds(problem)?;
        let n = s.population_size;
        let max_generations = s.max_generations_for(problem.n_vars());
        let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
        let mut state = match resume {
            Some(st) => {
                if st.population.len() != n {
                    return Err(Nsga2Error::ResumeMismatch {
                        reason: format!(
                            "the saved population has {} members, population_size is {n}",
                            st.population.len()
                        ),
                    });
                }
                let pos: u128 =
                    st.rng_word_pos
                        .parse()
                        .map_err(|_| Nsga2Error::ResumeMismatch {
                            reason: format!(
                                "rng_word_pos {:?} is not a whole number",
                                st.rng_word_pos
                            ),
                        })?;
                rng.set_word_pos(pos);
                st
            }
            None => {
                let initial: Vec<Vec<f64>> = (0..n)
                    .map(|_| {
                        bounds
                            .iter()
                            .map(|&(lo, hi)| lo + rng.random::<f64>() * (hi - lo))
                            .collect()
                    })
                    .collect();
                let evaluations = evaluate_all(problem, &initial, 0)?;
                let objectives: Vec<Vec<f64>> =
                    evaluations.iter().map(|e| e.objectives.clone()).collect();
                let violations: Vec<f64> = evaluations.iter().map(Evaluation::violation).collect();
                let fronts = non_dominated_sort(&objectives, &violations);
                let population = survivors(initial, evaluations, &fronts);
                Nsga2State {
                    generation: 0,
                    previous_extremes: first_front_extremes(&population),
                    population,
                    rng_word_pos: String::new(),
                    step: match s.mutation {
                        Mutation::AdaptiveFeasible { initial_step } => Some(initial_step),
                        Mutation::Polynomial { .. } => None,
                    },
                    spreads: Vec::new(),
                    history: Vec::new(),
                    evaluations: n,
                    stop: None,
                }
            }
        };
        let mut stall = StallTest::with_spreads(
            s.function_tolerance,
            s.stall_generations,
            std::mem::take(&mut state.spreads),
        );
        while state.stop.is_none() {
            if state.generation >= max_generations {
                state.stop = Some(StopReason::MaxGenerations);
                break;
            }
            state.generation += 1;
            let generation = state.generation;
            let population = std::mem::take(&mut state.population);
            let step = &mut state.step;
            let (children, n_mutants) = self.make_children(&population, &bounds, *step, &mut rng);
            let child_evaluations = evaluate_all(problem, &children, generation)?;
            state.evaluations += children.len();

            let n_parents = population.len();
            let mut xs: Vec<Vec<f64>> = population.iter().map(|i| i.x.clone()).collect();
            let mut evs: Vec<Evaluation> = population.into_iter().map(|i| i.evaluation).collect();
            xs.extend(children);
            evs.extend(child_evaluations);
            let objectives: Vec<Vec<f64>> = evs.iter().map(|e| e.objectives.clone()).collect();
            let violations: Vec<f64> = evs.iter().map(Evaluation::violation).collect();
            let selection = environmental_selection(&objectives, &violations, n, s.pareto_fraction);

            // Mutants are the last `n_mutants` children.
            let first_mutant = xs.len() - n_mutants;
            if let Some(st) = step.as_mut()
                && n_mutants > 0
            {
                let succeeded = selection
                    .kept
                    .iter()
                    .flatten()
                    .filter(|&&i| i >= first_mutant)
                    .count();
                *st = variation::adapt_step(*st, succeeded as f64 / n_mutants as f64);
            }
            debug_assert!(first_mutant >= n_parents);

            let population = survivors(xs, evs, &selection.kept);

            let extremes_now = first_front_extremes(&population);
            let mu = if state.previous_extremes.is_empty() {
                0.0
            } else {
                extremes_movement(&extremes_now, &state.previous_extremes)
            };
            state.previous_extremes = extremes_now;
            let front_crowding: Vec<f64> = population
                .iter()
                .filter(|i| i.rank == 0)
                .map(|i| i.crowding)
                .collect();
            let sp = spread(&front_crowding, mu);
            stall.push(sp);
            let report = GenerationReport {
                generation,
                max_generations,
                evaluations: state.evaluations,
                front_size: front_crowding.len(),
                feasible: population.iter().filter(|i| i.is_feasible()).count(),
                spread: sp,
                mean_spread_change: stall.mean_change(),
                mutation_step: state.step,
            };
            state.population = population;
            state.history.push(report.clone());
            if stall.stalled() {
                state.stop = Some(StopReason::FunctionTolerance);
            } else if state.generation >= max_generations {
                state.stop = Some(StopReason::MaxGenerations);
            }
            state.rng_word_pos = rng.get_word_pos().to_string();
            state.spreads = stall.spreads().to_vec();
            let go_on = after(&report, &state);
            if !go_on && state.stop.is_none() {
                return Ok(Outcome::Paused(Box::new(state)));
            }
        }
        Ok(Outcome::Finished(finish(state)))
    }

    /// The children of one generation and how many of them (the last ones) are
    /// mutants. All random numbers of the generation are drawn here.
    fn make_children(
        &self,
        population: &[Individual],
        bounds: &[(f64, f64)],
        step: Option<f64>,
        rng: &mut ChaCha8Rng,
    ) -> (Vec<Vec<f64>>, usize) {
        let s = &self.settings;
        let n = s.population_size;
        let n_crossover = ((s.crossover_fraction * n as f64).round() as usize).min(n);
        let n_mutants = n - n_crossover;
        let rank: Vec<usize> = population.iter().map(|i| i.rank).collect();
        let crowding: Vec<f64> = population.iter().map(|i| i.crowding).collect();
        let mut children = Vec::with_capacity(n);
        while children.len() < n_crossover {
            let p1 = &population[tournament(&rank, &crowding, rng)].x;
            let p2 = &population[tournament(&rank, &crowding, rng)].x;
            let mut made = match s.crossover {
                Crossover::Intermediate { ratio } => {
                    vec![variation::intermediate(p1, p2, ratio, bounds, rng)]
                }
                Crossover::Sbx { eta } => {
                    let (c1, c2) = variation::sbx(p1, p2, eta, bounds, rng);
                    vec![c1, c2]
                }
            };
            made.truncate(n_crossover - children.len());
            if s.mutate_crossover_children {
                for child in &mut made {
                    *child = self.mutate(child, bounds, step, rng);
                }
            }
            children.extend(made);
        }
        for _ in 0..n_mutants {
            let parent = &population[tournament(&rank, &crowding, rng)].x;
            children.push(self.mutate(parent, bounds, step, rng));
        }
        (children, n_mutants)
    }

    fn mutate(
        &self,
        x: &[f64],
        bounds: &[(f64, f64)],
        step: Option<f64>,
        rng: &mut ChaCha8Rng,
    ) -> Vec<f64> {
        match self.settings.mutation {
            Mutation::AdaptiveFeasible { initial_step } => {
                variation::adaptive_feasible(x, step.unwrap_or(initial_step), bounds, rng)
            }
            Mutation::Polynomial { eta, probability } => {
                let p = probability.unwrap_or(1.0 / x.len() as f64);
                let mut child = x.to_vec();
                variation::polynomial(&mut child, eta, p, bounds, rng);
                child
            }
        }
    }
}

/// The result of a run that stopped (`state.stop` set).
fn finish(state: Nsga2State) -> Nsga2Result {
    let population = state.population;
    let mut pareto: Vec<Individual> = Vec::new();
    for ind in population.iter().filter(|i| i.rank == 0) {
        if !pareto.iter().any(|p| p.x == ind.x) {
            pareto.push(ind.clone());
        }
    }
    pareto.sort_by(|a, b| {
        a.objectives()[0]
            .total_cmp(&b.objectives()[0])
            .then_with(|| a.x.partial_cmp(&b.x).unwrap_or(std::cmp::Ordering::Equal))
    });
    Nsga2Result {
        pareto,
        population,
        generations: state.generation,
        evaluations: state.evaluations,
        stop: state.stop.unwrap_or(StopReason::MaxGenerations),
        history: state.history,
    }
}

/// The problem's bounds, checked.
fn checked_bounds<P: Problem>(problem: &P) -> Result<Vec<(f64, f64)>, Nsga2Error> {
    let (n_vars, n_objectives) = (problem.n_vars(), problem.n_objectives());
    if n_vars == 0 || n_objectives == 0 {
        return Err(Nsga2Error::EmptyProblem {
            n_vars,
            n_objectives,
        });
    }
    let bounds = problem.bounds();
    if bounds.len() != n_vars {
        return Err(Nsga2Error::BoundsLength {
            n_vars,
            n_bounds: bounds.len(),
        });
    }
    for (index, &(lower, upper)) in bounds.iter().enumerate() {
        if !(lower.is_finite() && upper.is_finite() && lower <= upper) {
            return Err(Nsga2Error::InvalidBounds {
                index,
                lower,
                upper,
            });
        }
    }
    Ok(bounds)
}

/// Evaluate `xs` in parallel, in index order, and check every result.
fn evaluate_all<P: Problem>(
    problem: &P,
    xs: &[Vec<f64>],
    generation: usize,
) -> Result<Vec<Evaluation>, Nsga2Error> {
    let evaluations: Vec<Evaluation> = xs.par_iter().map(|x| problem.evaluate(x)).collect();
    let (n_obj, n_con) = (problem.n_objectives(), problem.n_constraints());
    for (x, e) in xs.iter().zip(&evaluations) {
        if e.objectives.len() != n_obj || e.constraints.len() != n_con {
            return Err(Nsga2Error::EvaluationShape {
                objectives: e.objectives.len(),
                constraints: e.constraints.len(),
                expected_objectives: n_obj,
                expected_constraints: n_con,
            });
        }
        if e.objectives
            .iter()
            .chain(&e.constraints)
            .any(|v| !v.is_finite())
        {
            return Err(Nsga2Error::NonFinite {
                generation,
                x: x.clone(),
                values: e.objectives.iter().chain(&e.constraints).copied().collect(),
            });
        }
    }
    Ok(evaluations)
}

/// The members of `fronts` (indices into `xs`/`evaluations`, grouped by rank), in
/// rank order, each with its rank and its crowding distance among the members of
/// its front.
fn survivors(
    xs: Vec<Vec<f64>>,
    evaluations: Vec<Evaluation>,
    fronts: &[Vec<usize>],
) -> Vec<Individual> {
    let objectives: Vec<Vec<f64>> = evaluations.iter().map(|e| e.objectives.clone()).collect();
    let mut slots: Vec<Option<(Vec<f64>, Evaluation)>> =
        xs.into_iter().zip(evaluations).map(Some).collect();
    let mut population = Vec::new();
    for (rank, front) in fronts.iter().enumerate() {
        let crowding = crowding_distance(&objectives, front);
        for (&i, crowding) in front.iter().zip(crowding) {
            let Some((x, evaluation)) = slots[i].take() else {
                continue;
            };
            population.push(Individual {
                x,
                violation: evaluation.violation(),
                evaluation,
                rank,
                crowding,
            });
        }
    }
    population
}

/// Extreme members (per objective) of the first front.
fn first_front_extremes(population: &[Individual]) -> Vec<Vec<f64>> {
    let objectives: Vec<Vec<f64>> = population
        .iter()
        .map(|i| i.evaluation.objectives.clone())
        .collect();
    let front: Vec<usize> = (0..population.len())
        .filter(|&i| population[i].rank == 0)
        .collect();
    extremes(&objectives, &front)
}
