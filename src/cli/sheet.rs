//! `facevo sheet`: one animated contact sheet of a population, each cell labelled with its id.

use super::common::{demo_population, RenderOpts};
use super::output::Output;
use anyhow::Context;
use facevo::batch::contact_sheet;
use facevo::encode::{encode_gif, GifOptions};
use facevo::population::read_file;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  facevo sheet pop.tsv -o sheet.gif --columns 5 --size 128\n  facevo sheet --demo -o demo-sheet.gif"
)]
pub struct SheetArgs {
    /// Population file (`-` for standard input).
    #[arg(required_unless_present = "demo")]
    pub file: Option<PathBuf>,
    /// The built-in demo population instead of a file.
    #[arg(long, conflicts_with = "file")]
    pub demo: bool,
    /// The GIF to write.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Cells per row.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub columns: u32,
    #[command(flatten)]
    pub look: RenderOpts,
}

pub fn run(args: SheetArgs) -> anyhow::Result<ExitCode> {
    args.look.check_gif_fps();
    if let Some(input) = args.file.as_deref().filter(|f| f.as_os_str() != "-") {
        anyhow::ensure!(
            !facevo::fsutil::same_file(input, &args.output),
            "{}: is the input population {}; refusing to write the sheet over its input",
            args.output.display(),
            input.display()
        );
    }
    let inds = match &args.file {
        Some(f) => read_file(f)?,
        None => demo_population(),
    };
    let rig = args.look.load_rig()?;
    let mut studio = args.look.studio(&rig, false)?;
    let mut cells = Vec::with_capacity(inds.len());
    for ind in &inds {
        let frames = studio
            .render(&ind.chromosome, args.look.frame_cap, args.look.easing)
            .with_context(|| format!("rendering {}", ind.id))?;
        cells.push((ind.id.clone(), frames));
    }
    let sheet = contact_sheet(&cells, args.columns, args.look.background);
    let mut out = Output::create(Some(&args.output))?;
    encode_gif(
        &sheet,
        &GifOptions {
            fps: args.look.fps as f32,
        },
        &mut out,
    )?;
    out.commit()?;
    eprintln!(
        "{}: {} cells, {} frames, {}x{}",
        args.output.display(),
        cells.len(),
        sheet.len(),
        sheet[0].width,
        sheet[0].height
    );
    Ok(ExitCode::SUCCESS)
}
