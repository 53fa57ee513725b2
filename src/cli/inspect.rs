//! `facevo inspect`: decoded genes and frame counts of every individual of a population file.

use super::common::{FrameCapOpt, JsonOpt};
use facevo::genome::{layout, Part};
use facevo::population::{read_file, Individual};
use facevo::timeline::{AnimationSettings, Easing, SegmentLengths, Timeline};
use serde_json::{json, Map, Value};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  facevo inspect pop.tsv\n  facevo random -n 3 | facevo inspect - --json --frame-cap 20"
)]
pub struct InspectArgs {
    /// Population file (`-` for standard input).
    pub file: PathBuf,
    #[command(flatten)]
    pub json: JsonOpt,
    #[command(flatten)]
    pub frame_cap: FrameCapOpt,
}

pub fn run(args: InspectArgs) -> anyhow::Result<ExitCode> {
    let inds = read_file(&args.file)?;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let mut write = || -> std::io::Result<()> {
        for ind in &inds {
            let timeline = Timeline::new(
                &ind.chromosome.decode(),
                &AnimationSettings::timing(args.frame_cap.frame_cap, Easing::default()),
            );
            if args.json.json {
                writeln!(out, "{}", to_json(ind, &timeline))?;
            } else {
                write_text(&mut out, ind, &timeline)?;
            }
        }
        out.flush()
    };
    write().map_err(super::stdout_error)?;
    Ok(ExitCode::SUCCESS)
}

fn lengths_json(l: SegmentLengths) -> Value {
    json!({
        "hold": l.hold, "move": l.moving, "hold_target": l.hold_target,
        "return": l.returning, "returns": l.returns, "steps": l.total(),
    })
}

/// The stable `inspect --json` record (documented in the README).
pub fn to_json(ind: &Individual, t: &Timeline) -> Value {
    let mut parts = Map::new();
    for part in Part::ALL {
        parts.insert(
            part.name().into(),
            json!({
                "process1": lengths_json(t.lengths(1, part)),
                "process2": lengths_json(t.lengths(2, part)),
            }),
        );
    }
    let genes: Map<String, Value> = layout()
        .iter()
        .zip(ind.chromosome.genes())
        .map(|(info, &v)| (info.name.clone(), json!(v)))
        .collect();
    let [p1, p2] = t.phase_lengths();
    json!({
        "id": ind.id, "line": ind.line, "frames": t.frame_count(),
        "phase1_frames": p1, "phase2_frames": p2, "parts": parts, "genes": genes,
    })
}

fn write_text(out: &mut impl Write, ind: &Individual, t: &Timeline) -> std::io::Result<()> {
    let [p1, p2] = t.phase_lengths();
    writeln!(
        out,
        "{} (line {}): {} frames = 1 + phase 1 ({p1}) + phase 2 ({p2})",
        ind.id,
        ind.line,
        t.frame_count()
    )?;
    writeln!(
        out,
        "  part     process: hold move hold_target return returns → steps"
    )?;
    for part in Part::ALL {
        for k in [1, 2] {
            let l = t.lengths(k, part);
            writeln!(
                out,
                "  {:<8} {k}: {:>4} {:>4} {:>11} {:>6} {:>7} → {}",
                part.name(),
                l.hold,
                l.moving,
                l.hold_target,
                l.returning,
                if l.returns { "yes" } else { "no" },
                l.total()
            )?;
        }
    }
    writeln!(out, "  genes:")?;
    for (info, v) in layout().iter().zip(ind.chromosome.genes()) {
        writeln!(out, "    {:>3} {:<28} {v}", info.number, info.name)?;
    }
    writeln!(out)
}
