//! `DIR/session.json`: a session's fixed settings, written once by `session new`.

use crate::iga::evolution::BreedingConfig;
use crate::iga::mutation::{ExclusionZones, MutationOperator, OperatorNameError};
use crate::timeline::{AnimationSettings, Easing};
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
    /// Operator `kind` with the paper's exclusion-zone parameters (s = 2, k = 0.4, cos; §3.2.1).
    pub fn paper(kind: &str) -> Self {
        let zones = ExclusionZones::PAPER;
        OperatorSettings {
            kind: kind.to_string(),
            s: zones.s,
            k: zones.k,
            f: zones.shape.name().to_string(),
        }
    }

    /// The operator these settings describe, or what is wrong with them.
    pub fn operator(&self) -> Result<MutationOperator, String> {
        MutationOperator::from_name(&self.kind, self.s, self.k, &self.f).map_err(|e| match e {
            OperatorNameError::Name(_) => format!("operator.kind: {e}"),
            OperatorNameError::Shape(_) => format!("operator.f: {e}"),
            OperatorNameError::Zone(e) => e.to_string(),
        })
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

impl SessionRender {
    /// Generations rendered at `width`×`height` with frame cap `frame_cap`, at the default fps,
    /// on the default head.
    pub fn new(width: u32, height: u32, frame_cap: u32) -> Self {
        SessionRender {
            width,
            height,
            frame_cap,
            fps: AnimationSettings::default().fps,
            rig: None,
        }
    }

    /// The timing of every generation's GIFs (moves eased by smoothstep).
    pub fn animation(&self) -> AnimationSettings {
        AnimationSettings {
            frame_cap: self.frame_cap,
            easing: Easing::Smoothstep,
            fps: self.fps,
        }
    }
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
    /// A session of `population_size` individuals bred with the paper's pc and pm (§3.2).
    pub fn new(
        seed: u64,
        population_size: usize,
        operator: OperatorSettings,
        render: SessionRender,
    ) -> Self {
        SessionSettings {
            facevo_session: SESSION_VERSION,
            seed,
            population_size,
            mutation_rate: BreedingConfig::PAPER_MUTATION_RATE,
            crossover_rate: BreedingConfig::PAPER_CROSSOVER_RATE,
            operator,
            render,
        }
    }

    /// Checks every field the session relies on; names the field and value.
    pub fn validate(&self) -> Result<(), String> {
        if self.facevo_session != SESSION_VERSION {
            return Err(format!(
                "facevo_session = {}: this facevo reads version {SESSION_VERSION}",
                self.facevo_session
            ));
        }
        if !crate::iga::evolution::POPULATION_SIZE.contains(&self.population_size) {
            return Err(format!(
                "population_size = {}: expected 3..=1000 (two are carried each generation)",
                self.population_size
            ));
        }
        for (name, v) in [
            ("mutation_rate", self.mutation_rate),
            ("crossover_rate", self.crossover_rate),
        ] {
            if !crate::iga::evolution::PROBABILITY.contains(&v) {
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
        r.animation().validate(true).map_err(|e| {
            format!(
                "render.frame_cap = {}, render.fps = {}: {e}",
                r.frame_cap, r.fps
            )
        })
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
