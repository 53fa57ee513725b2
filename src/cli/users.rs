//! `facevo users`: simulated users drawn from the designed archetypes (SPEC §7 decision).

use super::output::write_population;
use anyhow::Context;
use facevo::iga::archetypes::ArchetypeSet;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(
    after_help = "Users are archetype + noise (see docs/iga.md and assets/archetypes.json);\n\
the file is in the population format, so any population file can serve as users too.\n\n\
Examples:\n  facevo users --count 100 --seed 1 -o users.tsv\n  facevo users --from my-session -o real-users.tsv\n  facevo users --archetypes my-archetypes.json --count 40 --seed 3 -o users.tsv"
)]
pub struct UsersArgs {
    /// Number of users, 1 to 100000 (user j follows archetype j mod A, so each archetype gets
    /// its share).
    #[arg(short = 'n', long, default_value_t = 100, value_parser = super::common::parse_count)]
    pub count: usize,
    /// Seed of the noise; the same seed always gives the same users.
    #[arg(long, default_value_t = 1, value_parser = super::common::parse_seed)]
    pub seed: u64,
    /// Archetype file (default: the built-in assets/archetypes.json).
    #[arg(long)]
    pub archetypes: Option<PathBuf>,
    /// Output file (default: standard output, text). A name ending in `.jsonl` gets JSON Lines.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Turn a session's user libraries (every saved animation) into users instead.
    // One user per saved animation: --count and --seed would be ignored, so they are refused.
    #[arg(long, conflicts_with_all = ["archetypes", "count", "seed"])]
    pub from: Option<PathBuf>,
}

/// The archetype set named on the command line, or the built-in one.
pub fn load_archetypes(path: Option<&std::path::Path>) -> anyhow::Result<ArchetypeSet> {
    match path {
        Some(p) => ArchetypeSet::read_file(p).context("cannot use the archetype file"),
        None => Ok(ArchetypeSet::builtin()),
    }
}

pub fn run(args: UsersArgs) -> anyhow::Result<ExitCode> {
    if let Some(output) = &args.output {
        let inputs: Vec<(&str, &Path)> = (args.archetypes.iter())
            .map(|a| ("input archetype file", a.as_path()))
            .collect();
        let dirs: Vec<(&str, &Path)> = (args.from.iter())
            .map(|d| ("session directory", d.as_path()))
            .collect();
        facevo::fsutil::refuse_overwriting_inputs(output, &inputs, &dirs)?;
    }
    if let Some(dir) = &args.from {
        let users = facevo::session::Session::open(dir)?.library_users()?;
        anyhow::ensure!(
            !users.is_empty(),
            "{}: nobody has saved an animation yet, so there are no users to write",
            dir.display()
        );
        let header = format!(
            "facevo users --from {}: one user per saved animation (id USER.SESSION-ID)",
            dir.display()
        );
        write_population(args.output.as_deref(), &users, &header)?;
        return Ok(ExitCode::SUCCESS);
    }
    let set = load_archetypes(args.archetypes.as_deref())?;
    let users = set.draw_users(args.count, &mut facevo::rng::seeded(args.seed));
    let n = &set.noise;
    let source = args
        .archetypes
        .as_ref()
        .map_or("built-in assets/archetypes.json".to_string(), |p| {
            p.display().to_string()
        });
    let header = format!(
        "facevo users --count {} --seed {}: archetypes from {source}\n\
         noise: intensity U[{}, {}] on expression genes, Gaussian sd {} (expression) / {} (timing), flags flip with p = {}",
        args.count, args.seed, n.intensity_min, n.intensity_max, n.expression_sd, n.timing_sd, n.flag_flip
    );
    write_population(args.output.as_deref(), &users, &header)?;
    Ok(ExitCode::SUCCESS)
}
