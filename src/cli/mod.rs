//! Subcommands, one file each; every `run` returns the process exit code.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod asset;
mod common;
mod inspect;
mod output;
mod progress;
mod random;
mod render;
mod rig;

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
    /// Render population files (or one chromosome) to GIF / PNG / EXR.
    Render(render::RenderArgs),
    /// Generate built-in assets (the default head).
    Asset(asset::AssetArgs),
    /// Check a head rig or write a template for a new mesh.
    Rig(rig::RigArgs),
}

pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Random(a) => random::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::Render(a) => render::run(a),
        Command::Asset(a) => asset::run(a),
        Command::Rig(a) => rig::run(a),
    }
}
