//! Subcommands, one file each; every `run` returns the process exit code.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod asset;
mod common;
mod evolve;
mod experiment;
mod export;
mod inspect;
mod manifest;
mod output;
mod progress;
mod random;
mod render;
mod rig;
mod session;
mod sheet;
mod stream;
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
    /// Render population files (or one chromosome) to GIF / PNG / EXR.
    Render(render::RenderArgs),
    /// Render a population into one animated contact sheet (GIF) labelled with ids.
    Sheet(sheet::SheetArgs),
    /// Write one individual's frames to stdout (raw RGBA or y4m) for other programs.
    Stream(stream::StreamArgs),
    /// Merge the manifests of a sharded render.
    Manifest(manifest::ManifestArgs),
    /// Generate built-in assets (the default head).
    Asset(asset::AssetArgs),
    /// Check a head rig or write a template for a new mesh.
    Rig(rig::RigArgs),
    /// Draw simulated users from the designed archetypes (SPEC §7).
    Users(users::UsersArgs),
    /// Run one evolution with simulated users, writing every generation (SPEC §7).
    Evolve(evolve::EvolveArgs),
    /// Run the paper's simulated-user experiments: figures, runs above simI levels, Table 4 (SPEC §8).
    Experiment(experiment::ExperimentArgs),
    /// Evolve with real people: create a session, rate generations, breed the next.
    Session(session::SessionArgs),
    /// Animations for 3D tools: one glTF binary (.glb) per individual, or OBJ per frame.
    #[command(long_about = export::LONG_ABOUT)]
    Export(export::ExportArgs),
}

pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Random(a) => random::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::Render(a) => render::run(a),
        Command::Sheet(a) => sheet::run(a),
        Command::Stream(a) => stream::run(a),
        Command::Manifest(a) => manifest::run(a),
        Command::Asset(a) => asset::run(a),
        Command::Rig(a) => rig::run(a),
        Command::Users(a) => users::run(a),
        Command::Evolve(a) => evolve::run(a),
        Command::Experiment(a) => experiment::run(a),
        Command::Export(a) => export::run(a),
        Command::Session(a) => session::run(a),
    }
}
