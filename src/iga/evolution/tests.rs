use super::*;
use crate::iga::archetypes::ArchetypeSet;
use crate::iga::mutation::ExclusionZones;
use crate::rng::seeded;

fn users(count: usize) -> SimulatedUsers {
    let drawn = ArchetypeSet::builtin().draw_users(count, &mut seeded(99));
    SimulatedUsers::from_individuals(&drawn).unwrap()
}

fn small(operator: MutationOperator) -> EvolutionConfig {
    EvolutionConfig {
        generations: 8,
        ..EvolutionConfig::paper(operator)
    }
}

#[test]
fn identical_parents_without_mutation_breed_copies() {
    let mut rng = seeded(31);
    let p = Chromosome::random(&mut rng);
    let parents = vec![p.clone(); 4];
    let cfg = BreedingConfig {
        crossover_rate: 1.0,
        mutation_rate: 0.0,
        operator: MutationOperator::Uniform,
    };
    let kids = breed(
        &parents,
        &[1.0; 4],
        6,
        PopulationState::default(),
        &cfg,
        &mut rng,
    );
    assert_eq!(kids, vec![p; 6]);
}

#[test]
fn real_user_rule_carries_the_two_fittest_unchanged() {
    let mut rng = seeded(32);
    let parents: Vec<Chromosome> = (0..10).map(|_| Chromosome::random(&mut rng)).collect();
    let fit = [3.0, 1.0, 8.0, 0.0, 2.0, 9.0, 4.0, 4.0, 1.0, 0.0];
    let cfg = EvolutionConfig::paper(MutationOperator::SharedPoints).breeding;
    let next =
        next_generation_carrying_best(&parents, &fit, PopulationState::default(), &cfg, &mut rng);
    assert_eq!(next.chromosomes.len(), 10);
    assert_eq!(next.chromosomes[8], parents[5]);
    assert_eq!(next.chromosomes[9], parents[2]);
    let mut from = vec![None; 8];
    from.extend([Some(5), Some(2)]);
    assert_eq!(next.carried_from, from);
}

#[test]
fn population_state_reads_sim_i_and_div() {
    let mut rng = seeded(33);
    let pop: Vec<Chromosome> = (0..5).map(|_| Chromosome::random(&mut rng)).collect();
    let w = SimilarityWeights::paper();
    let mut history = DiversityTracker::new();
    let s1 = population_state(&pop, &[1.0; 5], &w, &mut history);
    assert_eq!(s1.sim_i, population_similarity(&pop, &w));
    assert_eq!(s1.div, 0.0); // no variance yet: γ = 0
    let s2 = population_state(&pop, &[0.0, 0.0, 2.0, 4.0, 4.0], &w, &mut history);
    assert!(s2.div > 0.0 && s2.div < 1.0, "{s2:?}");
}

#[test]
fn a_run_is_reproducible_from_its_seed() {
    let u = users(30);
    let cfg = small(MutationOperator::ExclusionZones(ExclusionZones::PAPER));
    let a = evolve_with_simulated_users(&cfg, &u, &mut seeded(5), |_| {}).unwrap();
    let b = evolve_with_simulated_users(&cfg, &u, &mut seeded(5), |_| {}).unwrap();
    let c = evolve_with_simulated_users(&cfg, &u, &mut seeded(6), |_| {}).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(a.len(), 8);
    assert_eq!(
        a.iter().map(|m| m.generation).collect::<Vec<_>>(),
        (1..=8).collect::<Vec<_>>()
    );
}

#[test]
fn every_generation_keeps_the_previous_ones_best_two() {
    let u = users(40);
    for op in [
        MutationOperator::Uniform,
        MutationOperator::ExclusionZones(ExclusionZones::PAPER),
        MutationOperator::SharedPoints,
    ] {
        let mut seen: Vec<(Vec<Chromosome>, Vec<f64>)> = Vec::new();
        evolve_with_simulated_users(&small(op), &u, &mut seeded(7), |g| {
            assert_eq!(g.population.len(), 10);
            seen.push((g.population.to_vec(), g.fitness.to_vec()));
        })
        .unwrap();
        for pair in seen.windows(2) {
            let (prev, prev_fit) = &pair[0];
            let (next, _) = &pair[1];
            for i in fittest(prev_fit, 2) {
                assert!(next.contains(&prev[i]), "{op:?}: a parent elite is missing");
            }
        }
    }
}

#[test]
fn metrics_agree_with_the_rated_generation() {
    let u = users(20);
    let mut rows = Vec::new();
    let m =
        evolve_with_simulated_users(&small(MutationOperator::Uniform), &u, &mut seeded(8), |g| {
            let saves: u32 = g.votes.iter().map(|v| v.saves).sum();
            assert_eq!(saves, g.metrics.total_saves);
            let best = g.fitness.iter().copied().fold(0.0, f64::max);
            assert_eq!(best, g.metrics.max_f);
            for v in g.votes {
                assert!(v.saves <= v.collects && v.collects <= 20);
            }
            rows.push(g.metrics);
        })
        .unwrap();
    assert_eq!(rows, m);
}

#[test]
fn bad_settings_are_refused() {
    let u = users(5);
    let mut cfg = small(MutationOperator::Uniform);
    cfg.population_size = 2;
    let e = evolve_with_simulated_users(&cfg, &u, &mut seeded(1), |_| {}).unwrap_err();
    assert_eq!(e, ConfigError::PopulationSize(2));
    let mut cfg = small(MutationOperator::Uniform);
    cfg.breeding.mutation_rate = 1.5;
    assert!(cfg.validate().unwrap_err().to_string().contains("pm = 1.5"));
}
