//! `facevo study …`: the paper's real-user study: one session per arm, invited participants.

use super::common::{usage_error, GenerationRunOpts, JsonOpt, SessionOpts, ZoneOpts};
use super::progress::ArmLines;
use anyhow::Context;
use facevo::batch::Progress;
use facevo::study::{export_csv, Study, StudyError};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(after_help = "Examples (a study with three arms):
  facevo study new lab --arms uniform,exclusion,shared --seed 7 -N 10   # renders generation 1
  facevo study invite lab ann bob cat          # one private link each
  facevo study invite lab --participants names.txt
  facevo serve lab                             # the pages; prints the researcher's link
  facevo study status lab --json
  facevo study advance lab                     # what the researcher page's button does
  facevo study export lab -o ratings.csv       # every rating; .json for JSON")]
pub struct StudyArgs {
    #[command(subcommand)]
    pub command: StudyCommand,
}

#[derive(clap::Subcommand)]
pub enum StudyCommand {
    /// Create a study (one session per arm, a shared generation 1) and render generation 1.
    New(NewArgs),
    /// Invite participants: prints one private link each.
    Invite(InviteArgs),
    /// Generation, who submitted, and every arm's F̄, F_max and simI by generation.
    Status(StatusArgs),
    /// Breed and render every arm's next generation from all submits.
    Advance(AdvanceArgs),
    /// Every rating: participant, arm, generation, id, action, time (CSV or JSON).
    Export(ExportArgs),
}

/// Each arm's render progress as lines naming the arm (nothing with `-q`).
fn progress(run: &GenerationRunOpts) -> impl Fn(&str) -> Box<dyn Progress + Send> + Sync + '_ {
    move |arm: &str| Box::new(ArmLines::new(arm, run.quiet.quiet)) as Box<dyn Progress + Send>
}

#[derive(clap::Args)]
pub struct NewArgs {
    /// The study directory to create (must not exist or be empty).
    #[arg(value_parser = super::common::parse_folder())]
    pub dir: PathBuf,
    /// The arms: one mutation operator each (SPEC §6), comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "uniform,exclusion,shared"
    )]
    pub arms: Vec<String>,
    #[command(flatten)]
    pub zone: ZoneOpts,
    #[command(flatten)]
    pub session: SessionOpts,
    /// Seed of every arm's generator (all arms share it, and so generation 1).
    #[arg(long, default_value_t = 1, value_parser = super::common::parse_seed)]
    pub seed: u64,
    #[command(flatten)]
    pub run: GenerationRunOpts,
    #[command(flatten)]
    pub json: JsonOpt,
}

#[derive(clap::Args)]
pub struct InviteArgs {
    pub dir: PathBuf,
    /// Participant names (letters, digits, . _ -).
    pub names: Vec<String>,
    /// A file of names, one per line (blank lines and `#` comments skipped).
    #[arg(long, value_name = "FILE")]
    pub participants: Option<PathBuf>,
    /// Where participants reach `facevo serve`, for the printed links [default: the address
    /// `facevo serve` last listened on, else http://127.0.0.1:8080].
    #[arg(long, value_parser = parse_base_url)]
    pub base_url: Option<String>,
    #[command(flatten)]
    pub json: JsonOpt,
}

#[derive(clap::Args)]
pub struct StatusArgs {
    pub dir: PathBuf,
    #[command(flatten)]
    pub json: JsonOpt,
}

#[derive(clap::Args)]
pub struct AdvanceArgs {
    pub dir: PathBuf,
    #[command(flatten)]
    pub run: GenerationRunOpts,
    #[command(flatten)]
    pub json: JsonOpt,
}

#[derive(clap::Args)]
pub struct ExportArgs {
    pub dir: PathBuf,
    /// Output file (`-` for standard output); `.json` writes JSON, anything else CSV.
    #[arg(short, long, default_value = "-")]
    pub output: PathBuf,
}

pub fn run(args: StudyArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        StudyCommand::New(a) => new(a),
        StudyCommand::Invite(a) => invite(a),
        StudyCommand::Status(a) => status(a),
        StudyCommand::Advance(a) => advance(a),
        StudyCommand::Export(a) => export(a),
    }
}

fn new(a: NewArgs) -> anyhow::Result<ExitCode> {
    let template = a.session.settings(a.seed, a.zone.settings("uniform"))?;
    let created = super::common::Creating::new(&a.dir, "study");
    // The library checks the arms and their settings; bad ones are usage errors.
    let study = Study::create(&a.dir, &a.arms, &template).map_err(|e| match e {
        StudyError::BadArms(_) | StudyError::BadSettings(_) => usage_error(e),
        e => e.into(),
    })?;
    let (adapter, jobs) = (a.run.adapter.adapter.clone(), a.run.jobs.threads());
    created.undo_on_error(study.render_all(1, adapter, jobs, &progress(&a.run)))?;
    if a.json.json {
        outln!(
            "{}",
            serde_json::json!({"generation": 1, "arms": study.settings().arms})
        );
    }
    a.run.quiet.note(format_args!(
        "study {} created with arms {}: generation 1 is rendered. Next: facevo study invite {} NAME…",
        a.dir.display(),
        study.settings().arms.join(", "),
        a.dir.display()
    ));
    Ok(ExitCode::SUCCESS)
}

fn invite(a: InviteArgs) -> anyhow::Result<ExitCode> {
    let study = Study::open(&a.dir)?;
    // Names on the command line are option values: a bad one is a usage error (exit 2).
    for name in &a.names {
        facevo::population::validate_id(name)
            .map_err(|e| super::common::usage_error(format!("participant name {name:?}: {e}")))?;
    }
    let mut names = a.names.clone();
    if let Some(file) = &a.participants {
        let mut seen: std::collections::HashSet<String> = names.iter().cloned().collect();
        let text = facevo::fsutil::read_limited_text(file, facevo::fsutil::MAX_TEXT_INPUT_BYTES)
            .with_context(|| format!("--participants {}", file.display()))?;
        for (i, line) in text.lines().enumerate() {
            let name = line.split('#').next().unwrap_or("").trim();
            if name.is_empty() {
                continue;
            }
            facevo::population::validate_id(name).map_err(|e| {
                anyhow::anyhow!("--participants {}:line {}: {e}", file.display(), i + 1)
            })?;
            if !seen.insert(name.to_string()) {
                anyhow::bail!(
                    "--participants {}:line {}: {name:?} is named twice in this invitation",
                    file.display(),
                    i + 1
                );
            }
            names.push(name.to_string());
        }
    }
    if names.is_empty() {
        return Err(super::common::usage_error(
            "no participants: give NAME… or --participants FILE",
        ));
    }
    let base = invite_base(&study, a.base_url.as_deref())?;
    for p in study.invite(&names)? {
        let link = format!("{base}/p/{}", p.token);
        if a.json.json {
            outln!("{}", serde_json::json!({"name": p.name, "link": link}));
        } else {
            outln!("{}\t{link}", p.name);
        }
    }
    eprintln!("each link is private: send it to that participant only");
    Ok(ExitCode::SUCCESS)
}

fn status(a: StatusArgs) -> anyhow::Result<ExitCode> {
    let study = Study::open(&a.dir)?;
    let state = study.state()?;
    let g = state.generation;
    let subs = study.submissions(g)?;
    let people: Vec<(String, bool)> = study
        .secrets()?
        .participants
        .into_iter()
        .map(|p| {
            let done = subs.iter().any(|s| s.participant == p.name);
            (p.name, done)
        })
        .collect();
    let metrics = study.metrics()?;
    let advancing = study.advancing()?;
    if a.json.json {
        let participants: Vec<_> = people
            .iter()
            .map(|(n, s)| serde_json::json!({"name": n, "submitted": s}))
            .collect();
        outln!(
            "{}",
            serde_json::json!({
                "generation": g, "advancing": advancing, "auto_advance": state.auto_advance,
                "arms": study.settings().arms, "participants": participants, "metrics": metrics,
            })
        );
        return Ok(ExitCode::SUCCESS);
    }
    outln!(
        "study {}: generation {g}{}, arms {}",
        a.dir.display(),
        if advancing {
            " (an advance is unfinished: run `facevo study advance` or `facevo serve`)"
        } else {
            ""
        },
        study.settings().arms.join(", ")
    );
    let done = people.iter().filter(|p| p.1).count();
    outln!("  submitted: {done} of {}", people.len());
    for (name, s) in &people {
        outln!("    {name}: {}", if *s { "submitted" } else { "not yet" });
    }
    let fmt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
    outln!("  arm        gen  F_mean  F_max  simI");
    for m in &metrics {
        outln!(
            "  {:<10} {:>3}  {:>6}  {:>5}  {:.3}",
            m.arm,
            m.generation,
            fmt(m.f_mean),
            fmt(m.f_max),
            m.sim_i
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn advance(a: AdvanceArgs) -> anyhow::Result<ExitCode> {
    let study = Study::open(&a.dir)?;
    let (adapter, jobs) = (a.run.adapter.adapter.clone(), a.run.jobs.threads());
    let g = study.advance(adapter, jobs, &progress(&a.run))?;
    if a.json.json {
        outln!("{}", serde_json::json!({ "generation": g }));
    }
    (a.run.quiet).note(format_args!(
        "generation {g} is bred and rendered in every arm"
    ));
    Ok(ExitCode::SUCCESS)
}

fn export(a: ExportArgs) -> anyhow::Result<ExitCode> {
    let study = Study::open(&a.dir)?;
    facevo::fsutil::refuse_overwriting_inputs(&a.output, &[], &[("study directory", &a.dir)])?;
    let rows = study.export()?;
    let json = a.output.extension().is_some_and(|e| e == "json");
    let text = if json {
        serde_json::to_string_pretty(&serde_json::json!({ "ratings": rows }))? + "\n"
    } else {
        export_csv(&rows)
    };
    if a.output.as_os_str() == "-" {
        out!("{text}");
    } else {
        facevo::fsutil::write_output(&a.output, text.as_bytes())
            .with_context(|| format!("-o {}", a.output.display()))?;
        eprintln!("{} ratings written to {}", rows.len(), a.output.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// The links' base: `--base-url`, else where `facevo serve` last listened, else its default
/// address. Says on stderr which, so a wrong port is seen before the links are sent.
fn invite_base(study: &Study, given: Option<&str>) -> anyhow::Result<String> {
    if let Some(url) = given {
        return Ok(url.trim_end_matches('/').to_string());
    }
    let Some(server) = study.last_server()? else {
        let base = "http://127.0.0.1:8080";
        eprintln!("links name {base}, the address `facevo serve` takes by default (--base-url for another)");
        return Ok(base.to_string());
    };
    let mut addr = server.address;
    if addr.ip().is_unspecified() {
        let all = addr;
        addr.set_ip(match addr.ip() {
            std::net::IpAddr::V4(_) => std::net::Ipv4Addr::LOCALHOST.into(),
            std::net::IpAddr::V6(_) => std::net::Ipv6Addr::LOCALHOST.into(),
        });
        eprintln!(
            "warning: `facevo serve` listened on every address ({all}); the links name {addr}, \
             which works on this machine only: give --base-url http://HOST:{} with the address \
             participants reach",
            addr.port()
        );
    } else {
        eprintln!(
            "links name http://{addr}, where `facevo serve` last listened ({}; --base-url for another)",
            server.started
        );
    }
    Ok(format!("http://{addr}"))
}

/// `--base-url`: an http(s) address with a host, and nothing after the path (the links add
/// `/p/TOKEN`).
fn parse_base_url(s: &str) -> Result<String, String> {
    let rest = (s
        .strip_prefix("http://")
        .or_else(|| s.strip_prefix("https://")))
    .ok_or_else(|| format!("{s:?}: expected an address starting with http:// or https://"))?;
    let host = rest.split('/').next().unwrap_or("");
    if host.is_empty()
        || host.starts_with(':')
        || s.contains(char::is_whitespace)
        || s.contains(['?', '#'])
    {
        return Err(format!(
            "{s:?}: expected http(s)://HOST[:PORT][/PATH], without spaces, `?` or `#`"
        ));
    }
    Ok(s.to_string())
}
