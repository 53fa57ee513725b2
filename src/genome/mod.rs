//! The chromosome (SPEC §2): 134 real genes, their layout, and typed views of them.
//!
//! [`Chromosome`] is the raw, validated gene vector. [`Chromosome::decode`] gives the typed
//! view — two [`TargetExpression`]s and two [`Timing`]s — which keeps every raw gene (so
//! `encode(decode(c)) == c`) and applies the symmetry and head-flag decisions only in its
//! `effective_*` accessors.

mod expression;
mod layout;

pub use expression::{EyeTarget, HeadTarget, KeyPointDeltas, TargetExpression, KEY_POINTS};
pub use layout::{
    gene, gene_by_name, layout, GeneInfo, Part, Segment, EXPRESSION_GENES, GENE_COUNT,
    PROCESS_OFFSET, TIMING_GENES,
};

use rand::Rng;

/// A gene value that is outside its range (or not a number).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("gene {number} ({name}) = {value}: expected {expected}")]
pub struct GeneError {
    pub number: usize,
    pub name: String,
    pub value: f64,
    pub expected: String,
}

/// A validated 134-gene chromosome: every gene is in its range, every flag is 0 or 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Chromosome([f64; GENE_COUNT]);

impl Chromosome {
    /// Validates `genes` against the layout; reports the first bad gene.
    pub fn new(genes: [f64; GENE_COUNT]) -> Result<Self, GeneError> {
        match Self::check(&genes).into_iter().next() {
            Some(e) => Err(e),
            None => Ok(Chromosome(genes)),
        }
    }

    /// Every gene of `genes` that is out of range, in gene order.
    pub fn check(genes: &[f64; GENE_COUNT]) -> Vec<GeneError> {
        layout()
            .iter()
            .zip(genes)
            .filter(|(info, &v)| !info.accepts(v))
            .map(|(info, &v)| GeneError {
                number: info.number,
                name: info.name.clone(),
                value: v,
                expected: info.expected(),
            })
            .collect()
    }

    /// The all-zero chromosome: neutral face throughout, zero-length animation (one frame).
    pub fn neutral() -> Self {
        Chromosome([0.0; GENE_COUNT])
    }

    /// A random individual (SPEC §7, generation 1): each gene uniform on its range, flags fair.
    pub fn random(rng: &mut impl Rng) -> Self {
        let mut genes = [0.0; GENE_COUNT];
        for (g, info) in genes.iter_mut().zip(layout()) {
            *g = random_gene(info, rng);
        }
        Chromosome(genes)
    }

    /// The raw genes, gene 1 at index 0.
    pub fn genes(&self) -> &[f64; GENE_COUNT] {
        &self.0
    }

    /// Gene `number` (1-based). Panics outside 1..=134, which is a programming error.
    pub fn get(&self, number: usize) -> f64 {
        self.0[number - 1]
    }

    /// Replaces gene `number` (1-based) if the value is legal for it.
    pub fn set(&mut self, number: usize, value: f64) -> Result<(), GeneError> {
        let info = gene(number).expect("gene number in 1..=134");
        if !info.accepts(value) {
            return Err(GeneError {
                number,
                name: info.name.clone(),
                value,
                expected: info.expected(),
            });
        }
        self.0[number - 1] = value;
        Ok(())
    }

    /// The typed view of both processes.
    pub fn decode(&self) -> Decoded {
        let process = |k: usize| {
            let base = k * PROCESS_OFFSET;
            let expr = TargetExpression::from_genes(&self.0[base..base + EXPRESSION_GENES]);
            let t = &self.0[base + EXPRESSION_GENES..base + PROCESS_OFFSET];
            (expr, Timing::from_genes(t))
        };
        let (e1, t1) = process(0);
        let (e2, t2) = process(1);
        Decoded {
            expressions: [e1, e2],
            timings: [t1, t2],
        }
    }
}

/// A uniform draw from one gene's range (a fair coin for a flag): SPEC eq 3's `lo + (up−lo)·r`.
pub fn random_gene(info: &GeneInfo, rng: &mut impl Rng) -> f64 {
    if info.is_flag {
        f64::from(u8::from(rng.random_bool(0.5)))
    } else {
        info.lo + (info.up - info.lo) * rng.random::<f64>()
    }
}

/// Typed view of a chromosome: `expressions[k]`, `timings[k]` for process k+1.
#[derive(Clone, Debug, PartialEq)]
pub struct Decoded {
    pub expressions: [TargetExpression; 2],
    pub timings: [Timing; 2],
}

impl Decoded {
    /// Back to the raw genes. Exact inverse of [`Chromosome::decode`].
    pub fn encode(&self) -> Chromosome {
        let mut genes = [0.0; GENE_COUNT];
        for k in 0..2 {
            let base = k * PROCESS_OFFSET;
            self.expressions[k].write_genes(&mut genes[base..base + EXPRESSION_GENES]);
            self.timings[k].write_genes(&mut genes[base + EXPRESSION_GENES..base + PROCESS_OFFSET]);
        }
        Chromosome(genes)
    }
}

/// Timing genes of one part in one process (SPEC §3), as fractions of the frame cap.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PartTiming {
    /// P1-s: hold the current state before moving.
    pub p1_hold: f64,
    /// P1-m: move to the target expression.
    pub p1_move: f64,
    /// P2-s: hold the target before returning (used only when `returns`).
    pub p2_hold: f64,
    /// P2-m: move back to neutral (used only when `returns`).
    pub p2_move: f64,
    /// The return bit.
    pub returns: bool,
}

/// Timing of the six parts for one process (segment C2 or C4).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Timing {
    /// Indexed by [`Part::index`].
    pub parts: [PartTiming; 6],
}

impl Timing {
    fn from_genes(g: &[f64]) -> Self {
        let mut parts = [PartTiming::default(); 6];
        for (p, t) in parts.iter_mut().enumerate() {
            let s = &g[5 * p..5 * p + 5];
            *t = PartTiming {
                p1_hold: s[0],
                p1_move: s[1],
                p2_hold: s[2],
                p2_move: s[3],
                returns: s[4] == 1.0,
            };
        }
        Timing { parts }
    }

    fn write_genes(&self, g: &mut [f64]) {
        for (p, t) in self.parts.iter().enumerate() {
            let flag = f64::from(u8::from(t.returns));
            g[5 * p..5 * p + 5]
                .copy_from_slice(&[t.p1_hold, t.p1_move, t.p2_hold, t.p2_move, flag]);
        }
    }

    /// The timing of one part.
    pub fn part(&self, part: Part) -> &PartTiming {
        &self.parts[part.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn arb_chromosome() -> impl Strategy<Value = Chromosome> {
        any::<u64>().prop_map(|seed| Chromosome::random(&mut crate::rng::seeded(seed)))
    }

    proptest! {
        #[test]
        fn decode_encode_round_trips(c in arb_chromosome()) {
            prop_assert_eq!(c.decode().encode(), c);
        }

        #[test]
        fn random_individuals_are_valid(c in arb_chromosome()) {
            prop_assert!(Chromosome::check(c.genes()).is_empty());
        }
    }

    #[test]
    fn random_is_reproducible_from_its_seed() {
        let a = Chromosome::random(&mut crate::rng::seeded(7));
        let b = Chromosome::random(&mut crate::rng::seeded(7));
        let c = Chromosome::random(&mut crate::rng::seeded(8));
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn new_rejects_out_of_range_and_bad_flags() {
        let mut g = [0.0; GENE_COUNT];
        g[27] = 0.75; // gene 28 tops out at 0.5
        let e = Chromosome::new(g).unwrap_err();
        assert_eq!((e.number, e.name.as_str()), (28, "expr1.mouth.y10"));
        g[27] = 0.0;
        g[12] = 0.5; // gene 13 is a flag
        assert_eq!(Chromosome::new(g).unwrap_err().number, 13);
        g[12] = f64::NAN;
        assert_eq!(Chromosome::new(g).unwrap_err().number, 13);
    }

    #[test]
    fn timing_genes_land_on_their_parts() {
        let mut c = Chromosome::neutral();
        c.set(59, 0.3).unwrap(); // timing1.mouth.p1_move
        c.set(62, 1.0).unwrap(); // timing1.mouth.return
        c.set(134, 1.0).unwrap(); // timing2.head.return
        let d = c.decode();
        assert_eq!(d.timings[0].part(Part::Mouth).p1_move, 0.3);
        assert!(d.timings[0].part(Part::Mouth).returns);
        assert!(d.timings[1].part(Part::Head).returns);
        assert!(!d.timings[0].part(Part::Head).returns);
    }
}
