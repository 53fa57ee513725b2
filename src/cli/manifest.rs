//! `facevo manifest merge DIR`: join the manifests of a sharded render into `manifest.json`.

use facevo::batch::merge_shards;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  facevo render pop.tsv -o out --shard 1/2 && facevo render pop.tsv -o out --shard 2/2\n  facevo manifest merge out        # writes out/manifest.json from out/manifest.shard-*.json\n  facevo manifest merge out --allow-partial   # some shards are missing: merge the rest"
)]
pub struct ManifestArgs {
    #[command(subcommand)]
    pub command: ManifestCommand,
}

#[derive(clap::Subcommand)]
pub enum ManifestCommand {
    /// Merge `DIR/manifest.shard-I-of-N.json` files into `DIR/manifest.json`: all of shards
    /// 1..N of one N and one set of settings must be there and finished.
    Merge {
        /// The output directory the shards rendered into.
        dir: PathBuf,
        /// Merge even when shards are missing or unfinished (they are listed).
        #[arg(long)]
        allow_partial: bool,
    },
}

pub fn run(args: ManifestArgs) -> anyhow::Result<ExitCode> {
    let ManifestCommand::Merge { dir, allow_partial } = args.command;
    match std::fs::metadata(&dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => anyhow::bail!(
            "{}: not a directory (give the folder the shards rendered into)",
            dir.display()
        ),
        Err(e) => anyhow::bail!(
            "{}: {e} (give the folder the shards rendered into)",
            dir.display()
        ),
    }
    let merged = merge_shards(&dir, allow_partial).map_err(|e| match e {
        facevo::batch::ManifestError::IncompleteShards(m) => {
            anyhow::anyhow!("{m} (--allow-partial)")
        }
        e => e.into(),
    });
    let Some(report) = merged? else {
        anyhow::bail!("{}: no manifest.shard-*.json files to merge", dir.display());
    };
    if !report.missing.is_empty() {
        eprintln!(
            "facevo: warning: partial merge (--allow-partial), missing: {}",
            report.missing.join(", ")
        );
    }
    eprintln!(
        "merged {} of {} shard manifests ({} individuals) into {}",
        report.merged,
        report.count,
        report.manifest.individuals.len(),
        dir.join("manifest.json").display()
    );
    Ok(ExitCode::SUCCESS)
}
