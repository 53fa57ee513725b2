//! `facevo evolve`: one evolution with simulated users, every generation written out.

use super::common::{
    create_dir, run_render, write_file, JobsOpt, LoopOptions, OperatorOpts, QuietOpt, RenderOpts,
    UsersOptions,
};
use anyhow::Context as _;
use facevo::batch::{default_gpu_workers, plan, BatchRequest, Formats};
use facevo::iga::evolution::evolve_with_simulated_users;
use facevo::population::{write_text, Individual};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(
    after_help = "Writes DIR/gen-001.tsv … (population format; fitness and votes in the header \
comments) and DIR/metrics.csv (generation, mean_f, max_f, sim_i, div, total_saves, total_collects).\n\n\
Examples:\n  facevo users --count 100 --seed 1 -o users.tsv\n  \
facevo evolve --users users.tsv --operator exclusion --s 2 --k 0.4 --f cos --seed 7 -o run-7\n  \
facevo evolve --operator shared -N 10 -G 20 --pm 0.2 --seed 1 -o run-shared\n  \
facevo evolve --operator exclusion -G 10 --seed 2 -o run-2 --render --size 128"
)]
pub struct EvolveArgs {
    #[command(flatten)]
    pub users: UsersOptions,
    #[command(flatten)]
    pub operator: OperatorOpts,
    #[command(flatten)]
    pub run: LoopOptions,
    /// Seed of the run (generation 1 and every operator draw).
    #[arg(long, default_value_t = 1, value_parser = super::common::parse_seed)]
    pub seed: u64,
    /// Output directory (created if missing).
    #[arg(short, long, value_parser = super::common::parse_folder())]
    pub output: PathBuf,
    /// Also render every generation: DIR/render/gen-NNN/ID.gif with DIR/render/manifest.json.
    #[arg(long)]
    pub render: bool,
    #[command(flatten)]
    pub rendering: RenderOpts,
    #[command(flatten)]
    pub jobs: JobsOpt,
    #[command(flatten)]
    pub quiet: QuietOpt,
}

pub fn run(args: EvolveArgs) -> anyhow::Result<ExitCode> {
    if args.render {
        args.rendering.animation.fps.check_gif()?;
    }
    let op = args.operator.operator()?;
    let config = args.run.config(op)?;
    let (users, source) = args.users.load()?;
    refuse_later_generations(&args.output, config.generations)?;
    // Every file this run writes, and the rig it renders with, checked before the first is
    // written: a run that stops half-way would leave its generations mixed with a folder's
    // earlier ones.
    let mut targets: Vec<PathBuf> = (1..=config.generations)
        .map(|t| args.output.join(format!("gen-{t:03}.tsv")))
        .collect();
    targets.push(args.output.join("metrics.csv"));
    // By the rules `create_dir` and `write_file` (an atomic replacement) follow.
    facevo::fsutil::check_output_dir(&args.output)
        .with_context(|| format!("cannot create directory {}", args.output.display()))?;
    let inputs: Vec<(&str, &std::path::Path)> = args
        .users
        .users
        .iter()
        .map(|p| ("users file", p.as_path()))
        .collect();
    for path in &targets {
        facevo::fsutil::check_replaceable(path)
            .and_then(|()| facevo::fsutil::refuse_overwriting_inputs(path, &inputs, &[]))
            .with_context(|| format!("cannot write {} (nothing was written)", path.display()))?;
        refuse_foreign(path)?;
    }
    let rig = if args.render {
        // The render folder too: something else in its place would stop the run after the
        // generations are written.
        let render = args.output.join("render");
        facevo::fsutil::check_output_dir(&render).with_context(|| {
            format!(
                "cannot render into {} (nothing was written)",
                render.display()
            )
        })?;
        Some(args.rendering.rig.load()?)
    } else {
        None
    };
    create_dir(&args.output)?;
    let mut rng = facevo::rng::seeded(args.seed);
    let mut failure: Option<anyhow::Error> = None;
    let g_total = config.generations;
    let metrics = evolve_with_simulated_users(&config, &users, &mut rng, |g| {
        if failure.is_some() {
            return;
        }
        let t = g.metrics.generation;
        let inds: Vec<Individual> = g
            .population
            .iter()
            .enumerate()
            .map(|(i, c)| Individual::new(format!("g{t:03}-{:02}", i + 1), c.clone()))
            .collect();
        let mut header = format!(
            "{}--operator {} --seed {}: generation {t} of {g_total}, users: {source}\n\
             simI {:.4}, div {:.4}, thresholds thc {:.4} thv {:.4}",
            &GENERATION_HEADER[2..],
            op.name(),
            args.seed,
            g.metrics.sim_i,
            g.metrics.div,
            g.thresholds.collect,
            g.thresholds.save
        );
        for (ind, (v, f)) in inds.iter().zip(g.votes.iter().zip(g.fitness)) {
            let _ = write!(
                header,
                "\n{}: F {f} (collects {}, saves {})",
                ind.id, v.collects, v.saves
            );
        }
        let mut text = Vec::new();
        let path = args.output.join(format!("gen-{t:03}.tsv"));
        let result = write_text(&mut text, &inds, &header)
            .map_err(anyhow::Error::from)
            .and_then(|_| write_file(&path, &text));
        failure = result.err();
    })?;
    if let Some(e) = failure {
        return Err(e);
    }
    let mut csv = format!("{METRICS_HEADER}\n");
    for m in &metrics {
        let _ = writeln!(
            csv,
            "{},{:.4},{},{:.6},{:.6},{},{}",
            m.generation, m.mean_f, m.max_f, m.sim_i, m.div, m.total_saves, m.total_collects
        );
    }
    write_file(&args.output.join("metrics.csv"), &csv)?;
    if let Some(last) = metrics.last().filter(|_| !args.quiet.quiet) {
        eprintln!(
            "facevo evolve: {} generations in {}; last: mean F {:.1}, max F {}, simI {:.3}, saves {}",
            metrics.len(),
            args.output.display(),
            last.mean_f,
            last.max_f,
            last.sim_i,
            last.total_saves
        );
    }
    if let Some(rig) = rig {
        let jobs = plan(std::slice::from_ref(&args.output))?;
        let mut request = BatchRequest::new(
            &args.output.join("render"),
            Formats::parse("gif").expect("gif"),
            args.rendering.animation.settings(),
            args.rendering.look.settings(),
            &rig.rig,
            &rig.label,
        )?;
        request.jobs = args.jobs.threads();
        let workers = default_gpu_workers();
        return run_render(&jobs, &request, &rig, workers, args.quiet.quiet, false);
    }
    Ok(ExitCode::SUCCESS)
}

/// The first line of `metrics.csv`.
const METRICS_HEADER: &str = "generation,mean_f,max_f,sim_i,div,total_saves,total_collects";

/// How every generation file `evolve` writes begins.
const GENERATION_HEADER: &str = "# facevo evolve ";

/// Refuses to replace a file at `path` that an earlier `evolve` did not write (its generation
/// files and metrics begin with their own header lines): a user's file of the same name.
fn refuse_foreign(path: &std::path::Path) -> anyhow::Result<()> {
    use std::io::Read;
    let Ok(mut file) = std::fs::File::open(path) else {
        return Ok(());
    };
    let want = if path.extension().is_some_and(|e| e == "csv") {
        METRICS_HEADER
    } else {
        GENERATION_HEADER
    };
    let mut head = vec![0u8; want.len()];
    if file.read_exact(&mut head).is_ok() && head == want.as_bytes() {
        return Ok(());
    }
    anyhow::bail!(
        "{} was not written by facevo evolve (it does not begin with {want:?}); facevo does not \
         replace it (nothing was written): move it away, or write elsewhere with -o",
        path.display()
    )
}

/// An earlier run into `dir` with more generations left `gen-NNN.tsv` (and `render/gen-NNN/`)
/// past `generations`; this run would not replace them, leaving two runs mixed in one folder.
/// Refused, naming them, before anything is written.
fn refuse_later_generations(dir: &std::path::Path, generations: usize) -> anyhow::Result<()> {
    let later = |folder: &std::path::Path, suffix: &str| -> Vec<String> {
        let Ok(entries) = std::fs::read_dir(folder) else {
            return Vec::new();
        };
        let mut names: Vec<String> = (entries.flatten())
            .filter_map(|e| e.file_name().into_string().ok())
            .filter(|n| {
                (n.strip_prefix("gen-").and_then(|r| r.strip_suffix(suffix)))
                    .and_then(|g| g.parse::<usize>().ok())
                    .is_some_and(|g| g > generations)
            })
            .collect();
        names.sort();
        names
    };
    let mut stale = later(dir, ".tsv");
    stale.extend(
        later(&dir.join("render"), "")
            .iter()
            .map(|n| format!("render/{n}/")),
    );
    if let (Some(first), Some(last)) = (stale.first(), stale.last()) {
        anyhow::bail!(
            "{}: holds {first}{} from an earlier run with more generations than this one's \
             {generations}; they would stay beside this run's files: remove them, or write \
             elsewhere with -o",
            dir.display(),
            if stale.len() > 1 {
                format!(" … {last}")
            } else {
                String::new()
            }
        );
    }
    Ok(())
}
