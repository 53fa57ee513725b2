//! Subcommands, one file each; every `run` returns the process exit code.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod evolve;
mod experiment;
mod inspect;
mod output;
mod random;
mod users;

#[derive(Parser)]
#[command(
    name = "facevo",
    version,
    about = "Evolve and render 3D facial expression animations"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Write a random population (generation 1 of SPEC §7).
    Random(random::RandomArgs),
    /// Show decoded genes and frame counts of a population file.
    Inspect(inspect::InspectArgs),
    /// Draw simulated users from the designed archetypes (SPEC §7).
    Users(users::UsersArgs),
    /// Run one evolution with simulated users, writing every generation (SPEC §7).
    Evolve(evolve::EvolveArgs),
    /// Run the paper's simulated-user experiments: figures, runs above simI levels, Table 4 (SPEC §8).
    Experiment(experiment::ExperimentArgs),
}

pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Random(a) => random::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::Users(a) => users::run(a),
        Command::Evolve(a) => evolve::run(a),
        Command::Experiment(a) => experiment::run(a),
    }
}
