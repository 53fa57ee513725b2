//! Planning a batch: find the population files, validate all of them, name every output and
//! choose this shard's share — all before anything is rendered.

use crate::genome::Chromosome;
use crate::population::{self, validate_id, PopulationError};
use std::fmt;
use std::path::{Path, PathBuf};

/// File endings read when a directory is given. (`.csv` files are not picked up from
/// directories — an evolve run's `metrics.csv` sits beside its generations — but any file named
/// explicitly is read.)
pub const POPULATION_EXTENSIONS: [&str; 3] = ["tsv", "txt", "jsonl"];

/// One animation to render.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// The population file it came from, as given (or found) on the command line.
    pub source: PathBuf,
    pub line: usize,
    pub id: String,
    /// Output name relative to the output directory, without extension: `ID`, or `STEM/ID`
    /// when the batch has several input files.
    pub name: String,
    pub chromosome: Chromosome,
}

/// `--shard I/N`: this machine renders the individuals whose name hashes to shard I.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 1-based.
    pub index: u32,
    pub count: u32,
}

impl Shard {
    /// Parses `I/N` with 1 ≤ I ≤ N.
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = || format!("bad shard {s:?}: expected I/N with 1 ≤ I ≤ N, e.g. 3/8");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether output `name` belongs to this shard: FNV-1a 64 of the name, modulo N. Depends
    /// only on the name, so shards never need to talk to each other.
    pub fn contains(&self, name: &str) -> bool {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in name.bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
        h % u64::from(self.count) == u64::from(self.index - 1)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Why a batch could not be planned; every input's problems are listed.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("{path}: cannot read directory: {source}")]
    Dir {
        path: String,
        source: std::io::Error,
    },
    #[error("{0}: no population files (*.tsv, *.txt, *.jsonl) found")]
    Empty(String),
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Invalid(Vec<PopulationError>),
    #[error("{0}")]
    Names(String),
}

/// Expands directories (sorted, non-recursive) into their population files.
pub fn find_inputs(paths: &[PathBuf]) -> Result<Vec<PathBuf>, PlanError> {
    let mut files = Vec::new();
    for p in paths {
        if p.is_dir() {
            let dir_err = |source| PlanError::Dir {
                path: p.display().to_string(),
                source,
            };
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(dir_err)?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.is_file()
                        && f.extension()
                            .is_some_and(|e| POPULATION_EXTENSIONS.iter().any(|x| e == *x))
                })
                .collect();
            if found.is_empty() {
                return Err(PlanError::Empty(p.display().to_string()));
            }
            found.sort();
            files.extend(found);
        } else {
            files.push(p.clone());
        }
    }
    Ok(files)
}

/// Reads and validates every input, then names each output. With one input file outputs are
/// `ID`; with several, `STEM/ID` (file stems must be valid ids and distinct).
pub fn plan(inputs: &[PathBuf]) -> Result<Vec<Job>, PlanError> {
    let files = find_inputs(inputs)?;
    let mut errors = Vec::new();
    let mut parsed = Vec::new();
    for f in &files {
        match population::read_file(f) {
            Ok(inds) => parsed.push((f.clone(), inds)),
            Err(e) => errors.push(e),
        }
    }
    if !errors.is_empty() {
        return Err(PlanError::Invalid(errors));
    }
    let several = files.len() > 1;
    let mut jobs = Vec::new();
    let mut stems: Vec<(String, &Path)> = Vec::new();
    for (file, inds) in &parsed {
        let prefix = if several {
            let stem = file_stem(file)?;
            if let Some((_, other)) = stems.iter().find(|(s, _)| *s == stem) {
                return Err(PlanError::Names(format!(
                    "{} and {} both map to output folder {stem:?}: rename one",
                    other.display(),
                    file.display()
                )));
            }
            stems.push((stem.clone(), file));
            format!("{stem}/")
        } else {
            String::new()
        };
        for ind in inds {
            jobs.push(Job {
                source: file.clone(),
                line: ind.line,
                id: ind.id.clone(),
                name: format!("{prefix}{}", ind.id),
                chromosome: ind.chromosome.clone(),
            });
        }
    }
    Ok(jobs)
}

/// Whether a top-level name in an output directory is facevo's own bookkeeping:
/// `manifest.json`, shard manifests `manifest.*.json`, journals `manifest.*journal`, and the
/// lock `.facevo.lock`.
pub fn is_reserved_name(name: &str) -> bool {
    name == "manifest.json"
        || name == ".facevo.lock"
        || (name.starts_with("manifest.")
            && (name.ends_with(".json") || name.ends_with(".journal")))
}

/// Checks every output path of `jobs` in `formats` before anything renders: no output may be
/// a reserved name ([`is_reserved_name`]), no two outputs may be the same path (`a.gif` the GIF
/// of `a` and `a.gif/` the frame folder of id `a.gif`), and what already exists at an output
/// path must be what facevo writes there (a regular file for an animation file, a real folder
/// for frames, a regular file for the manifest and journal): a symlink, device or FIFO is not
/// replaced, nor one of the population files read.
/// Every problem is listed (up to 50).
pub fn check_outputs(
    jobs: &[Job],
    formats: super::Formats,
    out_dir: &Path,
    manifest_name: &str,
) -> Result<(), PlanError> {
    use std::collections::HashMap;
    let mut problems = Vec::new();
    let mut taken: HashMap<String, String> = HashMap::new();
    let mut sources: Vec<&Path> = jobs.iter().map(|j| j.source.as_path()).collect();
    sources.dedup();
    let describe = |path: &str, is_file: bool, job: &Job| -> String {
        if is_file {
            let ext = path.rsplit('.').next().unwrap_or_default();
            format!(
                "{path} (the {} of {:?} from {})",
                ext.to_uppercase(),
                job.id,
                job.source.display()
            )
        } else {
            format!(
                "{path}/ (the frame folder of {:?} from {})",
                job.id,
                job.source.display()
            )
        }
    };
    for job in jobs {
        let mut paths = Vec::new();
        for ext in formats.animations() {
            paths.push((format!("{}.{ext}", job.name), true));
        }
        if !formats.sequences().is_empty() {
            paths.push((job.name.clone(), false));
        }
        for (path, is_file) in paths {
            let top = path.split('/').next().unwrap_or_default();
            let what = describe(&path, is_file, job);
            if is_reserved_name(top) {
                problems.push(format!(
                    "{what}: {top:?} is reserved for facevo's own files (manifest, journal, lock); rename the id or file"
                ));
            }
            if let Some(other) = taken.get(&path) {
                problems.push(format!(
                    "outputs collide: {other} and {what}; rename one id"
                ));
            } else {
                taken.insert(path.clone(), what.clone());
            }
            // A folder an output goes into (`STEM/` with several inputs) must be a real folder:
            // facevo does not write through a symlink into somewhere else.
            if let Some((folder, _)) = path.rsplit_once('/') {
                let f = out_dir.join(folder);
                if let Ok(m) = std::fs::symlink_metadata(&f) {
                    if !m.is_dir() {
                        let p = format!(
                            "{} is {}, where facevo would make the output folder of {}; facevo does not write through it",
                            f.display(),
                            crate::fsutil::kind_of(m.file_type()),
                            job.source.display()
                        );
                        if !problems.contains(&p) {
                            problems.push(p);
                        }
                    }
                }
            }
            let on_disk = out_dir.join(&path);
            if let Ok(m) = std::fs::symlink_metadata(&on_disk) {
                if let Some(input) = sources
                    .iter()
                    .find(|s| crate::fsutil::same_file(&on_disk, s))
                {
                    problems.push(format!(
                        "{what}: that is the population file {}, which this run reads; facevo \
                         does not write over its input (move the file, or render elsewhere)",
                        input.display()
                    ));
                    continue;
                }
                let fine = if is_file { m.is_file() } else { m.is_dir() };
                if !fine {
                    problems.push(format!(
                        "{} is {}, where facevo would write {}; facevo does not replace it (remove it, or render elsewhere)",
                        on_disk.display(),
                        crate::fsutil::kind_of(m.file_type()),
                        if is_file { "an animation file" } else { "a frame folder" }
                    ));
                }
            }
        }
    }
    let manifest = out_dir.join(manifest_name);
    for own in [manifest.clone(), super::journal::journal_path(&manifest)] {
        if let Ok(m) = std::fs::symlink_metadata(&own) {
            if !m.is_file() {
                problems.push(format!(
                    "{} is {}, where facevo keeps its {}; facevo does not replace it",
                    own.display(),
                    crate::fsutil::kind_of(m.file_type()),
                    if own == manifest {
                        "manifest"
                    } else {
                        "journal"
                    }
                ));
            }
        }
    }
    if problems.is_empty() {
        return Ok(());
    }
    let n = problems.len();
    let mut text = format!(
        "{}: {n} problem{} with output paths (nothing was rendered)",
        out_dir.display(),
        if n == 1 { "" } else { "s" }
    );
    for p in problems.iter().take(50) {
        text.push_str("\n  ");
        text.push_str(p);
    }
    if n > 50 {
        text.push_str(&format!("\n  … and {} more", n - 50));
    }
    Err(PlanError::Names(text))
}

fn file_stem(file: &Path) -> Result<String, PlanError> {
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    validate_id(&stem).map_err(|e| {
        PlanError::Names(format!(
            "{}: file name cannot name an output folder: {e}",
            file.display()
        ))
    })?;
    Ok(stem)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_parsing() {
        assert_eq!(Shard::parse("2/5"), Ok(Shard { index: 2, count: 5 }));
        for bad in ["0/3", "4/3", "1", "a/b", "1/0"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn shards_partition_the_names() {
        let names: Vec<String> = (0..500)
            .map(|i| format!("gen-{}/ind-{i:03}", i % 7))
            .collect();
        let shards: Vec<Shard> = (1..=4).map(|i| Shard { index: i, count: 4 }).collect();
        for n in &names {
            assert_eq!(shards.iter().filter(|s| s.contains(n)).count(), 1);
        }
        // Roughly balanced: each shard gets 125 ± 40 of 500.
        for s in &shards {
            let c = names.iter().filter(|n| s.contains(n)).count();
            assert!((85..=165).contains(&c), "{s}: {c}");
        }
    }
}
