use super::*;
use crate::genome::{gene, PROCESS_OFFSET};
use crate::rng::seeded;
use std::f64::consts::FRAC_1_SQRT_2;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

fn state(sim_i: f64, div: f64) -> PopulationState {
    PopulationState { sim_i, div }
}

#[test]
fn zone_shapes_by_hand() {
    // div = k/2 → angle π/4.
    assert!(close(ZoneShape::Cos.apply(0.2, 0.4), FRAC_1_SQRT_2));
    assert!(close(ZoneShape::Sin.apply(0.2, 0.4), 1.0 - FRAC_1_SQRT_2));
    assert!(close(ZoneShape::Linear.apply(0.2, 0.4), 0.5));
    for shape in [ZoneShape::Cos, ZoneShape::Sin, ZoneShape::Linear] {
        assert!(close(shape.apply(0.0, 0.4), 1.0));
        assert_eq!(shape.apply(0.4, 0.4), 0.0);
        assert_eq!(shape.apply(0.9, 0.4), 0.0);
    }
}

#[test]
fn zone_length_by_hand() {
    let p = ExclusionZones::PAPER;
    // c = 0.6 on [-1, 1]: l₁ = 1.6, l₂ = 0.4; simI = 0.5, s = 2 → d_max = 0.4 + 1.2·0.25 = 0.7.
    assert!(close(
        exclusion_zone_length(0.6, -1.0, 1.0, state(0.5, 0.0), &p),
        0.7
    ));
    // div = k/2 with cos → 0.7·cos(π/4).
    let d = exclusion_zone_length(0.6, -1.0, 1.0, state(0.5, 0.2), &p);
    assert!(close(d, 0.7 * FRAC_1_SQRT_2));
    // div ≥ k → no zone.
    assert_eq!(
        exclusion_zone_length(0.6, -1.0, 1.0, state(0.9, 0.4), &p),
        0.0
    );
    // The paper's Fig 9 example: l₁ = 0.8, l₂ = 0.2 (c = 0.2 on [0, 1]), simI = 1 → d_max = l₁.
    assert!(close(
        exclusion_zone_length(0.2, 0.0, 1.0, state(1.0, 0.0), &p),
        0.8
    ));
    // simI = 0 → d_max = l₂.
    assert!(close(
        exclusion_zone_length(0.2, 0.0, 1.0, state(0.0, 0.0), &p),
        0.2
    ));
}

#[test]
fn sampling_by_hand() {
    // c = 0, d = 0.5 on [-1, 1]: pieces [-1, -0.5] and [0.5, 1], each of length 0.5.
    assert!(close(sample_outside_zone(0.0, 0.5, -1.0, 1.0, 0.25), -0.75));
    assert!(close(sample_outside_zone(0.0, 0.5, -1.0, 1.0, 0.75), 0.75));
    // d = 0 is eq 3.
    for r in [0.0, 0.3, 0.99] {
        assert!(close(
            sample_outside_zone(0.4, 0.0, -1.0, 1.0, r),
            -1.0 + 2.0 * r
        ));
    }
}

#[test]
fn zone_as_long_as_l1_leaves_only_the_far_bound() {
    // c = 0.6 on [-1, 1]: l₁ = 1.6 reaches −1; the near side is all excluded.
    let d = exclusion_zone_length(0.6, -1.0, 1.0, state(1.0, 0.0), &ExclusionZones::PAPER);
    assert!(close(d, 1.6));
    for r in [0.0, 0.5, 0.999] {
        assert_eq!(sample_outside_zone(0.6, d, -1.0, 1.0, r), -1.0);
    }
    assert_eq!(sample_outside_zone(-0.6, 1.6, -1.0, 1.0, 0.3), 1.0);
}

/// Exclusion-zone samples never fall inside the zone and cover both sides in proportion to
/// their length. c = 0.6 on [−1, 1] with d = 0.3 leaves [−1, 0.3] (1.3) and [0.9, 1] (0.1), so a
/// draw lands right with p = 0.1/1.4 ≈ 0.0714. With n = 20 000 the binomial sd of the observed
/// fraction is √(p(1−p)/n) ≈ 0.0018; the bound 0.009 is 5 sd (false failure odds < 1e-6, and
/// the seed is fixed anyway), while a draw ignoring lengths (½ each side) would miss it by 0.43.
#[test]
fn samples_avoid_the_zone_and_split_by_length() {
    let mut rng = seeded(21);
    let n = 20_000;
    let mut right = 0;
    for _ in 0..n {
        let v = sample_outside_zone(0.6, 0.3, -1.0, 1.0, rng.random());
        assert!(!(v > 0.3 && v < 0.9), "{v} inside the zone");
        assert!((-1.0..=1.0).contains(&v));
        if v >= 0.9 {
            right += 1;
        }
    }
    let frac = right as f64 / n as f64;
    assert!((frac - 0.1 / 1.4).abs() < 0.009, "right fraction {frac}");
}

/// The same through the whole operator: every gene of a chromosome mutates (pm = 1), and none
/// lands within its own zone.
#[test]
fn the_operator_respects_every_genes_zone() {
    let mut rng = seeded(22);
    let zones = ExclusionZones::PAPER;
    let st = state(0.55, 0.1);
    for _ in 0..200 {
        let c = Chromosome::random(&mut rng);
        let m = exclusion_zone_mutation(&c, 1.0, &zones, st, &mut rng);
        for (i, info) in layout().iter().enumerate() {
            let (old, new) = (c.genes()[i], m.genes()[i]);
            if info.is_flag {
                assert_eq!(new, 1.0 - old, "flag {} flips when d > 0", info.number);
            } else {
                let d = exclusion_zone_length(old, info.lo, info.up, st, &zones);
                assert!(d > 0.0);
                assert!(
                    (new - old).abs() >= d - 1e-12,
                    "gene {}: {old} → {new}, d {d}",
                    info.number
                );
            }
        }
    }
}

#[test]
fn without_a_zone_flags_draw_fairly() {
    let mut rng = seeded(23);
    let st = state(0.9, 0.5); // div ≥ k: no zone
    let c = Chromosome::neutral();
    let mut ones = 0;
    for _ in 0..100 {
        let m = exclusion_zone_mutation(&c, 1.0, &ExclusionZones::PAPER, st, &mut rng);
        ones += layout()
            .iter()
            .filter(|g| g.is_flag && m.get(g.number) == 1.0)
            .count();
    }
    // 2400 fair draws: expected 1200, sd ≈ 24.5; a flip-always rule would give 2400.
    assert!((1080..1320).contains(&ones), "{ones}");
}

#[test]
fn pm_zero_changes_nothing_and_pm_one_changes_every_real_gene() {
    let mut rng = seeded(24);
    let c = Chromosome::random(&mut rng);
    let ops = [
        MutationOperator::Uniform,
        MutationOperator::ExclusionZones(ExclusionZones::PAPER),
        MutationOperator::SharedPoints,
    ];
    for op in &ops {
        assert_eq!(mutate(op, &c, 0.0, state(0.5, 0.0), &mut rng), c);
        let m = mutate(op, &c, 1.0, state(0.5, 0.0), &mut rng);
        for info in layout().iter().filter(|g| !g.is_flag) {
            assert_ne!(
                m.get(info.number),
                c.get(info.number),
                "{op:?} gene {}",
                info.number
            );
        }
    }
}

#[test]
fn uniform_mutation_hits_about_pm_of_the_genes() {
    let mut rng = seeded(25);
    let c = Chromosome::neutral();
    let mut changed = 0;
    for _ in 0..100 {
        let m = uniform_mutation(&c, 0.2, &mut rng);
        changed += layout()
            .iter()
            .filter(|g| !g.is_flag && m.get(g.number) != 0.0)
            .count();
    }
    // 11 000 real genes at pm = 0.2: expected 2200, sd ≈ 42; ±210 is 5 sd.
    assert!((1990..2410).contains(&changed), "{changed}");
}

#[test]
fn shared_groups_are_table_3() {
    let expected: [(usize, usize); 8] = [
        (1, 6),
        (7, 12),
        (14, 16),
        (17, 19),
        (21, 22),
        (23, 24),
        (25, 30),
        (35, 37),
    ];
    for (g, &(first, last)) in expected.iter().enumerate() {
        let want: Vec<usize> = (first..=last).collect();
        assert_eq!(shared_point_genes(g), want, "{}", SHARED_GROUP_NAMES[g]);
        let want2: Vec<usize> = want.iter().map(|n| n + PROCESS_OFFSET).collect();
        assert_eq!(shared_point_genes(g + 8), want2);
    }
    let grouped: usize = (0..SHARED_GROUPS)
        .map(|g| shared_point_genes(g).len())
        .sum();
    assert_eq!(grouped, 2 * (6 + 6 + 3 + 3 + 2 + 2 + 6 + 3));
    for n in [13, 20, 31, 32, 33, 34, 38, 67, 105, 134] {
        assert_eq!(shared_point_group(n), None, "gene {n}");
    }
}

/// The mutation point r of a mutated real gene, recovered from eq 3.
fn point(c: &Chromosome, number: usize) -> f64 {
    let info = gene(number).unwrap();
    (c.get(number) - info.lo) / (info.up - info.lo)
}

#[test]
fn shared_points_share_r_within_each_group_and_only_there() {
    let mut rng = seeded(26);
    for _ in 0..20 {
        let m = shared_point_mutation(&Chromosome::neutral(), 1.0, &mut rng);
        let mut group_points = Vec::new();
        for g in 0..SHARED_GROUPS {
            let genes = shared_point_genes(g);
            let r = point(&m, genes[0]);
            for &n in &genes {
                assert!((point(&m, n) - r).abs() < 1e-12, "group {g} gene {n}");
            }
            group_points.push(r);
        }
        // Different groups draw different points.
        for (i, a) in group_points.iter().enumerate() {
            for b in &group_points[i + 1..] {
                assert_ne!(a, b);
            }
        }
        // Timing genes each draw their own.
        let timing: Vec<f64> = layout()
            .iter()
            .filter(|g| !g.is_flag && !g.segment.is_expression())
            .map(|g| point(&m, g.number))
            .collect();
        for (i, a) in timing.iter().enumerate() {
            for b in &timing[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }
}

#[test]
fn bad_zone_parameters_are_refused() {
    assert_eq!(
        ExclusionZones::new(-1.0, 0.4, ZoneShape::Cos),
        Err(ZoneParamError::S(-1.0))
    );
    assert_eq!(
        ExclusionZones::new(2.0, 0.0, ZoneShape::Cos),
        Err(ZoneParamError::K(0.0))
    );
    assert!(ExclusionZones::new(2.0, 0.4, ZoneShape::Sin).is_ok());
}
