//! `facevo manifest merge DIR`: join the manifests of a sharded render into `manifest.json`.

use facevo::batch::{read_manifests, Manifest};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  facevo render pop.tsv -o out --shard 1/2 && facevo render pop.tsv -o out --shard 2/2\n  facevo manifest merge out        # writes out/manifest.json from out/manifest.shard-*.json"
)]
pub struct ManifestArgs {
    #[command(subcommand)]
    pub command: ManifestCommand,
}

#[derive(clap::Subcommand)]
pub enum ManifestCommand {
    /// Merge `DIR/manifest.shard-I-of-N.json` files into `DIR/manifest.json`.
    Merge {
        /// The output directory the shards rendered into.
        dir: PathBuf,
    },
}

pub fn run(args: ManifestArgs) -> anyhow::Result<ExitCode> {
    let ManifestCommand::Merge { dir } = args.command;
    if !dir.is_dir() {
        anyhow::bail!("{}: not a directory", dir.display());
    }
    let parts = read_manifests(&dir, "manifest.shard-")?;
    let Some(merged) = Manifest::merge(&parts)? else {
        anyhow::bail!("{}: no manifest.shard-*.json files to merge", dir.display());
    };
    let out = dir.join("manifest.json");
    merged.write(&out)?;
    eprintln!(
        "merged {} shard manifests ({} individuals) into {}",
        parts.len(),
        merged.individuals.len(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}
