//! `facevo asset build-head`: regenerate the default head's committed assets.

use clap::{Args, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
#[command(after_help = "Generate built-in assets.\n\n\
Example:\n  facevo asset build-head -o assets\n\
rewrites assets/head.obj and assets/head.rig.json from the generator in src/head/. \
The output is deterministic; a test fails when the committed files differ from it.")]
pub struct AssetArgs {
    #[command(subcommand)]
    pub command: AssetCommand,
}

#[derive(Subcommand)]
pub enum AssetCommand {
    /// Write the default head (head.obj, head.rig.json) into a folder.
    BuildHead {
        /// Output folder (created if missing).
        #[arg(short, long = "output", alias = "out", default_value = "assets")]
        out: PathBuf,
    },
}

pub fn run(args: AssetArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        AssetCommand::BuildHead { out } => {
            super::common::create_dir(&out)?;
            let assets = facevo::head::build();
            for (name, text) in [
                (facevo::head::OBJ_NAME, &assets.obj),
                (facevo::head::RIG_NAME, &assets.rig_json),
            ] {
                let path = out.join(name);
                std::fs::write(&path, text)
                    .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
                outln!("wrote {} ({} bytes)", path.display(), text.len());
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
