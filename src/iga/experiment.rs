//! The paper's experiments with simulated users (SPEC §8): settings per figure, repetitions in
//! parallel, and their summaries (means and standard deviations over repetitions, runs above
//! simI thresholds, Table 4).
//!
//! Repetition r of every setting draws from `rng::substream(seed, r)`, so all settings start
//! repetition r from the same random generation 1, and the result does not depend on how many
//! threads ran it (each run is sequential; rayon only distributes whole runs and collects them
//! in order).

use super::evolution::{
    evolve_with_simulated_users, ConfigError, EvolutionConfig, GenerationMetrics,
};
use super::mutation::{ExclusionZones, MutationOperator, ZoneShape};
use super::users::SimulatedUsers;
use rayon::prelude::*;
use std::fmt::Write as _;

/// Experiment names accepted by [`experiment`], in the paper's order.
pub const EXPERIMENT_NAMES: [&str; 4] = ["s-sweep", "k-sweep", "f-sweep", "operators"];

/// Generations reported in Table 4 (and the bar charts of Fig 16/17).
pub const TABLE4_GENERATIONS: [usize; 6] = [5, 10, 20, 30, 40, 50];

/// The paper's Table 4 (mean total saves over 100 runs): uniform, exclusion, shared.
pub const PAPER_TABLE4: [(usize, [f64; 3]); 6] = [
    (5, [158.02, 160.66, 169.11]),
    (10, [188.50, 196.31, 201.11]),
    (20, [209.94, 217.71, 210.49]),
    (30, [211.12, 231.72, 217.70]),
    (40, [209.31, 237.13, 229.24]),
    (50, [233.65, 239.24, 232.43]),
];

/// One line of a figure: a label and the configuration it runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    pub label: String,
    pub config: EvolutionConfig,
}

/// One experiment: which figure it reproduces and its settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Experiment {
    pub name: &'static str,
    /// e.g. "Fig 12".
    pub figure: &'static str,
    /// What varies, for legends and titles.
    pub varies: &'static str,
    pub settings: Vec<Setting>,
}

fn zones(s: f64, k: f64, shape: ZoneShape) -> MutationOperator {
    MutationOperator::ExclusionZones(ExclusionZones { s, k, shape })
}

/// The experiment `name` (one of [`EXPERIMENT_NAMES`]) with every setting built on `base`
/// (N, G, pc, pm, weights; the operator is the experiment's). `None` for an unknown name.
pub fn experiment(name: &str, base: &EvolutionConfig) -> Option<Experiment> {
    let with = |label: String, operator: MutationOperator| {
        let mut config = base.clone();
        config.breeding.operator = operator;
        Setting { label, config }
    };
    let cos = ZoneShape::Cos;
    let (name, figure, varies, settings): (&'static str, _, _, Vec<Setting>) = match name {
        "s-sweep" => (
            "s-sweep",
            "Fig 12",
            "s (exclusion zones, k = 0.4, f = cos)",
            [0.5, 1.0, 2.0, 3.0, 4.0]
                .iter()
                .map(|&s| with(format!("s={s}"), zones(s, 0.4, cos)))
                .collect(),
        ),
        "k-sweep" => (
            "k-sweep",
            "Fig 13",
            "k (exclusion zones, s = 2, f = cos)",
            [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
                .iter()
                .map(|&k| with(format!("k={k}"), zones(2.0, k, cos)))
                .collect(),
        ),
        "f-sweep" => (
            "f-sweep",
            "Fig 14",
            "f (exclusion zones, s = 2, k = 0.4)",
            [ZoneShape::Cos, ZoneShape::Sin, ZoneShape::Linear]
                .iter()
                .map(|&f| with(format!("f={}", f.name()), zones(2.0, 0.4, f)))
                .collect(),
        ),
        "operators" => (
            "operators",
            "Fig 15",
            "mutation operator",
            [
                MutationOperator::Uniform,
                MutationOperator::ExclusionZones(ExclusionZones::PAPER),
                MutationOperator::SharedPoints,
            ]
            .iter()
            .map(|op| with(op.name().to_string(), *op))
            .collect(),
        ),
        _ => return None,
    };
    Some(Experiment {
        name,
        figure,
        varies,
        settings,
    })
}

/// Every repetition of every setting: `runs[setting][rep][generation − 1]`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentRuns {
    pub experiment: Experiment,
    pub runs: Vec<Vec<Vec<GenerationMetrics>>>,
}

/// Runs `reps` repetitions of each setting on the current rayon pool. `on_run_done` is
/// called once per finished run (for progress bars).
pub fn run_experiment(
    experiment: &Experiment,
    users: &SimulatedUsers,
    reps: usize,
    seed: u64,
    on_run_done: &(dyn Fn() + Sync),
) -> Result<ExperimentRuns, ConfigError> {
    for s in &experiment.settings {
        s.config.validate()?;
    }
    let settings = experiment.settings.len();
    let flat: Vec<Vec<GenerationMetrics>> = (0..settings * reps)
        .into_par_iter()
        .map(|k| {
            let (s, rep) = (k / reps, k % reps);
            let mut rng = crate::rng::substream(seed, rep as u64);
            let run = evolve_with_simulated_users(
                &experiment.settings[s].config,
                users,
                &mut rng,
                |_| {},
            );
            on_run_done();
            run
        })
        .collect::<Result<_, _>>()?;
    let mut it = flat.into_iter();
    let runs = (0..settings)
        .map(|_| it.by_ref().take(reps).collect())
        .collect();
    Ok(ExperimentRuns {
        experiment: experiment.clone(),
        runs,
    })
}

/// Mean and standard deviation over repetitions.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct MeanSd {
    pub mean: f64,
    /// Sample standard deviation (n − 1); `None` for a single repetition, where it is
    /// undefined (the CSV leaves the field empty).
    pub sd: Option<f64>,
}

/// Mean and sample standard deviation of `values`.
pub fn mean_sd(values: impl Iterator<Item = f64> + Clone) -> MeanSd {
    let n = values.clone().count();
    if n == 0 {
        return MeanSd::default();
    }
    let mean = values.clone().sum::<f64>() / n as f64;
    let sd = (n > 1)
        .then(|| (values.map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64).sqrt());
    MeanSd { mean, sd }
}

/// The metrics reported per (setting, generation), over repetitions.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SummaryRow {
    pub generation: usize,
    pub mean_f: MeanSd,
    pub max_f: MeanSd,
    pub sim_i: MeanSd,
    pub div: MeanSd,
    pub total_saves: MeanSd,
    pub total_collects: MeanSd,
    /// How many runs have simI > 0.50 / > 0.60 at this generation (Fig 16 / 17).
    pub runs_above_050: usize,
    pub runs_above_060: usize,
}

impl ExperimentRuns {
    /// Generations per run.
    pub fn generations(&self) -> usize {
        self.runs
            .first()
            .and_then(|r| r.first())
            .map_or(0, Vec::len)
    }

    /// `summary()[setting][generation − 1]`.
    pub fn summary(&self) -> Vec<Vec<SummaryRow>> {
        self.runs
            .iter()
            .map(|reps| {
                (0..self.generations())
                    .map(|g| {
                        let col = |f: fn(&GenerationMetrics) -> f64| {
                            mean_sd(reps.iter().map(move |r| f(&r[g])))
                        };
                        SummaryRow {
                            generation: g + 1,
                            mean_f: col(|m| m.mean_f),
                            max_f: col(|m| m.max_f),
                            sim_i: col(|m| m.sim_i),
                            div: col(|m| m.div),
                            total_saves: col(|m| f64::from(m.total_saves)),
                            total_collects: col(|m| f64::from(m.total_collects)),
                            runs_above_050: reps.iter().filter(|r| r[g].sim_i > 0.50).count(),
                            runs_above_060: reps.iter().filter(|r| r[g].sim_i > 0.60).count(),
                        }
                    })
                    .collect()
            })
            .collect()
    }

    /// `NAME.csv`: one row per (setting, generation), each metric's mean over repetitions
    /// followed by its standard deviation.
    pub fn summary_csv(&self) -> String {
        let mut s = String::from(
            "setting,generation,mean_f,mean_f_sd,max_f,max_f_sd,sim_i,sim_i_sd,div,div_sd,\
             total_saves,total_saves_sd,total_collects,total_collects_sd\n",
        );
        for (setting, rows) in self.experiment.settings.iter().zip(self.summary()) {
            for r in rows {
                let _ = write!(s, "{},{}", setting.label, r.generation);
                for m in [
                    r.mean_f,
                    r.max_f,
                    r.sim_i,
                    r.div,
                    r.total_saves,
                    r.total_collects,
                ] {
                    let _ = write!(s, ",{:.6},", m.mean);
                    if let Some(sd) = m.sd {
                        let _ = write!(s, "{sd:.6}");
                    }
                }
                s.push('\n');
            }
        }
        s
    }

    /// Rows of `runs_above.csv` (without header): experiment, generation, setting, runs with
    /// simI > 0.50, runs with simI > 0.60.
    pub fn runs_above_rows(&self) -> String {
        let mut s = String::new();
        let summary = self.summary();
        for g in 0..self.generations() {
            for (setting, rows) in self.experiment.settings.iter().zip(&summary) {
                let r = &rows[g];
                let _ = writeln!(
                    s,
                    "{},{},{},{},{}",
                    self.experiment.name,
                    r.generation,
                    setting.label,
                    r.runs_above_050,
                    r.runs_above_060
                );
            }
        }
        s
    }

    /// Mean total saves per Table 4 generation (those within the run) and setting.
    pub fn table4(&self) -> Vec<(usize, Vec<MeanSd>)> {
        let summary = self.summary();
        TABLE4_GENERATIONS
            .iter()
            .filter(|&&g| g <= self.generations())
            .map(|&g| {
                (
                    g,
                    summary.iter().map(|rows| rows[g - 1].total_saves).collect(),
                )
            })
            .collect()
    }

    /// `table4.csv`: generation, then each setting's mean total saves.
    pub fn table4_csv(&self) -> String {
        let mut s = String::from("generation");
        for setting in &self.experiment.settings {
            let _ = write!(s, ",{}", setting.label);
        }
        s.push('\n');
        for (g, cells) in self.table4() {
            let _ = write!(s, "{g}");
            for c in cells {
                let _ = write!(s, ",{:.2}", c.mean);
            }
            s.push('\n');
        }
        s
    }

    /// Table 4 as a text table, with the paper's values beside ours when this is the
    /// operators experiment.
    pub fn table4_text(&self) -> String {
        let paper = self.experiment.name == "operators";
        let mut s = format!(
            "Mean total saves over {} runs (Table 4){}\n",
            self.runs.first().map_or(0, Vec::len),
            if paper {
                "; paper's value in brackets"
            } else {
                ""
            }
        );
        let _ = write!(s, "{:>10}", "generation");
        for setting in &self.experiment.settings {
            let _ = write!(s, "  {:>18}", setting.label);
        }
        s.push('\n');
        for (g, cells) in self.table4() {
            let _ = write!(s, "{g:>10}");
            let theirs = PAPER_TABLE4.iter().find(|(pg, _)| *pg == g).map(|(_, v)| v);
            for (i, c) in cells.iter().enumerate() {
                match theirs.filter(|_| paper) {
                    Some(v) => {
                        let _ = write!(s, "  {:>18}", format!("{:.2} ({:.2})", c.mean, v[i]));
                    }
                    None => {
                        let _ = write!(s, "  {:>18.2}", c.mean);
                    }
                }
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests;
