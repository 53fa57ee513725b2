//! `facevo evolve`: one evolution with simulated users, every generation written out.

use anyhow::Context;
use facevo::iga::evolution::{evolve_with_simulated_users, BreedingConfig, EvolutionConfig};
use facevo::iga::mutation::{ExclusionZones, MutationOperator, ZoneShape};
use facevo::iga::similarity::SimilarityWeights;
use facevo::iga::users::SimulatedUsers;
use facevo::population::{read_file, write_text, Individual};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The operator names of the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OperatorName {
    Uniform,
    Exclusion,
    Shared,
}

/// eq 9's f.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ShapeName {
    Cos,
    Sin,
    Linear,
}

/// Where the simulated users come from.
#[derive(clap::Args, Clone, Debug)]
pub struct UsersOptions {
    /// Users file in the population format (`facevo users`, or any population / saved
    /// library). Default: 100 users drawn from the built-in archetypes with --users-seed.
    #[arg(long)]
    pub users: Option<PathBuf>,
    /// Seed for the default users (ignored with --users).
    #[arg(long, default_value_t = 1)]
    pub users_seed: u64,
}

impl UsersOptions {
    pub fn load(&self) -> anyhow::Result<(SimulatedUsers, String)> {
        let (inds, source) = match &self.users {
            Some(p) => (read_file(p)?, p.display().to_string()),
            None => (
                facevo::iga::archetypes::ArchetypeSet::builtin()
                    .draw_users(100, &mut facevo::rng::seeded(self.users_seed)),
                format!("100 built-in archetype users, seed {}", self.users_seed),
            ),
        };
        let users = SimulatedUsers::from_individuals(&inds)
            .with_context(|| format!("users from {source}"))?;
        Ok((users, source))
    }
}

/// N, G, pc, pm (SPEC §8 defaults).
#[derive(clap::Args, Clone, Debug)]
pub struct LoopOptions {
    /// Population size N.
    #[arg(short = 'N', long = "population", default_value_t = 10,
          value_parser = super::common::count_in(3, 1000))]
    pub population: usize,
    /// Generations G (generation 1 is the random one).
    #[arg(short = 'G', long = "generations", default_value_t = 50,
          value_parser = super::common::count_in(1, 10_000))]
    pub generations: usize,
    /// Crossover probability pc.
    #[arg(long, default_value_t = 1.0)]
    pub pc: f64,
    /// Per-gene mutation probability pm.
    #[arg(long, default_value_t = 0.2)]
    pub pm: f64,
}

impl LoopOptions {
    pub fn config(&self, operator: MutationOperator) -> anyhow::Result<EvolutionConfig> {
        let config = EvolutionConfig {
            population_size: self.population,
            generations: self.generations,
            breeding: BreedingConfig {
                crossover_rate: self.pc,
                mutation_rate: self.pm,
                operator,
            },
            weights: SimilarityWeights::paper(),
        };
        config.validate()?;
        Ok(config)
    }
}

#[derive(clap::Args)]
#[command(
    after_help = "Writes DIR/gen-001.tsv … (population format; fitness and votes in the header \
comments) and DIR/metrics.csv (generation, mean_f, max_f, sim_i, div, total_saves, total_collects).\n\n\
Examples:\n  facevo users --count 100 --seed 1 -o users.tsv\n  \
facevo evolve --users users.tsv --operator exclusion --s 2 --k 0.4 --f cos --seed 7 -o run-7\n  \
facevo evolve --operator shared -N 10 -G 20 --pm 0.2 --seed 1 -o run-shared\n  \
facevo evolve --operator exclusion -G 10 --seed 2 -o run-2 --render --size 128"
)]
pub struct EvolveArgs {
    #[command(flatten)]
    pub users: UsersOptions,
    /// Mutation operator (SPEC §6).
    #[arg(long, value_enum, default_value_t = OperatorName::Exclusion)]
    pub operator: OperatorName,
    /// Exclusion zones: exponent s on simI (eq 8).
    #[arg(long, default_value_t = 2.0)]
    pub s: f64,
    /// Exclusion zones: div threshold k (eq 9).
    #[arg(long, default_value_t = 0.4)]
    pub k: f64,
    /// Exclusion zones: shape f (eq 9).
    #[arg(long, value_enum, default_value_t = ShapeName::Cos)]
    pub f: ShapeName,
    #[command(flatten)]
    pub run: LoopOptions,
    /// Seed of the run (generation 1 and every operator draw).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory (created if missing).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also render every generation: DIR/render/gen-NNN/ID.gif with DIR/render/manifest.json.
    #[arg(long)]
    pub render: bool,
    #[command(flatten)]
    pub look: super::common::RenderOpts,
}

/// The operator the options describe (s, k, f only matter for exclusion zones).
pub fn operator(
    name: OperatorName,
    s: f64,
    k: f64,
    f: ShapeName,
) -> anyhow::Result<MutationOperator> {
    Ok(match name {
        OperatorName::Uniform => MutationOperator::Uniform,
        OperatorName::Shared => MutationOperator::SharedPoints,
        OperatorName::Exclusion => {
            let shape = match f {
                ShapeName::Cos => ZoneShape::Cos,
                ShapeName::Sin => ZoneShape::Sin,
                ShapeName::Linear => ZoneShape::Linear,
            };
            MutationOperator::ExclusionZones(ExclusionZones::new(s, k, shape)?)
        }
    })
}

pub fn create_dir(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create directory {}", dir.display()))
}

pub fn write_file(path: &Path, bytes: impl AsRef<[u8]>) -> anyhow::Result<()> {
    facevo::fsutil::write_atomic(path, bytes.as_ref())
        .with_context(|| format!("cannot write {}", path.display()))
}

pub fn run(args: EvolveArgs) -> anyhow::Result<ExitCode> {
    let op = operator(args.operator, args.s, args.k, args.f)?;
    let config = args.run.config(op)?;
    let (users, source) = args.users.load()?;
    create_dir(&args.output)?;
    let mut rng = facevo::rng::seeded(args.seed);
    let mut failure: Option<anyhow::Error> = None;
    let g_total = config.generations;
    let metrics = evolve_with_simulated_users(&config, &users, &mut rng, |g| {
        if failure.is_some() {
            return;
        }
        let t = g.metrics.generation;
        let inds: Vec<Individual> = g
            .population
            .iter()
            .enumerate()
            .map(|(i, c)| Individual::new(format!("g{t:03}-{:02}", i + 1), c.clone()))
            .collect();
        let mut header = format!(
            "facevo evolve --operator {} --seed {}: generation {t} of {g_total}, users: {source}\n\
             simI {:.4}, div {:.4}, thresholds thc {:.4} thv {:.4}",
            op.name(),
            args.seed,
            g.metrics.sim_i,
            g.metrics.div,
            g.thresholds.collect,
            g.thresholds.save
        );
        for (ind, (v, f)) in inds.iter().zip(g.votes.iter().zip(g.fitness)) {
            let _ = write!(
                header,
                "\n{}: F {f} (collects {}, saves {})",
                ind.id, v.collects, v.saves
            );
        }
        let mut text = Vec::new();
        let path = args.output.join(format!("gen-{t:03}.tsv"));
        let result = write_text(&mut text, &inds, &header)
            .map_err(anyhow::Error::from)
            .and_then(|_| write_file(&path, &text));
        failure = result.err();
    })?;
    if let Some(e) = failure {
        return Err(e);
    }
    let mut csv = String::from("generation,mean_f,max_f,sim_i,div,total_saves,total_collects\n");
    for m in &metrics {
        let _ = writeln!(
            csv,
            "{},{:.4},{},{:.6},{:.6},{},{}",
            m.generation, m.mean_f, m.max_f, m.sim_i, m.div, m.total_saves, m.total_collects
        );
    }
    write_file(&args.output.join("metrics.csv"), &csv)?;
    if let Some(last) = metrics.last() {
        eprintln!(
            "facevo evolve: {} generations in {}; last: mean F {:.1}, max F {}, simI {:.3}, saves {}",
            metrics.len(),
            args.output.display(),
            last.mean_f,
            last.max_f,
            last.sim_i,
            last.total_saves
        );
    }
    if args.render {
        return super::render::run(super::render::RenderArgs {
            inputs: vec![args.output.clone()],
            output: args.output.join("render"),
            genes: None,
            id: "genes".into(),
            demo: false,
            format: facevo::batch::Formats::parse("gif").expect("gif"),
            look: args.look,
            jobs: None,
            gpu_workers: None,
            force: false,
            shard: None,
            quiet: false,
            json: false,
            inject_failure: Vec::new(),
        });
    }
    Ok(ExitCode::SUCCESS)
}
