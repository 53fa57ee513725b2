//! How alike two individuals are (eq 4) and how alike a whole population is (eq 5).
//!
//! Similarity is the hot loop of every simulated experiment (each individual against each of
//! the 100 users), so per-gene weights and flag masks are precomputed once and the sum runs
//! branch-free over four fixed lanes: fast, and still the same floating-point order on every
//! machine and thread count.

use crate::genome::{layout, Chromosome, Segment, GENE_COUNT};

/// Per-gene weights wᵢ of eq 4 together with the flag mask the δ operator needs.
#[derive(Clone, Debug, PartialEq)]
pub struct SimilarityWeights {
    weight: [f64; GENE_COUNT],
    /// 1.0 where the gene is a flag (from `genome::layout()`), else 0.0.
    flag: [f64; GENE_COUNT],
}

/// A weight that cannot be used in eq 4.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("similarity weight of gene {gene} is {value}: expected a finite number ≥ 0")]
pub struct WeightError {
    pub gene: usize,
    pub value: f64,
}

impl SimilarityWeights {
    /// SPEC §6 decision: wᵢ = 2 on C1/C3 (target expressions), 4 on C2/C4 (timing). The paper
    /// gives no values; these put random pairs at sim_ab ≈ 0.51, near its "about 0.5" remark.
    pub fn paper() -> Self {
        Self::by_segment(2.0, 4.0).expect("the default weights are valid")
    }

    /// One weight for the expression segments (C1, C3) and one for the timing ones (C2, C4).
    pub fn by_segment(expression: f64, timing: f64) -> Result<Self, WeightError> {
        let mut w = [0.0; GENE_COUNT];
        for (wi, info) in w.iter_mut().zip(layout()) {
            *wi = match info.segment {
                Segment::C1 | Segment::C3 => expression,
                Segment::C2 | Segment::C4 => timing,
            };
        }
        Self::from_weights(w)
    }

    /// Any per-gene weights (gene 1 at index 0).
    pub fn from_weights(weight: [f64; GENE_COUNT]) -> Result<Self, WeightError> {
        if let Some((i, &value)) = weight
            .iter()
            .enumerate()
            .find(|(_, w)| !(w.is_finite() && **w >= 0.0))
        {
            return Err(WeightError { gene: i + 1, value });
        }
        let mut flag = [0.0; GENE_COUNT];
        for (f, info) in flag.iter_mut().zip(layout()) {
            *f = f64::from(u8::from(info.is_flag));
        }
        Ok(SimilarityWeights { weight, flag })
    }

    /// The weight of gene `number` (1-based).
    pub fn weight(&self, number: usize) -> f64 {
        self.weight[number - 1]
    }
}

impl Default for SimilarityWeights {
    fn default() -> Self {
        Self::paper()
    }
}

/// sim_ab of eq 4: Σᵢ δᵢ / (l·(1 + wᵢ·|c_ai − c_bi|)), l = 134; δᵢ = 0 for a flag the two
/// individuals disagree on. 1 for identical individuals, > 0 otherwise.
pub fn raw_similarity(a: &[f64; GENE_COUNT], b: &[f64; GENE_COUNT], w: &SimilarityWeights) -> f64 {
    // Flags hold exactly 0 or 1, so δᵢ = 1 − flagᵢ·|Δᵢ| is exact: 0 on disagreement, 1 otherwise.
    let term = |i: usize| {
        let d = (a[i] - b[i]).abs();
        (1.0 - w.flag[i] * d) / (1.0 + w.weight[i] * d)
    };
    let mut lanes = [0.0f64; 4];
    for base in (0..LANE_GENES).step_by(4) {
        for (l, acc) in lanes.iter_mut().enumerate() {
            *acc += term(base + l);
        }
    }
    let tail = (LANE_GENES..GENE_COUNT).fold(0.0, |acc, i| acc + term(i));
    ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail) / GENE_COUNT as f64
}

/// Genes summed into each of the four lanes (the rest form the tail).
const LANE_GENES: usize = GENE_COUNT / 4 * 4;

/// Preferences of many individuals stored gene-major (`values[i·count + j]` is gene i + 1 of
/// individual j), so one individual's raw similarity to all of them vectorises across them.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneMajor {
    count: usize,
    values: Vec<f64>,
}

impl GeneMajor {
    /// Transposes `rows` (one gene array per individual).
    pub fn new(rows: &[[f64; GENE_COUNT]]) -> Self {
        let count = rows.len();
        let mut values = vec![0.0; GENE_COUNT * count];
        for (j, row) in rows.iter().enumerate() {
            for (i, &v) in row.iter().enumerate() {
                values[i * count + j] = v;
            }
        }
        GeneMajor { count, values }
    }

    /// How many individuals.
    pub fn len(&self) -> usize {
        self.count
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// [`raw_similarity`] of `b` to every stored individual, bit-identical to calling it per
    /// individual (same lanes, same order of additions), written into `out`.
    pub fn raw_similarities(
        &self,
        b: &[f64; GENE_COUNT],
        w: &SimilarityWeights,
        out: &mut Vec<f64>,
    ) {
        let m = self.count;
        // lanes[0..4] as in raw_similarity, lanes[4] the tail.
        let mut lanes: [Vec<f64>; 5] = std::array::from_fn(|_| vec![0.0; m]);
        for (i, &c) in b.iter().enumerate() {
            let lane = if i < LANE_GENES { i % 4 } else { 4 };
            let (wi, fi) = (w.weight[i], w.flag[i]);
            let column = &self.values[i * m..(i + 1) * m];
            for (acc, &a) in lanes[lane].iter_mut().zip(column) {
                let d = (a - c).abs();
                *acc += (1.0 - fi * d) / (1.0 + wi * d);
            }
        }
        out.clear();
        out.extend((0..m).map(|j| {
            ((lanes[0][j] + lanes[1][j]) + (lanes[2][j] + lanes[3][j]) + lanes[4][j])
                / GENE_COUNT as f64
        }));
    }
}

/// The sigmoid of eq 4 that spreads raw similarities (which crowd near 0.5) over (0, 1):
/// 1 / (1 + e^(−10(sim_ab − 0.5))).
pub fn sigmoid_stretch(raw: f64) -> f64 {
    1.0 / (1.0 + (-10.0 * (raw - 0.5)).exp())
}

/// sim(I_a, I_b) of eq 4. Identical individuals score 1/(1+e⁻⁵) ≈ 0.9933, not 1.
pub fn similarity(a: &Chromosome, b: &Chromosome, w: &SimilarityWeights) -> f64 {
    sigmoid_stretch(raw_similarity(a.genes(), b.genes(), w))
}

/// simI of eq 5: the mean of sim over all N(N−1)/2 unordered pairs. A population of fewer
/// than two individuals has no pairs; its simI is defined as 0 (nothing to be alike).
pub fn population_similarity(population: &[Chromosome], w: &SimilarityWeights) -> f64 {
    let n = population.len();
    if n < 2 {
        return 0.0;
    }
    let mut sum = 0.0;
    for (i, a) in population.iter().enumerate() {
        for b in &population[i + 1..] {
            sum += similarity(a, b, w);
        }
    }
    sum * 2.0 / (n * (n - 1)) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::seeded;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn identical_individuals_have_raw_similarity_one() {
        let c = Chromosome::random(&mut seeded(1));
        let w = SimilarityWeights::paper();
        assert!(close(raw_similarity(c.genes(), c.genes(), &w), 1.0));
        let expected = 1.0 / (1.0 + (-5.0f64).exp());
        assert!(close(similarity(&c, &c, &w), expected));
    }

    #[test]
    fn one_real_gene_and_one_flag_by_hand() {
        let w = SimilarityWeights::paper();
        let a = Chromosome::neutral();
        let mut b = Chromosome::neutral();
        // Gene 1 (C1, w = 2) differs by 0.5: term 1/(1 + 2·0.5) = 1/2 instead of 1.
        b.set(1, 0.5).unwrap();
        // Gene 40 (C2, w = 4) differs by 0.25: term 1/(1 + 4·0.25) = 1/2.
        b.set(40, 0.25).unwrap();
        // Gene 13 is a flag; disagreement sets δ = 0: term 0 instead of 1.
        b.set(13, 1.0).unwrap();
        let expected = (131.0 + 0.5 + 0.5 + 0.0) / 134.0;
        assert!(close(raw_similarity(a.genes(), b.genes(), &w), expected));
        assert!(close(
            similarity(&a, &b, &w),
            1.0 / (1.0 + (-10.0 * (expected - 0.5)).exp())
        ));
    }

    #[test]
    fn agreeing_flags_count_fully() {
        let w = SimilarityWeights::paper();
        let mut a = Chromosome::neutral();
        a.set(13, 1.0).unwrap();
        assert!(close(raw_similarity(a.genes(), a.genes(), &w), 1.0));
    }

    #[test]
    fn gene_major_matches_pairwise_bit_for_bit() {
        let w = SimilarityWeights::paper();
        let mut rng = seeded(6);
        let rows: Vec<[f64; GENE_COUNT]> = (0..7)
            .map(|_| *Chromosome::random(&mut rng).genes())
            .collect();
        let b = Chromosome::random(&mut rng);
        let mut out = Vec::new();
        GeneMajor::new(&rows).raw_similarities(b.genes(), &w, &mut out);
        let pairwise: Vec<f64> = rows
            .iter()
            .map(|a| raw_similarity(a, b.genes(), &w))
            .collect();
        assert_eq!(out, pairwise);
    }

    #[test]
    fn weights_come_from_segments() {
        let w = SimilarityWeights::paper();
        assert_eq!((w.weight(1), w.weight(37)), (2.0, 2.0));
        assert_eq!((w.weight(38), w.weight(67)), (4.0, 4.0));
        assert_eq!((w.weight(68), w.weight(104)), (2.0, 2.0));
        assert_eq!((w.weight(105), w.weight(134)), (4.0, 4.0));
        let e = SimilarityWeights::by_segment(2.0, f64::NAN).unwrap_err();
        assert_eq!(e.gene, 38);
    }

    #[test]
    fn random_pairs_sit_near_half() {
        // The SPEC §6 claim behind the default weights.
        let w = SimilarityWeights::paper();
        let mut rng = seeded(3);
        let pop: Vec<Chromosome> = (0..200).map(|_| Chromosome::random(&mut rng)).collect();
        let mean: f64 = pop
            .chunks(2)
            .map(|p| raw_similarity(p[0].genes(), p[1].genes(), &w))
            .sum::<f64>()
            / 100.0;
        assert!((0.49..0.53).contains(&mean), "mean raw similarity {mean}");
    }

    #[test]
    fn population_similarity_is_the_pair_mean() {
        let w = SimilarityWeights::paper();
        let mut rng = seeded(4);
        let pop: Vec<Chromosome> = (0..3).map(|_| Chromosome::random(&mut rng)).collect();
        let pairs = similarity(&pop[0], &pop[1], &w)
            + similarity(&pop[0], &pop[2], &w)
            + similarity(&pop[1], &pop[2], &w);
        assert!(close(population_similarity(&pop, &w), pairs / 3.0));
        let same = vec![pop[0].clone(); 4];
        assert!(close(
            population_similarity(&same, &w),
            similarity(&pop[0], &pop[0], &w)
        ));
        assert_eq!(population_similarity(&pop[..1], &w), 0.0);
    }
}
