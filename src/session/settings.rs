//! `DIR/session.json`: a session's fixed settings, written once by `session new`.

use crate::iga::evolution::BreedingConfig;
use crate::iga::mutation::{ExclusionZones, MutationOperator, ZoneShape};
use serde::{Deserialize, Serialize};

/// Schema version of `session.json`.
pub const SESSION_VERSION: u32 = 1;

/// The mutation operator and its parameters, as stored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OperatorSettings {
    /// `uniform`, `exclusion` or `shared`.
    pub kind: String,
    /// Exclusion zones' s, k and f (`cos`, `sin`, `linear`); ignored by the other operators.
    pub s: f64,
    pub k: f64,
    pub f: String,
}

impl OperatorSettings {
    /// The operator these settings describe, or what is wrong with them.
    pub fn operator(&self) -> Result<MutationOperator, String> {
        match self.kind.as_str() {
            "uniform" => Ok(MutationOperator::Uniform),
            "shared" => Ok(MutationOperator::SharedPoints),
            "exclusion" => {
                let shape = match self.f.as_str() {
                    "cos" => ZoneShape::Cos,
                    "sin" => ZoneShape::Sin,
                    "linear" => ZoneShape::Linear,
                    other => {
                        return Err(format!(
                            "operator.f = {other:?}: expected cos, sin or linear"
                        ))
                    }
                };
                ExclusionZones::new(self.s, self.k, shape)
                    .map(MutationOperator::ExclusionZones)
                    .map_err(|e| e.to_string())
            }
            other => Err(format!(
                "operator.kind = {other:?}: expected uniform, exclusion or shared"
            )),
        }
    }
}

/// How each generation is rendered.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionRender {
    pub width: u32,
    pub height: u32,
    pub frame_cap: u32,
    pub fps: u32,
    /// Rig file (absolute, or relative to the session directory); `None` = the default head.
    pub rig: Option<String>,
}

/// Everything fixed for a session's life.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionSettings {
    pub facevo_session: u32,
    pub seed: u64,
    /// N.
    pub population_size: usize,
    /// pm.
    pub mutation_rate: f64,
    /// pc.
    pub crossover_rate: f64,
    pub operator: OperatorSettings,
    pub render: SessionRender,
}

impl SessionSettings {
    /// Checks every field the session relies on; names the field and value.
    pub fn validate(&self) -> Result<(), String> {
        if self.facevo_session != SESSION_VERSION {
            return Err(format!(
                "facevo_session = {}: this facevo reads version {SESSION_VERSION}",
                self.facevo_session
            ));
        }
        if !(3..=999).contains(&self.population_size) {
            return Err(format!(
                "population_size = {}: expected 3..=999 (two are carried each generation)",
                self.population_size
            ));
        }
        for (name, v) in [
            ("mutation_rate", self.mutation_rate),
            ("crossover_rate", self.crossover_rate),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(format!("{name} = {v}: expected a probability in [0, 1]"));
            }
        }
        self.operator.operator()?;
        let r = &self.render;
        if !(16..=4096).contains(&r.width) || !(16..=4096).contains(&r.height) {
            return Err(format!(
                "render size {}x{}: expected 16..=4096 each",
                r.width, r.height
            ));
        }
        if !(1..=1000).contains(&r.frame_cap) || !(1..=100).contains(&r.fps) {
            return Err(format!(
                "render.frame_cap = {}, render.fps = {}: expected 1..=1000 and 1..=100",
                r.frame_cap, r.fps
            ));
        }
        Ok(())
    }

    /// The breeding configuration of SPEC §7 for this session.
    pub fn breeding(&self) -> BreedingConfig {
        BreedingConfig {
            crossover_rate: self.crossover_rate,
            mutation_rate: self.mutation_rate,
            operator: self.operator.operator().expect("validated on load"),
        }
    }
}
