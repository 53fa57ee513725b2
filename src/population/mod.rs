//! Population files: one individual per line, as text (tab/comma/space separated) or JSON Lines.
//!
//! Every problem in a file is collected (up to [`MAX_PROBLEMS`]) and reported together, each
//! naming the line, column or gene, the value and what was expected, before anything else runs.

mod parse;

pub use parse::{parse, parse_genes, strip_bom, MAX_LINE_BYTES};

use crate::genome::Chromosome;
use std::fmt;
use std::io::{self, Read, Write};
use std::path::Path;

/// Problems reported per file before the rest are only counted.
pub const MAX_PROBLEMS: usize = 50;

/// One member of a population.
#[derive(Clone, Debug, PartialEq)]
pub struct Individual {
    /// Unique within its file; safe as a file name (see [`validate_id`]).
    pub id: String,
    pub chromosome: Chromosome,
    /// 1-based line in the source file (0 for individuals made in memory).
    pub line: usize,
    /// Extra JSON fields of a JSON Lines record, kept so they can be written back.
    pub extra: serde_json::Map<String, serde_json::Value>,
}

impl Individual {
    /// An individual made in memory (no source line, no extra fields).
    pub fn new(id: impl Into<String>, chromosome: Chromosome) -> Self {
        Individual {
            id: id.into(),
            chromosome,
            line: 0,
            extra: Default::default(),
        }
    }
}

/// One problem at one place of a population file.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// 1-based line (0 for whole-file problems).
    pub line: usize,
    /// 1-based character column of the offending field, when there is one.
    pub column: Option<usize>,
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.line, self.column) {
            (0, _) => write!(f, "{}", self.message),
            (l, Some(c)) => write!(f, "line {l}, column {c}: {}", self.message),
            (l, None) => write!(f, "line {l}: {}", self.message),
        }
    }
}

/// A population file that could not be read or is invalid.
#[derive(Debug, thiserror::Error)]
pub enum PopulationError {
    #[error("{file}: {source}")]
    Io { file: String, source: io::Error },
    #[error("{}", format_problems(.file, .problems, *.more))]
    Invalid {
        file: String,
        problems: Vec<Problem>,
        /// Problems found beyond [`MAX_PROBLEMS`].
        more: usize,
    },
}

fn format_problems(file: &str, problems: &[Problem], more: usize) -> String {
    let n = problems.len() + more;
    let mut s = format!("{file}: {n} problem{}", if n == 1 { "" } else { "s" });
    for p in problems {
        let sep = if p.line == 0 { " " } else { "" };
        s.push_str(&format!("\n  {file}:{sep}{p}"));
    }
    if more > 0 {
        s.push_str(&format!("\n  … and {more} more"));
    }
    s
}

/// Reads and validates a population file; `-` reads standard input.
pub fn read_file(path: &Path) -> Result<Vec<Individual>, PopulationError> {
    let name = path.display().to_string();
    let io_err = |source| PopulationError::Io {
        file: name.clone(),
        source,
    };
    let text = if name == "-" {
        let mut s = String::new();
        io::stdin().read_to_string(&mut s).map_err(io_err)?;
        s
    } else {
        std::fs::read_to_string(path).map_err(io_err)?
    };
    let source = if name == "-" { "<stdin>" } else { &name };
    parse(&text, source)
}

/// Checks an id: `[A-Za-z0-9][A-Za-z0-9._-]{0,63}`, so it is always a safe file name (no path
/// separators, cannot start with `.`, so never `..`).
pub fn validate_id(id: &str) -> Result<(), String> {
    let ok_first = id.chars().next().is_some_and(|c| c.is_ascii_alphanumeric());
    let ok_rest = id
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'));
    if ok_first && ok_rest && id.len() <= 64 {
        Ok(())
    } else {
        Err(format!(
            "bad id {id:?}: expected 1–64 characters from [A-Za-z0-9._-], starting with a letter or digit"
        ))
    }
}

/// Writes the text format: `# header` lines, then `id<TAB>g1 … g134`. Values use Rust's
/// shortest round-trip formatting, so reading them back gives the same `f64`s.
pub fn write_text(w: &mut impl Write, inds: &[Individual], header: &str) -> io::Result<()> {
    for line in header.lines() {
        writeln!(w, "# {line}")?;
    }
    writeln!(
        w,
        "# {} individuals; columns: id, genes 1..134 (see facevo README)",
        inds.len()
    )?;
    for ind in inds {
        write!(w, "{}", ind.id)?;
        for g in ind.chromosome.genes() {
            write!(w, "\t{g}")?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Writes JSON Lines: `{"id": …, "genes": […], …extra fields}` per individual.
pub fn write_jsonl(w: &mut impl Write, inds: &[Individual]) -> io::Result<()> {
    for ind in inds {
        let mut obj = serde_json::Map::new();
        obj.insert("id".into(), ind.id.clone().into());
        obj.insert("genes".into(), ind.chromosome.genes().to_vec().into());
        for (k, v) in &ind.extra {
            obj.entry(k.clone()).or_insert_with(|| v.clone());
        }
        writeln!(w, "{}", serde_json::Value::Object(obj))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(n: usize) -> Vec<Individual> {
        let mut rng = crate::rng::seeded(3);
        (0..n)
            .map(|i| Individual::new(format!("x{i}"), Chromosome::random(&mut rng)))
            .collect()
    }

    #[test]
    fn text_round_trips_exactly() {
        let inds = sample(5);
        let mut out = Vec::new();
        write_text(&mut out, &inds, "test\nsecond line").unwrap();
        let back = parse(std::str::from_utf8(&out).unwrap(), "mem").unwrap();
        for (a, b) in inds.iter().zip(&back) {
            assert_eq!((&a.id, &a.chromosome), (&b.id, &b.chromosome));
        }
        assert_eq!(back[0].line, 4);
    }

    #[test]
    fn jsonl_round_trips_and_keeps_extra_fields() {
        let mut inds = sample(2);
        inds[1].extra.insert("note".into(), "kept".into());
        let mut out = Vec::new();
        write_jsonl(&mut out, &inds).unwrap();
        let back = parse(std::str::from_utf8(&out).unwrap(), "mem").unwrap();
        assert_eq!(back[1].chromosome, inds[1].chromosome);
        assert_eq!(back[1].extra["note"], "kept");
    }

    #[test]
    fn ids_that_could_escape_a_directory_are_rejected() {
        for bad in ["../x", "a/b", ".hidden", "", "a b", &"x".repeat(65), "é"] {
            assert!(validate_id(bad).is_err(), "{bad:?}");
        }
        for good in ["a", "ind-001", "G3.i7_b", &"x".repeat(64)] {
            assert!(validate_id(good).is_ok(), "{good:?}");
        }
    }
}
