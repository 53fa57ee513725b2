//! `facevo render`: population files (or one chromosome) → GIF / APNG / WebP / PNG / EXR, in
//! parallel, resumable and shardable, with a manifest.

use super::common::{demo_population, run_render, JobsOpt, JsonOpt, QuietOpt, RenderOpts};
use facevo::batch::{default_gpu_workers, plan, BatchRequest, Formats, Job, Shard};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(after_help = "Examples:
  facevo render --demo -o out                     # the built-in archetype expressions
  facevo render pop.tsv -o out --format gif,png
  facevo render pop.tsv -o out --format webp,apng  # true-colour animations
  facevo render runs/ -o out --jobs 2 --shard 3/8  # a directory of population files, shard 3 of 8
  facevo render pop.tsv -o out --gpu-workers 1     # one renderer (less memory)
  facevo render pop.tsv -o out --lod preview       # a coarser head: ~1.7× the frames/s at 256², less colour detail
  facevo render --genes \"0.5,0,…(134 values)\" --id mine -o out
Outputs: out/ID.gif|apng|webp, out/ID/frame_0000.png|exr, out/manifest.json (see README).
With several input files outputs go to out/STEM/ID.*. A rerun skips up-to-date outputs (checked
by content hash) and, after an interruption, renders only what is missing (out/manifest.journal).
Runs into one directory take turns and share its manifest; a run with other settings that would
orphan outputs of that manifest needs --force.")]
pub struct RenderArgs {
    /// Population files, or directories of them (their *.tsv, *.txt, *.jsonl files).
    pub inputs: Vec<PathBuf>,
    /// Output directory.
    #[arg(short, long, value_parser = super::common::parse_folder())]
    pub output: PathBuf,
    /// Render one chromosome given as 134 comma-separated genes (the first may be negative:
    /// `--genes -0.5,0,…`).
    #[arg(long, conflicts_with_all = ["inputs", "demo"], allow_hyphen_values = true)]
    pub genes: Option<String>,
    /// Id (output name) for --genes [default: genes]. Only with --genes: population files
    /// and --demo carry their own ids.
    // clap drops a requirement that conflicts with a given argument, so --id names its
    // conflicts itself.
    #[arg(long, requires = "genes", conflicts_with_all = ["inputs", "demo"])]
    pub id: Option<String>,
    /// Render the built-in demo population (one archetype expression each).
    #[arg(long, conflicts_with = "inputs")]
    pub demo: bool,
    /// Output formats, comma-separated: gif, apng, webp (animations, one file each), png, exr
    /// (frame sequences).
    #[arg(long, default_value = "gif", value_parser = Formats::parse)]
    pub format: Formats,
    #[command(flatten)]
    pub rendering: RenderOpts,
    #[command(flatten)]
    pub jobs: JobsOpt,
    /// GPU workers, each with its own renderer (default: one per core, at most 4).
    #[arg(long, value_parser = super::common::parse_gpu_workers)]
    pub gpu_workers: Option<u16>,
    /// Re-render outputs that are already up to date; replace a manifest made with other
    /// settings even when it lists outputs this run does not render (they stay on disk, no
    /// longer recorded), files at output paths that facevo did not write, and the outputs of
    /// another population file's individuals of the same ids.
    #[arg(long)]
    pub force: bool,
    /// Render only shard I of N (by id hash); shards never overlap and together make the whole.
    #[arg(long, value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    #[command(flatten)]
    pub quiet: QuietOpt,
    #[command(flatten)]
    pub json: JsonOpt,
    /// Make writing these ids fail (crash-safety testing).
    #[arg(long, hide = true, value_delimiter = ',')]
    pub inject_failure: Vec<String>,
}

/// One chromosome from `--genes`, validated exactly like a population file line. A bad
/// `--genes` or `--id` is a bad option value: a usage error (exit code 2), as the parser's are.
fn genes_job(text: &str, id: &str) -> anyhow::Result<Job> {
    use super::common::usage_error;
    facevo::population::validate_id(id).map_err(|e| usage_error(format!("--id: {e}")))?;
    let chromosome = facevo::population::parse_genes(text, "--genes").map_err(usage_error)?;
    Ok(Job {
        source: PathBuf::from("--genes"),
        line: 0,
        name: id.to_string(),
        id: id.to_string(),
        chromosome,
    })
}

/// Validates every input, then renders.
pub fn run(args: RenderArgs) -> anyhow::Result<ExitCode> {
    if args.format.gif {
        args.rendering.animation.fps.check_gif()?;
    }
    let jobs = if let Some(g) = &args.genes {
        vec![genes_job(g, args.id.as_deref().unwrap_or("genes"))?]
    } else if args.demo {
        demo_population()
            .into_iter()
            .map(|ind| Job {
                source: PathBuf::from("demo"),
                line: 0,
                name: ind.id.clone(),
                id: ind.id,
                chromosome: ind.chromosome,
            })
            .collect()
    } else if args.inputs.is_empty() {
        return Err(super::common::usage_error(
            "nothing to render: give population files, --demo or --genes (see --help)",
        ));
    } else {
        plan(&args.inputs)?
    };
    let rig = args.rendering.rig.load()?;
    let mut request = BatchRequest::new(
        &args.output,
        args.format,
        args.rendering.animation.settings(),
        args.rendering.look.settings(),
        &rig.rig,
        &rig.label,
    )?;
    request.force = args.force;
    request.shard = args.shard;
    request.jobs = args.jobs.threads();
    request.inject_failures = args.inject_failure.clone();
    let workers = args
        .gpu_workers
        .map_or_else(default_gpu_workers, usize::from);
    run_render(
        &jobs,
        &request,
        &rig,
        workers,
        args.quiet.quiet,
        args.json.json,
    )
}
