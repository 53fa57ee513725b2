//! `facevo sheet`: one animated contact sheet of a population, each cell labelled with its id.

use super::common::{demo_population, QuietOpt, RenderOpts};
use super::output::write_output;
use super::progress::BatchProgress;
use anyhow::Context;
use facevo::batch::{contact_sheet, sheet_columns, sheet_size};
use facevo::batch::{Outcome, Progress};
use facevo::encode::{gif_bytes, GifOptions, GIF_MAX_SIDE};
use facevo::population::read_file;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  facevo sheet pop.tsv -o sheet.gif --columns 5 --size 128\n  facevo sheet --demo -o demo-sheet.gif",
    // Without either, the error names both ways to give a population.
    group(clap::ArgGroup::new("population").required(true).args(["file", "demo"]))
)]
pub struct SheetArgs {
    /// Population file (`-` for standard input).
    pub file: Option<PathBuf>,
    /// The built-in demo population instead of a file.
    #[arg(long, conflicts_with = "file")]
    pub demo: bool,
    /// The GIF to write (a name ending in .gif, or one without an extension).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Cells per row.
    #[arg(long, default_value_t = 5, value_parser = super::common::parse_columns)]
    pub columns: u32,
    #[command(flatten)]
    pub rendering: RenderOpts,
    #[command(flatten)]
    pub quiet: QuietOpt,
}

/// The sheet is a GIF: a name with another extension (`sheet.png`) would hold a file that is
/// not what its name says, so it is a usage error. A name without one is taken as it is.
fn check_gif_name(path: &std::path::Path) -> anyhow::Result<()> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(_) if !super::output::has_extension(path, "gif") => {
            Err(super::common::usage_error(format!(
                "-o {}: a contact sheet is a GIF; name it .gif (for other formats render the \
             population with `facevo render --format …`)",
                path.display()
            )))
        }
        _ => Ok(()),
    }
}

pub fn run(args: SheetArgs) -> anyhow::Result<ExitCode> {
    args.rendering.animation.fps.check_gif()?;
    super::output::check_target(&args.output)?;
    let population = args.file.as_deref().filter(|f| f.as_os_str() != "-");
    let rig = args.rendering.rig.load()?;
    super::common::refuse_overwriting_rig(
        &args.output,
        &rig.inputs,
        &population
            .map(|p| ("input population", p))
            .into_iter()
            .collect::<Vec<_>>(),
    )?;
    check_gif_name(&args.output)?;
    let inds = match &args.file {
        Some(f) => read_file(f)?,
        None => demo_population(),
    };
    // The sheet's size is known before anything renders: a GIF too large for its 16-bit sizes
    // is refused now, not after every cell.
    let look = args.rendering.look.settings();
    let (w, h) = sheet_size(inds.len(), args.columns, look.width, look.height);
    if w > u64::from(GIF_MAX_SIDE) || h > u64::from(GIF_MAX_SIDE) {
        return Err(super::common::usage_error(format!(
            "{}: {} cells in rows of {} (--columns) at {}x{} make a {w}x{h} sheet, beyond a \
             GIF's {GIF_MAX_SIDE} pixels a side: choose other --columns or a smaller --size",
            args.output.display(),
            inds.len(),
            sheet_columns(inds.len(), args.columns),
            look.width,
            look.height
        )));
    }
    let mut renderer = args.rendering.renderer_for(&rig)?;
    let animation = args.rendering.animation.settings();
    let mut progress = BatchProgress::new(args.quiet.quiet);
    progress.start(inds.len());
    let mut cells = Vec::with_capacity(inds.len());
    for ind in &inds {
        let frames = renderer
            .render(&ind.chromosome, &animation)
            .with_context(|| format!("rendering {}", ind.id))?;
        let outcome = Outcome::Rendered {
            frames: frames.len() as u32,
        };
        progress.done(&ind.id, &outcome);
        cells.push((ind.id.clone(), frames));
    }
    progress.finish();
    let sheet = contact_sheet(&cells, args.columns, args.rendering.look.background);
    let options = GifOptions {
        fps: animation.fps as f32,
        matte: args.rendering.look.background,
    };
    let bytes = gif_bytes(&sheet, &options)?;
    write_output(Some(&args.output), |out| out.write_all(&bytes))?;
    if !args.quiet.quiet {
        eprintln!(
            "{}: {} cells, {} frames, {}x{}",
            args.output.display(),
            cells.len(),
            sheet.len(),
            sheet[0].width,
            sheet[0].height
        );
    }
    Ok(ExitCode::SUCCESS)
}
