//! Population files: one individual per line, as text (tab/comma/space separated) or JSON Lines.
//!
//! Every problem in a file is collected (up to [`MAX_PROBLEMS`]) and reported together, each
//! naming the line, column or gene, the value and what was expected, before anything else runs.

mod parse;

pub use parse::{parse, parse_genes, strip_bom, MAX_LINE_BYTES};

use crate::genome::Chromosome;
use std::fmt;
use std::io::{self, BufRead, Read, Write};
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
///
/// Read line by line, so that endless input ends in an error instead of filling memory: a
/// line longer than [`MAX_READ_LINE_BYTES`] (`/dev/zero`) stops the reading there, and so do
/// [`parse::STOP_AFTER_PROBLEMS`] problems (`yes |`), more than [`MAX_INDIVIDUALS`]
/// individuals and more than [`LINES_PER_INDIVIDUAL`] lines per individual allowed (an endless
/// stream of comments).
pub fn read_file(path: &Path) -> Result<Vec<Individual>, PopulationError> {
    let name = path.display().to_string();
    let io_err = |source| PopulationError::Io {
        file: name.clone(),
        source,
    };
    let (reader, source): (Box<dyn io::BufRead>, &str) = if name == "-" {
        (Box::new(io::stdin().lock()), "<stdin>")
    } else {
        let file = std::fs::File::open(path).map_err(io_err)?;
        (Box::new(io::BufReader::new(file)), &name)
    };
    read_lines(reader, source, MAX_INDIVIDUALS).map_err(io_err)?
}

/// The most individuals [`read_file`] reads from one file (about 1 GB in memory), so an
/// endless stream of valid lines ends too.
pub const MAX_INDIVIDUALS: usize = 1_000_000;

/// Lines [`read_file`] reads per individual it allows, comments and blank lines included
/// (4 000 000 in all), so an endless stream of comments ends too.
pub const LINES_PER_INDIVIDUAL: usize = 4;

/// The longest line [`read_file`] reads, comment included: four times [`MAX_LINE_BYTES`],
/// room for long comments.
pub const MAX_READ_LINE_BYTES: usize = 4 * MAX_LINE_BYTES;

fn read_lines(
    mut reader: impl io::BufRead,
    source: &str,
    max_individuals: usize,
) -> io::Result<Result<Vec<Individual>, PopulationError>> {
    let mut parser = parse::Parser::default();
    let mut buf = Vec::new();
    for n in 1.. {
        buf.clear();
        let read = (&mut reader)
            .take(MAX_READ_LINE_BYTES as u64 + 2)
            .read_until(b'\n', &mut buf)?;
        if read == 0 {
            break;
        }
        let ended = buf.last() == Some(&b'\n');
        // (+ 1: room for a `\r` before the `\n` that did not fit.)
        if !ended && buf.len() > MAX_READ_LINE_BYTES + 1 {
            let message = format!(
                "line is longer than {MAX_READ_LINE_BYTES} bytes: expected at most \
                 {MAX_LINE_BYTES} bytes without its comment; stopped reading here"
            );
            parser.stopped(n, message);
            break;
        }
        let mut bytes = buf.as_slice();
        if ended {
            bytes = &bytes[..bytes.len() - 1];
        }
        let bytes = bytes.strip_suffix(b"\r").unwrap_or(bytes);
        match std::str::from_utf8(bytes) {
            Ok(line) if n == 1 => parser.line(n, strip_bom(line)),
            Ok(line) => parser.line(n, line),
            Err(e) => parser.reading_problem(
                n,
                format!("not UTF-8 text (byte {} of the line)", e.valid_up_to() + 1),
            ),
        }
        if n > max_individuals * LINES_PER_INDIVIDUAL {
            parser.stopped(
                n,
                format!(
                    "more than {} lines (comments and blank lines included): expected at most \
                     that many in one file; stopped reading here",
                    max_individuals * LINES_PER_INDIVIDUAL
                ),
            );
            break;
        }
        if parser.individual_count() > max_individuals {
            parser.stopped(
                n,
                format!(
                    "more than {max_individuals} individuals: expected at most that many in one \
                     file; stopped reading here"
                ),
            );
            break;
        }
        if parser.problem_count() >= parse::STOP_AFTER_PROBLEMS {
            parser.stopped(
                n,
                format!(
                    "stopped reading here after {} problems",
                    parse::STOP_AFTER_PROBLEMS
                ),
            );
            break;
        }
    }
    Ok(parser.finish(source))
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

    /// `y` lines without end, like `yes`.
    struct Yes;
    impl Read for Yes {
        fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
            for (i, b) in buf.iter_mut().enumerate() {
                *b = if i % 2 == 0 { b'y' } else { b'\n' };
            }
            Ok(buf.len() & !1)
        }
    }

    #[test]
    fn endless_input_ends_in_an_error_that_says_where_reading_stopped() {
        let text = |r: Result<Vec<Individual>, PopulationError>| r.unwrap_err().to_string();
        let e =
            text(read_lines(io::BufReader::new(io::repeat(0)), "zero", MAX_INDIVIDUALS).unwrap());
        assert!(
            e.contains("zero:line 1: line is longer than 262144 bytes") && e.contains("stopped"),
            "{e}"
        );
        let e = text(read_lines(io::BufReader::new(Yes), "yes", MAX_INDIVIDUALS).unwrap());
        assert!(
            e.contains("yes:line 1000: stopped reading here after 1000 problems"),
            "{e}"
        );
        assert!(e.contains("yes:line 1: expected 134 gene values"), "{e}");
        // What reads as before: CRLF, a BOM, comments, a blank line; a bad byte names its line.
        let mut file = "\u{feff}# a comment\r\n\r\n".to_string();
        let inds = sample(2);
        let mut written = Vec::new();
        write_text(&mut written, &inds, "made here").unwrap();
        file.push_str(&String::from_utf8(written).unwrap().replace('\n', "\r\n"));
        let read = read_lines(file.as_bytes(), "ok", MAX_INDIVIDUALS)
            .unwrap()
            .unwrap();
        assert_eq!(read, parse(&file, "ok").unwrap());
        let genes = |v: &[Individual]| -> Vec<(String, Chromosome)> {
            v.iter()
                .map(|i| (i.id.clone(), i.chromosome.clone()))
                .collect()
        };
        assert_eq!(genes(&read), genes(&inds));
        let e = text(read_lines(&b"x 1 2\n\xff\n"[..], "bytes", MAX_INDIVIDUALS).unwrap());
        assert!(e.contains("bytes:line 2: not UTF-8 text"), "{e}");
        // Valid lines without end stop at the individual limit; one id repeated without end
        // stops at the problem limit, each repeat counted as it is read.
        let mut line = Vec::new();
        write_text(&mut line, &sample(1), "").unwrap();
        let line = String::from_utf8(line).unwrap();
        let one = line
            .lines()
            .find(|l| l.starts_with("x0"))
            .unwrap()
            .to_string();
        let unnamed = one.split_once('\t').unwrap().1.to_string() + "\n";
        let many = |line: &str| line.repeat(5_000);
        let e = text(read_lines(many(&unnamed).as_bytes(), "valid", 100).unwrap());
        assert!(
            e.contains("valid:line 101: more than 100 individuals") && e.contains("stopped"),
            "{e}"
        );
        let e = text(read_lines(many(&(one + "\n")).as_bytes(), "dup", MAX_INDIVIDUALS).unwrap());
        assert!(
            e.contains("dup:line 2: duplicate id \"x0\" (first used on line 1)"),
            "{e}"
        );
        assert!(
            e.contains("dup:line 1001: stopped reading here after 1000 problems"),
            "{e}"
        );
        // Endless blank lines or comments (no individual, no problem) stop at the line limit.
        for (reader, name) in [
            (Box::new(io::repeat(b'\n')) as Box<dyn io::Read>, "blank"),
            (
                Box::new(io::Cursor::new(b"# a comment\n".repeat(1000))),
                "comments",
            ),
        ] {
            let e = text(read_lines(io::BufReader::new(reader), name, 10).unwrap());
            assert!(
                e.contains(&format!("{name}:line 41: more than 40 lines")) && e.contains("stopped"),
                "{e}"
            );
        }
    }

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
