//! `facevo asset build-head`: regenerate the default head's committed assets.

use anyhow::Context;
use clap::{Args, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
#[command(after_help = "Generate built-in assets.\n\n\
Examples:\n  facevo asset build-head -o my-head          # a copy of the default head to edit\n  \
facevo asset build-head -o assets --force   # regenerate the committed assets\n\n\
Writes head.obj and head.rig.json from the generator in src/head/. The output is deterministic; \
a test fails when the committed files differ from it. A file that differs from the generator's \
is replaced only with --force.")]
pub struct AssetArgs {
    #[command(subcommand)]
    pub command: AssetCommand,
}

#[derive(Subcommand)]
pub enum AssetCommand {
    /// Write the default head (head.obj, head.rig.json) into a folder.
    BuildHead {
        /// Output folder (created if missing).
        #[arg(short, long = "output", alias = "out", value_name = "OUTPUT", default_value = "assets",
              value_parser = super::common::parse_folder())]
        out: PathBuf,
        /// Replace a head.obj or head.rig.json that differs from the generator's (an edited
        /// or another head); without it such a file is left alone and nothing is written.
        #[arg(long)]
        force: bool,
    },
}

pub fn run(args: AssetArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        AssetCommand::BuildHead { out, force } => {
            let assets = facevo::head::build();
            let files = [
                (out.join(facevo::head::OBJ_NAME), &assets.obj),
                (out.join(facevo::head::RIG_NAME), &assets.rig_json),
            ];
            // Both checked before either is written.
            facevo::fsutil::check_output_dir(&out)
                .with_context(|| format!("cannot create directory {}", out.display()))?;
            for (path, text) in &files {
                facevo::fsutil::check_replaceable(path)
                    .with_context(|| format!("cannot write {}", path.display()))?;
                // A file that cannot be read counts as differing: it may be anyone's.
                let differs = match std::fs::read(path) {
                    Ok(old) => old != text.as_bytes(),
                    Err(e) => e.kind() != std::io::ErrorKind::NotFound,
                };
                if differs && !force {
                    anyhow::bail!(
                        "{} exists and differs from the generator's (an edited or another \
                         head); refusing to replace it (nothing was written): pass --force to \
                         replace it, or -o another folder",
                        path.display()
                    );
                }
            }
            super::common::create_dir(&out)?;
            for (path, text) in &files {
                super::common::write_file(path, text)?;
                outln!("wrote {} ({} bytes)", path.display(), text.len());
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
