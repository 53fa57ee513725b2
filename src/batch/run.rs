//! The batch pipeline: render individuals one after another on the GPU stage while a rayon
//! pool encodes and writes the previous ones; skip what is up to date; record a manifest.

use super::animation::AnimationRenderer;
use super::outputs::{outputs_present, write_outputs, Formats};
use super::{
    manifest_file_name, read_manifests, render_hash, Entry, Job, Manifest, RenderSettingsRecord,
    Shard,
};
use crate::timeline::Easing;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// What a batch writes and how.
#[derive(Clone, Debug)]
pub struct BatchConfig {
    pub out_dir: PathBuf,
    pub formats: Formats,
    pub frame_cap: u32,
    pub easing: Easing,
    pub fps: u32,
    /// Re-render even outputs whose manifest hash is current.
    pub force: bool,
    pub shard: Option<Shard>,
    /// Encoder threads (the GPU stage runs on the calling thread).
    pub jobs: usize,
    /// Names (or ids) whose writing fails on purpose, for crash-safety tests.
    pub inject_failures: Vec<String>,
}

/// How one individual ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    Rendered { frames: u32 },
    Skipped,
    Failed(String),
}

/// Receives progress; `facevo render` shows a bar or log lines.
pub trait Progress {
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
}

/// Entries of every manifest in `dir` (whole and shard manifests) rendered with `settings`.
fn previous_entries(dir: &Path, settings: &RenderSettingsRecord) -> Result<Manifest, BatchError> {
    let mut out = Manifest::new(settings.clone());
    for (_, m) in read_manifests(dir, "manifest")? {
        if &m.settings == settings {
            out.upsert(m.individuals);
        }
    }
    Ok(out)
}

/// Renders `jobs` (already planned and validated) into `config.out_dir`.
pub fn run_batch(
    jobs: &[Job],
    studio: &mut AnimationRenderer,
    settings: &RenderSettingsRecord,
    config: &BatchConfig,
    progress: &mut dyn Progress,
) -> Result<Summary, BatchError> {
    let start = Instant::now();
    let out = &config.out_dir;
    std::fs::create_dir_all(out).map_err(|source| BatchError::Io {
        path: out.display().to_string(),
        source,
    })?;
    let mine: Vec<&Job> = jobs
        .iter()
        .filter(|j| config.shard.is_none_or(|s| s.contains(&j.name)))
        .collect();
    let previous = previous_entries(out, settings)?;
    let manifest_path = out.join(manifest_file_name(config.shard));
    let mut manifest = Manifest::new(settings.clone());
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
            _ => todo.push((job, hash)),
        }
    }

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(config.jobs.max(1))
        .thread_name(|i| format!("facevo-encode-{i}"))
        .build()
        .expect("encoder thread pool");
    let (tx, rx) = mpsc::channel::<(String, Result<Entry, String>)>();
    // Frames held in memory at once: one animation per encoder, plus the one being rendered.
    let max_in_flight = config.jobs.max(1) + 1;
    let mut in_flight = 0usize;
    let mut last_write = Instant::now();
    let mut record = |name: String,
                      result: Result<Entry, String>,
                      manifest: &mut Manifest,
                      summary: &mut Summary,
                      progress: &mut dyn Progress|
     -> Result<(), BatchError> {
        let outcome = match result {
            Ok(entry) => {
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

    pool.in_place_scope(|scope| -> Result<(), BatchError> {
        for (job, hash) in todo {
            while in_flight >= max_in_flight {
                let (name, r) = rx.recv().expect("encoders report");
                in_flight -= 1;
                record(name, r, &mut manifest, &mut summary, progress)?;
            }
            let frames = match studio.render(&job.chromosome, config.frame_cap, config.easing) {
                Ok(f) => f,
                Err(e) => {
                    record(
                        job.name.clone(),
                        Err(e.to_string()),
                        &mut manifest,
                        &mut summary,
                        progress,
                    )?;
                    continue;
                }
            };
            let inject = config
                .inject_failures
                .iter()
                .any(|n| *n == job.name || *n == job.id);
            let tx = tx.clone();
            in_flight += 1;
            scope.spawn(move |_| {
                let result =
                    write_outputs(out, &job.name, &frames, config.formats, config.fps, inject)
                        .map(|outputs| entry_of(job, hash, frames.len() as u32, outputs))
                        .map_err(|e| format!("writing {}: {e}", job.name));
                let _ = tx.send((job.name.clone(), result));
            });
            while let Ok((name, r)) = rx.try_recv() {
                in_flight -= 1;
                record(name, r, &mut manifest, &mut summary, progress)?;
            }
        }
        while in_flight > 0 {
            let (name, r) = rx.recv().expect("encoders report");
            in_flight -= 1;
            record(name, r, &mut manifest, &mut summary, progress)?;
        }
        Ok(())
    })?;
    manifest.write(&manifest_path)?;
    summary.seconds = start.elapsed().as_secs_f64();
    Ok(summary)
}
