//! `cargo bench --bench experiment`: the `operators` experiment of SPEC §8 (3 operators × 100
//! repetitions × 50 generations, N = 10, 100 simulated users) on the default rayon pool.
//! Prints a table and, last, one JSON line with `seconds`. Target: under 2 s on 2 cores.

use facevo::iga::archetypes::ArchetypeSet;
use facevo::iga::evolution::EvolutionConfig;
use facevo::iga::experiment::{experiment, run_experiment};
use facevo::iga::mutation::MutationOperator;
use facevo::iga::users::SimulatedUsers;
use std::time::Instant;

fn main() {
    let reps = 100;
    let base = EvolutionConfig::paper(MutationOperator::Uniform);
    let exp = experiment("operators", &base).expect("operators is an experiment");
    let drawn = ArchetypeSet::builtin().draw_users(100, &mut facevo::rng::seeded(1));
    let users = SimulatedUsers::from_individuals(&drawn).expect("100 users");
    let threads = rayon::current_num_threads();

    // One untimed warm-up repetition per setting (page faults, lazy tables).
    run_experiment(&exp, &users, 1, 0, &|| {}).expect("valid settings");
    let mut times = Vec::new();
    let mut sim_i_50 = Vec::new();
    for _ in 0..3 {
        let started = Instant::now();
        let runs = run_experiment(&exp, &users, reps, 1, &|| {}).expect("valid settings");
        times.push(started.elapsed().as_secs_f64());
        sim_i_50 = runs
            .summary()
            .iter()
            .map(|rows| rows[49].sim_i.mean)
            .collect();
    }
    times.sort_by(f64::total_cmp);
    let seconds = times[times.len() / 2];
    let runs = exp.settings.len() * reps;
    let individuals = runs * base.generations * base.population_size;
    let user_evaluations = individuals * users.len();

    println!(
        "operators experiment: {runs} runs × {} generations, N = {}, {} users, {threads} threads",
        base.generations,
        base.population_size,
        users.len()
    );
    println!("{:>28} {:>12}", "measure", "value");
    println!("{:>28} {:>12.3}", "median seconds (of 3)", seconds);
    println!("{:>28} {:>12.3}", "fastest seconds", times[0]);
    println!(
        "{:>28} {:>12.0}",
        "individuals rated / s",
        individuals as f64 / seconds
    );
    println!(
        "{:>28} {:>12.0}",
        "user similarities / s",
        user_evaluations as f64 / seconds
    );
    for (s, v) in exp.settings.iter().zip(&sim_i_50) {
        println!("{:>28} {:>12.4}", format!("simI at gen 50, {}", s.label), v);
    }
    println!(
        "{{\"bench\":\"experiment\",\"seconds\":{seconds:.4},\"threads\":{threads},\"runs\":{runs},\
         \"individual_evaluations\":{individuals},\"user_similarities\":{user_evaluations},\
         \"user_similarities_per_s\":{:.0}}}",
        user_evaluations as f64 / seconds
    );
}
