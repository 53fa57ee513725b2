//! Rig loading errors: every problem names the file, the field (with index), the value found
//! and what was expected, so a user can fix a hand-written rig without guessing.

use std::fmt;
use std::path::PathBuf;

/// One thing wrong with a rig or its mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// File the problem is in (`head.rig.json`, `head.obj`).
    pub file: String,
    /// Field path with indices, e.g. `mask[12]`, `key_points[3].vertex`, `edge (4, 9)`.
    pub field: String,
    pub value: String,
    pub expected: String,
}

impl Problem {
    pub fn new(
        file: &str,
        field: impl Into<String>,
        value: impl Into<String>,
        expected: impl Into<String>,
    ) -> Self {
        Problem {
            file: file.to_string(),
            field: field.into(),
            value: value.into(),
            expected: expected.into(),
        }
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} = {}: expected {}",
            self.file, self.field, self.value, self.expected
        )
    }
}

/// Why a rig could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum RigError {
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The OBJ a rig file's `mesh.obj` names cannot be read.
    #[error("{rig}: mesh.obj {obj:?}: {}: cannot read: {source}", path.display())]
    Mesh {
        rig: String,
        obj: String,
        path: PathBuf,
        source: std::io::Error,
    },
    /// Malformed JSON, a missing or unknown field, or a value of the wrong type (serde's
    /// message names the field).
    #[error("{file}:{line}:{column}: {message}")]
    Json {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{file}: not a readable OBJ: {message}")]
    Obj { file: String, message: String },
    /// The files parse but describe an unusable rig.
    #[error("{}", list(problems))]
    Invalid { problems: Vec<Problem> },
}

/// The file name problems of `rig template`'s own rig carry.
pub const TEMPLATE_RIG: &str = "the template rig";

/// At most this many problems are listed; the rest are counted.
const SHOWN: usize = 12;

fn list(problems: &[Problem]) -> String {
    let mut out = format!(
        "invalid rig ({} problem{}):",
        problems.len(),
        if problems.len() == 1 { "" } else { "s" }
    );
    for p in problems.iter().take(SHOWN) {
        out.push_str("\n  ");
        out.push_str(&p.to_string());
    }
    if problems.len() > SHOWN {
        out.push_str(&format!("\n  … and {} more", problems.len() - SHOWN));
    }
    // Eyes away from their groups, or masked vertices outside the controls: the mesh and the
    // rig disagree about where the face is, most often a mesh changed after its rig was made.
    // Not for the template's own rig: the hint would name the command that just failed.
    let geometry = problems.iter().all(|p| p.file != TEMPLATE_RIG)
        && problems.iter().any(|p| {
            p.expected.contains("convex hull")
                || p.expected.contains("control hull")
                || (p.field.starts_with("eyes[") && p.field.ends_with(".center"))
        });
    if geometry {
        out.push_str(
            "\nhint: the rig and the mesh disagree about where the face is; if the mesh was \
             moved, scaled, turned or re-exported after the rig was made, make a new rig with \
             `facevo rig template MESH` and carry your corrections over",
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_problems_end_with_the_stale_rig_hint() {
        let hull = Problem::new(
            "r.json",
            "mask[3]",
            "0.5",
            "0 outside the (x, y) convex hull of key points, controls and anchors",
        );
        let other = Problem::new("r.json", "fps", "0", "a number from 1");
        let with = RigError::Invalid {
            problems: vec![other.clone(), hull],
        };
        assert!(with
            .to_string()
            .contains("\nhint: the rig and the mesh disagree"));
        let without = RigError::Invalid {
            problems: vec![other],
        };
        assert!(!without.to_string().contains("hint"));
    }
}
