//! Every rating of a study, one row per participant, arm, generation and id, for analysis
//! elsewhere. `save` implies a collect (SPEC eq 10); an arm a participant liked none of has
//! one `none` row with an empty id, as `session rate --import` reads it.

use super::{Study, StudyError};
use serde::Serialize;

/// One exported rating.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RatingRow {
    pub participant: String,
    pub arm: String,
    pub generation: usize,
    pub id: String,
    /// `collect`, `save` or `none`.
    pub action: String,
    /// When the participant submitted (UTC, RFC 3339).
    pub time: String,
}

impl Study {
    /// Every stored submit of every generation up to the current one, as rows sorted by
    /// generation, participant, arm (study order) and id.
    pub fn export(&self) -> Result<Vec<RatingRow>, StudyError> {
        let last = self.generation()?;
        let mut rows = Vec::new();
        for g in 1..=last {
            for s in self.submissions(g)? {
                for c in &s.arms {
                    let row = |id: &str, action: &str| RatingRow {
                        participant: s.participant.clone(),
                        arm: c.arm.clone(),
                        generation: g,
                        id: id.to_string(),
                        action: action.to_string(),
                        time: s.time.clone(),
                    };
                    if c.collect.is_empty() {
                        rows.push(row("", "none"));
                    }
                    for id in &c.collect {
                        let action = if c.save.contains(id) {
                            "save"
                        } else {
                            "collect"
                        };
                        rows.push(row(id, action));
                    }
                }
            }
        }
        Ok(rows)
    }
}

/// The rows as CSV with a header (no field needs quoting: names and ids are `[A-Za-z0-9._-]`).
pub fn export_csv(rows: &[RatingRow]) -> String {
    let mut out = String::from("participant,arm,generation,id,action,time\n");
    for r in rows {
        out.push_str(&format!(
            "{},{},{},{},{},{}\n",
            r.participant, r.arm, r.generation, r.id, r.action, r.time
        ));
    }
    out
}
