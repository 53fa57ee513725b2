//! The `facevo` command line: parses, validates into library calls, maps errors to exit codes.

use std::process::ExitCode;

mod cli;

/// Exit code of a bad option or value (the parser's and [`cli::UsageError`]).
const USAGE: u8 = 2;

fn main() -> ExitCode {
    quiet_mesa_runtime_dir();
    let args = match cli::Cli::parse_from_args(std::env::args_os()) {
        Ok(args) => args,
        Err(e) => return parse_failure(e),
    };
    match cli::run(args) {
        Ok(code) => code,
        // A closed pipe (`facevo inspect … | head`) is a normal end, not an error.
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("facevo: {}{}", message(&e), flag_hint(&e));
            if e.chain().any(|c| c.is::<cli::UsageError>()) {
                ExitCode::from(USAGE)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

/// `--help` and `--version` print as the parser does; its errors are written as every other
/// error is (`facevo: …`, with its hint to `--help`), exit code 2.
fn parse_failure(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        // `facevo study` without a subcommand: the help, on stderr.
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            return ExitCode::from(USAGE);
        }
        _ => {}
    }
    let text = e.render().to_string();
    eprint!("facevo: {}", text.strip_prefix("error: ").unwrap_or(&text));
    ExitCode::from(USAGE)
}

/// The error and its causes joined by ": ", like `{:#}`, but leaving out a cause whose text
/// the message already holds (errors that print their source, such as "FILE: No such file or
/// directory (os error 2)", would otherwise show it twice).
fn message(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

/// Library errors name settings, not flags; the flag that sets an adapter is added here.
fn flag_hint(e: &anyhow::Error) -> &'static str {
    use facevo::animation::AnimationError;
    use facevo::render::RenderError;
    let no_adapter = e.chain().any(|c| {
        matches!(
            c.downcast_ref::<RenderError>(),
            Some(RenderError::NoAdapter { .. })
        ) || matches!(
            c.downcast_ref::<AnimationError>(),
            Some(AnimationError::Render(RenderError::NoAdapter { .. }))
        )
    });
    if no_adapter {
        " (choose with --adapter cpu|gpu|auto|NAME)"
    } else {
        ""
    }
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Mesa's Vulkan loader complains on stderr ("XDG_RUNTIME_DIR is invalid or not set") on
/// headless machines. Point it at a private per-user directory before any thread starts.
fn quiet_mesa_runtime_dir() {
    use std::os::unix::fs::{DirBuilderExt, MetadataExt};
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    let uid = std::fs::metadata("/proc/self")
        .map(|m| m.uid())
        .unwrap_or(0);
    let dir = std::env::temp_dir().join(format!("facevo-runtime-{uid}"));
    let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
    if std::fs::metadata(&dir).is_ok_and(|m| m.uid() == uid && m.mode() & 0o077 == 0) {
        // Edition 2021: set_var is safe; no other thread exists yet.
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
    }
}
