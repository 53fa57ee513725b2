//! How simulated users depart from their archetype (the noise model of docs/iga.md).

use super::{index_of, MIRRORS};
use crate::genome::{layout, GENE_COUNT};
use rand::Rng;
use serde::Deserialize;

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

pub(super) fn check_noise(n: &NoiseModel) -> Result<(), String> {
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
pub(super) fn perturb(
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
