//! The three mutation operators (SPEC §6): uniform mutation (eq 3), uniform mutation with
//! exclusion zones (eq 8, 9) and uniform mutation with shared mutation points (Table 3).
//! Ranges and flags come only from `genome::layout()`.

use crate::genome::{layout, Chromosome, GeneInfo, GENE_COUNT};
use rand::Rng;
use std::f64::consts::FRAC_PI_2;
use std::sync::LazyLock;

/// Which mutation operator breeding uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MutationOperator {
    /// Eq 3 on every gene.
    Uniform,
    /// Eq 8–9: a zone of length d on each side of the old value is excluded.
    ExclusionZones(ExclusionZones),
    /// Table 3: genes of one face part in C1/C3 share one mutation point r.
    SharedPoints,
}

impl MutationOperator {
    /// Short name used on the command line and in CSV files.
    pub fn name(&self) -> &'static str {
        match self {
            MutationOperator::Uniform => "uniform",
            MutationOperator::ExclusionZones(_) => "exclusion",
            MutationOperator::SharedPoints => "shared",
        }
    }

    /// The operator named `name` (`uniform`, `exclusion` or `shared`; [`Self::NAMES`]); s, k
    /// and the shape f (`cos`, `sin`, `linear`; [`ZoneShape::NAMES`]) matter only for exclusion
    /// zones. The one mapping of names to operators.
    pub fn from_name(name: &str, s: f64, k: f64, f: &str) -> Result<Self, OperatorNameError> {
        match name {
            "uniform" => Ok(MutationOperator::Uniform),
            "shared" => Ok(MutationOperator::SharedPoints),
            "exclusion" => {
                let shape = f.parse().map_err(OperatorNameError::Shape)?;
                Ok(MutationOperator::ExclusionZones(ExclusionZones::new(
                    s, k, shape,
                )?))
            }
            other => Err(OperatorNameError::Name(other.to_string())),
        }
    }

    /// The operator names [`Self::from_name`] takes.
    pub const NAMES: [&'static str; 3] = ["uniform", "exclusion", "shared"];
}

/// A mutation operator that cannot be made from its name and parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OperatorNameError {
    #[error("operator {0:?}: expected uniform, exclusion or shared")]
    Name(String),
    #[error("{0}")]
    Shape(String),
    #[error(transparent)]
    Zone(#[from] ZoneParamError),
}

/// The shape f of eq 9: how d shrinks as div(t) grows toward k.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ZoneShape {
    /// cos(π/(2k)·div).
    Cos,
    /// 1 − sin(π/(2k)·div).
    Sin,
    /// 1 − div/k.
    Linear,
}

impl std::str::FromStr for ZoneShape {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "cos" => Ok(ZoneShape::Cos),
            "sin" => Ok(ZoneShape::Sin),
            "linear" => Ok(ZoneShape::Linear),
            other => Err(format!("shape {other:?}: expected cos, sin or linear")),
        }
    }
}

impl ZoneShape {
    /// The names of eq 9's shapes, as the command line and session files spell them.
    pub const NAMES: [&'static str; 3] = ["cos", "sin", "linear"];

    /// f(div) of eq 9, for div in [0, k]; 0 from div = k on (no zone, eq 8's rule).
    pub fn apply(self, div: f64, k: f64) -> f64 {
        if div >= k {
            return 0.0;
        }
        let angle = FRAC_PI_2 / k * div;
        match self {
            ZoneShape::Cos => angle.cos(),
            ZoneShape::Sin => 1.0 - angle.sin(),
            ZoneShape::Linear => 1.0 - div / k,
        }
    }

    /// `cos`, `sin` or `linear`.
    pub fn name(self) -> &'static str {
        match self {
            ZoneShape::Cos => "cos",
            ZoneShape::Sin => "sin",
            ZoneShape::Linear => "linear",
        }
    }
}

/// Parameters of eq 8–9. The paper settles on s = 2, k = 0.4, f = cos ([`ExclusionZones::PAPER`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExclusionZones {
    /// Exponent on simI in d_max: smaller s, longer zones.
    pub s: f64,
    /// div threshold: from div ≥ k on there is no zone.
    pub k: f64,
    pub shape: ZoneShape,
}

/// Exclusion-zone parameters that eq 8–9 cannot use.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ZoneParamError {
    #[error("exclusion-zone s = {0}: expected a finite number ≥ 0")]
    S(f64),
    #[error("exclusion-zone k = {0}: expected a finite number > 0")]
    K(f64),
}

impl ExclusionZones {
    /// The paper's final choice (its §3.2.1).
    pub const PAPER: ExclusionZones = ExclusionZones {
        s: 2.0,
        k: 0.4,
        shape: ZoneShape::Cos,
    };

    /// Validated parameters.
    pub fn new(s: f64, k: f64, shape: ZoneShape) -> Result<Self, ZoneParamError> {
        if !(s.is_finite() && s >= 0.0) {
            return Err(ZoneParamError::S(s));
        }
        if !(k.is_finite() && k > 0.0) {
            return Err(ZoneParamError::K(k));
        }
        Ok(ExclusionZones { s, k, shape })
    }
}

/// What the exclusion-zone operator knows of the generation being bred from.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PopulationState {
    /// simI(t), eq 5.
    pub sim_i: f64,
    /// div(t), eq 7.
    pub div: f64,
}

/// d of eq 8 for a gene of value `c` on [lo, up]: d = d_max·f(div), d_max = l₂ + (l₁ − l₂)·simI^s,
/// l₁/l₂ the longer/shorter distance from c to a bound; 0 when div ≥ k.
pub fn exclusion_zone_length(
    c: f64,
    lo: f64,
    up: f64,
    state: PopulationState,
    p: &ExclusionZones,
) -> f64 {
    let shape = p.shape.apply(state.div, p.k);
    if shape <= 0.0 {
        return 0.0;
    }
    let (l1, l2) = ((up - c).max(c - lo), (up - c).min(c - lo));
    let d_max = l2 + (l1 - l2) * state.sim_i.powf(p.s);
    d_max * shape
}

/// A draw uniform on [lo, c − d] ∪ [c + d, up] (eq 8's new value), each piece clipped to the
/// range and chosen in proportion to its length; `r` in [0, 1) is the mutation point. When
/// both pieces are empty (d = l₁: only the far bound is left) the far bound is returned.
/// With d = 0 this is exactly eq 3's lo + (up − lo)·r.
pub fn sample_outside_zone(c: f64, d: f64, lo: f64, up: f64, r: f64) -> f64 {
    let left = (c - d - lo).max(0.0);
    let right = (up - c - d).max(0.0);
    let total = left + right;
    if total <= 0.0 {
        return if c - lo >= up - c { lo } else { up };
    }
    let x = r * total;
    let v = if x < left { lo + x } else { c + d + (x - left) };
    v.clamp(lo, up)
}

/// Eq 3 for one gene: lo + (up − lo)·r; a flag draws 0 or 1 (r < ½ gives 0).
pub fn uniform_gene(info: &GeneInfo, r: f64) -> f64 {
    if info.is_flag {
        f64::from(u8::from(r >= 0.5))
    } else {
        (info.lo + (info.up - info.lo) * r).clamp(info.lo, info.up)
    }
}

/// Uniform mutation, eq 3: each gene mutates with probability `pm` to a uniform draw from its
/// range (flags to a fair 0/1).
pub fn uniform_mutation(c: &Chromosome, pm: f64, rng: &mut impl Rng) -> Chromosome {
    let mut genes = *c.genes();
    for (g, info) in genes.iter_mut().zip(layout()) {
        if rng.random_bool(pm) {
            *g = uniform_gene(info, rng.random());
        }
    }
    Chromosome::new(genes).expect("eq 3 draws inside each gene's range")
}

/// Uniform mutation with exclusion zones, eq 8–9: a mutating gene moves at least d away from
/// its old value. SPEC §6 decision: a mutating flag flips when d > 0 (the only value outside a
/// zone around it), else it draws fairly as in eq 3.
pub fn exclusion_zone_mutation(
    c: &Chromosome,
    pm: f64,
    zones: &ExclusionZones,
    state: PopulationState,
    rng: &mut impl Rng,
) -> Chromosome {
    let mut genes = *c.genes();
    for (g, info) in genes.iter_mut().zip(layout()) {
        if !rng.random_bool(pm) {
            continue;
        }
        let d = exclusion_zone_length(*g, info.lo, info.up, state, zones);
        let r: f64 = rng.random();
        *g = if info.is_flag {
            if d > 0.0 {
                1.0 - *g
            } else {
                uniform_gene(info, r)
            }
        } else {
            sample_outside_zone(*g, d, info.lo, info.up, r)
        };
    }
    Chromosome::new(genes).expect("exclusion-zone draws stay inside each gene's range")
}

/// The face-part groups of Table 3 within one target expression, in order.
pub const SHARED_GROUP_NAMES: [&str; 8] = [
    "brow_l",
    "brow_r",
    "eye_l",
    "eye_r",
    "mouth_corner_l",
    "mouth_corner_r",
    "mouth_mid",
    "head",
];

/// Groups over both target expressions: group g of expression 2 is g + 8.
pub const SHARED_GROUPS: usize = 2 * SHARED_GROUP_NAMES.len();

static GROUP_OF_GENE: LazyLock<[Option<usize>; GENE_COUNT]> = LazyLock::new(|| {
    let mut groups = [None; GENE_COUNT];
    for (slot, info) in groups.iter_mut().zip(layout()) {
        *slot = group_from_layout(info);
    }
    groups
});

/// Table 3's group of a gene, derived from its layout entry: non-flag genes of C1/C3, grouped
/// by part, with the mouth split by key point (7 left corner, 8 right corner, 9–10 lip mids).
fn group_from_layout(info: &GeneInfo) -> Option<usize> {
    if info.is_flag || !info.segment.is_expression() {
        return None;
    }
    let short = info.name.rsplit('.').next().unwrap_or("");
    let name = match info.part {
        "mouth" if short.ends_with('7') => "mouth_corner_l",
        "mouth" if short.ends_with('8') => "mouth_corner_r",
        "mouth" => "mouth_mid",
        part => part,
    };
    let within = SHARED_GROUP_NAMES.iter().position(|&n| n == name)?;
    Some(within + SHARED_GROUP_NAMES.len() * info.segment.process())
}

/// The shared-point group of gene `number` (1-based), `None` for flags and C2/C4 genes.
/// Groups 0–7 are [`SHARED_GROUP_NAMES`] of expression 1, 8–15 the same of expression 2.
pub fn shared_point_group(number: usize) -> Option<usize> {
    number
        .checked_sub(1)
        .and_then(|i| GROUP_OF_GENE.get(i).copied().flatten())
}

/// The 1-based gene numbers in each shared-point group (Table 3).
pub fn shared_point_genes(group: usize) -> Vec<usize> {
    (1..=GENE_COUNT)
        .filter(|&n| shared_point_group(n) == Some(group))
        .collect()
}

/// Uniform mutation with shared mutation points (Table 3): each gene still mutates with
/// probability `pm` by eq 3, but all mutating genes of one group share one r per individual.
/// Flags and C2/C4 genes draw their own r as in eq 3.
pub fn shared_point_mutation(c: &Chromosome, pm: f64, rng: &mut impl Rng) -> Chromosome {
    let shared: [f64; SHARED_GROUPS] = std::array::from_fn(|_| rng.random());
    let mut genes = *c.genes();
    for ((g, info), group) in genes.iter_mut().zip(layout()).zip(GROUP_OF_GENE.iter()) {
        if !rng.random_bool(pm) {
            continue;
        }
        let r = match group {
            Some(k) => shared[*k],
            None => rng.random(),
        };
        *g = uniform_gene(info, r);
    }
    Chromosome::new(genes).expect("eq 3 draws inside each gene's range")
}

/// Applies `operator` to one child.
pub fn mutate(
    operator: &MutationOperator,
    c: &Chromosome,
    pm: f64,
    state: PopulationState,
    rng: &mut impl Rng,
) -> Chromosome {
    match operator {
        MutationOperator::Uniform => uniform_mutation(c, pm, rng),
        MutationOperator::ExclusionZones(z) => exclusion_zone_mutation(c, pm, z, state, rng),
        MutationOperator::SharedPoints => shared_point_mutation(c, pm, rng),
    }
}

#[cfg(test)]
mod tests;
