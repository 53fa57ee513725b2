//! `cargo bench --bench experiment`: the `operators` experiment of SPEC §8 (3 operators × 100
//! repetitions × 50 generations, N = 10, 100 simulated users) on the default rayon pool.
//! Prints a table and, last, one JSON line with `seconds`. Target: under 2 s on 2 cores.

use facevo::iga::archetypes::ArchetypeSet;
use facevo::iga::evolution::EvolutionConfig;
use facevo::iga::experiment::{experiment, run_experiment};
use facevo::iga::mutation::MutationOperator;
use facevo::iga::users::SimulatedUsers;
use std::time::Instant;

/// User + system CPU seconds of this process, all threads (Linux `/proc/self/stat`, in the
/// kernel's USER_HZ = 100 ticks); `None` elsewhere. On a shared machine wall time includes
/// waiting for other people's jobs, CPU time does not.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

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
    let mut cpu = Vec::new();
    let mut sim_i_50 = Vec::new();
    for _ in 0..3 {
        let started = Instant::now();
        let cpu_before = process_cpu_seconds();
        let runs = run_experiment(&exp, &users, reps, 1, &|| {}).expect("valid settings");
        times.push(started.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (cpu_before, process_cpu_seconds()) {
            cpu.push(b - a);
        }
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
    cpu.sort_by(f64::total_cmp);
    let cpu_seconds = cpu.get(cpu.len() / 2).copied().unwrap_or(f64::NAN);
    println!("{:>28} {:>12.3}", "median CPU seconds", cpu_seconds);
    println!(
        "{:>28} {:>12.3}",
        "CPU s / threads (idle est.)",
        cpu_seconds / threads as f64
    );
    println!("{:>28} {:>12.2}", "load average (1 min)", load_average());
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
         \"user_similarities_per_s\":{:.0},\"cpu_seconds\":{cpu_seconds:.3}}}",
        user_evaluations as f64 / seconds
    );
}

/// The 1-minute load average (Linux), to judge how shared the machine was; NaN elsewhere.
fn load_average() -> f64 {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(f64::NAN)
}
