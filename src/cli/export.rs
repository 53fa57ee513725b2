//! `facevo export`: individuals' animations for Blender, three.js and other tools: one glTF
//! binary per individual, or the posed mesh per frame as OBJ.

use super::common::{find_individual, AnimationOpts, QuietOpt, RigOpt};
use anyhow::Context;
use facevo::pose::{
    export_frames, export_glb, frame_file_name, glb_file_name, is_exported_glb, is_exported_obj,
    Poser,
};
use std::path::PathBuf;
use std::process::ExitCode;

/// What `export` writes.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportFormat {
    /// DIR/ID_NNNN.obj per frame: `v x y z r g b` (sRGB colours), `vt` of a textured rig,
    /// normals, one `o` per group.
    Obj,
    /// DIR/ID.glb per individual: rest mesh, vertex colours, a textured rig's coordinates and
    /// images, morph targets and a weights animation, head and eyeball rotations, at --fps.
    Glb,
}

/// `facevo export --help`: what the files hold (set on the subcommand, whose doc comment would
/// otherwise stand in for it).
pub const LONG_ABOUT: &str = "Write individuals' animations for 3D tools.\n\n\
--format glb (glTF 2.0 binary): DIR/ID.glb per individual with the rest mesh, its vertex \
colours (COLOR_0), one morph target per distinct posed face with a weights animation, and the \
head and eyeballs as nodes whose rotations are animated, at --fps, for Blender (File > Import > \
glTF 2.0), three.js and other glTF viewers. A textured rig's images are embedded (a JPEG \
file as it is, others as PNG; baseColorTexture, at TEXCOORD_0; viewers multiply them with \
COLOR_0, as facevo does).\n\n\
--format obj (default): the posed mesh of every frame (or one frame) as DIR/ID_NNNN.obj. \
Vertex order and groups are those of the rig's mesh: vertex i is OBJ vertex i+1 in every file, \
each vertex carries its sRGB colour (`v x y z r g b`) and, for a textured rig, its `vt` \
(faces `f v/vt/vn`), and each group (skin, eye_l, eye_r, ...) is an `o` object, so the frames can drive shape keys or a mesh cache in Blender.";

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  facevo export pop.tsv --format glb -o anims/            # every individual\n  \
facevo export pop.tsv --id ind-003 --format glb --fps 30 -o anims/\n  \
facevo export pop.tsv --id ind-003 -o frames/\n  \
facevo export pop.tsv --id ind-003 -o frames/ --frame 12 --rig my.rig.json"
)]
pub struct ExportArgs {
    /// Population file (`-` for standard input).
    pub file: PathBuf,
    /// Id of the individual to export (default: every individual in the file).
    #[arg(long)]
    pub id: Option<String>,
    /// Output folder (created if missing).
    #[arg(short, long, alias = "out", value_parser = super::common::parse_folder())]
    pub output: PathBuf,
    /// File format.
    #[arg(long, value_enum, default_value_t = ExportFormat::Obj)]
    pub format: ExportFormat,
    /// Only this frame (0 = the neutral face); default: every frame. OBJ only.
    #[arg(long)]
    pub frame: Option<u32>,
    /// Replace files at the output paths that facevo did not export (its own exports are
    /// replaced anyway).
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub rig: RigOpt,
    #[command(flatten)]
    pub animation: AnimationOpts,
    #[command(flatten)]
    pub quiet: QuietOpt,
}

pub fn run(args: ExportArgs) -> anyhow::Result<ExitCode> {
    if args.frame.is_some() && args.format == ExportFormat::Glb {
        return Err(super::common::usage_error(
            "--frame applies to --format obj; a .glb holds the whole animation",
        ));
    }
    let inds = facevo::population::read_file(&args.file)?;
    let chosen: Vec<_> = match &args.id {
        Some(id) => vec![find_individual(&inds, id, &args.file)?],
        None => inds.iter().collect(),
    };
    let rig = args.rig.load()?;
    let poser = Poser::new(&rig.rig).with_context(|| format!("rig {}", rig.label))?;
    // A glTF's keyframes carry the fps; OBJ frames are numbered, so only the timing matters.
    let timing = args.animation.settings();
    let anims: Vec<_> = (chosen.iter())
        .map(|ind| poser.animate(&ind.chromosome.decode(), &timing))
        .collect();
    // --frame is checked against every chosen animation before anything is written.
    if let Some(frame) = args.frame {
        for (ind, anim) in chosen.iter().zip(&anims) {
            facevo::pose::check_frame(anim, frame).map_err(|e| {
                super::common::usage_error(format!(
                    "--frame {frame}: {}: {e} (at --frame-cap {})",
                    ind.id, timing.frame_cap
                ))
            })?;
        }
    }
    // What is at the output paths must be facevo's own export, checked before the first file
    // is written.
    if !args.force {
        let mut foreign = Vec::new();
        for (ind, anim) in chosen.iter().zip(&anims) {
            let paths: Vec<PathBuf> = match args.format {
                ExportFormat::Glb => vec![args.output.join(glb_file_name(&ind.id))],
                ExportFormat::Obj => args
                    .frame
                    .map_or(0..=anim.frame_count() - 1, |f| f..=f)
                    .map(|f| args.output.join(frame_file_name(&ind.id, f)))
                    .collect(),
            };
            foreign.extend(paths.into_iter().filter(|p| {
                p.exists()
                    && !match args.format {
                        ExportFormat::Glb => is_exported_glb(p),
                        ExportFormat::Obj => is_exported_obj(p),
                    }
            }));
        }
        if let Some(first) = foreign.first() {
            anyhow::bail!(
                "{} is not a file facevo exported{}; facevo does not replace it (nothing was \
                 written): move it away, export elsewhere with -o, or replace it with --force",
                first.display(),
                match foreign.len() {
                    1 => String::new(),
                    n => format!(" (nor are {} more at this export's paths)", n - 1),
                }
            );
        }
    }
    super::common::create_dir(&args.output)?;
    let mut files = 0;
    for (ind, anim) in chosen.iter().zip(&anims) {
        files += match args.format {
            ExportFormat::Glb => {
                export_glb(anim, &ind.id, timing.fps as f32, &args.output)
                    .with_context(|| format!("exporting {} as glTF", ind.id))?;
                1
            }
            ExportFormat::Obj => export_frames(anim, &ind.id, args.frame, &args.output)
                .with_context(|| {
                    args.frame
                        .map_or(format!("exporting every frame of {}", ind.id), |f| {
                            format!("{}: --frame {f}", ind.id)
                        })
                })?
                .len(),
        };
    }
    if args.quiet.quiet {
        return Ok(ExitCode::SUCCESS);
    }
    eprintln!(
        "facevo: wrote {files} {} file(s) for {} individual(s) to {}",
        match args.format {
            ExportFormat::Glb => "glTF",
            ExportFormat::Obj => "OBJ",
        },
        chosen.len(),
        args.output.display()
    );
    Ok(ExitCode::SUCCESS)
}
