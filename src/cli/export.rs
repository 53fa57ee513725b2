//! `facevo export`: an individual's posed mesh per frame as OBJ, for Blender and other tools.

use anyhow::Context;
use facevo::pose::{export_frames, Poser};
use facevo::rig::Rig;
use facevo::timeline::Easing;
use std::path::{Path, PathBuf};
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
    #[arg(short = 'o', long = "out")]
    pub out: PathBuf,
    /// Only this frame (0 = the neutral face); default: every frame.
    #[arg(long)]
    pub frame: Option<u32>,
    /// Rig file (`*.rig.json`), or `default` for the embedded default head.
    #[arg(long, default_value = "default")]
    pub rig: String,
    /// Frames per process F (SPEC §3: a segment lasts round(gene × F) frames).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub frame_cap: u32,
    /// Easing of moves: smoothstep or linear.
    #[arg(long, default_value = "smoothstep")]
    pub easing: Easing,
}

pub fn run(args: ExportArgs) -> anyhow::Result<ExitCode> {
    let inds = facevo::population::read_file(&args.file)?;
    let ind = inds.iter().find(|i| i.id == args.id).with_context(|| {
        format!(
            "{}: no individual with id {:?} (the file has {} individuals)",
            args.file.display(),
            args.id,
            inds.len()
        )
    })?;
    let rig = if args.rig == "default" {
        Rig::default_head()
    } else {
        Rig::load(Path::new(&args.rig))?
    };
    let poser = Poser::new(&rig).with_context(|| format!("rig {}", args.rig))?;
    let anim = poser.animate(&ind.chromosome.decode(), args.frame_cap, args.easing);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let written = export_frames(&anim, &ind.id, args.frame, &args.out).with_context(|| {
        args.frame.map_or("exporting every frame".to_string(), |f| {
            format!("--frame {f}")
        })
    })?;
    eprintln!(
        "facevo: wrote {} OBJ file(s) for {} to {}",
        written.len(),
        ind.id,
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
