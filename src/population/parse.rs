//! Parsing and validating population files (text and JSON Lines).

use super::{validate_id, Individual, PopulationError, Problem, MAX_PROBLEMS};
use crate::genome::{layout, Chromosome, GENE_COUNT};
use std::collections::HashMap;

/// Collects problems, keeping the first [`MAX_PROBLEMS`] and counting the rest.
#[derive(Default)]
struct Problems {
    list: Vec<Problem>,
    more: usize,
}

impl Problems {
    fn push(&mut self, line: usize, column: Option<usize>, message: String) {
        if self.list.len() < MAX_PROBLEMS {
            self.list.push(Problem {
                line,
                column,
                message,
            });
        } else {
            self.more += 1;
        }
    }
}

/// A field of a text line and the 1-based character column where it starts.
struct Field<'a> {
    text: &'a str,
    column: usize,
}

/// Parses a whole population file. `source` names it in messages. Text or JSON Lines is chosen
/// by the first non-comment character (`{` → JSON Lines).
pub fn parse(text: &str, source: &str) -> Result<Vec<Individual>, PopulationError> {
    let mut parser = Parser::default();
    // A UTF-8 byte order mark (spreadsheets and Windows editors write one) is not content.
    for (i, line) in strip_bom(text).lines().enumerate() {
        parser.line(i + 1, line);
    }
    parser.finish(source)
}

/// Problems after which a reader stops reading: an endless stream of bad lines (`yes |`)
/// ends with an error instead of growing without end.
pub(super) const STOP_AFTER_PROBLEMS: usize = 1_000;

/// A population file parsed line by line, so a reader can feed it as it reads.
#[derive(Default)]
pub(super) struct Parser {
    problems: Problems,
    inds: Vec<Individual>,
    /// JSON Lines or text, from the first line with content.
    json: Option<bool>,
    /// Each id and the line it was first used on: a repeat is a problem as soon as it is read.
    first_use: HashMap<String, usize>,
}

impl Parser {
    /// Line `n` (1-based) as read, without its line ending.
    pub(super) fn line(&mut self, n: usize, raw: &str) {
        let line = strip_comment(raw).trim();
        if line.is_empty() {
            return;
        }
        let json = *self.json.get_or_insert(line.starts_with('{'));
        if line.len() > MAX_LINE_BYTES {
            self.problems.push(
                n,
                None,
                format!(
                    "line is {} bytes long: expected at most {MAX_LINE_BYTES} bytes (an individual \
                     needs about 3 000)",
                    line.len()
                ),
            );
            return;
        }
        // The id counts even when the line's genes fail: a repeat is reported with them.
        let mut id = None;
        let parsed = if json {
            parse_json_line(n, line, &mut self.problems, &mut id)
        } else {
            parse_text_line(n, line, &mut self.problems, &mut id)
        };
        if let Some(id) = id {
            if let Some(&first) = self.first_use.get(&id) {
                let message = format!("duplicate id {id:?} (first used on line {first})");
                self.problems.push(n, None, message);
            } else {
                self.first_use.insert(id, n);
            }
        }
        if let Some(ind) = parsed {
            self.inds.push(ind);
        }
    }

    /// Individuals read so far.
    pub(super) fn individual_count(&self) -> usize {
        self.inds.len()
    }

    /// Problems found so far.
    pub(super) fn problem_count(&self) -> usize {
        self.problems.list.len() + self.problems.more
    }

    /// A problem of the reading itself (a line too long to read, not UTF-8).
    pub(super) fn reading_problem(&mut self, n: usize, message: String) {
        self.problems.push(n, None, message);
    }

    /// Why reading stopped at line `n`: always listed, even past [`MAX_PROBLEMS`].
    pub(super) fn stopped(&mut self, n: usize, message: String) {
        self.problems.list.push(Problem {
            line: n,
            column: None,
            message,
        });
    }

    pub(super) fn finish(mut self, source: &str) -> Result<Vec<Individual>, PopulationError> {
        if self.json.is_none() && self.problems.list.is_empty() {
            self.problems.push(
                0,
                None,
                "no individuals (the file is empty or all comments)".into(),
            );
        }
        if self.problems.list.is_empty() {
            Ok(self.inds)
        } else {
            Err(PopulationError::Invalid {
                file: source.to_string(),
                problems: self.problems.list,
                more: self.problems.more,
            })
        }
    }
}

/// The longest line (after removing its comment) a population file may have, in bytes. 134
/// genes printed in full take about 3 000 bytes; the rest is room for JSON Lines' extra fields.
pub const MAX_LINE_BYTES: usize = 65_536;

/// `text` without a leading UTF-8 byte order mark.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

fn strip_comment(line: &str) -> &str {
    line.split_once('#').map_or(line, |(before, _)| before)
}

/// Splits at runs of spaces/tabs and at commas (with optional surrounding blanks); an empty
/// field between two commas is kept so it can be reported.
fn fields(line: &str) -> Vec<Field<'_>> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    let mut pending_comma = false;
    // The 1-based character column of the current character and of the field being read,
    // counted as we go (counting from the line start for every field is quadratic).
    let mut start_column = 0;
    for (column, (i, c)) in (1..).zip(line.char_indices()) {
        let sep = c == ',' || c == ' ' || c == '\t';
        match (sep, start) {
            (false, None) => {
                start = Some(i);
                start_column = column;
                pending_comma = false;
            }
            (true, Some(s)) => {
                out.push(Field {
                    text: &line[s..i],
                    column: start_column,
                });
                start = None;
                pending_comma = c == ',';
            }
            (true, None) if c == ',' => {
                if pending_comma || out.is_empty() {
                    out.push(Field { text: "", column });
                }
                pending_comma = true;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push(Field {
            text: &line[s..],
            column: start_column,
        });
    }
    out
}

/// Parses one chromosome given as exactly 134 numbers on one line (`render --genes`), validated
/// like a population file line; `source` names it in messages.
pub fn parse_genes(text: &str, source: &str) -> Result<Chromosome, PopulationError> {
    let invalid = |message: String| PopulationError::Invalid {
        file: source.to_string(),
        problems: vec![Problem {
            line: 0,
            column: None,
            message,
        }],
        more: 0,
    };
    if text.contains(['\n', '\r', '#']) {
        return Err(invalid(format!(
            "expected one line of {GENE_COUNT} numbers (no line breaks or comments)"
        )));
    }
    if text.len() > MAX_LINE_BYTES {
        return Err(invalid(format!(
            "{} bytes: expected at most {MAX_LINE_BYTES}",
            text.len()
        )));
    }
    let count = fields(text.trim()).len();
    if count != GENE_COUNT {
        return Err(invalid(format!(
            "expected {GENE_COUNT} gene values separated by commas, tabs or spaces, found {count}"
        )));
    }
    let mut problems = Problems::default();
    match parse_text_line(1, text.trim(), &mut problems, &mut None) {
        Some(ind) if problems.list.is_empty() => Ok(ind.chromosome),
        _ => Err(PopulationError::Invalid {
            file: source.to_string(),
            problems: problems
                .list
                .into_iter()
                .map(|p| Problem { line: 0, ..p })
                .collect(),
            more: problems.more,
        }),
    }
}

/// Line `n` of the text format; `seen_id` gets the line's id once it is read and valid.
fn parse_text_line(
    n: usize,
    line: &str,
    problems: &mut Problems,
    seen_id: &mut Option<String>,
) -> Option<Individual> {
    let f = fields(line);
    // 134 fields of which the first is not a number: an id and one gene too few, not 134
    // genes of which the first is bad.
    let id_first = (f.first()).is_some_and(|x| {
        x.text.starts_with(|c: char| c.is_ascii_alphabetic()) && x.text.parse::<f64>().is_err()
    });
    if f.len() == GENE_COUNT && id_first && validate_id(f[0].text).is_ok() {
        problems.push(
            n,
            None,
            format!(
                "expected {GENE_COUNT} gene values after the id {:?}, found {} (or \
                 {GENE_COUNT} values without an id)",
                f[0].text,
                GENE_COUNT - 1
            ),
        );
        return None;
    }
    let (id, genes) = match f.len() {
        GENE_COUNT => {
            *seen_id = Some(format!("ind-{n:03}"));
            (format!("ind-{n:03}"), &f[..])
        }
        c if c == GENE_COUNT + 1 => {
            match validate_id(f[0].text) {
                Ok(()) => *seen_id = Some(f[0].text.to_string()),
                Err(e) => problems.push(n, Some(f[0].column), e),
            }
            (f[0].text.to_string(), &f[1..])
        }
        c => {
            problems.push(
                n,
                None,
                format!(
                    "expected {GENE_COUNT} gene values, optionally preceded by an id, found {c} fields"
                ),
            );
            return None;
        }
    };
    let mut values = [0.0; GENE_COUNT];
    let mut ok = true;
    for (i, field) in genes.iter().enumerate() {
        let info = &layout()[i];
        match field.text.parse::<f64>() {
            Ok(v) => values[i] = v,
            Err(_) => {
                ok = false;
                problems.push(
                    n,
                    Some(field.column),
                    format!(
                        "gene {} ({}) = {:?} is not a number: expected {}",
                        info.number,
                        info.name,
                        field.text,
                        info.expected()
                    ),
                );
            }
        }
    }
    let columns: Vec<usize> = genes.iter().map(|f| f.column).collect();
    // A number as the id of 135 fields is allowed, but when the genes then fail, the likelier
    // reading is 134 genes and one stray value: say so beside the gene problems.
    let numeric_id =
        f.len() == GENE_COUNT + 1 && f[0].text.parse::<f64>().is_ok_and(f64::is_finite);
    let before = problems.list.len() + problems.more;
    let ind = finish(n, id, values, &columns, ok, problems);
    if numeric_id && problems.list.len() + problems.more > before {
        problems.push(
            n,
            Some(f[0].column),
            format!(
                "the line has {} fields and its first, {:?}, is read as the id: if it is a gene \
                 value, the line has one value too many",
                GENE_COUNT + 1,
                f[0].text
            ),
        );
    }
    ind
}

/// Line `n` of JSON Lines, by the rules of [`parse_text_line`].
fn parse_json_line(
    n: usize,
    line: &str,
    problems: &mut Problems,
    seen_id: &mut Option<String>,
) -> Option<Individual> {
    let value: serde_json::Value = match serde_json::from_str::<StrictJson>(line) {
        Ok(v) => v.0,
        Err(e) => {
            problems.push(n, Some(e.column()), format!("invalid JSON: {e}"));
            return None;
        }
    };
    let serde_json::Value::Object(mut obj) = value else {
        problems.push(
            n,
            None,
            "expected a JSON object {\"id\": …, \"genes\": […]}".into(),
        );
        return None;
    };
    let id = match obj.remove("id") {
        None => {
            *seen_id = Some(format!("ind-{n:03}"));
            format!("ind-{n:03}")
        }
        Some(serde_json::Value::String(s)) => {
            match validate_id(&s) {
                Ok(()) => *seen_id = Some(s.clone()),
                Err(e) => problems.push(n, None, format!("field \"id\": {e}")),
            }
            s
        }
        Some(other) => {
            problems.push(
                n,
                None,
                format!("field \"id\" = {other}: expected a string"),
            );
            return None;
        }
    };
    let Some(serde_json::Value::Array(genes)) = obj.remove("genes") else {
        problems.push(
            n,
            None,
            "field \"genes\": expected an array of 134 numbers".into(),
        );
        return None;
    };
    if genes.len() != GENE_COUNT {
        problems.push(
            n,
            None,
            format!(
                "field \"genes\": expected {GENE_COUNT} numbers, found {}",
                genes.len()
            ),
        );
        return None;
    }
    let mut values = [0.0; GENE_COUNT];
    let mut ok = true;
    for (i, g) in genes.iter().enumerate() {
        match g.as_f64() {
            Some(v) => values[i] = v,
            None => {
                ok = false;
                let info = &layout()[i];
                problems.push(
                    n,
                    None,
                    format!(
                        "gene {} ({}) = {g} is not a number: expected {}",
                        info.number,
                        info.name,
                        info.expected()
                    ),
                );
            }
        }
    }
    let mut ind = finish(n, id, values, &[], ok, problems)?;
    ind.extra = obj;
    Some(ind)
}

/// A JSON value that, unlike `serde_json::Value`, rejects an object with the same key twice
/// (`Value` silently keeps the last one, so `"genes"` twice would ignore the first).
struct StrictJson(serde_json::Value);

impl<'de> serde::Deserialize<'de> for StrictJson {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(StrictVisitor).map(StrictJson)
    }
}

struct StrictVisitor;

impl<'de> serde::de::Visitor<'de> for StrictVisitor {
    type Value = serde_json::Value;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_i64<E>(self, v: i64) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_u64<E>(self, v: u64) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_f64<E>(self, v: f64) -> Result<Self::Value, E> {
        Ok(serde_json::Number::from_f64(v).map_or(serde_json::Value::Null, Into::into))
    }
    fn visit_str<E>(self, v: &str) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_string<E>(self, v: String) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_unit<E>(self) -> Result<Self::Value, E> {
        Ok(serde_json::Value::Null)
    }
    fn visit_none<E>(self) -> Result<Self::Value, E> {
        Ok(serde_json::Value::Null)
    }
    fn visit_some<D: serde::Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut a: A) -> Result<Self::Value, A::Error> {
        let mut v = Vec::new();
        while let Some(StrictJson(x)) = a.next_element()? {
            v.push(x);
        }
        Ok(v.into())
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut a: A) -> Result<Self::Value, A::Error> {
        let mut m = serde_json::Map::new();
        while let Some(key) = a.next_key::<String>()? {
            if m.contains_key(&key) {
                return Err(serde::de::Error::custom(format!(
                    "duplicate key {key:?}: expected each key once"
                )));
            }
            let StrictJson(value) = a.next_value()?;
            m.insert(key, value);
        }
        Ok(m.into())
    }
}

/// Range-checks the genes (reporting each bad one) and builds the individual.
fn finish(
    n: usize,
    id: String,
    values: [f64; GENE_COUNT],
    columns: &[usize],
    parsed_all: bool,
    problems: &mut Problems,
) -> Option<Individual> {
    let errors = Chromosome::check(&values);
    for e in &errors {
        problems.push(n, columns.get(e.number - 1).copied(), e.to_string());
    }
    if !parsed_all || !errors.is_empty() {
        return None;
    }
    let chromosome = Chromosome::new(values).ok()?;
    Some(Individual {
        id,
        chromosome,
        line: n,
        extra: Default::default(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line_of(values: &[String]) -> String {
        values.join("\t")
    }

    fn zeros() -> Vec<String> {
        vec!["0".to_string(); GENE_COUNT]
    }

    fn problems_of(text: &str) -> Vec<Problem> {
        match parse(text, "pop.tsv") {
            Err(PopulationError::Invalid { problems, .. }) => problems,
            other => panic!("expected invalid, got {other:?}"),
        }
    }

    #[test]
    fn separators_and_comments_and_auto_ids() {
        let g = zeros();
        let text = format!(
            "# header\n\n{}\nabc,{}  # trailing comment\n",
            g.join(" , "),
            g.join(",")
        );
        let inds = parse(&text, "t").unwrap();
        assert_eq!(inds[0].id, "ind-003");
        assert_eq!(inds[1].id, "abc");
        assert_eq!(inds[1].line, 4);
    }

    #[test]
    fn wrong_field_count_names_the_line() {
        let p = problems_of(&line_of(&zeros()[..133]));
        assert_eq!(p.len(), 1);
        assert!(p[0].to_string().starts_with("line 1: "), "{}", p[0]);
        assert!(p[0].message.contains("found 133 fields"), "{}", p[0]);
    }

    #[test]
    fn an_id_with_one_gene_too_few_is_named_as_such() {
        let mut g = zeros()[..133].to_vec();
        g.insert(0, "ind-007".into());
        let p = problems_of(&line_of(&g));
        assert_eq!(p.len(), 1, "{p:?}");
        assert!(
            p[0].message
                .contains("134 gene values after the id \"ind-007\", found 133"),
            "{}",
            p[0]
        );
        // A bad first gene that is no id-like word is still reported as a gene.
        let mut g = zeros();
        g[0] = "0.5x".into();
        let p = problems_of(&line_of(&g));
        assert!(p[0].message.contains("gene 1"), "{}", p[0]);
    }

    #[test]
    fn a_stray_value_after_the_genes_is_suggested_when_the_shifted_genes_fail() {
        // 134 valid genes and one value more: read as a numeric id and genes shifted by one,
        // whose flags then fail; the likelier reading is named beside them.
        let c = crate::genome::Chromosome::random(&mut crate::rng::seeded(4));
        let mut g: Vec<String> = c.genes().iter().map(|v| v.to_string()).collect();
        assert!(parse(&line_of(&g), "t").is_ok());
        g.push("0.25".into());
        let p = problems_of(&line_of(&g));
        let last = p.last().unwrap();
        assert!(
            last.message.contains("135 fields") && last.message.contains("one value too many"),
            "{p:?}"
        );
        assert!(p.len() > 1, "the gene problems stay: {p:?}");
        // A numeric id whose genes are fine is an id, without a word more.
        let mut g: Vec<String> = c.genes().iter().map(|v| v.to_string()).collect();
        g.insert(0, "7".into());
        assert_eq!(parse(&line_of(&g), "t").unwrap()[0].id, "7");
    }

    #[test]
    fn non_number_names_line_column_and_gene() {
        let mut g = zeros();
        g[4] = "abc".into();
        let p = problems_of(&format!("# c\n{}", line_of(&g)));
        let s = p[0].to_string();
        assert!(s.starts_with("line 2, column 9:"), "{s}");
        assert!(
            s.contains("gene 5 (expr1.brow_l.x3)") && s.contains("\"abc\""),
            "{s}"
        );
    }

    #[test]
    fn nan_and_infinity_are_rejected() {
        let mut g = zeros();
        g[0] = "NaN".into();
        g[1] = "inf".into();
        let p = problems_of(&line_of(&g));
        assert_eq!(p.len(), 2);
        assert!(p[0].message.contains("gene 1") && p[0].message.contains("NaN"));
        assert!(p[1].message.contains("gene 2") && p[1].message.contains("inf"));
    }

    #[test]
    fn out_of_range_names_gene_value_and_range() {
        let mut g = zeros();
        g[27] = "0.75".into();
        let p = problems_of(&line_of(&g));
        assert!(
            p[0].message
                .contains("gene 28 (expr1.mouth.y10) = 0.75: expected [-1, 0.5]"),
            "{}",
            p[0]
        );
    }

    #[test]
    fn half_a_flag_is_rejected() {
        let mut g = zeros();
        g[12] = "0.5".into();
        let p = problems_of(&line_of(&g));
        assert!(p[0]
            .message
            .contains("gene 13 (expr1.brows.symmetric) = 0.5"));
        assert!(p[0].message.contains("0 or 1"));
    }

    #[test]
    fn bad_and_duplicate_ids() {
        let g = zeros();
        let text = format!("../x\t{0}\nok\t{0}\nok\t{0}\n", line_of(&g));
        let p = problems_of(&text);
        assert_eq!(p.len(), 2, "{p:?}");
        assert!(p[0]
            .to_string()
            .starts_with("line 1, column 1: bad id \"../x\""));
        assert!(p[1]
            .to_string()
            .starts_with("line 3: duplicate id \"ok\" (first used on line 2)"));
    }

    #[test]
    fn a_duplicate_of_a_line_with_bad_genes_is_reported_too() {
        let mut g = zeros();
        let good = line_of(&g);
        g[4] = "-inf".into();
        let bad = line_of(&g);
        for text in [
            format!("a\t{bad}\na\t{good}\n"),
            format!(
                "{{\"id\": \"a\", \"genes\": [\"x\",{}]}}\n{{\"id\": \"a\", \"genes\": [{}]}}\n",
                ["0"; 133].join(","),
                ["0"; 134].join(",")
            ),
        ] {
            let p = problems_of(&text);
            let last = p.last().unwrap().to_string();
            assert!(
                last.starts_with("line 2: duplicate id \"a\" (first used on line 1)"),
                "{p:?}"
            );
        }
    }

    #[test]
    fn empty_file_is_an_error() {
        let p = problems_of("# only a comment\n\n");
        assert!(p[0].message.contains("no individuals"));
    }

    #[test]
    fn every_problem_of_a_file_is_reported() {
        let mut g = zeros();
        g[0] = "2".into();
        let text = (0..60).map(|_| line_of(&g)).collect::<Vec<_>>().join("\n");
        match parse(&text, "big") {
            Err(PopulationError::Invalid { problems, more, .. }) => {
                assert_eq!((problems.len(), more), (MAX_PROBLEMS, 10));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn fields_are_found_in_linear_time() {
        // Counting each field's column from the line start took 21 s for this line.
        let line = "0\t".repeat(320_000);
        let start = std::time::Instant::now();
        let f = fields(&line);
        assert_eq!(f.len(), 320_000);
        assert_eq!(f[319_999].column, 639_999);
        assert!(start.elapsed() < std::time::Duration::from_secs(3));
    }

    #[test]
    fn a_byte_order_mark_is_not_part_of_the_first_field() {
        let g = zeros();
        let inds = parse(&format!("\u{feff}a\t{}", line_of(&g)), "t").unwrap();
        assert_eq!(inds[0].id, "a");
        let json = format!("\u{feff}{{\"id\": \"j\", \"genes\": [{}]}}", g.join(","));
        assert_eq!(parse(&json, "t").unwrap()[0].id, "j");
    }

    #[test]
    fn duplicate_json_keys_are_rejected_at_any_depth() {
        let g = zeros().join(",");
        let p = problems_of(&format!("{{\"genes\": [{g}], \"genes\": [{g}]}}"));
        assert!(p[0].message.contains("duplicate key \"genes\""), "{p:?}");
        let p = problems_of(&format!(
            "{{\"genes\": [{g}], \"x\": {{\"a\": 1, \"a\": 2}}}}"
        ));
        assert!(p[0].message.contains("duplicate key \"a\""), "{p:?}");
        // Extra fields without duplicates are kept as before.
        let ok = parse(&format!("{{\"genes\": [{g}], \"x\": {{\"a\": 1.5}}}}"), "t").unwrap();
        assert_eq!(ok[0].extra["x"]["a"], 1.5);
    }

    #[test]
    fn a_line_over_the_cap_is_one_problem_naming_its_length() {
        let text = format!("# c\n{}", "0,".repeat(40_000));
        let p = problems_of(&text);
        assert_eq!(p.len(), 1);
        assert!(
            p[0].to_string()
                .starts_with("line 2: line is 80000 bytes long: expected at most 65536"),
            "{}",
            p[0]
        );
    }

    #[test]
    fn genes_on_their_own_are_counted_without_an_id() {
        let e = parse_genes("1,2,3", "--genes").unwrap_err().to_string();
        assert!(e.contains("found 3") && !e.contains("id"), "{e}");
        assert!(parse_genes(&zeros().join(","), "--genes").is_ok());
    }

    #[test]
    fn json_lines_errors() {
        let p = problems_of("{\"id\": \"a\", \"genes\": [1, 2]}\n{\"genes\": \"x\"}\n{oops\n");
        assert_eq!(p.len(), 3, "{p:?}");
        assert!(p[0].message.contains("expected 134 numbers, found 2"));
        assert!(p[1].to_string().starts_with("line 2:"));
        assert!(p[2].message.contains("invalid JSON"));
    }
}
