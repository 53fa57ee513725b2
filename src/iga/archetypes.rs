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

/// How one user departs from its archetype.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseModel {
    /// Standard deviation of the Gaussian noise on each C1/C3 real gene.
    pub expression_sd: f64,
    /// Standard deviation of the Gaussian noise on each C2/C4 real gene.
    pub timing_sd: f64,
    /// Probability that each flag is flipped.
    pub flag_flip: f64,
    /// A user's expression genes are first scaled by an intensity drawn uniformly from
    /// [intensity_min, intensity_max] (some people like it subtle, some exaggerated).
    pub intensity_min: f64,
    pub intensity_max: f64,
    /// When true, genes the decoder ignores for the user's own flags ([`inert_genes`]) are
    /// drawn uniformly, as they would lie in any evolved individual a person saved.
    #[serde(default)]
    pub inert_uniform: bool,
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

fn check_noise(n: &NoiseModel) -> Result<(), String> {
    let sd_ok = |v: f64| v.is_finite() && v >= 0.0;
    if !sd_ok(n.expression_sd) || !sd_ok(n.timing_sd) {
        return Err("noise: standard deviations must be finite and ≥ 0".into());
    }
    if !(0.0..=1.0).contains(&n.flag_flip) {
        return Err(format!(
            "noise: flag_flip = {}: expected a probability in [0, 1]",
            n.flag_flip
        ));
    }
    if !(n.intensity_min.is_finite()
        && n.intensity_min >= 0.0
        && n.intensity_min <= n.intensity_max
        && n.intensity_max.is_finite())
    {
        return Err(format!(
            "noise: intensity range [{}, {}]: expected 0 ≤ min ≤ max",
            n.intensity_min, n.intensity_max
        ));
    }
    Ok(())
}

impl ArchetypeSet {
    /// Reads and checks an archetype file.
    pub fn read_file(path: &Path) -> Result<Self, ArchetypeError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ArchetypeError::Io {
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
        if raw.archetypes.is_empty() {
            return Err(invalid("no archetypes".into()));
        }
        let mut base = [0.0; GENE_COUNT];
        let mut default_touched = [false; GENE_COUNT];
        apply_keys(
            &raw.defaults,
            &mut base,
            &mut default_touched,
            file,
            "defaults",
        )?;
        let mut archetypes: Vec<Archetype> = Vec::new();
        for entry in raw.archetypes {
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
            let chromosome =
                Chromosome::new(genes).map_err(|e| invalid(format!("{place}: {e}")))?;
            archetypes.push(Archetype {
                name: entry.name,
                description: entry.description,
                chromosome,
            });
        }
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

/// A standard normal draw (Box–Muller; `rand` 0.9 has no normal distribution without rand_distr).
fn standard_normal(rng: &mut impl Rng) -> f64 {
    let u1 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Genes that have no effect on the animation of `genes` (SPEC §2–3): the right side of a
/// symmetric pair (it copies the left), the amplitude of a head axis whose flag is 0, and
/// P2-s/P2-m of a part that does not return.
pub fn inert_genes(genes: &[f64; GENE_COUNT]) -> [bool; GENE_COUNT] {
    let mut inert = [false; GENE_COUNT];
    for process in 1..=2 {
        let on = |name: String| genes[index_of(&name)] == 1.0;
        for (flag, pairs) in MIRRORS {
            if on(format!("expr{process}.{flag}")) {
                for (_, right, _) in pairs {
                    inert[index_of(&format!("expr{process}.{right}"))] = true;
                }
            }
        }
        for axis in ["pitch", "yaw", "roll"] {
            if !on(format!("expr{process}.head.{axis}_on")) {
                inert[index_of(&format!("expr{process}.head.{axis}"))] = true;
            }
        }
        for part in crate::genome::Part::ALL {
            let part = part.name();
            if !on(format!("timing{process}.{part}.return")) {
                for short in ["p2_hold", "p2_move"] {
                    inert[index_of(&format!("timing{process}.{part}.{short}"))] = true;
                }
            }
        }
    }
    inert
}

/// One user's chromosome: archetype × intensity (expression genes) + Gaussian noise, clipped
/// to each gene's range; each flag flips with probability `flag_flip`; then, with
/// `inert_uniform`, every gene the user's flags make inert is drawn uniformly from its range.
fn perturb(
    archetype: &[f64; GENE_COUNT],
    noise: &NoiseModel,
    rng: &mut impl Rng,
) -> [f64; GENE_COUNT] {
    let intensity = if noise.intensity_max > noise.intensity_min {
        rng.random_range(noise.intensity_min..=noise.intensity_max)
    } else {
        noise.intensity_min
    };
    let mut genes = *archetype;
    for (g, info) in genes.iter_mut().zip(layout()) {
        if info.is_flag {
            if rng.random_bool(noise.flag_flip) {
                *g = 1.0 - *g;
            }
        } else if info.segment.is_expression() {
            *g = (*g * intensity + noise.expression_sd * standard_normal(rng))
                .clamp(info.lo, info.up);
        } else {
            *g = (*g + noise.timing_sd * standard_normal(rng)).clamp(info.lo, info.up);
        }
    }
    if noise.inert_uniform {
        let inert = inert_genes(&genes);
        for ((g, info), _) in genes
            .iter_mut()
            .zip(layout())
            .zip(inert)
            .filter(|(_, i)| *i)
        {
            *g = crate::genome::random_gene(info, rng);
        }
    }
    genes
}

#[cfg(test)]
mod tests;
