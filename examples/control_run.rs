//! The operators experiment per repetition, for a control run (docs/iga.md): which runs some
//! user ever collected in, and simI of the runs that stayed at F = 0 throughout.
//!
//! The runs are exactly those of `facevo experiment operators --users USERS --reps R --seed S`
//! (the same `run_experiment` with the same base settings).
//!
//! ```sh
//! cargo run --release --example control_run -- docs/figures/control-user.tsv 100 1
//! ```

use facevo::iga::evolution::EvolutionConfig;
use facevo::iga::experiment::{experiment, run_experiment};
use facevo::iga::mutation::MutationOperator;
use facevo::iga::users::SimulatedUsers;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [users, reps, seed] = &args[..] else {
        return Err("usage: control_run USERS.tsv REPS SEED".into());
    };
    let users = SimulatedUsers::from_individuals(&facevo::population::read_file(users.as_ref())?)?;
    let (reps, seed): (usize, u64) = (reps.parse()?, seed.parse()?);
    let base = EvolutionConfig::paper(MutationOperator::Uniform);
    let exp = experiment("operators", &base).expect("a known experiment");
    let runs = run_experiment(&exp, &users, reps, seed, &|| {})?;
    println!("setting,reps,runs_with_a_collect,sim_i_gen50_all,sim_i_gen50_f0_runs,max_sim_i_gen50_f0_runs");
    for (setting, runs) in exp.settings.iter().zip(&runs.runs) {
        let last = |run: &Vec<facevo::iga::evolution::GenerationMetrics>| run.last().unwrap().sim_i;
        let collected = |run: &&Vec<facevo::iga::evolution::GenerationMetrics>| {
            run.iter().any(|g| g.total_collects > 0)
        };
        let with: Vec<_> = runs.iter().filter(collected).collect();
        let without: Vec<_> = runs.iter().filter(|r| !collected(r)).collect();
        let mean = |v: &[&Vec<_>]| v.iter().map(|r| last(r)).sum::<f64>() / v.len().max(1) as f64;
        let max = without.iter().map(|r| last(r)).fold(f64::NAN, f64::max);
        println!(
            "{},{},{},{:.3},{:.3},{:.3}",
            setting.label,
            runs.len(),
            with.len(),
            runs.iter().map(last).sum::<f64>() / runs.len() as f64,
            mean(&without),
            max
        );
    }
    Ok(())
}
