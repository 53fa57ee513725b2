//! `facevo stream`: one individual's frames on stdout, for other programs.

use super::common::{find_individual, RenderOpts};
use anyhow::{bail, Context};
use facevo::encode::Y4mWriter;
use facevo::population::read_file;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum StreamFormat {
    /// Raw frames: W×H×4 bytes each (8-bit sRGB RGBA, rows top to bottom), no header.
    Rgba,
    /// YUV4MPEG2, 4:4:4, BT.601 limited range (ffmpeg -f yuv4mpegpipe).
    Y4m,
}

#[derive(clap::Args)]
#[command(after_help = "Examples:
  facevo stream pop.tsv --id ind-003 --format y4m | ffmpeg -f yuv4mpegpipe -i - -c:v libx264 -pix_fmt yuv420p -crf 18 -movflags +faststart out.mp4
  facevo stream pop.tsv --id ind-003 --format rgba --size 320x240 | my-ui --width 320 --height 240
(-pix_fmt yuv420p: the stream is 4:4:4, which H.264 keeps unless told, and most players refuse
4:4:4 H.264; 4:2:0 needs an even width and height.)
RGBA frames are exactly W*H*4 bytes each (default 256x256: 262144 bytes); the frame count is
printed on stderr first as `facevo-stream: W H FRAMES FPS`.")]
pub struct StreamArgs {
    /// Population file (`-` for standard input).
    pub file: PathBuf,
    /// The individual to stream.
    #[arg(long)]
    pub id: String,
    #[arg(long, value_enum, default_value = "y4m")]
    pub format: StreamFormat,
    #[command(flatten)]
    pub rendering: RenderOpts,
}

pub fn run(args: StreamArgs) -> anyhow::Result<ExitCode> {
    use std::io::IsTerminal;
    if std::io::stdout().is_terminal() {
        bail!(
            "standard output is a terminal: the stream is binary; pipe it into a program \
             (`| ffmpeg -f yuv4mpegpipe -i - -pix_fmt yuv420p out.mp4`) or redirect it to a file (`> frames.{}`)",
            match args.format {
                StreamFormat::Y4m => "y4m",
                StreamFormat::Rgba => "rgba",
            }
        );
    }
    let inds = read_file(&args.file)?;
    let ind = find_individual(&inds, &args.id, &args.file)?;
    let (_, mut renderer) = args.rendering.open_renderer()?;
    let animation = args.rendering.animation.settings();
    let (w, h) = args.rendering.look.size.size;
    let count = renderer.frame_count(&ind.chromosome, &animation);
    eprintln!("facevo-stream: {w} {h} {count} {}", animation.fps);
    let stdout = std::io::stdout().lock();
    let mut y4m = Y4mWriter::new(std::io::BufWriter::new(stdout), w, h, animation.fps)
        .with_matte(args.rendering.look.background);
    let mut raw = std::io::BufWriter::new(std::io::stdout().lock());
    // Write errors name where the stream goes (a full disk behind `> frames.rgba`); a reader
    // that stops early is a broken pipe, which main ends quietly.
    let to_stdout = || format!("writing the frames of {} to standard output", ind.id);
    for frame in renderer.frames(&ind.chromosome, &animation)? {
        let frame = frame.with_context(|| format!("rendering {}", ind.id))?;
        match args.format {
            StreamFormat::Y4m => y4m.write_frame(&frame),
            StreamFormat::Rgba => raw.write_all(&frame.rgba),
        }
        .with_context(to_stdout)?;
    }
    y4m.finish().with_context(to_stdout)?;
    raw.flush().with_context(to_stdout)?;
    Ok(ExitCode::SUCCESS)
}
