//! `facevo export`: an individual's posed mesh per frame as OBJ, for Blender and other tools.

use super::common::{find_individual, EasingOpt, FrameCapOpt, RigOpt};
use anyhow::Context;
use facevo::pose::{export_frames, Poser};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(
    long_about = "Write the posed mesh of every frame of one individual (or one frame) \
as Wavefront OBJ files DIR/ID_NNNN.obj.\n\n\
Vertex order and groups are those of the rig's mesh: vertex i is OBJ vertex i+1 in every file \
and each group (skin, eye_l, eye_r, ...) is an `o` object, so the frames can drive shape keys \
or a mesh cache in Blender.",
    after_help = "Examples:\n  facevo export pop.tsv --id ind-003 -o frames/\n  \
facevo export pop.tsv --id ind-003 -o frames/ --frame 12 --rig my.rig.json"
)]
pub struct ExportArgs {
    /// Population file (`-` for standard input).
    pub file: PathBuf,
    /// Id of the individual to export.
    #[arg(long)]
    pub id: String,
    /// Output folder (created if missing).
    #[arg(short, long, alias = "out")]
    pub output: PathBuf,
    /// Only this frame (0 = the neutral face); default: every frame.
    #[arg(long)]
    pub frame: Option<u32>,
    #[command(flatten)]
    pub rig: RigOpt,
    #[command(flatten)]
    pub frame_cap: FrameCapOpt,
    #[command(flatten)]
    pub easing: EasingOpt,
}

pub fn run(args: ExportArgs) -> anyhow::Result<ExitCode> {
    let inds = facevo::population::read_file(&args.file)?;
    let ind = find_individual(&inds, &args.id, &args.file)?;
    let rig = args.rig.load()?;
    let poser = Poser::new(&rig.rig).with_context(|| format!("rig {}", rig.label))?;
    let anim = poser.animate(
        &ind.chromosome.decode(),
        args.frame_cap.frame_cap,
        args.easing.easing(),
    );
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("cannot create {}", args.output.display()))?;
    let written = export_frames(&anim, &ind.id, args.frame, &args.output).with_context(|| {
        args.frame.map_or("exporting every frame".to_string(), |f| {
            format!("--frame {f}")
        })
    })?;
    eprintln!(
        "facevo: wrote {} OBJ file(s) for {} to {}",
        written.len(),
        ind.id,
        args.output.display()
    );
    Ok(ExitCode::SUCCESS)
}
