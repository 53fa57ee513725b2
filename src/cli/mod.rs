//! Subcommands, one file each; every `run` returns the process exit code.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// `println!` that hands a failed write of standard output back to the command as an error
/// naming standard output (a full disk), instead of panicking; a reader that closed the pipe
/// keeps its kind, which `main` ends on quietly.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout(), $($arg)*).map_err($crate::cli::stdout_error)?
    }};
}

/// `print!` by the rule of [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout(), $($arg)*).map_err($crate::cli::stdout_error)?
    }};
}

/// A failed write of standard output, saying so (its kind kept).
pub fn stdout_error(e: std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("cannot write standard output: {e}"))
}

/// A bad option value or combination found after parsing: reported as `facevo: …` with exit
/// code 2, as the parser's own errors are.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

mod asset;
mod common;
mod evolve;
mod experiment;
mod export;
mod inspect;
mod manifest;
mod output;
mod progress;
mod random;
mod render;
mod rig;
mod serve;
mod session;
mod sheet;
mod stream;
mod study;
mod users;

#[derive(Parser)]
#[command(
    name = "facevo",
    version,
    about = "Evolve and render 3D facial expression animations"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

impl Cli {
    /// Parses `argv` (the program's name first). A value that looks like a negative number
    /// (`--pm -0.1`, `--seed -1`) is taken as the option's value, so that its parser names
    /// the range, instead of the parser reporting an unknown flag `-0`.
    pub fn parse_from_args<I, T>(argv: I) -> Result<Cli, clap::Error>
    where
        I: IntoIterator<Item = T>,
        T: Into<std::ffi::OsString> + Clone,
    {
        use clap::{CommandFactory, FromArgMatches};
        fn negative_values(cmd: clap::Command) -> clap::Command {
            cmd.mut_args(|a| {
                let takes = a.get_action().takes_values();
                a.allow_negative_numbers(takes)
            })
            .mut_subcommands(negative_values)
        }
        // `evolve`'s render options act only with --render: given without it they are a
        // usage error, not silently ignored.
        let render_options: Vec<clap::Id> =
            <common::RenderOpts as clap::Args>::augment_args(clap::Command::new("render"))
                .get_arguments()
                .map(|a| a.get_id().clone())
                .collect();
        let mut cmd = negative_values(Cli::command()).mut_subcommand("evolve", |evolve| {
            render_options
                .iter()
                .fold(evolve, |c, id| c.mut_arg(id, |a| a.requires("render")))
        });
        let mut matches = cmd.try_get_matches_from_mut(argv)?;
        Cli::from_arg_matches_mut(&mut matches).map_err(|e| e.format(&mut cmd))
    }
}

#[derive(Subcommand)]
pub enum Command {
    /// Write a random population (generation 1 of SPEC §7).
    Random(random::RandomArgs),
    /// Show decoded genes and frame counts of a population file.
    Inspect(inspect::InspectArgs),
    /// Render population files (or one chromosome) to GIF, APNG, WebP, PNG or EXR frames.
    Render(render::RenderArgs),
    /// Render a population into one animated contact sheet (GIF) labelled with ids.
    Sheet(sheet::SheetArgs),
    /// Write one individual's frames to stdout (raw RGBA or y4m) for other programs.
    Stream(stream::StreamArgs),
    /// Merge the manifests of a sharded render.
    Manifest(manifest::ManifestArgs),
    /// Generate built-in assets (the default head).
    Asset(asset::AssetArgs),
    /// Check a head rig or write a template for a new mesh.
    Rig(rig::RigArgs),
    /// Draw simulated users from the designed archetypes (SPEC §7).
    Users(users::UsersArgs),
    /// Run one evolution with simulated users, writing every generation (SPEC §7).
    Evolve(evolve::EvolveArgs),
    /// Run the paper's simulated-user experiments: figures, runs above simI levels, Table 4 (SPEC §8).
    Experiment(experiment::ExperimentArgs),
    /// Evolve with real people: create a session, rate generations, breed the next.
    Session(session::SessionArgs),
    /// The paper's real-user study: one session per arm, invited participants, export.
    Study(study::StudyArgs),
    /// Serve a study's web pages: participants rate, the researcher advances and watches.
    Serve(serve::ServeArgs),
    /// Animations for 3D tools: one glTF binary (.glb) per individual, or OBJ per frame.
    #[command(long_about = export::LONG_ABOUT)]
    Export(export::ExportArgs),
}

pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Random(a) => random::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::Render(a) => render::run(a),
        Command::Sheet(a) => sheet::run(a),
        Command::Stream(a) => stream::run(a),
        Command::Manifest(a) => manifest::run(a),
        Command::Asset(a) => asset::run(a),
        Command::Rig(a) => rig::run(a),
        Command::Users(a) => users::run(a),
        Command::Evolve(a) => evolve::run(a),
        Command::Experiment(a) => experiment::run(a),
        Command::Export(a) => export::run(a),
        Command::Session(a) => session::run(a),
        Command::Study(a) => study::run(a),
        Command::Serve(a) => serve::run(a),
    }
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::CommandFactory;
    use std::collections::BTreeMap;

    /// Flags whose text differs by command on purpose (a file or a folder, whose seed); only
    /// their short form must agree.
    const PER_COMMAND: [&str; 10] = [
        "output", "seed", "id", "force", "users", "demo", "count", "format", "help", "version",
    ];

    /// What a flag means: short letter, help, defaults, accepted values, aliases.
    fn meaning(arg: &clap::Arg) -> String {
        format!(
            "-{:?} help={:?} default={:?} values={:?} aliases={:?}",
            arg.get_short(),
            arg.get_help().map(|h| h.to_string()),
            arg.get_default_values(),
            arg.get_possible_values()
                .iter()
                .map(|v| v.get_name().to_string())
                .collect::<Vec<_>>(),
            arg.get_all_aliases(),
        )
    }

    fn walk(cmd: &mut clap::Command, path: String, out: &mut Vec<(String, clap::Arg)>) {
        // Renders the help exactly as `--help` prints it: a broken declaration fails here.
        let help = cmd.render_long_help().to_string();
        assert!(!help.is_empty(), "{path}: empty help");
        for arg in cmd.get_arguments() {
            if arg.get_long().is_some() && !arg.is_hide_set() {
                out.push((path.clone(), arg.clone()));
            }
        }
        for sub in cmd.get_subcommands_mut() {
            let name = format!("{path} {}", sub.get_name());
            walk(sub, name, out);
        }
    }

    #[test]
    fn every_help_builds_and_shared_flags_mean_the_same_everywhere() {
        let mut cmd = Cli::command();
        cmd.build();
        let mut args = Vec::new();
        walk(&mut cmd, "facevo".into(), &mut args);
        let mut by_flag: BTreeMap<String, BTreeMap<String, Vec<String>>> = BTreeMap::new();
        for (path, arg) in &args {
            let long = arg.get_long().unwrap().to_string();
            assert!(
                !["out", "threads"].contains(&long.as_str()),
                "{path}: --{long} is an old spelling, kept only as a hidden alias"
            );
            let m = if PER_COMMAND.contains(&long.as_str()) {
                format!("-{:?}", arg.get_short())
            } else {
                meaning(arg)
            };
            by_flag
                .entry(long)
                .or_default()
                .entry(m)
                .or_default()
                .push(path.clone());
        }
        let differing: Vec<_> = by_flag.iter().filter(|(_, m)| m.len() > 1).collect();
        assert!(
            differing.is_empty(),
            "flags that mean different things in different commands: {differing:#?}"
        );
        let short = |flag: &str| meanings_short(&by_flag, flag);
        assert_eq!(short("output"), "-Some('o')");
        // Usage lines and error messages name it the same way everywhere.
        for (path, arg) in &args {
            if arg.get_long() == Some("output") {
                let names = arg.get_value_names().map(|n| n.to_vec());
                assert_eq!(names, Some(vec!["OUTPUT".into()]), "{path} --output");
            }
        }
        assert!(short("jobs").starts_with("-Some('j')"));
        assert!(short("quiet").starts_with("-Some('q')"));
        for (path, arg) in &args {
            if arg.get_long() == Some("jobs") {
                assert!(
                    arg.get_all_aliases()
                        .is_some_and(|a| a.contains(&"threads")),
                    "{path}"
                );
            }
        }
        // The commands that must offer each convention.
        let has = |cmd: &str, flag: &str| by_flag[flag].values().flatten().any(|p| p == cmd);
        for cmd in [
            "render",
            "sheet",
            "evolve",
            "experiment",
            "session new",
            "session next",
        ] {
            assert!(has(&format!("facevo {cmd}"), "quiet"), "{cmd} -q");
        }
        for cmd in [
            "render",
            "inspect",
            "session rate",
            "session next",
            "session status",
        ] {
            assert!(has(&format!("facevo {cmd}"), "json"), "{cmd} --json");
        }
        for cmd in [
            "render",
            "experiment",
            "evolve",
            "session new",
            "session next",
        ] {
            assert!(has(&format!("facevo {cmd}"), "jobs"), "{cmd} --jobs");
        }
        for cmd in [
            "random",
            "users",
            "render",
            "sheet",
            "export",
            "evolve",
            "experiment",
            "asset build-head",
            "rig check",
            "rig template",
        ] {
            assert!(has(&format!("facevo {cmd}"), "output"), "{cmd} -o");
        }
    }

    fn meanings_short(
        by_flag: &BTreeMap<String, BTreeMap<String, Vec<String>>>,
        flag: &str,
    ) -> String {
        by_flag[flag].keys().next().unwrap().clone()
    }

    #[test]
    fn negative_numbers_are_values() {
        for argv in [
            "facevo render --genes -0.5,0.25 -o d",
            "facevo evolve --pm -0.1 -o d",
            "facevo random --seed -1",
        ] {
            // The value reaches its parser (which may refuse it), never read as a flag.
            match Cli::parse_from_args(argv.split(' ')) {
                Ok(_) => {}
                Err(e) => assert!(
                    e.kind() == clap::error::ErrorKind::ValueValidation,
                    "{argv}: {e}"
                ),
            }
        }
    }

    #[test]
    fn old_spellings_still_parse() {
        for argv in [
            "facevo export p.tsv --id a --out d",
            "facevo experiment all --threads 2 -o d",
            "facevo rig check default --out c.svg",
            "facevo asset build-head --out a",
        ] {
            let r = Cli::parse_from_args(argv.split(' '));
            assert!(r.is_ok(), "{argv}: {}", r.err().unwrap());
        }
    }
}
