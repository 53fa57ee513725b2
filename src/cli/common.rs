//! Options shared by several commands, each declared once as a flattened clap group, and the
//! helpers the commands share (rendering a batch, finding an individual, writing files).

use super::progress::BatchProgress;
use anyhow::Context;
use facevo::animation::AnimationRenderer;
use facevo::batch::{run_batch, BatchError, BatchRequest, Job};
use facevo::iga::evolution::{BreedingConfig, EvolutionConfig};
use facevo::iga::mutation::{ExclusionZones, MutationOperator, ZoneShape};
use facevo::iga::similarity::SimilarityWeights;
use facevo::iga::users::SimulatedUsers;
use facevo::population::Individual;
use facevo::render::{AdapterChoice, RenderSettings};
use facevo::rig::Rig;
use facevo::timeline::{AnimationSettings, Easing};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `--frame-cap` (SPEC §3).
#[derive(clap::Args, Clone, Debug)]
pub struct FrameCapOpt {
    /// Frames per process F (SPEC §3): a timing gene x lasts round(x·F) steps; 1 to 1000.
    #[arg(long, default_value_t = AnimationSettings::default().frame_cap,
          value_parser = parse_frame_cap)]
    pub frame_cap: u32,
}

/// `--easing`.
#[derive(clap::Args, Clone, Debug)]
pub struct EasingOpt {
    /// Easing of moves.
    #[arg(long, default_value = "smoothstep", value_parser = ["smoothstep", "linear"])]
    pub easing: String,
}

impl EasingOpt {
    pub fn easing(&self) -> Easing {
        self.easing
            .parse()
            .expect("the value parser lists the easings")
    }
}

/// `--fps`.
#[derive(clap::Args, Clone, Debug)]
pub struct FpsOpt {
    /// Frames per second: 1 to 50 when a GIF is written (its delays are whole hundredths of a
    /// second), up to 240 for APNG, WebP, PNG/EXR sequences, glTF and streams.
    #[arg(long, default_value_t = AnimationSettings::default().fps, value_parser = parse_fps)]
    pub fps: u32,
}

impl FpsOpt {
    /// `--fps` above the GIF range is a usage error for commands that write GIFs.
    pub fn check_gif(&self) -> anyhow::Result<()> {
        if !AnimationSettings::GIF_FPS.contains(&self.fps) {
            let max = AnimationSettings::GIF_FPS.end();
            return Err(usage_error(format!(
                "invalid value '{}' for '--fps <FPS>': GIFs play at most {max} frames per second (expected 1..={max}; APNG, WebP, PNG/EXR and streams allow up to 240)",
                self.fps
            )));
        }
        Ok(())
    }
}

/// How an animation is timed: `--frame-cap`, `--easing`, `--fps`.
#[derive(clap::Args, Clone, Debug)]
pub struct AnimationOpts {
    #[command(flatten)]
    pub frame_cap: FrameCapOpt,
    #[command(flatten)]
    pub easing: EasingOpt,
    #[command(flatten)]
    pub fps: FpsOpt,
}

impl AnimationOpts {
    pub fn settings(&self) -> AnimationSettings {
        AnimationSettings {
            frame_cap: self.frame_cap.frame_cap,
            easing: self.easing.easing(),
            fps: self.fps.fps,
        }
    }
}

/// `--size`.
#[derive(clap::Args, Clone, Debug)]
pub struct SizeOpt {
    /// Image size: `W` (square) or `WxH`, 16 to 4096 each.
    #[arg(long, default_value = "256", value_parser = parse_size)]
    pub size: (u32, u32),
}

/// `--adapter`.
#[derive(clap::Args, Clone, Debug)]
pub struct AdapterOpt {
    /// Vulkan adapter: `cpu` (lavapipe, reproducible; default), `gpu`, `auto`, or a name substring.
    #[arg(long, default_value = "cpu", value_parser = parse_adapter)]
    pub adapter: AdapterChoice,
}

/// How frames look: size, MSAA, background, adapter.
#[derive(clap::Args, Clone, Debug)]
pub struct LookOpts {
    #[command(flatten)]
    pub size: SizeOpt,
    /// MSAA samples: 1 (off) or 4.
    #[arg(long, default_value_t = facevo::render::RenderSettings::default().msaa, value_parser = parse_msaa)]
    pub msaa: u32,
    /// Mesh detail: `auto` (simplified for small outputs, from the head's size on screen),
    /// `preview` (a third of auto's triangles, 30 % of the default head at 256² and below: about
    /// 1.7× auto's frames per second, less colour detail),
    /// `full`, or a triangle count N (at least 500).
    #[arg(long, default_value_t = facevo::render::Lod::default())]
    pub lod: facevo::render::Lod,
    /// Background colour, `#rrggbb` or `#rrggbbaa` (sRGB).
    #[arg(long, default_value = "#e8eaee", value_parser = facevo::frame::parse_rgba_hex)]
    pub background: [u8; 4],
    #[command(flatten)]
    pub adapter: AdapterOpt,
}

impl LookOpts {
    /// Renderer settings (depth off; a batch request turns it on for EXR).
    pub fn settings(&self) -> RenderSettings {
        RenderSettings {
            width: self.size.size.0,
            height: self.size.size.1,
            msaa: self.msaa,
            background: self.background,
            adapter: self.adapter.adapter.clone(),
            lod: self.lod,
            ..RenderSettings::default()
        }
    }
}

/// The render options group of every rendering command: timing, look and rig.
#[derive(clap::Args, Clone, Debug)]
pub struct RenderOpts {
    #[command(flatten)]
    pub animation: AnimationOpts,
    #[command(flatten)]
    pub look: LookOpts,
    #[command(flatten)]
    pub rig: RigOpt,
}

impl RenderOpts {
    /// The rig and one renderer of it with these settings (for sheets and streams; batches
    /// open theirs through a [`BatchRequest`]).
    pub fn open_renderer(&self) -> anyhow::Result<(LoadedRig, AnimationRenderer)> {
        let rig = self.rig.load()?;
        let renderer = self.renderer_for(&rig)?;
        Ok((rig, renderer))
    }

    /// A renderer of these settings for a rig loaded already.
    pub fn renderer_for(&self, rig: &LoadedRig) -> anyhow::Result<AnimationRenderer> {
        AnimationRenderer::new(&rig.rig, self.look.settings())
            .with_context(|| format!("cannot set up rendering of rig {}", rig.label))
    }
}

/// `--rig`.
#[derive(clap::Args, Clone, Debug)]
pub struct RigOpt {
    /// Head rig (`*.rig.json`); default: the embedded head (also `--rig default`).
    #[arg(long, value_name = "FILE.rig.json")]
    pub rig: Option<PathBuf>,
}

/// A loaded rig with the label the manifest records and the files it was read from.
pub struct LoadedRig {
    pub rig: Rig,
    pub label: String,
    pub inputs: facevo::rig::RigInputs,
}

impl RigOpt {
    /// The rig named by `--rig`, or the embedded default head.
    pub fn load(&self) -> anyhow::Result<LoadedRig> {
        let (rig, label, inputs) = Rig::load_or_default_with_inputs(self.rig.as_deref())?;
        Ok(LoadedRig { rig, label, inputs })
    }
}

/// A session or study directory being created (it must be new or empty): if its first
/// generation cannot be rendered (no such adapter, a full disk), [`Creating::undo_on_error`]
/// takes back what the command wrote, so the same command can simply be run again.
pub struct Creating<'a> {
    dir: &'a Path,
    what: &'static str,
    existed: bool,
}

impl<'a> Creating<'a> {
    /// Call before creating `dir`.
    pub fn new(dir: &'a Path, what: &'static str) -> Self {
        Creating {
            dir,
            what,
            existed: dir.exists(),
        }
    }

    pub fn undo_on_error<T, E: Into<anyhow::Error>>(
        &self,
        result: Result<T, E>,
    ) -> anyhow::Result<T> {
        let e = match result {
            Ok(v) => return Ok(v),
            Err(e) => e.into(),
        };
        let undone = if self.existed {
            std::fs::read_dir(self.dir).and_then(|entries| {
                entries.into_iter().try_for_each(|entry| {
                    let path = entry?.path();
                    if path.is_dir() {
                        std::fs::remove_dir_all(path)
                    } else {
                        std::fs::remove_file(path)
                    }
                })
            })
        } else {
            std::fs::remove_dir_all(self.dir)
        };
        let (dir, what) = (self.dir.display(), self.what);
        Err(match undone {
            Ok(()) => e.context(format!(
                "{dir}: generation 1 could not be rendered, so the {what} was not created"
            )),
            Err(u) => e.context(format!(
                "{dir}: generation 1 could not be rendered, and removing the half-made {what} \
                 failed ({u}): delete it before creating it again"
            )),
        })
    }
}

/// Refuses `-o output` over a file this command reads: the files `rig` was loaded from (none
/// for the embedded head) and `others` (each with what it is).
pub fn refuse_overwriting_rig(
    output: &Path,
    rig: &facevo::rig::RigInputs,
    others: &[(&str, &Path)],
) -> anyhow::Result<()> {
    let mut inputs: Vec<(&str, &Path)> = others.to_vec();
    inputs.extend(rig.iter().map(|(what, p)| (*what, p.as_path())));
    facevo::fsutil::refuse_overwriting_inputs(output, &inputs, &[])?;
    Ok(())
}

/// `-j/--jobs` (`--threads` is its old spelling on `experiment`).
#[derive(clap::Args, Clone, Debug)]
pub struct JobsOpt {
    /// Worker threads, 1 to 256 (default: all cores); results never depend on it.
    #[arg(short, long, alias = "threads", value_parser = parse_jobs)]
    pub jobs: Option<u16>,
}

impl JobsOpt {
    pub fn threads(&self) -> usize {
        self.jobs.map_or_else(
            || std::thread::available_parallelism().map_or(1, |n| n.get()),
            usize::from,
        )
    }
}

/// `-q/--quiet`.
#[derive(clap::Args, Clone, Debug)]
pub struct QuietOpt {
    /// No progress output on stderr.
    #[arg(short, long)]
    pub quiet: bool,
}

impl QuietOpt {
    /// A command's closing line on stderr, unless `-q`.
    pub fn note(&self, line: impl std::fmt::Display) {
        if !self.quiet {
            eprintln!("{line}");
        }
    }
}

/// `--json`.
#[derive(clap::Args, Clone, Debug)]
pub struct JsonOpt {
    /// Machine-readable output on stdout instead of text: JSON, one object per line.
    #[arg(long)]
    pub json: bool,
}

/// How a command that renders whole generations runs: adapter, encoder threads, progress
/// (`session new`/`next`, `study new`/`advance`).
#[derive(clap::Args, Clone, Debug)]
pub struct GenerationRunOpts {
    #[command(flatten)]
    pub adapter: AdapterOpt,
    #[command(flatten)]
    pub jobs: JobsOpt,
    #[command(flatten)]
    pub quiet: QuietOpt,
}

/// The mutation operator and its exclusion-zone parameters (SPEC §6).
#[derive(clap::Args, Clone, Debug)]
pub struct OperatorOpts {
    /// Mutation operator (SPEC §6).
    #[arg(long, default_value = "exclusion", value_parser = MutationOperator::NAMES)]
    pub operator: String,
    #[command(flatten)]
    pub zone: ZoneOpts,
}

/// The exclusion zones' parameters (SPEC §6, eq 8–9); other operators ignore them.
#[derive(clap::Args, Clone, Debug)]
pub struct ZoneOpts {
    /// Exclusion zones: exponent s on simI (eq 8).
    #[arg(long, default_value_t = ExclusionZones::PAPER.s)]
    pub s: f64,
    /// Exclusion zones: div threshold k (eq 9).
    #[arg(long, default_value_t = ExclusionZones::PAPER.k)]
    pub k: f64,
    /// Exclusion zones: shape f (eq 9).
    #[arg(long, default_value = ExclusionZones::PAPER.shape.name(), value_parser = ZoneShape::NAMES)]
    pub f: String,
}

impl ZoneOpts {
    /// The stored operator settings of operator `kind` with these zone parameters.
    pub fn settings(&self, kind: &str) -> facevo::session::OperatorSettings {
        facevo::session::OperatorSettings {
            kind: kind.to_string(),
            s: self.s,
            k: self.k,
            f: self.f.clone(),
        }
    }
}

impl OperatorOpts {
    /// The operator the options describe (s, k, f only matter for exclusion zones).
    pub fn operator(&self) -> anyhow::Result<MutationOperator> {
        MutationOperator::from_name(&self.operator, self.zone.s, self.zone.k, &self.zone.f)
            .map_err(usage_error)
    }
}

/// N, pc, pm (SPEC §8 defaults).
#[derive(clap::Args, Clone, Debug)]
pub struct BreedingOpts {
    /// Population size N, 3 to 1000.
    #[arg(short = 'N', long = "population", default_value_t = EvolutionConfig::PAPER_POPULATION_SIZE,
          value_parser = count_in(*facevo::iga::evolution::POPULATION_SIZE.start(), *facevo::iga::evolution::POPULATION_SIZE.end()))]
    pub population: usize,
    /// Crossover probability pc, 0 to 1.
    #[arg(long, default_value_t = BreedingConfig::PAPER_CROSSOVER_RATE, value_parser = parse_probability)]
    pub pc: f64,
    /// Per-gene mutation probability pm, 0 to 1.
    #[arg(long, default_value_t = BreedingConfig::PAPER_MUTATION_RATE, value_parser = parse_probability)]
    pub pm: f64,
}

/// What a real-user session is made of besides its operator and seed: N, pc, pm, the rig
/// and how its generations are rendered (`session new`, and each arm of `study new`).
#[derive(clap::Args, Clone, Debug)]
pub struct SessionOpts {
    #[command(flatten)]
    pub breeding: BreedingOpts,
    #[command(flatten)]
    pub rig: RigOpt,
    #[command(flatten)]
    pub size: SizeOpt,
    #[command(flatten)]
    pub frame_cap: FrameCapOpt,
    #[command(flatten)]
    pub fps: FpsOpt,
}

impl SessionOpts {
    /// The session settings these options describe; a rig path is stored absolute so the
    /// session does not depend on the current directory.
    pub fn settings(
        &self,
        seed: u64,
        operator: facevo::session::OperatorSettings,
    ) -> anyhow::Result<facevo::session::SessionSettings> {
        self.fps.check_gif()?;
        let rig = match self
            .rig
            .rig
            .as_deref()
            .filter(|p| *p != Path::new(facevo::rig::DEFAULT_LABEL))
        {
            Some(p) => Some(
                std::fs::canonicalize(p)
                    .map_err(|e| anyhow::anyhow!("--rig {}: {e}", p.display()))?,
            ),
            None => None,
        };
        Ok(facevo::session::SessionSettings {
            facevo_session: facevo::session::SESSION_VERSION,
            seed,
            population_size: self.breeding.population,
            mutation_rate: self.breeding.pm,
            crossover_rate: self.breeding.pc,
            operator,
            render: facevo::session::SessionRender {
                width: self.size.size.0,
                height: self.size.size.1,
                frame_cap: self.frame_cap.frame_cap,
                fps: self.fps.fps,
                rig: rig.map(|p| p.display().to_string()),
            },
        })
    }
}

/// N, G, pc, pm of an evolution with simulated users.
#[derive(clap::Args, Clone, Debug)]
pub struct LoopOptions {
    #[command(flatten)]
    pub breeding: BreedingOpts,
    /// Generations G (generation 1 is the random one).
    #[arg(short = 'G', long = "generations", default_value_t = EvolutionConfig::PAPER_GENERATIONS,
          value_parser = count_in(1, 10_000))]
    pub generations: usize,
}

impl LoopOptions {
    pub fn config(&self, operator: MutationOperator) -> anyhow::Result<EvolutionConfig> {
        let config = EvolutionConfig {
            population_size: self.breeding.population,
            generations: self.generations,
            breeding: BreedingConfig {
                crossover_rate: self.breeding.pc,
                mutation_rate: self.breeding.pm,
                operator,
            },
            weights: SimilarityWeights::paper(),
        };
        config.validate().map_err(usage_error)?;
        Ok(config)
    }
}

/// Where the simulated users come from.
#[derive(clap::Args, Clone, Debug)]
pub struct UsersOptions {
    /// Users file in the population format (`facevo users`, or any population / saved
    /// library). Default: 100 users drawn from the built-in archetypes with --users-seed.
    #[arg(long)]
    pub users: Option<PathBuf>,
    /// Seed for the default users (not with --users: it would be ignored).
    #[arg(long, default_value_t = 1, value_parser = parse_seed, conflicts_with = "users")]
    pub users_seed: u64,
}

impl UsersOptions {
    pub fn load(&self) -> anyhow::Result<(SimulatedUsers, String)> {
        let (inds, source) = match &self.users {
            Some(p) => (facevo::population::read_file(p)?, p.display().to_string()),
            None => (
                facevo::iga::archetypes::ArchetypeSet::builtin()
                    .draw_users(100, &mut facevo::rng::seeded(self.users_seed)),
                format!("100 built-in archetype users, seed {}", self.users_seed),
            ),
        };
        let users = SimulatedUsers::from_individuals(&inds)
            .with_context(|| format!("users from {source}"))?;
        Ok((users, source))
    }
}

/// Renders `jobs` as `request` asks with `gpu_workers` renderers of `rig`: the whole of
/// `facevo render` after its options are read, shared by `evolve --render`. Progress and the
/// summary go to stderr (none with `quiet`), the summary also to stdout as JSON with `json`.
pub fn run_render(
    jobs: &[Job],
    request: &BatchRequest,
    rig: &LoadedRig,
    gpu_workers: usize,
    quiet: bool,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let out = request.out_dir();
    // Every output path, and that the directory takes files, before any renderer starts.
    facevo::batch::check_outputs(
        jobs,
        request.formats(),
        out,
        &facevo::batch::manifest_file_name(request.shard),
    )?;
    let existed = out.exists();
    facevo::fsutil::check_writable_dir(out)
        .with_context(|| format!("cannot render into {}", out.display()))?;
    let mut renderers = request
        .open_renderers(&rig.rig, gpu_workers)
        .with_context(|| format!("cannot set up rendering of rig {}", rig.label))
        .inspect_err(|_| {
            // No renderer (no such adapter, no Vulkan driver): a folder this run made is
            // taken back while it is still empty, so the retry finds things as they were.
            if !existed {
                let _ = std::fs::remove_dir(out);
            }
        })?;
    let mut progress = BatchProgress::new(quiet);
    let summary = run_batch(jobs, &mut renderers, request, &mut progress)
        .map_err(|e| match e {
            BatchError::Conflict { .. } | BatchError::Taken(_) => {
                anyhow::anyhow!("{e} (--force)")
            }
            e => e.into(),
        })
        .with_context(|| format!("rendering into {}", out.display()))?;
    progress.finish();
    if !quiet {
        eprintln!(
            "{} rendered, {} skipped, {} failed; {} frames in {:.1} s ({:.1} frames/s); manifest {}",
            summary.rendered,
            summary.skipped,
            summary.failed.len(),
            summary.frames,
            summary.seconds,
            summary.frames_per_second(),
            summary.manifest.display()
        );
    }
    for (name, e) in &summary.failed {
        eprintln!("facevo: {name}: {e}");
    }
    if json {
        let failed: Vec<_> = summary
            .failed
            .iter()
            .map(|(n, e)| serde_json::json!({"name": n, "error": e}))
            .collect();
        outln!(
            "{}",
            serde_json::json!({
                "rendered": summary.rendered, "skipped": summary.skipped, "failed": failed,
                "frames": summary.frames, "seconds": summary.seconds,
                "frames_per_second": summary.frames_per_second(),
                "manifest": summary.manifest.display().to_string(),
            })
        );
    }
    Ok(if summary.failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// The individual `id` of `file`'s population, or an error listing the ids there are.
/// The individual `--id` names in `file`; an id the file lacks is a bad option value (a
/// usage error, exit 2), as `--frame` past the last frame is.
pub fn find_individual<'a>(
    inds: &'a [Individual],
    id: &str,
    file: &Path,
) -> anyhow::Result<&'a Individual> {
    inds.iter().find(|i| i.id == id).ok_or_else(|| {
        let ids: Vec<&str> = inds.iter().take(20).map(|i| i.id.as_str()).collect();
        usage_error(format!(
            "--id {id:?}: {} has no such individual (ids: {}{})",
            file.display(),
            ids.join(", "),
            if inds.len() > 20 { ", …" } else { "" }
        ))
    })
}

pub fn create_dir(dir: &Path) -> anyhow::Result<()> {
    facevo::fsutil::create_output_dir(dir)
        .with_context(|| format!("cannot create directory {}", dir.display()))
}

pub fn write_file(path: &Path, bytes: impl AsRef<[u8]>) -> anyhow::Result<()> {
    facevo::fsutil::write_atomic(path, bytes.as_ref())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The most individuals or users one command makes (`random -n`, `users --count`): each is a
/// line of about 3 KB, so the largest file is about 300 MB.
pub const MAX_COUNT: usize = 100_000;

/// A count of individuals or users: 1 to [`MAX_COUNT`].
pub fn parse_count(s: &str) -> Result<usize, String> {
    whole_number(s, 1, MAX_COUNT as u64, "").map(|n| n as usize)
}

/// `s` as a whole number in `lo..=hi` (of what `of` says), or an error that names the range:
/// a count with no upper bound aborted with an allocation failure.
fn whole_number(s: &str, lo: u64, hi: u64, of: &str) -> Result<u64, String> {
    match s.parse::<u64>() {
        Ok(n) if (lo..=hi).contains(&n) => Ok(n),
        _ => Err(format!(
            "{s:?}: expected a whole number{of} from {lo} to {hi}"
        )),
    }
}

/// `--frame-cap`: a whole number in [`AnimationSettings::FRAME_CAP`].
fn parse_frame_cap(s: &str) -> Result<u32, String> {
    let range = AnimationSettings::FRAME_CAP;
    whole_number(s, (*range.start()).into(), (*range.end()).into(), "").map(|n| n as u32)
}

/// `-j/--jobs`: 1 to 256 threads.
fn parse_jobs(s: &str) -> Result<u16, String> {
    whole_number(s, 1, 256, "").map(|n| n as u16)
}

/// `--gpu-workers`: 1 to 64 renderers.
pub fn parse_gpu_workers(s: &str) -> Result<u16, String> {
    whole_number(s, 1, 64, "").map(|n| n as u16)
}

/// `sheet --columns`: 1 to 100 cells a row.
pub fn parse_columns(s: &str) -> Result<u32, String> {
    whole_number(s, 1, 100, "").map(|n| n as u32)
}

/// A seed: any whole number a `u64` holds.
pub fn parse_seed(s: &str) -> Result<u64, String> {
    whole_number(s, 0, u64::MAX, "")
}

/// A parser for a whole number in `lo..=hi`.
pub fn count_in(
    lo: usize,
    hi: usize,
) -> impl Fn(&str) -> Result<usize, String> + Clone + Send + Sync + 'static {
    move |s: &str| whole_number(s, lo as u64, hi as u64, "").map(|n| n as usize)
}

/// Frames per second: a whole number in [`AnimationSettings::FPS`] (settings and manifests
/// hold it as one), with a message that says so for `29.97`.
pub fn parse_fps(s: &str) -> Result<u32, String> {
    let (lo, hi) = (
        *AnimationSettings::FPS.start(),
        *AnimationSettings::FPS.end(),
    );
    whole_number(s, lo.into(), hi.into(), " of frames per second").map(|n| n as u32)
}

/// A probability (pc, pm): a number in [`facevo::iga::evolution::PROBABILITY`].
pub fn parse_probability(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(p) if facevo::iga::evolution::PROBABILITY.contains(&p) => Ok(p),
        _ => Err(format!(
            "{s:?}: expected a probability, a number from 0 to 1"
        )),
    }
}

pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("bad size {s:?}: expected W or WxH with 16..=4096, e.g. 256 or 320x240");
    let (w, h) = match s.split_once(['x', 'X']) {
        Some((w, h)) => (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?),
        None => {
            let w = s.parse().map_err(|_| bad())?;
            (w, w)
        }
    };
    if !(16..=4096).contains(&w) || !(16..=4096).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

/// An output folder: `-`, which means standard output to the commands that write one file,
/// names none here (it made a folder called `-`). Any other path, UTF-8 or not.
pub fn parse_folder() -> impl clap::builder::TypedValueParser<Value = std::path::PathBuf> {
    use clap::builder::TypedValueParser;
    clap::builder::PathBufValueParser::new().try_map(|p| match p.as_os_str() == "-" {
        true => Err(
            "`-` is standard output, and this command writes a folder of files: name a \
                     folder (`./-` for one called -)",
        ),
        false => Ok(p),
    })
}

/// `cpu`, `gpu`, `auto` or a name substring.
pub fn parse_adapter(s: &str) -> Result<AdapterChoice, String> {
    match s.parse::<AdapterChoice>() {
        Ok(AdapterChoice::Name(n)) if n.trim().is_empty() => {
            Err(format!("expected {}", facevo::render::ADAPTER_CHOICES))
        }
        Ok(a) => Ok(a),
        Err(never) => match never {},
    }
}

pub fn parse_msaa(s: &str) -> Result<u32, String> {
    match s {
        "1" => Ok(1),
        "4" => Ok(4),
        _ => Err(format!("{s:?}: expected 1 (off) or 4")),
    }
}

/// A bad option value or combination (exit code 2, like the parser's own errors).
pub fn usage_error(message: impl std::fmt::Display) -> anyhow::Error {
    super::UsageError(message.to_string()).into()
}

/// The built-in demo population: the designed individuals of `assets/demo.json`.
pub fn demo_population() -> Vec<facevo::population::Individual> {
    facevo::iga::archetypes::demo_designs()
        .into_iter()
        .map(|a| facevo::population::Individual::new(a.name, a.chromosome))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn option_parsers() {
        assert_eq!(parse_size("256"), Ok((256, 256)));
        assert_eq!(parse_size("320x240"), Ok((320, 240)));
        assert!(parse_size("8").is_err() && parse_size("axb").is_err());
    }

    /// `--size`, `--msaa`, `--lod`, `--background` and `--adapter` left out give the library's
    /// default render settings (size and background are parsed from strings, so checked here).
    #[test]
    fn look_flag_defaults_are_the_default_render_settings() {
        #[derive(clap::Parser)]
        struct Args {
            #[command(flatten)]
            look: LookOpts,
        }
        let a = <Args as clap::Parser>::try_parse_from(["facevo"]).unwrap();
        assert_eq!(a.look.settings(), RenderSettings::default());
    }

    /// The flags' defaults are the library's paper settings, declared there once.
    #[test]
    fn session_and_loop_flag_defaults_are_the_paper_settings() {
        #[derive(clap::Parser)]
        struct Args {
            #[command(flatten)]
            operator: OperatorOpts,
            #[command(flatten)]
            session: SessionOpts,
        }
        let a = <Args as clap::Parser>::try_parse_from(["facevo"]).unwrap();
        let operator = a.operator.zone.settings(&a.operator.operator);
        let settings = a.session.settings(7, operator).unwrap();
        let paper = facevo::session::SessionSettings::new(
            7,
            EvolutionConfig::PAPER_POPULATION_SIZE,
            facevo::session::OperatorSettings::paper("exclusion"),
            facevo::session::SessionRender::new(256, 256, AnimationSettings::default().frame_cap),
        );
        assert_eq!(settings, paper);
        assert_eq!(settings.validate(), Ok(()));

        #[derive(clap::Parser)]
        struct Loop {
            #[command(flatten)]
            run: LoopOptions,
        }
        let l = <Loop as clap::Parser>::try_parse_from(["facevo"]).unwrap();
        let op = MutationOperator::ExclusionZones(ExclusionZones::PAPER);
        assert_eq!(l.run.config(op).unwrap(), EvolutionConfig::paper(op));
    }
}
