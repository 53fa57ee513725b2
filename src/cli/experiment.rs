//! `facevo experiment`: the paper's simulated-user experiments (SPEC §8), CSV and SVG out.

use super::common::{create_dir, write_file, JobsOpt, LoopOptions, QuietOpt, UsersOptions};
use facevo::iga::experiment::{experiment, run_experiment, ExperimentRuns, EXPERIMENT_NAMES};
use facevo::iga::mutation::MutationOperator;
use facevo::iga::plots::{runs_above_svg, trend_figure_svg};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(clap::Args)]
#[command(
    after_help = "NAME: s-sweep (Fig 12), k-sweep (Fig 13), f-sweep (Fig 14), operators (Fig 15-17, Table 4), all.\n\
Writes DIR/NAME.csv and DIR/NAME.svg per experiment, DIR/runs_above.csv for all of them, and for\n\
operators DIR/table4.csv, DIR/operators-runs-above-0.50.svg (Fig 16), DIR/operators-runs-above-0.60.svg (Fig 17).\n\
Results depend only on the seed, never on --jobs.\n\n\
Examples:\n  facevo experiment operators --reps 100 --seed 1 -o results\n  \
facevo experiment all --reps 100 --seed 1 --users users.tsv -o results\n  \
facevo experiment k-sweep --reps 20 -G 30 --jobs 1 -o quick"
)]
pub struct ExperimentArgs {
    /// Which experiment.
    #[arg(value_parser = ["s-sweep", "k-sweep", "f-sweep", "operators", "all"])]
    pub name: String,
    /// Repetitions per setting (1 to 10000).
    #[arg(long, default_value_t = 100, value_parser = super::common::count_in(1, 10_000))]
    pub reps: usize,
    /// Seed: repetition r of every setting uses stream r of it.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[command(flatten)]
    pub users: UsersOptions,
    #[command(flatten)]
    pub run: LoopOptions,
    #[command(flatten)]
    pub jobs: JobsOpt,
    #[command(flatten)]
    pub quiet: QuietOpt,
    /// Output directory (created if missing).
    #[arg(short, long)]
    pub output: PathBuf,
}

pub fn run(args: ExperimentArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(args.reps > 0, "--reps 0: expected at least one repetition");
    let base = args.run.config(MutationOperator::Uniform)?;
    let (users, source) = args.users.load()?;
    create_dir(&args.output)?;
    let names: Vec<&str> = if args.name == "all" {
        EXPERIMENT_NAMES.to_vec()
    } else {
        vec![args.name.as_str()]
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.threads())
        .build()?;
    let quiet = args.quiet.quiet;
    if !quiet {
        eprintln!(
            "facevo experiment: {} repetitions per setting, seed {}, users: {source}",
            args.reps, args.seed
        );
    }
    let mut runs_above =
        String::from("experiment,generation,setting,runs_sim_i_above_0.50,runs_sim_i_above_0.60\n");
    for name in names {
        let exp = experiment(name, &base).expect("names come from the value parser");
        let total = (exp.settings.len() * args.reps) as u64;
        let bar = if quiet {
            indicatif::ProgressBar::hidden()
        } else {
            indicatif::ProgressBar::new(total).with_message(name.to_string())
        };
        let started = Instant::now();
        let runs =
            pool.install(|| run_experiment(&exp, &users, args.reps, args.seed, &|| bar.inc(1)))?;
        bar.finish_and_clear();
        if !quiet {
            eprintln!(
                "{name} ({}): {} runs in {:.2} s",
                exp.figure,
                total,
                started.elapsed().as_secs_f64()
            );
        }
        write_file(&args.output.join(format!("{name}.csv")), runs.summary_csv())?;
        write_file(
            &args.output.join(format!("{name}.svg")),
            &trend_figure_svg(&runs)?,
        )?;
        runs_above.push_str(&runs.runs_above_rows());
        print_sim_i(&runs)?;
        if name == "operators" {
            write_file(&args.output.join("table4.csv"), runs.table4_csv())?;
            write_file(
                &args.output.join("operators-runs-above-0.50.svg"),
                &runs_above_svg(&runs, false)?,
            )?;
            write_file(
                &args.output.join("operators-runs-above-0.60.svg"),
                &runs_above_svg(&runs, true)?,
            )?;
            outln!("{}", runs.table4_text());
        }
    }
    write_file(&args.output.join("runs_above.csv"), &runs_above)?;
    Ok(ExitCode::SUCCESS)
}

/// A short terminal summary: mean simI and mean F at a few generations per setting.
fn print_sim_i(runs: &ExperimentRuns) -> std::io::Result<()> {
    let summary = runs.summary();
    let g = runs.generations();
    let at: Vec<usize> = [1, 5, 10, 20, 30, 40, 50]
        .into_iter()
        .filter(|&x| x <= g)
        .collect();
    outln!(
        "{} ({}): mean simI (mean F) by generation",
        runs.experiment.name,
        runs.experiment.figure
    );
    out!("{:>12}", "setting");
    for t in &at {
        out!("  {:>13}", format!("gen {t}"));
    }
    outln!();
    for (setting, rows) in runs.experiment.settings.iter().zip(&summary) {
        out!("{:>12}", setting.label);
        for &t in &at {
            let r = &rows[t - 1];
            out!(
                "  {:>13}",
                format!("{:.3} ({:.1})", r.sim_i.mean, r.mean_f.mean)
            );
        }
        outln!();
    }
    outln!();
    Ok(())
}
