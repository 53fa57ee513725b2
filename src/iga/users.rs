//! Simulated users (eq 11, 12) and fitness (eq 10).
//!
//! A simulated user is one preferred chromosome U_j: it collects an individual whose similarity
//! to U_j passes thc and saves one that passes thv, both thresholds rising with the population's
//! simI (people do not keep two near-copies). Any population file can serve as users
//! ([`SimulatedUsers::from_individuals`], e.g. a person's saved library); the default 100 come
//! from designed archetypes ([`super::archetypes`]).

use super::similarity::{raw_threshold, sigmoid_stretch, GeneMajor, SimilarityWeights};
use crate::genome::{Chromosome, GENE_COUNT};
use crate::population::Individual;

/// The collect and save thresholds of one generation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    /// thc: collect when sim > thc.
    pub collect: f64,
    /// thv: save when sim > thv.
    pub save: f64,
}

/// Eq 12: thc = 0.45 + (simI − 0.45)³, thv = 0.55 + (simI − 0.45)² when simI > 0.45, else
/// 0.45 and 0.55. thv > thc for every simI ≤ 1, so saving implies collecting.
pub fn thresholds(sim_i: f64) -> Thresholds {
    let x = (sim_i - 0.45).max(0.0);
    Thresholds {
        collect: 0.45 + x * x * x,
        save: 0.55 + x * x,
    }
}

/// How many users collected and saved one individual (c(U, I) and v(U, I) of eq 11).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Votes {
    pub collects: u32,
    pub saves: u32,
}

/// Eq 10: F(I) = c(U, I) + 2·v(U, I).
pub fn fitness(votes: Votes) -> f64 {
    f64::from(votes.collects) + 2.0 * f64::from(votes.saves)
}

/// Eq 11 on raw similarities: the same counts as [`count_votes`] on their sigmoids (the
/// sigmoid is increasing, so sim > th ⟺ sim_ab > [`raw_threshold`](th)), without one
/// exponential per user. The evolution loop uses this.
pub fn count_votes_raw(raw_similarities: &[f64], th: Thresholds) -> Votes {
    let (collect, save) = (raw_threshold(th.collect), raw_threshold(th.save));
    let mut v = Votes::default();
    for &s in raw_similarities {
        v.collects += u32::from(s > collect);
        v.saves += u32::from(s > save);
    }
    v
}

/// Eq 11: from each user's sim(U_j, I), the number of users with sim > thc (collect) and with
/// sim > thv (save).
pub fn count_votes(similarities: &[f64], th: Thresholds) -> Votes {
    let mut v = Votes::default();
    for &s in similarities {
        v.collects += u32::from(s > th.collect);
        v.saves += u32::from(s > th.save);
    }
    v
}

/// A set of simulated users could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UsersError {
    #[error("no users: a users file needs at least one individual")]
    Empty,
}

/// The preferred chromosomes of M simulated users.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulatedUsers {
    ids: Vec<String>,
    /// Gene-major, for the similarity hot loop (each individual against every user).
    preferences: GeneMajor,
}

impl SimulatedUsers {
    /// Users whose preferences are these individuals (any population file; sessions pass a
    /// person's saved library here).
    pub fn from_individuals(individuals: &[Individual]) -> Result<Self, UsersError> {
        if individuals.is_empty() {
            return Err(UsersError::Empty);
        }
        Ok(SimulatedUsers {
            ids: individuals.iter().map(|i| i.id.clone()).collect(),
            preferences: GeneMajor::new(
                &individuals
                    .iter()
                    .map(|i| *i.chromosome.genes())
                    .collect::<Vec<[f64; GENE_COUNT]>>(),
            ),
        })
    }

    /// M, the number of users.
    pub fn len(&self) -> usize {
        self.preferences.len()
    }

    /// Never true: construction refuses an empty set.
    pub fn is_empty(&self) -> bool {
        self.preferences.is_empty()
    }

    /// The users' ids, in order.
    pub fn ids(&self) -> &[String] {
        &self.ids
    }

    /// sim(U_j, I) of eq 4 for every user j, written into `out` (cleared first) so a caller
    /// can reuse one buffer.
    pub fn similarities_into(
        &self,
        individual: &Chromosome,
        w: &SimilarityWeights,
        out: &mut Vec<f64>,
    ) {
        self.raw_similarities_into(individual, w, out);
        for s in out.iter_mut() {
            *s = sigmoid_stretch(*s);
        }
    }

    /// sim_ab of eq 4 (before the sigmoid) for every user j, into `out` (cleared first).
    pub fn raw_similarities_into(
        &self,
        individual: &Chromosome,
        w: &SimilarityWeights,
        out: &mut Vec<f64>,
    ) {
        self.preferences
            .raw_similarities(individual.genes(), w, out);
    }

    /// sim(U_j, I) for every user j.
    pub fn similarities(&self, individual: &Chromosome, w: &SimilarityWeights) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.len());
        self.similarities_into(individual, w, &mut out);
        out
    }
}

/// Users from individuals people saved (the `users --from SESSION_DIR` hook): each
/// saved individual becomes one simulated user with the same chromosome, renamed
/// `user-001-<saved id>` (cut to the 64-character id limit) so a users file stays unique.
pub fn users_from_saved(saved: &[Individual]) -> Vec<Individual> {
    saved
        .iter()
        .enumerate()
        .map(|(j, ind)| {
            let mut id = format!("user-{:03}-{}", j + 1, ind.id);
            id.truncate(64);
            Individual::new(id, ind.chromosome.clone())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn thresholds_by_hand() {
        assert_eq!(
            thresholds(0.30),
            Thresholds {
                collect: 0.45,
                save: 0.55
            }
        );
        assert_eq!(
            thresholds(0.45),
            Thresholds {
                collect: 0.45,
                save: 0.55
            }
        );
        // simI = 0.65 → x = 0.2: thc = 0.45 + 0.008, thv = 0.55 + 0.04.
        let t = thresholds(0.65);
        assert!(close(t.collect, 0.458));
        assert!(close(t.save, 0.59));
        // Saving implies collecting over the whole range.
        for i in 0..=100 {
            let t = thresholds(f64::from(i) / 100.0);
            assert!(t.save > t.collect);
        }
    }

    #[test]
    fn votes_and_fitness_by_hand() {
        let th = Thresholds {
            collect: 0.45,
            save: 0.55,
        };
        // 0.45 is not above thc; 0.55 collects but does not save.
        let v = count_votes(&[0.2, 0.45, 0.46, 0.55, 0.56, 0.9], th);
        assert_eq!(
            v,
            Votes {
                collects: 4,
                saves: 2
            }
        );
        assert_eq!(fitness(v), 8.0);
        assert_eq!(fitness(Votes::default()), 0.0);
    }

    #[test]
    fn similarities_to_users_are_eq_4() {
        let mut rng = crate::rng::seeded(6);
        let us: Vec<Individual> = (0..5)
            .map(|i| Individual::new(format!("u{i}"), Chromosome::random(&mut rng)))
            .collect();
        let c = Chromosome::random(&mut rng);
        let w = SimilarityWeights::paper();
        let users = SimulatedUsers::from_individuals(&us).unwrap();
        let want: Vec<f64> = us
            .iter()
            .map(|u| crate::iga::similarity::similarity(&u.chromosome, &c, &w))
            .collect();
        assert_eq!(users.similarities(&c, &w), want);
        assert_eq!(users.ids()[4], "u4");
    }

    #[test]
    fn saved_individuals_become_users_with_unique_ids() {
        let c = Chromosome::random(&mut crate::rng::seeded(7));
        let long = "x".repeat(64);
        let saved = [
            Individual::new("g003-02", c.clone()),
            Individual::new(long, c.clone()),
        ];
        let users = users_from_saved(&saved);
        assert_eq!(users[0].id, "user-001-g003-02");
        assert_eq!(users[1].id.len(), 64);
        assert!(users
            .iter()
            .all(|u| u.chromosome == c && crate::population::validate_id(&u.id).is_ok()));
    }

    #[test]
    fn raw_votes_equal_sigmoid_votes() {
        let mut rng = crate::rng::seeded(8);
        let us: Vec<Individual> = (0..200)
            .map(|i| Individual::new(format!("u{i}"), Chromosome::random(&mut rng)))
            .collect();
        let users = SimulatedUsers::from_individuals(&us).unwrap();
        let w = SimilarityWeights::paper();
        let mut raw = Vec::new();
        for _ in 0..20 {
            let c = Chromosome::random(&mut rng);
            users.raw_similarities_into(&c, &w, &mut raw);
            let sims = users.similarities(&c, &w);
            for sim_i in [0.3, 0.5, 0.7] {
                let th = thresholds(sim_i);
                assert_eq!(count_votes_raw(&raw, th), count_votes(&sims, th));
            }
        }
    }

    #[test]
    fn a_user_identical_to_the_individual_saves_it() {
        let c = Chromosome::random(&mut crate::rng::seeded(5));
        let users = SimulatedUsers::from_individuals(&[Individual::new("u1", c.clone())]).unwrap();
        let w = SimilarityWeights::paper();
        let sims = users.similarities(&c, &w);
        assert_eq!(sims.len(), 1);
        let v = count_votes(&sims, thresholds(0.9));
        assert_eq!(
            v,
            Votes {
                collects: 1,
                saves: 1
            }
        );
        assert_eq!(
            SimulatedUsers::from_individuals(&[]),
            Err(UsersError::Empty)
        );
    }
}
