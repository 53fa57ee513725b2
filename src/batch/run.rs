//! The batch pipeline: render individuals one after another on the GPU stage while a rayon
//! pool encodes and writes the previous ones; skip what is up to date; record a manifest.

use super::journal::{journal_path, Journal};
use super::manifest::settings_diff;
use super::outputs::{outputs_present, write_outputs, Encoding, Existing};
use super::plan::check_outputs;
use super::request::BatchRequest;
use super::{
    manifest_file_name, read_manifests, render_hash, Entry, Job, Manifest, OutputRecord,
    RenderSettingsRecord,
};
use crate::animation::AnimationRenderer;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// How one individual ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    Rendered { frames: u32 },
    Skipped,
    Failed(String),
}

/// Receives progress; `facevo render` shows a bar or log lines.
pub trait Progress {
    /// Another run holds the output directory's lock `lock`; this one waits for it.
    fn waiting(&mut self, _lock: &Path) {}
    fn start(&mut self, _total: usize) {}
    fn done(&mut self, _name: &str, _outcome: &Outcome) {}
}

/// No progress output.
pub struct Silent;
impl Progress for Silent {}

/// What a batch did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    pub rendered: usize,
    pub skipped: usize,
    /// (name, error) per failed individual.
    pub failed: Vec<(String, String)>,
    /// Frames rendered (not counting skipped individuals).
    pub frames: u64,
    /// Wall time from the output directory's locks taken (time waiting for another run is
    /// not counted) to the manifest written.
    pub seconds: f64,
    /// The manifest written.
    pub manifest: PathBuf,
}

impl Summary {
    /// Rendered frames per second of wall time.
    pub fn frames_per_second(&self) -> f64 {
        if self.seconds > 0.0 {
            self.frames as f64 / self.seconds
        } else {
            0.0
        }
    }
}

/// Errors that stop a batch before or around rendering (a single individual's failure does
/// not: it is reported in [`Summary::failed`]).
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error(transparent)]
    Manifest(#[from] super::ManifestError),
    #[error(transparent)]
    Plan(#[from] super::PlanError),
    #[error("no renderer to render with")]
    NoRenderer,
    #[error(
        "{path} was made with other settings ({diff}) and lists {others} output(s) this run does \
         not render (e.g. {example}); facevo merges a run only into a manifest of the same \
         settings: render into another directory, or force the replacement of that manifest (the \
         outputs it lists stay on disk, no longer recorded)"
    )]
    Conflict {
        path: String,
        diff: String,
        others: usize,
        example: String,
    },
    /// Outputs recorded for an individual of another population file (the same ids): a run
    /// does not replace them without force.
    #[error(transparent)]
    Taken(Box<TakenOutputs>),
    /// A manifest or journal in the output directory (the run's or a shard's) that is not
    /// facevo's, or is from a newer facevo: it is never replaced, not even by a forced run.
    #[error(
        "{0}; facevo neither replaces nor reads past a manifest or journal it cannot read: move \
         that file away, or render into another directory"
    )]
    UnreadableManifest(super::ManifestError),
}

/// [`BatchError::Taken`]: the first output of another population's individual this run would
/// replace, and how many there are.
#[derive(Debug, thiserror::Error)]
#[error(
    "{dir}/{name}: the output of {id:?} from {file} (line {line}) would be replaced by \
     {new_id:?} from {new_file} (line {new_line}){}; facevo does not replace another \
     population's outputs: give the individuals other ids, render into another directory, or \
     force the render",
    match count - 1 {
        0 => String::new(),
        1 => ", and 1 more output of another population".into(),
        n => format!(", and {n} more outputs of other populations"),
    }
)]
pub struct TakenOutputs {
    pub dir: String,
    pub name: String,
    pub id: String,
    pub file: String,
    pub line: usize,
    pub new_id: String,
    pub new_file: String,
    pub new_line: usize,
    pub count: usize,
}

/// The run's manifest, if any: one that is not facevo's or too new is
/// [`BatchError::UnreadableManifest`].
fn read_manifest(path: &Path) -> Result<Option<Manifest>, BatchError> {
    Manifest::read(path).map_err(unreadable)
}

/// A manifest's content problem (not facevo's, too new) as [`BatchError::UnreadableManifest`];
/// a read error stays one.
fn unreadable(e: super::ManifestError) -> BatchError {
    use super::ManifestError as E;
    match e {
        E::Parse { .. } | E::Version { .. } | E::Invalid { .. } | E::Journal { .. } => {
            BatchError::UnreadableManifest(e)
        }
        e => e.into(),
    }
}

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> BatchError + '_ {
    move |source| BatchError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// What the manifests in `dir` (whole and shard manifests) recorded.
struct Previous {
    /// The entries rendered with this run's settings (a rerun may skip them).
    same: Manifest,
    /// Per output name, every output recorded under any settings (the frames of a sequence
    /// beyond a re-render's count are stale, whichever settings made them).
    recorded: HashMap<String, Vec<OutputRecord>>,
    /// Per output name, the individual it was rendered from: (id, population file, line).
    sources: HashMap<String, (String, String, usize)>,
}

fn previous_entries(dir: &Path, settings: &RenderSettingsRecord) -> Result<Previous, BatchError> {
    let mut previous = Previous {
        same: Manifest::new(settings.clone()),
        recorded: HashMap::new(),
        sources: HashMap::new(),
    };
    for (_, m) in read_manifests(dir, "manifest").map_err(unreadable)? {
        for e in &m.individuals {
            (previous.recorded.entry(e.name.clone()).or_default())
                .extend(e.outputs.iter().cloned());
            previous
                .sources
                .entry(e.name.clone())
                .or_insert_with(|| (e.id.clone(), e.source.clone(), e.line));
        }
        if &m.settings == settings {
            previous.same.upsert(m.individuals);
        }
    }
    Ok(previous)
}

/// Whether population file `recorded` (as a manifest names it) is `now`'s: the same path, or
/// the same file name where the two cannot be told apart as different existing files (a
/// session or output folder moved, or copied to another machine, keeps its file names).
fn same_source(recorded: &str, now: &Path) -> bool {
    let old = Path::new(recorded);
    old == now
        || (old.file_name() == now.file_name()
            && (!old.exists() || !now.exists() || crate::fsutil::same_file(old, now)))
}

/// GPU workers when the user names none: one per core, at most 4. On two cores two workers
/// render the benchmark workload about 1.4× faster than one (README, Benchmarks).
pub fn default_gpu_workers() -> usize {
    std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, 4)
}

/// A counting semaphore: bounds the rendered animations waiting in memory for their encoder.
struct Slots {
    free: Mutex<usize>,
    freed: Condvar,
}

impl Slots {
    fn new(n: usize) -> Self {
        Slots {
            free: Mutex::new(n),
            freed: Condvar::new(),
        }
    }

    fn acquire(&self) {
        let mut free = self.free.lock().unwrap_or_else(|e| e.into_inner());
        while *free == 0 {
            free = self.freed.wait(free).unwrap_or_else(|e| e.into_inner());
        }
        *free -= 1;
    }

    fn release(&self) {
        *self.free.lock().unwrap_or_else(|e| e.into_inner()) += 1;
        self.freed.notify_one();
    }
}

/// Renders `jobs` (already planned and validated) into the request's directory, one GPU worker per
/// renderer in `renderers` (each its own device: lavapipe's per-device vertex and set-up work
/// is single-threaded, so two workers keep two cores busy where one leaves them waiting).
/// Outputs do not depend on which worker rendered them.
pub fn run_batch(
    jobs: &[Job],
    renderers: &mut [AnimationRenderer],
    config: &BatchRequest,
    progress: &mut dyn Progress,
) -> Result<Summary, BatchError> {
    let adapter = renderers
        .first()
        .ok_or(BatchError::NoRenderer)?
        .adapter_description();
    let settings = &config.record(&adapter);
    let animation = *config.animation();
    let formats = config.formats();
    let matte = config.render_settings().background;
    let out = config.out_dir();
    let manifest_name = manifest_file_name(config.shard);
    // Every output path is checked before anything is written or rendered.
    check_outputs(jobs, formats, out, &manifest_name)?;
    // A manifest this run may not replace stops it before anything (the directory, its lock, a
    // journal) is made; it is read again under the lock below.
    let manifest_path = out.join(&manifest_name);
    read_manifest(&manifest_path)?;
    super::journal::check(&journal_path(&manifest_path)).map_err(unreadable)?;
    crate::fsutil::check_writable_dir(out).map_err(io_error(out))?;
    // The directory lock: shared by shards (each writes its own manifest and outputs no other
    // shard writes), exclusive for an unsharded run; then the journal's exclusive lock on this
    // run's manifest.
    let dir_lock_path = out.join(".facevo.lock");
    let _dir_lock = crate::fsutil::lock_file(&dir_lock_path, config.shard.is_none(), || {
        progress.waiting(&dir_lock_path)
    })
    .map_err(io_error(&dir_lock_path))?;
    let (mut journal, recovered) =
        Journal::open(&journal_path(&manifest_path), &mut |p| progress.waiting(p))?;
    let start = Instant::now();
    // A run killed before it finished: its journal joins its manifest first.
    let mut existing = read_manifest(&manifest_path)?;
    if let Some(r) = recovered {
        let mut m = match existing.take() {
            Some(m) if m.settings == r.settings => m,
            _ => Manifest::new(r.settings),
        };
        m.upsert(r.entries);
        m.write(&manifest_path)?;
        existing = Some(m);
    }
    let mine: Vec<&Job> = jobs
        .iter()
        .filter(|j| config.shard.is_none_or(|s| s.contains(&j.name)))
        .collect();
    // A manifest of other settings may be replaced only when this run renders everything it
    // lists (nothing is orphaned: a session's generation re-rendered on another adapter, the
    // same population in another format), or with --force.
    let mut manifest = match existing {
        Some(m) if m.settings == *settings => m,
        Some(m) if !config.force => {
            let names: std::collections::HashSet<&str> =
                mine.iter().map(|j| j.name.as_str()).collect();
            let others: Vec<&str> = m
                .individuals
                .iter()
                .map(|e| e.name.as_str())
                .filter(|n| !names.contains(n))
                .collect();
            if others.is_empty() {
                Manifest::new(settings.clone())
            } else {
                return Err(BatchError::Conflict {
                    path: manifest_path.display().to_string(),
                    diff: settings_diff(&m.settings, settings),
                    others: others.len(),
                    example: others[0].to_string(),
                });
            }
        }
        _ => Manifest::new(settings.clone()),
    };
    remove_stale_temporaries(out, &mine, &manifest_name)?;
    let Previous {
        same: previous,
        mut recorded,
        sources,
    } = previous_entries(out, settings)?;
    // Outputs of another population's individual (two files with the same ids) are not
    // replaced without force.
    if !config.force {
        let taken: Vec<(&Job, &(String, String, usize))> = mine
            .iter()
            .filter_map(|j| Some((*j, sources.get(&j.name)?)))
            .filter(|(j, (_, source, _))| !same_source(source, &j.source))
            .collect();
        if let Some(&(job, (id, source, line))) = taken.first() {
            return Err(BatchError::Taken(Box::new(TakenOutputs {
                dir: out.display().to_string(),
                name: job.name.clone(),
                id: id.clone(),
                file: source.clone(),
                line: *line,
                new_id: job.id.clone(),
                new_file: job.source.display().to_string(),
                new_line: job.line,
                count: taken.len(),
            })));
        }
    }
    journal.start(settings)?;
    let mut summary = Summary {
        manifest: manifest_path.clone(),
        ..Default::default()
    };
    progress.start(mine.len());

    let entry_of = |job: &Job, hash: String, frames: u32, outputs| Entry {
        id: job.id.clone(),
        name: job.name.clone(),
        source: job.source.display().to_string(),
        line: job.line,
        hash,
        frames,
        outputs,
    };
    let mut todo = Vec::new();
    for job in mine {
        let hash = render_hash(&job.chromosome, settings);
        match previous.get(&job.name) {
            Some(e) if !config.force && e.hash == hash && outputs_present(out, &e.outputs) => {
                manifest.upsert([e.clone()]);
                summary.skipped += 1;
                progress.done(&job.name, &Outcome::Skipped);
            }
            _ => {
                // Each name is one job's: its record moves to it.
                let outputs = recorded.remove(&job.name).unwrap_or_default();
                todo.push((job, hash, outputs));
            }
        }
    }

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(config.jobs.max(1))
        .thread_name(|i| format!("facevo-encode-{i}"))
        .build()
        .expect("encoder thread pool");
    let (tx, rx) = mpsc::channel::<(String, Result<Entry, String>)>();
    // Animations held in memory at once, rendered but not yet written: one per encoder, plus
    // the one each GPU worker is rendering.
    let slots = Slots::new(config.jobs.max(1) + renderers.len());
    let next = AtomicUsize::new(0);
    let mut last_write = Instant::now();
    let mut record = |name: String, result: Result<Entry, String>| -> Result<(), BatchError> {
        let outcome = match result {
            Ok(entry) => {
                // Durable before it counts: a rerun after a kill skips it.
                journal.append(&entry)?;
                summary.rendered += 1;
                summary.frames += u64::from(entry.frames);
                let o = Outcome::Rendered {
                    frames: entry.frames,
                };
                manifest.upsert([entry]);
                o
            }
            Err(e) => {
                summary.failed.push((name.clone(), e.clone()));
                Outcome::Failed(e)
            }
        };
        progress.done(&name, &outcome);
        if last_write.elapsed() > Duration::from_secs(2) {
            manifest.write(&manifest_path)?;
            last_write = Instant::now();
        }
        Ok(())
    };

    pool.in_place_scope(|encoders| {
        std::thread::scope(|workers| {
            // Each GPU worker takes the next individual, renders it, and hands the frames to
            // the encoder pool; the calling thread records results as they come.
            for renderer in renderers.iter_mut() {
                let (tx, todo, next, slots) = (tx.clone(), &todo, &next, &slots);
                workers.spawn(move || {
                    while let Some((job, hash, previous)) =
                        todo.get(next.fetch_add(1, Ordering::Relaxed))
                    {
                        slots.acquire();
                        let frames = match renderer.render(&job.chromosome, &animation) {
                            Ok(f) => f,
                            Err(e) => {
                                slots.release();
                                let _ = tx.send((job.name.clone(), Err(e.to_string())));
                                continue;
                            }
                        };
                        let inject = config
                            .inject_failures
                            .iter()
                            .any(|n| *n == job.name || *n == job.id);
                        let tx = tx.clone();
                        encoders.spawn(move |_| {
                            let result = write_outputs(
                                out,
                                &job.name,
                                &frames,
                                Encoding {
                                    formats,
                                    fps: animation.fps,
                                    matte,
                                },
                                Existing {
                                    recorded: previous,
                                    force: config.force,
                                },
                                inject,
                            )
                            .map(|outputs| {
                                entry_of(job, hash.clone(), frames.len() as u32, outputs)
                            })
                            .map_err(|e| format!("writing {}: {e}", job.name));
                            drop(frames);
                            slots.release();
                            let _ = tx.send((job.name.clone(), result));
                        });
                    }
                });
            }
            drop(tx);
            // Ends when every worker and encoder has dropped its sender. After a manifest write
            // error the rest still finish (their files are complete), then the error returns.
            let mut first_error = None;
            for (name, result) in rx {
                if let Err(e) = record(name, result) {
                    first_error.get_or_insert(e);
                }
            }
            first_error.map_or(Ok(()), Err)
        })
    })?;
    manifest.write(&manifest_path)?;
    journal.finish()?;
    summary.seconds = start.elapsed().as_secs_f64();
    Ok(summary)
}

/// Removes what killed runs left half-written (`.NAME.PID.N.tmp` files and folders) for this
/// run's outputs and manifest. Called under the locks, so no live run is writing them.
fn remove_stale_temporaries(
    out: &Path,
    jobs: &[&Job],
    manifest_name: &str,
) -> Result<(), BatchError> {
    use std::collections::BTreeMap;
    let mut by_dir: BTreeMap<PathBuf, Vec<String>> = BTreeMap::new();
    by_dir
        .entry(out.to_path_buf())
        .or_default()
        .push(manifest_name.to_string());
    for job in jobs {
        let target = out.join(&job.name);
        let (Some(dir), Some(base)) = (target.parent(), target.file_name()) else {
            continue;
        };
        let base = base.to_string_lossy().into_owned();
        let names = by_dir.entry(dir.to_path_buf()).or_default();
        for ext in super::outputs::ANIMATION_FORMATS {
            names.push(format!("{base}.{ext}"));
        }
        names.push(base);
    }
    for (dir, names) in by_dir {
        crate::fsutil::remove_temporaries(&dir, &names).map_err(io_error(&dir))?;
    }
    Ok(())
}
