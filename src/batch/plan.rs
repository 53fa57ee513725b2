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
