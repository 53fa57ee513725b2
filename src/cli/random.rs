//! `facevo random`: a random population (SPEC §7 generation 1).

use super::output::write_population;
use facevo::genome::Chromosome;
use facevo::population::Individual;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  facevo random -n 10 --seed 7 -o pop.tsv\n  facevo random -n 10 --seed 7 -o pop.jsonl    # JSON Lines, by the extension\n  facevo random -n 3 --seed 1 | facevo inspect -"
)]
pub struct RandomArgs {
    /// Number of individuals (1 to 100000).
    #[arg(short = 'n', long, default_value_t = 10, value_parser = super::common::parse_count)]
    pub count: usize,
    /// Seed of the generator; the same seed always gives the same population.
    #[arg(long, default_value_t = 1, value_parser = super::common::parse_seed)]
    pub seed: u64,
    /// Output file (default: standard output, text). A name ending in `.jsonl` gets JSON Lines.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

pub fn run(args: RandomArgs) -> anyhow::Result<ExitCode> {
    let mut rng = facevo::rng::seeded(args.seed);
    let inds: Vec<Individual> = (1..=args.count)
        .map(|i| Individual::new(format!("ind-{i:03}"), Chromosome::random(&mut rng)))
        .collect();
    let header = format!("facevo random -n {} --seed {}", args.count, args.seed);
    write_population(args.output.as_deref(), &inds, &header)?;
    Ok(ExitCode::SUCCESS)
}
