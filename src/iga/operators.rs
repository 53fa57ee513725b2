//! Selection, crossover and elitism (SPEC §6–7): the parts of breeding that do not mutate.

use crate::genome::{layout, Chromosome, GENE_COUNT};
use rand::Rng;

/// Flat crossover, eq 2: each child gene cᵢ′ = min(c_ai, c_bi) + uᵢ·|c_ai − c_bi|, uᵢ ~ U[0,1];
/// one child per crossover. SPEC §6 decision: where the parents' flags differ the child takes
/// one of them at random (eq 2 would give a non-flag value in between).
pub fn flat_crossover(a: &Chromosome, b: &Chromosome, rng: &mut impl Rng) -> Chromosome {
    let mut child = [0.0; GENE_COUNT];
    for (((c, &x), &y), info) in child.iter_mut().zip(a.genes()).zip(b.genes()).zip(layout()) {
        *c = if info.is_flag && x != y {
            if rng.random_bool(0.5) {
                x
            } else {
                y
            }
        } else {
            let lo = x.min(y);
            let u: f64 = rng.random();
            // Rounding can never leave [lo, max(x, y)] after the clamp.
            (lo + u * (x - y).abs()).clamp(lo, x.max(y))
        };
    }
    Chromosome::new(child).expect("flat crossover stays between two valid parents")
}

/// Roulette selection: the index of one individual, drawn with probability Fᵢ / ΣF.
/// When every fitness is 0 (nobody collected anything) the draw is uniform (SPEC §7).
/// Fitness values are counts (eq 10), never negative; a negative value counts as 0.
pub fn roulette_selection(fitness: &[f64], rng: &mut impl Rng) -> usize {
    assert!(!fitness.is_empty(), "roulette over an empty population");
    let total: f64 = fitness.iter().map(|f| f.max(0.0)).sum();
    if total <= 0.0 {
        return rng.random_range(0..fitness.len());
    }
    let mut x = rng.random::<f64>() * total;
    for (i, f) in fitness.iter().enumerate() {
        let f = f.max(0.0);
        if x < f {
            return i;
        }
        x -= f;
    }
    // Rounding left x a hair above the last slice: the last positive one takes it.
    fitness
        .iter()
        .rposition(|&f| f > 0.0)
        .expect("total > 0 means some fitness is positive")
}

/// Indices of the `count` fittest individuals, fittest first (ties: lower index first).
pub fn fittest(fitness: &[f64], count: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..fitness.len()).collect();
    order.sort_by(|&a, &b| fitness[b].total_cmp(&fitness[a]).then(a.cmp(&b)));
    order.truncate(count);
    order
}

/// Indices of the `count` least fit individuals, least fit first (ties: lower index first).
pub fn least_fit(fitness: &[f64], count: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..fitness.len()).collect();
    order.sort_by(|&a, &b| fitness[a].total_cmp(&fitness[b]).then(a.cmp(&b)));
    order.truncate(count);
    order
}

/// Elitism (SPEC §7) as a decision: pairs (child index, parent index) saying which two
/// lowest-fitness children are replaced by which of the parent generation's two fittest
/// (the least fit child gets the fittest parent).
pub fn elitism_replacements(
    children_fitness: &[f64],
    parents_fitness: &[f64],
) -> Vec<(usize, usize)> {
    least_fit(children_fitness, 2)
        .into_iter()
        .zip(fittest(parents_fitness, 2))
        .collect()
}

/// Elitism applied: the children with their two lowest replaced by the parents' two fittest.
pub fn elitism(
    mut children: Vec<Chromosome>,
    children_fitness: &[f64],
    parents: &[Chromosome],
    parents_fitness: &[f64],
) -> Vec<Chromosome> {
    for (child, parent) in elitism_replacements(children_fitness, parents_fitness) {
        children[child] = parents[parent].clone();
    }
    children
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::seeded;

    #[test]
    fn flat_crossover_stays_between_parents_and_keeps_agreeing_flags() {
        let mut rng = seeded(11);
        for _ in 0..50 {
            let a = Chromosome::random(&mut rng);
            let b = Chromosome::random(&mut rng);
            let c = flat_crossover(&a, &b, &mut rng);
            for (i, info) in layout().iter().enumerate() {
                let (x, y, v) = (a.genes()[i], b.genes()[i], c.genes()[i]);
                if info.is_flag {
                    assert!(v == x || v == y, "gene {} = {v}", info.number);
                } else {
                    assert!(x.min(y) <= v && v <= x.max(y), "gene {}", info.number);
                }
            }
        }
    }

    #[test]
    fn flat_crossover_of_identical_parents_is_a_copy() {
        let mut rng = seeded(12);
        let a = Chromosome::random(&mut rng);
        assert_eq!(flat_crossover(&a, &a, &mut rng), a);
    }

    #[test]
    fn differing_flags_take_each_parent_about_half_the_time() {
        let mut rng = seeded(13);
        let a = Chromosome::neutral();
        let mut b = Chromosome::neutral();
        b.set(13, 1.0).unwrap();
        let ones = (0..2000)
            .filter(|_| flat_crossover(&a, &b, &mut rng).get(13) == 1.0)
            .count();
        // Binomial(2000, ½): sd ≈ 22; 1000 ± 110 is a 5-sd band.
        assert!((890..1110).contains(&ones), "{ones}");
    }

    #[test]
    fn roulette_follows_fitness_and_is_uniform_when_all_zero() {
        let mut rng = seeded(14);
        let fitness = [0.0, 1.0, 3.0];
        let mut hits = [0usize; 3];
        for _ in 0..4000 {
            hits[roulette_selection(&fitness, &mut rng)] += 1;
        }
        assert_eq!(hits[0], 0);
        // Expected 1000 / 3000; sd ≈ 27: allow 5 sd.
        assert!((865..1135).contains(&hits[1]), "{hits:?}");
        let mut hits = [0usize; 4];
        for _ in 0..4000 {
            hits[roulette_selection(&[0.0; 4], &mut rng)] += 1;
        }
        // Expected 1000 each; sd ≈ 27.
        assert!(hits.iter().all(|&h| (865..1135).contains(&h)), "{hits:?}");
    }

    #[test]
    fn fittest_and_least_fit_break_ties_by_index() {
        let f = [2.0, 5.0, 5.0, 1.0, 1.0];
        assert_eq!(fittest(&f, 2), vec![1, 2]);
        assert_eq!(least_fit(&f, 2), vec![3, 4]);
        assert_eq!(fittest(&f, 9).len(), 5);
    }

    #[test]
    fn elitism_keeps_the_parents_best_two() {
        let mut rng = seeded(15);
        let parents: Vec<Chromosome> = (0..4).map(|_| Chromosome::random(&mut rng)).collect();
        let children: Vec<Chromosome> = (0..4).map(|_| Chromosome::random(&mut rng)).collect();
        let pf = [1.0, 9.0, 4.0, 7.0];
        let cf = [3.0, 0.0, 8.0, 2.0];
        assert_eq!(elitism_replacements(&cf, &pf), vec![(1, 1), (3, 3)]);
        let next = elitism(children.clone(), &cf, &parents, &pf);
        assert_eq!(next[0], children[0]);
        assert_eq!(next[1], parents[1]);
        assert_eq!(next[2], children[2]);
        assert_eq!(next[3], parents[3]);
    }
}
