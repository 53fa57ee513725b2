//! The `facevo` command line: parses, validates into library calls, maps errors to exit codes.

use clap::Parser;

mod cli;

fn main() -> std::process::ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("facevo: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
