//! The 134-gene layout of SPEC §2 as one table.
//!
//! Every other module asks this table for a gene's range, flag-ness or name; no gene number is
//! hard-coded elsewhere except through the named constants below.

use std::sync::LazyLock;

/// Genes in a chromosome.
pub const GENE_COUNT: usize = 134;
/// Genes in one target expression (C1, C3).
pub const EXPRESSION_GENES: usize = 37;
/// Genes in one timing segment (C2, C4): five per part.
pub const TIMING_GENES: usize = 30;
/// Offset from process 1's genes (C1, C2) to process 2's (C3, C4).
pub const PROCESS_OFFSET: usize = EXPRESSION_GENES + TIMING_GENES;

/// The four chromosome segments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Segment {
    /// Target expression 1 (genes 1–37).
    C1,
    /// Timing of process 1 (genes 38–67).
    C2,
    /// Target expression 2 (genes 68–104).
    C3,
    /// Timing of process 2 (genes 105–134).
    C4,
}

impl Segment {
    /// 0 for process 1 (C1, C2), 1 for process 2 (C3, C4).
    pub fn process(self) -> usize {
        match self {
            Segment::C1 | Segment::C2 => 0,
            Segment::C3 | Segment::C4 => 1,
        }
    }
    /// True for the target-expression segments C1 and C3.
    pub fn is_expression(self) -> bool {
        matches!(self, Segment::C1 | Segment::C3)
    }
}

/// The six independently timed face parts, in chromosome order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Part {
    BrowL,
    BrowR,
    EyeL,
    EyeR,
    Mouth,
    Head,
}

impl Part {
    /// All parts in chromosome order (the order of the timing genes).
    pub const ALL: [Part; 6] = [
        Part::BrowL,
        Part::BrowR,
        Part::EyeL,
        Part::EyeR,
        Part::Mouth,
        Part::Head,
    ];

    /// The name used in gene names, CLI output and JSON (`brow_l`, …, `head`).
    pub fn name(self) -> &'static str {
        match self {
            Part::BrowL => "brow_l",
            Part::BrowR => "brow_r",
            Part::EyeL => "eye_l",
            Part::EyeR => "eye_r",
            Part::Mouth => "mouth",
            Part::Head => "head",
        }
    }

    /// Position in [`Part::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// One gene's description.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneInfo {
    /// 1-based gene number, as in the paper.
    pub number: usize,
    pub segment: Segment,
    /// The part group in the gene's name: a [`Part`] name, or `brows`/`eyes` for pair flags.
    pub part: &'static str,
    /// Full name, e.g. `expr1.brow_l.x2`, `expr2.mouth.y10`, `timing1.mouth.p1_move`.
    pub name: String,
    /// Lower bound of the range.
    pub lo: f64,
    /// Upper bound of the range.
    pub up: f64,
    /// Flags take exactly 0 or 1.
    pub is_flag: bool,
}

impl GeneInfo {
    /// Whether `v` is a legal value of this gene.
    pub fn accepts(&self, v: f64) -> bool {
        if self.is_flag {
            v == 0.0 || v == 1.0
        } else {
            v.is_finite() && v >= self.lo && v <= self.up
        }
    }

    /// The expected values in words, for error messages: `0 or 1`, `[-1, 1]`.
    pub fn expected(&self) -> String {
        if self.is_flag {
            "0 or 1 (flag)".to_string()
        } else {
            format!("[{}, {}]", self.lo, self.up)
        }
    }
}

/// Gene names within one expression segment (SPEC §2 table), with part and range.
/// `(part, short name, lo, up, is_flag)`.
const EXPRESSION: [(&str, &str, f64, f64, bool); EXPRESSION_GENES] = [
    ("brow_l", "x1", -1.0, 1.0, false),
    ("brow_l", "y1", -1.0, 1.0, false),
    ("brow_l", "x2", -1.0, 1.0, false),
    ("brow_l", "y2", -1.0, 1.0, false),
    ("brow_l", "x3", -1.0, 1.0, false),
    ("brow_l", "y3", -1.0, 1.0, false),
    ("brow_r", "x4", -1.0, 1.0, false),
    ("brow_r", "y4", -1.0, 1.0, false),
    ("brow_r", "x5", -1.0, 1.0, false),
    ("brow_r", "y5", -1.0, 1.0, false),
    ("brow_r", "x6", -1.0, 1.0, false),
    ("brow_r", "y6", -1.0, 1.0, false),
    ("brows", "symmetric", 0.0, 1.0, true),
    ("eye_l", "gaze_v", -1.0, 1.0, false),
    ("eye_l", "gaze_h", -1.0, 1.0, false),
    ("eye_l", "closure", -1.0, 1.0, false),
    ("eye_r", "gaze_v", -1.0, 1.0, false),
    ("eye_r", "gaze_h", -1.0, 1.0, false),
    ("eye_r", "closure", -1.0, 1.0, false),
    ("eyes", "symmetric", 0.0, 1.0, true),
    ("mouth", "x7", -1.0, 1.0, false),
    ("mouth", "y7", -1.0, 1.0, false),
    ("mouth", "x8", -1.0, 1.0, false),
    ("mouth", "y8", -1.0, 1.0, false),
    ("mouth", "x9", -1.0, 1.0, false),
    ("mouth", "y9", -1.0, 1.0, false),
    ("mouth", "x10", -1.0, 1.0, false),
    // Gene 28: the lower lip may drop far (mouth open) but rise only half as far.
    ("mouth", "y10", -1.0, 0.5, false),
    ("mouth", "z9", -1.0, 1.0, false),
    ("mouth", "z10", -1.0, 1.0, false),
    ("mouth", "symmetric", 0.0, 1.0, true),
    ("head", "pitch_on", 0.0, 1.0, true),
    ("head", "yaw_on", 0.0, 1.0, true),
    ("head", "roll_on", 0.0, 1.0, true),
    ("head", "pitch", -1.0, 1.0, false),
    ("head", "yaw", -1.0, 1.0, false),
    ("head", "roll", -1.0, 1.0, false),
];

/// Timing genes of one part, in order (P1-s, P1-m, P2-s, P2-m, return flag).
const TIMING: [(&str, bool); 5] = [
    ("p1_hold", false),
    ("p1_move", false),
    ("p2_hold", false),
    ("p2_move", false),
    ("return", true),
];

static LAYOUT: LazyLock<Vec<GeneInfo>> = LazyLock::new(build_layout);

fn build_layout() -> Vec<GeneInfo> {
    let mut genes = Vec::with_capacity(GENE_COUNT);
    for process in 0..2 {
        let (expr_seg, timing_seg) = if process == 0 {
            (Segment::C1, Segment::C2)
        } else {
            (Segment::C3, Segment::C4)
        };
        for &(part, short, lo, up, is_flag) in &EXPRESSION {
            genes.push(GeneInfo {
                number: genes.len() + 1,
                segment: expr_seg,
                part,
                name: format!("expr{}.{part}.{short}", process + 1),
                lo,
                up,
                is_flag,
            });
        }
        for part in Part::ALL {
            for &(short, is_flag) in &TIMING {
                genes.push(GeneInfo {
                    number: genes.len() + 1,
                    segment: timing_seg,
                    part: part.name(),
                    name: format!("timing{}.{}.{short}", process + 1, part.name()),
                    lo: 0.0,
                    up: 1.0,
                    is_flag,
                });
            }
        }
    }
    genes
}

/// The whole layout, gene 1 first (index = number − 1).
pub fn layout() -> &'static [GeneInfo] {
    &LAYOUT
}

/// The description of gene `number` (1-based); `None` outside 1..=134.
pub fn gene(number: usize) -> Option<&'static GeneInfo> {
    number.checked_sub(1).and_then(|i| LAYOUT.get(i))
}

/// The gene with this full name.
pub fn gene_by_name(name: &str) -> Option<&'static GeneInfo> {
    LAYOUT.iter().find(|g| g.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn there_are_134_genes_numbered_in_order() {
        assert_eq!(layout().len(), GENE_COUNT);
        for (i, g) in layout().iter().enumerate() {
            assert_eq!(g.number, i + 1);
        }
        assert_eq!(gene(0), None);
        assert_eq!(gene(135), None);
    }

    #[test]
    fn flags_are_exactly_the_24_listed() {
        let base = [13, 20, 31, 32, 33, 34, 42, 47, 52, 57, 62, 67];
        let mut expected: Vec<usize> = base.iter().flat_map(|&n| [n, n + 67]).collect();
        expected.sort();
        let flags: Vec<usize> = layout()
            .iter()
            .filter(|g| g.is_flag)
            .map(|g| g.number)
            .collect();
        assert_eq!(flags, expected);
        assert_eq!(flags.len(), 24);
    }

    #[test]
    fn gene_28_is_the_lower_lip_with_its_short_range() {
        for n in [28, 28 + 67] {
            let g = gene(n).unwrap();
            assert!(g.name.ends_with("mouth.y10"), "{}", g.name);
            assert_eq!((g.lo, g.up), (-1.0, 0.5));
        }
        let others = layout()
            .iter()
            .filter(|g| !g.is_flag && (g.lo, g.up) != (-1.0, 1.0) && (g.lo, g.up) != (0.0, 1.0));
        assert_eq!(others.count(), 2);
    }

    #[test]
    fn process_two_mirrors_process_one_at_offset_67() {
        for g in &layout()[..PROCESS_OFFSET] {
            let h = gene(g.number + PROCESS_OFFSET).unwrap();
            assert_eq!(
                (g.lo, g.up, g.is_flag, g.part),
                (h.lo, h.up, h.is_flag, h.part)
            );
            assert_eq!(g.name.replacen('1', "2", 1), h.name);
            assert_eq!(g.segment.process(), 0);
            assert_eq!(h.segment.process(), 1);
        }
        assert_eq!(gene(1).unwrap().segment, Segment::C1);
        assert_eq!(gene(38).unwrap().segment, Segment::C2);
        assert_eq!(gene(68).unwrap().segment, Segment::C3);
        assert_eq!(gene(105).unwrap().segment, Segment::C4);
    }

    #[test]
    fn names_are_unique_and_findable() {
        let mut names: Vec<&str> = layout().iter().map(|g| g.name.as_str()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), GENE_COUNT);
        assert_eq!(gene_by_name("expr1.brow_l.x2").unwrap().number, 3);
        assert_eq!(gene_by_name("expr1.mouth.y10").unwrap().number, 28);
        assert_eq!(gene_by_name("expr1.head.yaw_on").unwrap().number, 33);
        // Mouth is part 4: genes 38 + 5·4 = 58 … 62.
        assert_eq!(gene_by_name("timing1.mouth.p1_move").unwrap().number, 59);
        assert_eq!(gene_by_name("timing2.head.return").unwrap().number, 134);
    }
}
