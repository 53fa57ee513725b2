//! The IGA loop (SPEC §7), split so people can drive it too (sessions).
//!
//! Breeding ([`breed`], [`next_generation_carrying_best`]) needs only the parents, their
//! fitness and the population state (simI, div) — however the fitness was obtained.
//! [`evolve_with_simulated_users`] wraps breeding in the simulated-user evaluation of eq 11–12.

use super::diversity::DiversityTracker;
use super::mutation::{mutate, MutationOperator, PopulationState};
use super::operators::{elitism_replacements, fittest, flat_crossover, roulette_selection};
use super::similarity::{population_similarity, SimilarityWeights};
use super::users::{count_votes_raw, fitness, thresholds, SimulatedUsers, Thresholds, Votes};
use crate::genome::Chromosome;
use rand::Rng;

/// How children are made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BreedingConfig {
    /// pc: probability that a child comes from flat crossover (else it copies its first parent).
    pub crossover_rate: f64,
    /// pm: per-gene mutation probability.
    pub mutation_rate: f64,
    pub operator: MutationOperator,
}

impl BreedingConfig {
    /// The paper's pc (§3.2).
    pub const PAPER_CROSSOVER_RATE: f64 = 1.0;
    /// The paper's pm (§3.2).
    pub const PAPER_MUTATION_RATE: f64 = 0.2;
}

/// The population sizes N accepted: elitism carries 2, so at least 3; at most 1000 (each
/// generation compares every pair, SPEC §6).
pub const POPULATION_SIZE: std::ops::RangeInclusive<usize> = 3..=1000;

/// What pc and pm may be (SPEC §3.2): probabilities.
pub const PROBABILITY: std::ops::RangeInclusive<f64> = 0.0..=1.0;

/// One simulated evolution run.
#[derive(Clone, Debug, PartialEq)]
pub struct EvolutionConfig {
    /// N.
    pub population_size: usize,
    /// G: generations including the random first one.
    pub generations: usize,
    pub breeding: BreedingConfig,
    /// The wᵢ of eq 4, used for simI and for the users' similarity.
    pub weights: SimilarityWeights,
}

impl EvolutionConfig {
    /// The paper's N (§3.2).
    pub const PAPER_POPULATION_SIZE: usize = 10;
    /// The paper's G (§3.2).
    pub const PAPER_GENERATIONS: usize = 50;

    /// The paper's §3.2 settings: N = 10, G = 50, pc = 1, pm = 0.2.
    pub fn paper(operator: MutationOperator) -> Self {
        EvolutionConfig {
            population_size: Self::PAPER_POPULATION_SIZE,
            generations: Self::PAPER_GENERATIONS,
            breeding: BreedingConfig {
                crossover_rate: BreedingConfig::PAPER_CROSSOVER_RATE,
                mutation_rate: BreedingConfig::PAPER_MUTATION_RATE,
                operator,
            },
            weights: SimilarityWeights::paper(),
        }
    }

    /// Checks the numbers the loop relies on.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !POPULATION_SIZE.contains(&self.population_size) {
            return Err(ConfigError::PopulationSize(self.population_size));
        }
        if self.generations < 1 {
            return Err(ConfigError::Generations);
        }
        for (name, v) in [
            ("pc", self.breeding.crossover_rate),
            ("pm", self.breeding.mutation_rate),
        ] {
            if !PROBABILITY.contains(&v) {
                return Err(ConfigError::Probability { name, value: v });
            }
        }
        Ok(())
    }
}

/// Settings the loop cannot run with.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConfigError {
    #[error("population size N = {0}: expected 3..=1000 (elitism carries 2)")]
    PopulationSize(usize),
    #[error("generations G = 0: expected at least 1")]
    Generations,
    #[error("{name} = {value}: expected a probability in [0, 1]")]
    Probability { name: &'static str, value: f64 },
}

/// simI(t) and div(t) of a rated generation, recording its fitness variance in `history`
/// (call once per generation, in order). This is what the exclusion-zone operator reads.
pub fn population_state(
    population: &[Chromosome],
    fitness: &[f64],
    weights: &SimilarityWeights,
    history: &mut DiversityTracker,
) -> PopulationState {
    let sim_i = population_similarity(population, weights);
    let div = history.observe(fitness, sim_i).div;
    PopulationState { sim_i, div }
}

/// `count` children: each from two roulette-selected parents by flat crossover (with
/// probability pc; else a copy of the first), then mutated by the configured operator.
pub fn breed(
    parents: &[Chromosome],
    parent_fitness: &[f64],
    count: usize,
    state: PopulationState,
    config: &BreedingConfig,
    rng: &mut impl Rng,
) -> Vec<Chromosome> {
    (0..count)
        .map(|_| {
            let a = &parents[roulette_selection(parent_fitness, rng)];
            let b = &parents[roulette_selection(parent_fitness, rng)];
            let child = if rng.random_bool(config.crossover_rate) {
                flat_crossover(a, b, rng)
            } else {
                a.clone()
            };
            mutate(&config.operator, &child, config.mutation_rate, state, rng)
        })
        .collect()
}

/// A generation bred for people to rate, with where each member came from.
#[derive(Clone, Debug, PartialEq)]
pub struct CarriedGeneration {
    pub chromosomes: Vec<Chromosome>,
    /// Per chromosome: `Some(parent index)` for a parent carried over unchanged, `None` for a
    /// child.
    pub carried_from: Vec<Option<usize>>,
}

/// The next generation when people rate (SPEC §7 decision): children's fitness is unknown
/// until rated, so it is N − 2 children followed by the parents' two fittest, unchanged.
pub fn next_generation_carrying_best(
    parents: &[Chromosome],
    parent_fitness: &[f64],
    state: PopulationState,
    config: &BreedingConfig,
    rng: &mut impl Rng,
) -> CarriedGeneration {
    let n = parents.len();
    let mut chromosomes = breed(
        parents,
        parent_fitness,
        n.saturating_sub(2),
        state,
        config,
        rng,
    );
    let mut carried_from = vec![None; chromosomes.len()];
    for i in fittest(parent_fitness, 2) {
        chromosomes.push(parents[i].clone());
        carried_from.push(Some(i));
    }
    CarriedGeneration {
        chromosomes,
        carried_from,
    }
}

/// One generation's numbers (the columns of `metrics.csv`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GenerationMetrics {
    /// 1-based; generation 1 is the random one.
    pub generation: usize,
    pub mean_f: f64,
    pub max_f: f64,
    pub sim_i: f64,
    pub div: f64,
    /// Σ over the population of v(U, I) (Table 4's "total save number").
    pub total_saves: u32,
    /// Σ over the population of c(U, I).
    pub total_collects: u32,
}

/// A rated generation, as shown to the observer of [`evolve_with_simulated_users`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Generation<'a> {
    pub population: &'a [Chromosome],
    pub votes: &'a [Votes],
    pub fitness: &'a [f64],
    pub thresholds: Thresholds,
    pub metrics: GenerationMetrics,
}

/// A population with every member's raw similarity (sim_ab) to every user (computed once per individual:
/// elites carried into the next generation keep theirs).
struct Scored {
    population: Vec<Chromosome>,
    user_sims: Vec<Vec<f64>>,
}

impl Scored {
    fn new(population: Vec<Chromosome>, users: &SimulatedUsers, w: &SimilarityWeights) -> Self {
        let user_sims = population
            .iter()
            .map(|c| {
                let mut raw = Vec::with_capacity(users.len());
                users.raw_similarities_into(c, w, &mut raw);
                raw
            })
            .collect();
        Scored {
            population,
            user_sims,
        }
    }

    /// Eq 11–12 with this population's own simI; returns (simI, thresholds, votes, fitness).
    fn rate(&self, w: &SimilarityWeights) -> (f64, Thresholds, Vec<Votes>, Vec<f64>) {
        let sim_i = population_similarity(&self.population, w);
        let th = thresholds(sim_i);
        let votes: Vec<Votes> = self
            .user_sims
            .iter()
            .map(|s| count_votes_raw(s, th))
            .collect();
        let fit = votes.iter().map(|&v| fitness(v)).collect();
        (sim_i, th, votes, fit)
    }
}

/// Runs one evolution with simulated users (SPEC §7): generation 1 random; then per
/// generation roulette → flat crossover → mutation → rate the children → elitism (their two
/// lowest replaced by the parents' two fittest) → rate the new population again (thresholds
/// follow its simI). `observe` sees every rated generation; the metrics are returned.
pub fn evolve_with_simulated_users(
    config: &EvolutionConfig,
    users: &SimulatedUsers,
    rng: &mut impl Rng,
    mut observe: impl FnMut(&Generation),
) -> Result<Vec<GenerationMetrics>, ConfigError> {
    config.validate()?;
    let w = &config.weights;
    let n = config.population_size;
    let mut history = DiversityTracker::new();
    let mut metrics = Vec::with_capacity(config.generations);

    let first = (0..n).map(|_| Chromosome::random(rng)).collect();
    let mut current = Scored::new(first, users, w);
    let (mut sim_i, mut th, mut votes, mut fit) = current.rate(w);
    for generation in 1..=config.generations {
        let state = PopulationState {
            sim_i,
            div: history.observe(&fit, sim_i).div,
        };
        let m = GenerationMetrics {
            generation,
            mean_f: fit.iter().sum::<f64>() / n as f64,
            max_f: fit.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            sim_i,
            div: state.div,
            total_saves: votes.iter().map(|v| v.saves).sum(),
            total_collects: votes.iter().map(|v| v.collects).sum(),
        };
        observe(&Generation {
            population: &current.population,
            votes: &votes,
            fitness: &fit,
            thresholds: th,
            metrics: m,
        });
        metrics.push(m);
        if generation == config.generations {
            break;
        }
        let children = breed(&current.population, &fit, n, state, &config.breeding, rng);
        let mut next = Scored::new(children, users, w);
        let (_, _, _, child_fit) = next.rate(w);
        for (c, p) in elitism_replacements(&child_fit, &fit) {
            next.population[c] = current.population[p].clone();
            next.user_sims[c] = std::mem::take(&mut current.user_sims[p]);
        }
        current = next;
        (sim_i, th, votes, fit) = current.rate(w);
    }
    Ok(metrics)
}

#[cfg(test)]
mod tests;
