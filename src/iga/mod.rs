//! The interactive genetic algorithm (SPEC §6–8): operators, similarity, diversity, users,
//! the evolution loop and the paper's experiments with simulated users.
//!
//! Every formula is one small function named after the paper's term, citing its equation.
//! Randomness always comes in through an explicit generator (`crate::rng`).

pub mod archetypes;
pub mod diversity;
pub mod evolution;
pub mod experiment;
pub mod mutation;
pub mod operators;
pub mod plots;
pub mod similarity;
pub mod users;
