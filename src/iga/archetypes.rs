//! Designed archetype expressions (`assets/archetypes.json`) and the simulated users drawn
//! from them (SPEC §7 decision: archetype + per-user noise).
//!
//! The file names genes, never numbers: a key is a gene name from `genome::layout()` or a
//! pattern over names where `*` matches any run of characters (`expr*.mouth.y7` sets the left
//! mouth corner's Δy in both expressions). Every key must match some gene and its value must
//! be legal for every gene it matches, so the file is checked against the layout on load.
//! Broader keys apply first and narrower ones override them; an archetype's own keys override
//! the file's `defaults`.

use crate::genome::{gene_by_name, layout, Chromosome, GENE_COUNT};
use crate::population::Individual;
use rand::Rng;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

mod noise;

use noise::{check_noise, perturb};
pub use noise::{inert_genes, NoiseModel};

/// The archetype file as written (see `assets/archetypes.json` for the conventions).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ArchetypeFile {
    #[serde(default)]
    #[allow(dead_code)]
    about: Vec<String>,
    defaults: BTreeMap<String, f64>,
    noise: NoiseModel,
    archetypes: Vec<ArchetypeEntry>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ArchetypeEntry {
    name: String,
    description: String,
    genes: BTreeMap<String, f64>,
}

/// One designed archetype.
#[derive(Clone, Debug, PartialEq)]
pub struct Archetype {
    pub name: String,
    /// What the expression looks like, in words.
    pub description: String,
    pub chromosome: Chromosome,
}

/// The archetypes with the noise model their users are drawn with.
#[derive(Clone, Debug, PartialEq)]
pub struct ArchetypeSet {
    pub archetypes: Vec<Archetype>,
    pub noise: NoiseModel,
}

/// A problem in an archetype file.
#[derive(Debug, thiserror::Error)]
pub enum ArchetypeError {
    #[error("{file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}: not a valid archetype file: {source}")]
    Json {
        file: String,
        source: serde_json::Error,
    },
    #[error("{file}: {place}: key {key:?} matches no gene name (see genome::layout(), e.g. \"expr1.mouth.y7\")")]
    UnknownGene {
        file: String,
        place: String,
        key: String,
    },
    #[error("{file}: {message}")]
    BadValue { file: String, message: String },
    #[error("{file}: {message}")]
    Invalid { file: String, message: String },
}

/// `*` matches any run of characters; everything else matches itself.
fn glob_matches(pattern: &str, text: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == text;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !text.starts_with(first) || !text[first.len()..].ends_with(last) {
        return false;
    }
    let mut rest = &text[first.len()..text.len() - last.len()];
    for mid in &parts[1..parts.len() - 1] {
        match rest.find(mid) {
            Some(at) => rest = &rest[at + mid.len()..],
            None => return false,
        }
    }
    true
}

/// Applies `keys` (broadest first) to `genes`, marking the genes set in `touched`.
fn apply_keys(
    keys: &BTreeMap<String, f64>,
    genes: &mut [f64; GENE_COUNT],
    touched: &mut [bool; GENE_COUNT],
    file: &str,
    place: &str,
) -> Result<(), ArchetypeError> {
    let mut matched: Vec<(&String, f64, Vec<usize>)> = Vec::new();
    for (key, &value) in keys {
        let hits: Vec<usize> = (0..GENE_COUNT)
            .filter(|&i| glob_matches(key, &layout()[i].name))
            .collect();
        if hits.is_empty() {
            return Err(ArchetypeError::UnknownGene {
                file: file.into(),
                place: place.into(),
                key: key.clone(),
            });
        }
        if let Some(&i) = hits.iter().find(|&&i| !layout()[i].accepts(value)) {
            let info = &layout()[i];
            return Err(ArchetypeError::BadValue {
                file: file.into(),
                message: format!(
                    "{place}: key {key:?} = {value}: gene {} ({}) expects {}",
                    info.number,
                    info.name,
                    info.expected()
                ),
            });
        }
        matched.push((key, value, hits));
    }
    // Broadest first, so narrower keys override; the sort is stable over the sorted keys.
    matched.sort_by_key(|(_, _, hits)| std::cmp::Reverse(hits.len()));
    for (_, value, hits) in matched {
        for i in hits {
            genes[i] = value;
            touched[i] = true;
        }
    }
    Ok(())
}

/// (left gene, right gene, sign) per symmetric pair, by short names within one expression;
/// the flag that governs each set comes first. SPEC §2: brows and mouth corners mirror (Δx
/// negated), eyes copy.
/// (left short name, right short name, sign of the copy).
type MirrorPairs = &'static [(&'static str, &'static str, f64)];

const MIRRORS: [(&str, MirrorPairs); 3] = [
    (
        "brows.symmetric",
        &[
            ("brow_l.x1", "brow_r.x4", -1.0),
            ("brow_l.y1", "brow_r.y4", 1.0),
            ("brow_l.x2", "brow_r.x5", -1.0),
            ("brow_l.y2", "brow_r.y5", 1.0),
            ("brow_l.x3", "brow_r.x6", -1.0),
            ("brow_l.y3", "brow_r.y6", 1.0),
        ],
    ),
    (
        "eyes.symmetric",
        &[
            ("eye_l.gaze_v", "eye_r.gaze_v", 1.0),
            ("eye_l.gaze_h", "eye_r.gaze_h", 1.0),
            ("eye_l.closure", "eye_r.closure", 1.0),
        ],
    ),
    (
        "mouth.symmetric",
        &[
            ("mouth.x7", "mouth.x8", -1.0),
            ("mouth.y7", "mouth.y8", 1.0),
        ],
    ),
];

fn index_of(name: &str) -> usize {
    gene_by_name(name)
        .expect("mirror table names layout genes")
        .number
        - 1
}

/// Where a pair is symmetric and the archetype did not name the right side itself, the right
/// side's raw genes copy the left as the decoder shows them, so the raw chromosome (which is
/// what similarity compares) says what the face does.
fn fill_mirrored_sides(genes: &mut [f64; GENE_COUNT], touched: &[bool; GENE_COUNT]) {
    for process in 1..=2 {
        for (flag, pairs) in MIRRORS {
            if genes[index_of(&format!("expr{process}.{flag}"))] != 1.0 {
                continue;
            }
            for (left, right, sign) in pairs {
                let (l, r) = (
                    index_of(&format!("expr{process}.{left}")),
                    index_of(&format!("expr{process}.{right}")),
                );
                if !touched[r] {
                    genes[r] = sign * genes[l];
                }
            }
        }
    }
}

impl ArchetypeSet {
    /// Reads and checks an archetype file.
    pub fn read_file(path: &Path) -> Result<Self, ArchetypeError> {
        let file = path.display().to_string();
        let text = crate::fsutil::read_limited_text(path, crate::fsutil::MAX_TEXT_INPUT_BYTES)
            .map_err(|source| ArchetypeError::Io {
                file: file.clone(),
                source,
            })?;
        Self::parse(&text, &file)
    }

    /// The archetypes shipped in `assets/archetypes.json` (compiled in).
    pub fn builtin() -> Self {
        Self::parse(
            include_str!("../../assets/archetypes.json"),
            "assets/archetypes.json",
        )
        .expect("the shipped archetype file is valid (tested)")
    }

    /// Parses the JSON text of an archetype file; `file` names it in messages.
    pub fn parse(text: &str, file: &str) -> Result<Self, ArchetypeError> {
        let raw: ArchetypeFile =
            serde_json::from_str(text).map_err(|source| ArchetypeError::Json {
                file: file.into(),
                source,
            })?;
        let invalid = |message: String| ArchetypeError::Invalid {
            file: file.into(),
            message,
        };
        check_noise(&raw.noise).map_err(invalid)?;
        let archetypes = build_entries(&raw.defaults, raw.archetypes, file, "archetypes")?;
        Ok(ArchetypeSet {
            archetypes,
            noise: raw.noise,
        })
    }

    /// `count` simulated users (SPEC §7): user j follows archetype j mod A (so each archetype
    /// has the same share), scaled by a random intensity and perturbed by the noise model.
    /// Ids are `user-001-happy`, … .
    pub fn draw_users(&self, count: usize, rng: &mut impl Rng) -> Vec<Individual> {
        (0..count)
            .map(|j| {
                let a = &self.archetypes[j % self.archetypes.len()];
                let genes = perturb(a.chromosome.genes(), &self.noise, rng);
                let chromosome =
                    Chromosome::new(genes).expect("noise is clipped to each gene's range");
                Individual::new(format!("user-{:03}-{}", j + 1, a.name), chromosome)
            })
            .collect()
    }
}

/// The designed individuals of `render --demo` (`assets/demo.json`, compiled in): the six
/// basic emotions from their FACS prototypes (docs/face-facts.md) and four expressions without a
/// name. Same file conventions as the archetypes, without a noise model.
pub fn demo_designs() -> Vec<Archetype> {
    parse_designs(include_str!("../../assets/demo.json"), "assets/demo.json")
        .expect("the shipped demo file is valid (tested)")
}

/// Parses a design file (`{"about", "defaults", "designs": [{name, description, genes}]}`).
pub fn parse_designs(text: &str, file: &str) -> Result<Vec<Archetype>, ArchetypeError> {
    let raw: DesignFile = serde_json::from_str(text).map_err(|source| ArchetypeError::Json {
        file: file.into(),
        source,
    })?;
    build_entries(&raw.defaults, raw.designs, file, "designs")
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DesignFile {
    #[serde(default)]
    #[allow(dead_code)]
    about: Vec<String>,
    defaults: BTreeMap<String, f64>,
    designs: Vec<ArchetypeEntry>,
}

/// Resolves each entry's gene keys over the file's defaults into a checked chromosome.
fn build_entries(
    defaults: &BTreeMap<String, f64>,
    entries: Vec<ArchetypeEntry>,
    file: &str,
    list: &str,
) -> Result<Vec<Archetype>, ArchetypeError> {
    let invalid = |message: String| ArchetypeError::Invalid {
        file: file.into(),
        message,
    };
    if entries.is_empty() {
        return Err(invalid(format!("no {list}")));
    }
    let mut base = [0.0; GENE_COUNT];
    let mut default_touched = [false; GENE_COUNT];
    apply_keys(defaults, &mut base, &mut default_touched, file, "defaults")?;
    let mut archetypes: Vec<Archetype> = Vec::new();
    for entry in entries {
        let place = format!("archetype {:?}", entry.name);
        let name_ok = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        if entry.name.is_empty() || !entry.name.chars().all(name_ok) {
            return Err(invalid(format!("{place}: names use only [A-Za-z0-9_-]")));
        }
        if archetypes.iter().any(|a| a.name == entry.name) {
            return Err(invalid(format!("{place}: the name is used twice")));
        }
        if entry.description.trim().is_empty() {
            return Err(invalid(format!("{place}: needs a description in words")));
        }
        let mut genes = base;
        let mut touched = [false; GENE_COUNT];
        apply_keys(&entry.genes, &mut genes, &mut touched, file, &place)?;
        fill_mirrored_sides(&mut genes, &touched);
        let chromosome = Chromosome::new(genes).map_err(|e| invalid(format!("{place}: {e}")))?;
        archetypes.push(Archetype {
            name: entry.name,
            description: entry.description,
            chromosome,
        });
    }
    Ok(archetypes)
}

#[cfg(test)]
mod tests;
