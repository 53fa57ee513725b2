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
        }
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

/// One user's choices as imported: (user, collects, saves).
pub type ImportedRating = (String, Vec<String>, Vec<String>);

/// Parses a ratings CSV exported by another UI: `user,id,action` lines with action `collect` or
/// `save` (an optional header line `user,id,action` and `#` comments are skipped). Returns
/// (user, collects, saves) per user in first-seen order, or every problem with its line.
pub fn parse_csv(text: &str, file: &str) -> Result<Vec<ImportedRating>, String> {
    let mut users: Vec<ImportedRating> = Vec::new();
    let mut problems = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() || (i == 0 && line.replace(' ', "") == "user,id,action") {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let [user, id, action] = f[..] else {
            problems.push(format!(
                "{file}:line {}: expected 3 fields user,id,action, found {}",
                i + 1,
                f.len()
            ));
            continue;
        };
        let idx = match users.iter().position(|(u, _, _)| u == user) {
            Some(k) => k,
            None => {
                users.push((user.to_string(), Vec::new(), Vec::new()));
                users.len() - 1
            }
        };
        match action {
            "collect" => users[idx].1.push(id.to_string()),
            "save" => users[idx].2.push(id.to_string()),
            other => problems.push(format!(
                "{file}:line {}: action {other:?}: expected collect or save",
                i + 1
            )),
        }
    }
    if problems.is_empty() {
        Ok(users)
    } else {
        Err(problems.join("\n"))
    }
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
