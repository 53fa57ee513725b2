//! `facevo session …`: evolution driven by real people's ratings.

use super::common::{usage_error, GenerationRunOpts, JsonOpt, OperatorOpts, SessionOpts};
use super::progress::BatchProgress;
use facevo::session::Session;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(after_help = "Examples (a session, step by step):
  facevo session new study --seed 7            # generation 1, rendered to study/generations/gen-001/render/
  facevo session rate study --user ann --collect g001-02,g001-05 --save g001-05
  facevo session rate study --user bob --collect g001-05
  facevo session rate study --user cat --none  # saw generation 1, liked none of it
  facevo session next study                    # breeds and renders generation 2
  facevo session status study
  facevo session rate study --import ratings.csv   # user,id,action lines from another UI")]
pub struct SessionArgs {
    #[command(subcommand)]
    pub command: SessionCommand,
}

#[derive(clap::Subcommand)]
pub enum SessionCommand {
    /// Create a session and render its random generation 1.
    New(NewArgs),
    /// Record one user's collects and saves for the current generation (or import a CSV).
    Rate(RateArgs),
    /// Evolve from all ratings and render the next generation.
    Next(NextArgs),
    /// Generation, users, ratings and simI history.
    Status(StatusArgs),
}

/// How `new` and `next` render a generation and report.
#[derive(clap::Args)]
pub struct RunOpts {
    #[command(flatten)]
    pub run: GenerationRunOpts,
    #[command(flatten)]
    pub json: JsonOpt,
}

impl RunOpts {
    /// Renders the session's current generation.
    fn render_current(&self, session: &Session) -> anyhow::Result<()> {
        let r = &self.run;
        let mut progress = BatchProgress::new(r.quiet.quiet);
        let (g, jobs) = (session.generation(), r.jobs.threads());
        session.render_generation(g, r.adapter.adapter.clone(), jobs, &mut progress)?;
        progress.finish();
        Ok(())
    }
}

#[derive(clap::Args)]
pub struct NewArgs {
    /// The session directory to create (must not exist or be empty).
    #[arg(value_parser = super::common::parse_folder())]
    pub dir: PathBuf,
    #[command(flatten)]
    pub operator: OperatorOpts,
    #[command(flatten)]
    pub session: SessionOpts,
    /// Seed of the session's generator.
    #[arg(long, value_parser = super::common::parse_seed)]
    pub seed: u64,
    #[command(flatten)]
    pub run: RunOpts,
}

#[derive(clap::Args)]
pub struct RateArgs {
    pub dir: PathBuf,
    /// The rating user's name (letters, digits, . _ -).
    #[arg(long, required_unless_present = "import")]
    pub user: Option<String>,
    /// Ids the user collected (comma-separated).
    #[arg(long, value_delimiter = ',')]
    pub collect: Vec<String>,
    /// Ids the user saved (a save implies a collect).
    #[arg(long, value_delimiter = ',')]
    pub save: Vec<String>,
    /// The user saw the generation and liked none of it (a rating with no choices; without
    /// it a rating needs at least one --collect or --save).
    #[arg(long, conflicts_with_all = ["collect", "save"])]
    pub none: bool,
    /// Import `user,id,action` lines (action collect, save, or none with an empty id) instead.
    #[arg(long, conflicts_with_all = ["user", "collect", "save", "none"])]
    pub import: Option<PathBuf>,
    #[command(flatten)]
    pub json: JsonOpt,
}

#[derive(clap::Args)]
pub struct NextArgs {
    pub dir: PathBuf,
    /// Evolve even when nobody rated the current generation (all fitness equal).
    #[arg(long)]
    pub allow_unrated: bool,
    #[command(flatten)]
    pub run: RunOpts,
}

#[derive(clap::Args)]
pub struct StatusArgs {
    pub dir: PathBuf,
    #[command(flatten)]
    pub json: JsonOpt,
}

pub fn run(args: SessionArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        SessionCommand::New(a) => new(a),
        SessionCommand::Rate(a) => rate(a),
        SessionCommand::Next(a) => next(a),
        SessionCommand::Status(a) => status(a),
    }
}

fn new(a: NewArgs) -> anyhow::Result<ExitCode> {
    let operator = a.operator.zone.settings(&a.operator.operator);
    let settings = a.session.settings(a.seed, operator)?;
    let created = super::common::Creating::new(&a.dir, "session");
    // The library checks the settings; bad ones are the command line's usage errors.
    let session = Session::create(&a.dir, settings).map_err(|e| match e {
        facevo::session::SessionError::BadSettings(m) => usage_error(m),
        e => e.into(),
    })?;
    created.undo_on_error(a.run.render_current(&session))?;
    let render_dir = session.render_dir(1);
    if a.run.json.json {
        outln!(
            "{}",
            serde_json::json!({"generation": 1, "render_dir": render_dir.display().to_string()})
        );
    }
    a.run.run.quiet.note(format_args!(
        "session {} created: generation 1 is in {}",
        a.dir.display(),
        render_dir.display()
    ));
    Ok(ExitCode::SUCCESS)
}

fn rate(a: RateArgs) -> anyhow::Result<ExitCode> {
    let session = Session::open(&a.dir)?;
    if let Some(user) = &a.user {
        facevo::population::validate_id(user)
            .map_err(|e| usage_error(format!("--user {user:?}: {e}")))?;
    }
    // Nobody has seen a generation whose animations are not rendered (an interrupted `session
    // new` or `next`): its ratings would be blind, as the study server refuses them too.
    let g = session.generation();
    if !session.is_rendered(g)? {
        anyhow::bail!(
            "{}: generation {g} is not rendered yet (a `session new` or `next` was interrupted): \
             `facevo session next {}` finishes rendering it; rate it once its animations exist",
            a.dir.display(),
            a.dir.display()
        );
    }
    let ratings = match (&a.import, &a.user) {
        (Some(csv), _) => session.import_ratings(csv)?,
        (None, Some(user)) if a.none => vec![session.rate_none(user).map_err(option_error)?],
        (None, Some(user)) if a.collect.is_empty() && a.save.is_empty() => {
            return Err(usage_error(format!(
                "user {user:?} chose nothing: give --collect and/or --save ids, or --none if they saw the generation and liked none"
            )))
        }
        // A bad --user, or an id the generation lacks, is a bad option value (exit 2).
        (None, Some(user)) => vec![session
            .rate(user, &a.collect, &a.save)
            .map_err(option_error)?],
        (None, None) => return Err(usage_error("give --user NAME or --import FILE")),
    };
    if a.json.json {
        outln!("{}", serde_json::json!({ "ratings": ratings }));
    }
    for r in &ratings {
        if r.none {
            eprintln!("generation {}: {} liked none", r.generation, r.user);
            continue;
        }
        eprintln!(
            "generation {}: {} collected {}, saved {}",
            r.generation,
            r.user,
            r.collect.len(),
            r.save.len()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// A rating's problem with the command line's own values (`--user`, `--collect`, `--save`) as
/// a usage error; others (files) stay errors.
fn option_error(e: facevo::session::SessionError) -> anyhow::Error {
    use facevo::session::SessionError as E;
    match e {
        E::BadUser(_) | E::BadIds(_) => usage_error(e),
        e => e.into(),
    }
}

fn next(a: NextArgs) -> anyhow::Result<ExitCode> {
    let session = Session::open(&a.dir)?;
    let g = session.generation();
    let finished_unrendered = !session.is_rendered(g)?;
    let shown = if finished_unrendered {
        // A crash left the current generation unrendered: finish it, do not evolve again.
        a.run.render_current(&session)?;
        g
    } else {
        let allow = a.allow_unrated;
        let new = session.next(allow).map_err(|e| match e {
            facevo::session::SessionError::Unrated(g) => anyhow::anyhow!(
                "generation {g} has no ratings yet: rate it first (`facevo session rate`), or \
                 pass --allow-unrated to evolve with equal fitness"
            ),
            e => e.into(),
        })?;
        a.run.render_current(&session)?;
        new
    };
    let dir = session.render_dir(shown);
    if a.run.json.json {
        outln!(
            "{}",
            serde_json::json!({
                "generation": shown, "render_dir": dir.display().to_string(),
                "bred": !finished_unrendered,
            })
        );
    }
    if finished_unrendered {
        eprintln!(
            "generation {g} was not fully rendered (interrupted?); rendered it now in {}. Rate it, then run next.",
            dir.display()
        );
    } else {
        (a.run.run.quiet).note(format_args!("generation {shown} is in {}", dir.display()));
    }
    Ok(ExitCode::SUCCESS)
}

fn status(a: StatusArgs) -> anyhow::Result<ExitCode> {
    let session = Session::open(&a.dir)?;
    let gens = session.status()?;
    let current = session.generation();
    // An interrupted `new` or `next` leaves the current generation unrendered.
    let rendered = session.is_rendered(current)?;
    if a.json.json {
        let list: Vec<_> = gens
            .iter()
            .map(|g| {
                let ratings: Vec<_> = g
                    .ratings
                    .iter()
                    .map(|r| {
                        let mut v = serde_json::json!({
                            "user": r.user, "collects": r.collect.len(), "saves": r.save.len()
                        });
                        if r.none {
                            v["none"] = true.into();
                        }
                        v
                    })
                    .collect();
                let mut v = serde_json::json!({
                    "generation": g.generation, "sim_i": g.sim_i, "f_mean": g.f_mean,
                    "f_max": g.f_max, "ratings": ratings
                });
                if !g.bad_ratings.is_empty() {
                    v["bad_ratings"] = g.bad_ratings.clone().into();
                }
                v
            })
            .collect();
        outln!(
            "{}",
            serde_json::json!({
                "generation": current,
                "rendered": rendered,
                "generations": list
            })
        );
        return Ok(ExitCode::SUCCESS);
    }
    let s = session.settings();
    outln!(
        "session {}: generation {}, N = {}, operator {}, seed {}",
        a.dir.display(),
        session.generation(),
        s.population_size,
        s.operator.kind,
        s.seed
    );
    for g in &gens {
        let who: Vec<String> = g
            .ratings
            .iter()
            .map(|r| match r.none {
                true => format!("{} (liked none)", r.user),
                false => format!(
                    "{} ({} collected, {} saved)",
                    r.user,
                    r.collect.len(),
                    r.save.len()
                ),
            })
            .collect();
        let fitness = match (g.f_mean, g.f_max) {
            (Some(mean), Some(max)) => format!("  F̄ {mean:.2}  F_max {max}"),
            _ => String::new(),
        };
        outln!(
            "  gen {:>3}  simI {:.3}{fitness}  {}",
            g.generation,
            g.sim_i,
            if g.generation == current && !rendered {
                format!(
                    "not rendered: `facevo session next {}` finishes it",
                    a.dir.display()
                )
            } else if who.is_empty() {
                "not rated".to_string()
            } else {
                who.join(", ")
            }
        );
        for bad in &g.bad_ratings {
            outln!("           unusable rating file: {bad}");
        }
    }
    Ok(ExitCode::SUCCESS)
}
