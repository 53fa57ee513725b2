//! A whole experiment is reproducible from its seed whatever the thread count.

use facevo::iga::archetypes::ArchetypeSet;
use facevo::iga::evolution::{evolve_with_simulated_users, EvolutionConfig};
use facevo::iga::experiment::{experiment, run_experiment, ExperimentRuns};
use facevo::iga::mutation::MutationOperator;
use facevo::iga::users::SimulatedUsers;

fn users() -> SimulatedUsers {
    SimulatedUsers::from_individuals(
        &ArchetypeSet::builtin().draw_users(30, &mut facevo::rng::seeded(2)),
    )
    .unwrap()
}

fn run_on(threads: usize, seed: u64) -> ExperimentRuns {
    let base = EvolutionConfig {
        generations: 10,
        ..EvolutionConfig::paper(MutationOperator::Uniform)
    };
    let exp = experiment("operators", &base).unwrap();
    let u = users();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| run_experiment(&exp, &u, 5, seed, &|| {}))
        .unwrap()
}

#[test]
fn one_and_two_threads_give_identical_experiments() {
    let one = run_on(1, 11);
    let two = run_on(2, 11);
    assert_eq!(one, two);
    assert_eq!(one.summary_csv(), two.summary_csv());
    assert_ne!(one, run_on(2, 12));
}

#[test]
fn an_experiment_repetition_is_the_single_run_of_its_substream() {
    let runs = run_on(2, 11);
    let config = &runs.experiment.settings[2].config;
    let single =
        evolve_with_simulated_users(config, &users(), &mut facevo::rng::substream(11, 3), |_| {})
            .unwrap();
    assert_eq!(runs.runs[2][3], single);
}
