//! What a participant sees: one card per distinct animation of the generation, over all
//! arms, in an order shuffled per participant and generation. A card's number is its place
//! in that participant's grid, so nothing a page shows or sends names an arm. Arms that hold
//! the same chromosome (all of them in generation 1) share one card: a click on it counts in
//! every arm holding it, which keeps the arms' ratings of a shared population identical.

use super::{arm_err, Study, StudyError, Submission};
use rand::seq::SliceRandom;
use sha2::{Digest, Sha256};

/// One distinct animation of a generation and the (arm, id) pairs that hold it.
#[derive(Clone, Debug, PartialEq)]
pub struct Card {
    pub members: Vec<(String, String)>,
}

/// A participant's grid for one generation: `cards[n - 1]` is card number n.
#[derive(Clone, Debug, PartialEq)]
pub struct CardView {
    pub generation: usize,
    pub cards: Vec<Card>,
}

impl CardView {
    /// Card numbers (1-based) → the (arm, id) pairs they stand for; an unknown number is an
    /// error naming it and the valid range.
    pub fn resolve(&self, numbers: &[usize]) -> Result<Vec<(String, String)>, StudyError> {
        let mut out = Vec::new();
        for &n in numbers {
            let card = n
                .checked_sub(1)
                .and_then(|i| self.cards.get(i))
                .ok_or_else(|| {
                    StudyError::BadCards(format!(
                        "card {n}: expected a card number 1..={} of generation {}",
                        self.cards.len(),
                        self.generation
                    ))
                })?;
            out.extend(card.members.iter().cloned());
        }
        Ok(out)
    }

    /// The card numbers a stored submit collected and saved (each list sorted).
    pub fn numbers_of(&self, s: &Submission) -> (Vec<usize>, Vec<usize>) {
        let has = |card: &Card, save: bool| {
            card.members.iter().any(|(arm, id)| {
                s.arms
                    .iter()
                    .any(|c| &c.arm == arm && if save { &c.save } else { &c.collect }.contains(id))
            })
        };
        let pick = |save| {
            (1..=self.cards.len())
                .filter(|&n| has(&self.cards[n - 1], save))
                .collect()
        };
        (pick(false), pick(true))
    }
}

impl Study {
    /// The distinct animations of generation `g`, in arm order then id order.
    pub fn cards(&self, g: usize) -> Result<Vec<Card>, StudyError> {
        let mut cards: Vec<(crate::genome::Chromosome, Card)> = Vec::new();
        for (arm, session) in self.settings.arms.iter().zip(&self.arms) {
            for ind in session.population(g).map_err(arm_err(arm))? {
                let member = (arm.clone(), ind.id);
                match cards.iter_mut().find(|(c, _)| *c == ind.chromosome) {
                    Some((_, card)) => card.members.push(member),
                    None => cards.push((
                        ind.chromosome,
                        Card {
                            members: vec![member],
                        },
                    )),
                }
            }
        }
        Ok(cards.into_iter().map(|(_, c)| c).collect())
    }

    /// `participant`'s grid of generation `g`: the cards shuffled by a generator seeded from
    /// the study's seed, the participant's name and `g` (the same grid on every visit).
    pub fn card_view(&self, participant: &str, g: usize) -> Result<CardView, StudyError> {
        let mut cards = self.cards(g)?;
        let name: [u8; 32] = Sha256::digest(participant.as_bytes()).into();
        let name_seed = u64::from_le_bytes(name[..8].try_into().expect("8 bytes"));
        let mut rng = crate::rng::substream(self.settings.seed ^ name_seed, g as u64);
        cards.shuffle(&mut rng);
        Ok(CardView {
            generation: g,
            cards,
        })
    }
}
