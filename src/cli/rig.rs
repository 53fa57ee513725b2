//! `facevo rig check` and `facevo rig template`: inspect a rig, or start one for a new mesh.

use anyhow::Context;
use clap::{Args, Subcommand};
use facevo::rig::Rig;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args)]
#[command(after_help = "Inspect or create head rigs (*.rig.json).\n\n\
Examples:\n  facevo rig check default -o check.png\n  facevo rig check default -o check.svg\n  facevo rig check my.rig.json -o check.svg\n  \
facevo rig template my_head.obj -o my.rig.json\n  facevo rig template my_head.obj --force   # replace my_head.rig.json\n\n\
`check` validates the rig, prints a summary and draws its frontal projection (mask, P², \
anchors, numbered key points). `template` writes a starting rig from a bounding-box guess, \
for you to correct and check.")]
pub struct RigArgs {
    #[command(subcommand)]
    pub command: RigCommand,
}

#[derive(Subcommand)]
pub enum RigCommand {
    /// Validate a rig, print a summary, draw its frontal projection.
    Check {
        /// The rig file, or `default` for the embedded default head.
        rig: String,
        /// Drawing to write: .png (rendered rest pose with the rig over it) or .svg (frontal
        /// projection).
        #[arg(short, long = "output", alias = "out", value_name = "OUTPUT")]
        out: Option<PathBuf>,
    },
    /// Write a starting rig for an OBJ head.
    Template {
        /// The mesh (groups as `o`/`g`; eyeballs named eye_l / eye_r, or found as separate
        /// round parts and written to MESH-STEM.eyes.obj beside the rig; such a rig is refused
        /// once MESH is edited: run the template again).
        mesh: PathBuf,
        /// Rig file to write (default: MESH with extension .rig.json). Never the mesh itself.
        #[arg(short, long = "output", alias = "out", value_name = "OUTPUT")]
        out: Option<PathBuf>,
        /// Replace the rig file if it exists (it may hold hand-tuned work).
        #[arg(long)]
        force: bool,
    },
}

pub fn run(args: RigArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        RigCommand::Check { rig, out } => check(&rig, out.as_deref()),
        RigCommand::Template { mesh, out, force } => template(&mesh, out, force),
    }
}

/// The drawing `rig check -o` makes, chosen by the file's extension.
#[derive(Clone, Copy)]
enum Drawing {
    Svg,
    Png,
}

impl Drawing {
    /// The drawing `path` names: `.svg` or `.png` (any case). Anything else, `-` included (the
    /// format comes from the name, and the summary already goes to standard output), is a
    /// usage error, found before the rig is loaded or anything printed.
    fn of(path: &Path) -> anyhow::Result<Drawing> {
        use super::output::has_extension;
        if has_extension(path, "svg") {
            Ok(Drawing::Svg)
        } else if has_extension(path, "png") {
            Ok(Drawing::Png)
        } else {
            Err(super::common::usage_error(format!(
                "-o {}: the drawing must be a file named .svg (frontal projection) or .png \
                 (rendered overlay)",
                path.display()
            )))
        }
    }
}

fn check(rig: &str, out: Option<&Path>) -> anyhow::Result<ExitCode> {
    let drawing = out.map(Drawing::of).transpose()?;
    if let Some(out) = out {
        super::output::check_target(out)?;
    }
    let (loaded, _, inputs) = Rig::load_or_default_with_inputs(Some(Path::new(rig)))?;
    out!("{}", facevo::rig::check::summary(&loaded));
    for warning in facevo::rig::check::warnings(&loaded) {
        eprintln!("warning: {warning}");
    }
    if let (Some(out), Some(drawing)) = (out, drawing) {
        super::common::refuse_overwriting_rig(out, &inputs, &[])?;
        match drawing {
            Drawing::Svg => {
                facevo::fsutil::write_output(out, facevo::rig::check::svg(&loaded).as_bytes())
                    .with_context(|| format!("cannot write {}", out.display()))?
            }
            Drawing::Png => {
                let image = facevo::rig::overlay::overlay(&loaded, 768)
                    .context("rendering the rig overlay")?;
                let mut png = std::io::Cursor::new(Vec::new());
                image
                    .write_to(&mut png, image::ImageFormat::Png)
                    .context("encoding the rig overlay")?;
                facevo::fsutil::write_output(out, png.get_ref())
                    .with_context(|| format!("cannot write {}", out.display()))?
            }
        }
        eprintln!("wrote {}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn template(mesh_path: &Path, out: Option<PathBuf>, force: bool) -> anyhow::Result<ExitCode> {
    let bytes = facevo::fsutil::read_limited(mesh_path, facevo::rig::MAX_OBJ_BYTES)
        .with_context(|| format!("cannot read {}", mesh_path.display()))?;
    let parsed = facevo::rig::obj::parse_obj_parts(&bytes)
        .map_err(|e| anyhow::anyhow!("{}: not a readable OBJ: {e}", mesh_path.display()))?;
    let mesh = &parsed.mesh;
    let default_name = mesh_path.with_extension("rig.json");
    let default_name = default_name.file_name().unwrap_or_default();
    let out = match out {
        None => mesh_path.with_extension("rig.json"),
        // `-o DIR/` or an existing folder: the rig goes into it under its default name.
        Some(dir) if dir.is_dir() || dir.as_os_str().to_string_lossy().ends_with('/') => {
            if !dir.is_dir() {
                anyhow::bail!(
                    "{}: no such folder to write the rig into (create it first, or name an \
                     existing folder or a file with -o)",
                    dir.display()
                );
            }
            dir.join(default_name)
        }
        Some(file) => file,
    };
    let to_stdout = out.as_os_str() == "-";
    super::output::check_target(&out)?;
    let input = [("input mesh", mesh_path)];
    facevo::fsutil::refuse_overwriting_inputs(&out, &input, &[])?;
    if !force && !to_stdout && std::fs::symlink_metadata(&out).is_ok() {
        anyhow::bail!(
            "{} already exists (it may be a hand-tuned rig); refusing to replace it: pass --force \
             to overwrite it, or name another file with -o",
            out.display()
        );
    }
    // The rig names its OBJ relative to its own folder; a rig on standard output is meant to be
    // saved beside the mesh.
    let mesh_dir = mesh_path.parent().unwrap_or(Path::new(""));
    let same_dir = to_stdout || out.parent().unwrap_or(Path::new("")) == mesh_dir;
    let obj_ref = if same_dir {
        PathBuf::from(mesh_path.file_name().unwrap_or_default())
    } else {
        std::fs::canonicalize(mesh_path).unwrap_or_else(|_| mesh_path.to_path_buf())
    };
    let Some(obj_ref) = obj_ref.to_str().map(str::to_string) else {
        anyhow::bail!(
            "{}: the path is not UTF-8, which a rig file (JSON) cannot hold; rename the mesh or \
             its folder",
            obj_ref.display()
        );
    };
    // Used only when the eyeballs have to be split out of another group: next to the rig.
    let stem = mesh_path.file_stem().unwrap_or_default().to_string_lossy();
    let split_name = format!("{stem}.eyes.obj");
    let split_path = if to_stdout {
        mesh_path.with_file_name(&split_name)
    } else {
        out.with_file_name(&split_name)
    };
    facevo::fsutil::refuse_overwriting_inputs(&split_path, &input, &[])?;
    let split_ref = split_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let made = facevo::head::template::template_for(
        mesh,
        &obj_ref,
        &split_ref,
        &mesh_path.display().to_string(),
        parsed.lines.as_ref(),
    )?;
    if made.split_obj.is_some()
        && (split_path == out || facevo::fsutil::same_file(&split_path, &out))
    {
        anyhow::bail!(
            "{}: is where the eyeballs split out of {} go; refusing to write the rig over them \
             (name the rig another file with -o)",
            out.display(),
            mesh_path.display()
        );
    }
    let mut file = made.file;
    if made.split_obj.is_some() {
        file.mesh.split_from = Some(facevo::rig::file::SplitSource::of(&obj_ref, &bytes));
    }
    let mut notes = made.notes;
    // Textures from the OBJ's materials, worked out before anything is written.
    let materials = facevo::rig::textures::from_materials(&bytes, mesh_dir);
    notes.extend(materials.notes.iter().cloned());
    // The OBJ the rig names: what `rig check` will read the texture coordinates from.
    let split_parsed;
    let rig_obj = match &made.split_obj {
        Some(text) => {
            split_parsed = facevo::rig::obj::parse_obj_parts(text.as_bytes()).map_err(|e| {
                anyhow::anyhow!("{}: not a readable OBJ: {e}", split_path.display())
            })?;
            &split_parsed
        }
        None => &parsed,
    };
    let (images, image_notes) =
        facevo::rig::textures::images_by_group(mesh, &materials, &made.eye_triangles);
    notes.extend(image_notes);
    for (group, image) in images {
        if !file.mesh.groups.contains(&group) {
            continue;
        }
        if !rig_obj.textured_everywhere(&group) {
            notes.push(format!(
                "group {group}'s material names the image {}, which is not used: not every face \
                 of the group has texture coordinates (`f v/vt …`)",
                image.display()
            ));
            continue;
        }
        let checked = facevo::fsutil::read_limited(&image, facevo::rig::MAX_IMAGE_BYTES)
            .map_err(|e| format!("a readable image file ({e})"))
            .and_then(|b| facevo::rig::textures::decode_image(&image.display().to_string(), &b));
        if let Err(reason) = checked {
            notes.push(format!(
                "group {group}'s material names the image {}, which is not used: expected {reason}",
                image.display()
            ));
            continue;
        }
        // Relative to the rig's folder where the rig sits beside the OBJ, as `mesh.obj` is.
        let reference = match image.strip_prefix(mesh_dir) {
            Ok(rel) if same_dir => rel.to_path_buf(),
            _ => std::fs::canonicalize(&image).unwrap_or(image.clone()),
        };
        let Some(reference) = reference.to_str() else {
            notes.push(format!(
                "group {group}'s material names the image {}, which is not used: its path is \
                 not UTF-8, which a rig file (JSON) cannot hold",
                image.display()
            ));
            continue;
        };
        notes.push(format!(
            "group {group} is textured with {reference} (its material's map_Kd)"
        ));
        file.mesh.textures.insert(group, reference.to_string());
    }
    // Every target is checked before anything is written, and a split OBJ written for a rig
    // that then cannot be is removed: a failed run leaves nothing to block the next.
    let mut split_is_new = false;
    if made.split_obj.is_some() {
        super::output::check_target(&split_path)?;
        split_is_new = std::fs::symlink_metadata(&split_path).is_err();
        if !force && !split_is_new {
            anyhow::bail!(
                "{} already exists; refusing to replace it: pass --force to overwrite it, or \
                 name the rig elsewhere with -o",
                split_path.display()
            );
        }
    }
    if let Some(text) = &made.split_obj {
        facevo::fsutil::write_output(&split_path, text.as_bytes())
            .with_context(|| format!("cannot write {}", split_path.display()))?;
    }
    let written = facevo::fsutil::write_output(&out, facevo::rig::file::to_json(&file).as_bytes())
        .with_context(|| format!("cannot write {}", out.display()));
    if written.is_err() && split_is_new {
        let _ = std::fs::remove_file(&split_path);
    }
    written?;
    // Standard output holds only the rig (with `-o -`): everything else goes to stderr.
    for note in &notes {
        eprintln!("note: {note}");
    }
    for warning in &made.warnings {
        eprintln!("warning: {warning}");
    }
    if made.split_obj.is_some() {
        eprintln!("wrote {}", split_path.display());
    }
    if to_stdout {
        let saved = mesh_path.with_file_name(format!("{stem}.rig.json"));
        let taken = match std::fs::symlink_metadata(&saved).is_ok() {
            true => " (that file exists: a redirection would replace it, so pick a new name)",
            false => "",
        };
        eprintln!(
            "wrote the rig to standard output (a guess; its paths are relative to the mesh's \
             folder, so save it there, e.g. `> {}`{taken}, and check it with `facevo rig check \
             {} -o check.svg`)",
            saved.display(),
            saved.display()
        );
    } else {
        eprintln!(
            "wrote {} (a guess: check it with `facevo rig check {} -o check.svg`)",
            out.display(),
            out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
