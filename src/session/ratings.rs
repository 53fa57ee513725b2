//! One user's choices for one generation: `generations/gen-NNN/ratings/USER.json`.
//!
//! One file per user, written atomically, so two people rating at once never lose each other's
//! choices, and rating again replaces only that user's file.

use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// A user's collects and saves (a save implies a collect, SPEC eq 10).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rating {
    pub user: String,
    pub generation: usize,
    /// Every id the user collected, saves included; sorted, unique.
    pub collect: Vec<String>,
    /// The ids the user saved; sorted, unique, a subset of `collect`.
    pub save: Vec<String>,
    /// The user saw the generation and liked none of it (`session rate --none`); then
    /// `collect` and `save` are empty. Written only when true.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub none: bool,
}

impl Rating {
    /// Normalises the choices: sorted, unique, saves added to collects.
    pub fn new(user: &str, generation: usize, collect: &[String], save: &[String]) -> Self {
        let save: BTreeSet<String> = save.iter().cloned().collect();
        let mut collect: BTreeSet<String> = collect.iter().cloned().collect();
        collect.extend(save.iter().cloned());
        Rating {
            user: user.to_string(),
            generation,
            collect: collect.into_iter().collect(),
            save: save.into_iter().collect(),
            none: false,
        }
    }

    /// "I saw them and liked none": a rating with no choices that still counts as one.
    pub fn liked_none(user: &str, generation: usize) -> Self {
        Rating {
            none: true,
            ..Rating::new(user, generation, &[], &[])
        }
    }

    /// Checks a rating read from `ratings/FILE_USER.json` of generation `generation` whose
    /// ids are `known`, and normalises it (sorted, unique, saves among the collects). Every
    /// problem is returned, each naming the field and what was expected.
    pub fn checked(
        self,
        file_user: &str,
        generation: usize,
        known: &std::collections::HashSet<&str>,
    ) -> Result<Rating, Vec<String>> {
        let mut problems = Vec::new();
        if let Err(e) = crate::population::validate_id(&self.user) {
            problems.push(format!("\"user\": {e}"));
        }
        if self.user != file_user {
            problems.push(format!(
                "\"user\" = {:?}: expected {file_user:?}, the file's name",
                self.user
            ));
        }
        if self.generation != generation {
            problems.push(format!(
                "\"generation\" = {}: expected {generation}, the generation whose ratings/ folder holds it",
                self.generation
            ));
        }
        for (field, ids) in [("collect", &self.collect), ("save", &self.save)] {
            for id in ids {
                if !known.contains(id.as_str()) {
                    problems.push(format!(
                        "\"{field}\": {id:?} is not an id of generation {generation}"
                    ));
                }
            }
        }
        let empty = self.collect.is_empty() && self.save.is_empty();
        if self.none && !empty {
            problems
                .push("\"none\" = true with collects or saves: expected one or the other".into());
        }
        if !self.none && empty {
            problems.push(
                "no collects or saves: expected at least one, or \"none\": true (liked none)"
                    .into(),
            );
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        let mut rating = Rating::new(file_user, generation, &self.collect, &self.save);
        rating.none = self.none;
        Ok(rating)
    }
}

/// F = c + 2v per individual (SPEC eq 10) from all users' ratings, in `ids` order.
pub fn fitness(ids: &[String], ratings: &[Rating]) -> Vec<f64> {
    ids.iter()
        .map(|id| {
            let c = ratings.iter().filter(|r| r.collect.contains(id)).count();
            let v = ratings.iter().filter(|r| r.save.contains(id)).count();
            (c + 2 * v) as f64
        })
        .collect()
}

/// One user's choices as imported: (user, collects, saves). Both lists empty means the user
/// liked none (action `none`).
pub type ImportedRating = (String, Vec<String>, Vec<String>);

/// One line of a ratings CSV.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvRecord {
    /// 1-based line in the file.
    pub line: usize,
    pub user: String,
    /// Empty for action `none`.
    pub id: String,
    /// `collect`, `save` or `none`.
    pub action: String,
}

/// Splits one CSV line into fields (RFC 4180 quoting: `"a,b"`, `""` for a quote inside).
fn csv_fields(line: &str) -> Result<Vec<String>, String> {
    let mut fields = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        let mut field = String::new();
        while chars.peek().is_some_and(|c| *c == ' ' || *c == '\t') {
            chars.next();
        }
        if chars.peek() == Some(&'"') {
            chars.next();
            loop {
                match chars.next() {
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        field.push('"');
                    }
                    Some('"') => break,
                    Some(c) => field.push(c),
                    None => {
                        return Err("a quoted field is not closed: expected a closing \"".into())
                    }
                }
            }
            while chars.peek().is_some_and(|c| *c == ' ' || *c == '\t') {
                chars.next();
            }
            match chars.next() {
                None => {
                    fields.push(field);
                    return Ok(fields);
                }
                Some(',') => fields.push(field),
                Some(c) => {
                    return Err(format!(
                        "{c:?} after a quoted field: expected a comma or the end of the line"
                    ))
                }
            }
        } else {
            loop {
                match chars.next() {
                    None => {
                        fields.push(field.trim().to_string());
                        return Ok(fields);
                    }
                    Some(',') => break,
                    Some(c) => field.push(c),
                }
            }
            fields.push(field.trim().to_string());
        }
    }
}

/// Reads a ratings CSV exported by another UI into its lines: `user,id,action` with action
/// `collect`, `save` or `none` (id empty: the user liked none). A byte order mark, a header line
/// `user,id,action`, blank lines and `#` comments are skipped; fields may be quoted. Every
/// problem is reported with its line; a file without any rating is an error.
pub fn parse_csv_records(text: &str, file: &str) -> Result<Vec<CsvRecord>, String> {
    let (records, problems) = csv_records_and_problems(text, file);
    if problems.is_empty() {
        Ok(records)
    } else {
        Err(join_problems(problems))
    }
}

/// Problems with their lines (0: the whole file), one per line in line order.
pub(crate) type LineProblems = Vec<(usize, String)>;

/// Joins problems into one message, in line order (a stable sort: one line's problems stay in
/// the order they were found).
pub(crate) fn join_problems(mut problems: LineProblems) -> String {
    problems.sort_by_key(|(line, _)| *line);
    let lines: Vec<String> = problems.into_iter().map(|(_, p)| p).collect();
    lines.join("\n")
}

/// [`parse_csv_records`]'s records and every problem, so that a caller can add its own checks
/// of the same lines and report them all at once.
pub(crate) fn csv_records_and_problems(text: &str, file: &str) -> (Vec<CsvRecord>, LineProblems) {
    let text = crate::population::strip_bom(text);
    let mut records = Vec::new();
    let mut problems = Vec::new();
    let mut first = true;
    for (i, raw) in text.lines().enumerate() {
        let n = i + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        if line.len() > crate::population::MAX_LINE_BYTES {
            problems.push((
                n,
                format!(
                    "{file}:line {n}: {} bytes: expected at most {}",
                    line.len(),
                    crate::population::MAX_LINE_BYTES
                ),
            ));
            continue;
        }
        let f = match csv_fields(line) {
            Ok(f) => f,
            Err(e) => {
                problems.push((n, format!("{file}:line {n}: {e}")));
                continue;
            }
        };
        let header = first && f.iter().map(String::as_str).eq(["user", "id", "action"]);
        first = false;
        if header {
            continue;
        }
        let [user, id, action]: [String; 3] = match f.try_into() {
            Ok(three) => three,
            Err(f) => {
                problems.push((
                    n,
                    format!(
                        "{file}:line {n}: expected 3 fields user,id,action, found {}",
                        f.len()
                    ),
                ));
                continue;
            }
        };
        match action.as_str() {
            "collect" | "save" if id.is_empty() => problems.push((n, format!(
                "{file}:line {n}: id is empty: expected an id of the current generation for action {action}"
            ))),
            "none" if !id.is_empty() => problems.push((n, format!(
                "{file}:line {n}: id {id:?} with action none: expected an empty id (user,,none)"
            ))),
            "collect" | "save" | "none" => {}
            other => problems.push((n, format!(
                "{file}:line {n}: action {other:?}: expected collect, save or none"
            ))),
        }
        records.push(CsvRecord {
            line: n,
            user,
            id,
            action,
        });
    }
    if problems.is_empty() && records.is_empty() {
        problems.push((0, format!(
            "{file}: no ratings (the file is empty or has only a header and comments): expected user,id,action lines"
        )));
    }
    (records, problems)
}

/// Parses a ratings CSV (see [`parse_csv_records`]) and groups it by user: (user, collects,
/// saves) in first-seen order. A user with only a `none` line has no collects and no saves;
/// `none` together with choices for the same user is an error.
pub fn parse_csv(text: &str, file: &str) -> Result<Vec<ImportedRating>, String> {
    let records = parse_csv_records(text, file)?;
    let (users, problems) = group_records(&records, file);
    if problems.is_empty() {
        Ok(users)
    } else {
        Err(join_problems(problems))
    }
}

/// Groups checked CSV records by user (linear in the number of lines).
pub(crate) fn group_records(
    records: &[CsvRecord],
    file: &str,
) -> (Vec<ImportedRating>, LineProblems) {
    let mut index: std::collections::HashMap<&str, usize> = Default::default();
    let mut users: Vec<ImportedRating> = Vec::new();
    // Per user: the line of a `none` and of the first choice, to report a contradiction.
    let mut lines: Vec<(Option<usize>, Option<usize>)> = Vec::new();
    for r in records {
        let k = *index.entry(&r.user).or_insert_with(|| {
            users.push((r.user.clone(), Vec::new(), Vec::new()));
            lines.push((None, None));
            users.len() - 1
        });
        match r.action.as_str() {
            "collect" => users[k].1.push(r.id.clone()),
            "save" => users[k].2.push(r.id.clone()),
            "none" => {
                lines[k].0.get_or_insert(r.line);
                continue;
            }
            // Reported by `csv_records_and_problems`; nothing to group.
            _ => continue,
        }
        lines[k].1.get_or_insert(r.line);
    }
    let problems = (users.iter().zip(&lines))
        .filter_map(|((user, _, _), l)| match *l {
            (Some(none), Some(choice)) => Some((none, format!(
                "{file}:line {none}: user {user:?} liked none, but chose on line {choice}: expected one or the other"
            ))),
            _ => None,
        })
        .collect();
    (users, problems)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ids(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn a_save_implies_a_collect_and_fitness_is_c_plus_2v() {
        let a = Rating::new("ann", 1, &ids(&["x", "y"]), &ids(&["z"]));
        assert_eq!(a.collect, ids(&["x", "y", "z"]));
        let b = Rating::new("bob", 1, &ids(&["x"]), &ids(&["x"]));
        assert_eq!(
            fitness(&ids(&["x", "y", "z", "w"]), &[a, b]),
            [4.0, 1.0, 3.0, 0.0]
        );
    }

    #[test]
    fn csv_fields_follow_rfc_4180_quoting() {
        let f = |l: &str| csv_fields(l).unwrap();
        assert_eq!(f("a,b,c"), ["a", "b", "c"]);
        assert_eq!(
            f(" \"a\" , \"b,c\",\"say \"\"hi\"\"\""),
            ["a", "b,c", "say \"hi\""]
        );
        assert_eq!(f("ann,,none"), ["ann", "", "none"]);
        assert_eq!(f("\"a\","), ["a", ""]);
        assert!(csv_fields("\"open,b").unwrap_err().contains("not closed"));
        assert!(csv_fields("\"a\"x,b")
            .unwrap_err()
            .contains("after a quoted field"));
    }

    #[test]
    fn a_rating_file_is_checked_against_its_name_generation_and_ids() {
        let known: std::collections::HashSet<&str> = ["g001-01", "g001-02"].into();
        let r = Rating::new("ann", 1, &ids(&["g001-02", "g001-01"]), &ids(&["g001-02"]));
        assert_eq!(r.clone().checked("ann", 1, &known).unwrap(), r);
        let e = r.clone().checked("bob", 2, &known).unwrap_err();
        assert_eq!(e.len(), 2, "{e:?}");
        let none = Rating::liked_none("ann", 1);
        assert!(none.clone().checked("ann", 1, &known).unwrap().none);
        let mut both = none;
        both.collect = ids(&["g001-01"]);
        assert!(both.checked("ann", 1, &known).unwrap_err()[0].contains("\"none\" = true"));
        // A save the other UI did not also list as a collect counts as one.
        let ui = Rating {
            user: "ui".into(),
            generation: 1,
            collect: vec![],
            save: ids(&["g001-01", "g001-01"]),
            none: false,
        };
        let fixed = ui.checked("ui", 1, &known).unwrap();
        assert_eq!(
            (fixed.collect, fixed.save),
            (ids(&["g001-01"]), ids(&["g001-01"]))
        );
    }

    #[test]
    fn csv_import_groups_by_user_and_reports_bad_lines() {
        let ok = parse_csv(
            "user,id,action\nann,g001-01,collect\nbob,g001-02,save\nann,g001-03,save\n",
            "r.csv",
        )
        .unwrap();
        assert_eq!(ok.len(), 2);
        assert_eq!(ok[0], ("ann".into(), ids(&["g001-01"]), ids(&["g001-03"])));
        let err = parse_csv("ann,g001-01\nann,g001-01,like\n", "r.csv").unwrap_err();
        assert!(err.contains("r.csv:line 1: expected 3 fields"), "{err}");
        assert!(err.contains("r.csv:line 2: action \"like\""), "{err}");
    }
}
