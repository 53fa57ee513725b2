//! `facevo experiment`: the paper's simulated-user experiments (SPEC §8), CSV and SVG out.

use super::common::{create_dir, write_file, JobsOpt, LoopOptions, QuietOpt, UsersOptions};
use facevo::iga::experiment::{experiment, run_experiment, ExperimentRuns, EXPERIMENT_NAMES};
use facevo::iga::mutation::MutationOperator;
use facevo::iga::plots::{runs_above_svg, trend_figure_svg};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(clap::Args)]
#[command(
    after_help = "NAME: s-sweep (Fig 12), k-sweep (Fig 13), f-sweep (Fig 14), operators (Fig 15-17, Table 4), all.\n\
Writes DIR/NAME.csv and DIR/NAME.svg per experiment, DIR/runs_above.csv for all of them, and for\n\
operators DIR/table4.csv, DIR/operators-runs-above-0.50.svg (Fig 16), DIR/operators-runs-above-0.60.svg (Fig 17);\n\
DIR/experiment.json records the settings. A folder holding results of other settings is refused.\n\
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
    #[arg(long, default_value_t = 1, value_parser = super::common::parse_seed)]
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
    #[arg(short, long, value_parser = super::common::parse_folder())]
    pub output: PathBuf,
}

pub fn run(args: ExperimentArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(args.reps > 0, "--reps 0: expected at least one repetition");
    let base = args.run.config(MutationOperator::Uniform)?;
    let (users, source) = args.users.load()?;
    let names: Vec<&str> = if args.name == "all" {
        EXPERIMENT_NAMES.to_vec()
    } else {
        vec![args.name.as_str()]
    };
    let mut record = RunRecord {
        facevo_experiment: 1,
        seed: args.seed,
        reps: args.reps,
        users: users_digest(&args.users, &source)?,
        population: base.population_size,
        generations: base.generations,
        pc: base.breeding.crossover_rate,
        pm: base.breeding.mutation_rate,
        experiments: Vec::new(),
    };
    let earlier = check_earlier_run(&args.output, &record)?;
    create_dir(&args.output)?;
    // Recorded first, so that a run stopped half-way can be run again into the folder.
    record.experiments = earlier.map(|e| e.experiments).unwrap_or_default();
    write_record(&args.output, &record)?;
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
    let mut runs_above: std::collections::HashMap<&str, String> = Default::default();
    for &name in &names {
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
        runs_above.insert(name, runs.runs_above_rows());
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
    // Rows of the folder's other experiments (same settings, checked above) stay, in the
    // order `all` writes them.
    let runs_above_path = args.output.join("runs_above.csv");
    let kept = match std::fs::read_to_string(&runs_above_path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => anyhow::bail!("cannot read {}: {e}", runs_above_path.display()),
    };
    for line in kept.lines().skip(1) {
        let Some(name) = EXPERIMENT_NAMES
            .iter()
            .find(|n| line.split(',').next() == Some(n))
        else {
            continue;
        };
        if !names.contains(name) {
            let rows = runs_above.entry(name).or_default();
            rows.push_str(line);
            rows.push('\n');
        }
    }
    let mut csv =
        String::from("experiment,generation,setting,runs_sim_i_above_0.50,runs_sim_i_above_0.60\n");
    for name in EXPERIMENT_NAMES {
        if let Some(rows) = runs_above.get(name) {
            csv.push_str(rows);
        }
    }
    write_file(&runs_above_path, &csv)?;
    // The folder holds what it held before and what this run wrote, in `all`'s order.
    record.experiments = (EXPERIMENT_NAMES.iter())
        .filter(|n| runs_above.contains_key(*n) || record.experiments.iter().any(|e| e == *n))
        .map(|n| n.to_string())
        .collect();
    write_record(&args.output, &record)?;
    Ok(ExitCode::SUCCESS)
}

fn write_record(dir: &Path, record: &RunRecord) -> anyhow::Result<()> {
    let json = serde_json::to_string_pretty(record)? + "\n";
    write_file(&dir.join(RECORD), json)
}

/// What the users are, for the record: the built-in draw by its seed, a file by its content
/// (so an edited file is noticed and another path to the same file is not).
fn users_digest(users: &super::common::UsersOptions, source: &str) -> anyhow::Result<String> {
    match &users.users {
        None => Ok(source.to_string()),
        Some(path) => {
            let bytes = facevo::fsutil::read_limited(path, facevo::fsutil::MAX_TEXT_INPUT_BYTES)
                .map_err(|e| anyhow::anyhow!("--users {}: {e}", path.display()))?;
            Ok(format!(
                "file with sha256 {}",
                facevo::batch::bytes_hash([bytes.as_slice()])
            ))
        }
    }
}

/// `DIR/experiment.json`: the settings every result file in the folder was made with.
const RECORD: &str = "experiment.json";

/// What a folder's results depend on, so that runs with other settings never mix there.
#[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
#[serde(deny_unknown_fields)]
struct RunRecord {
    facevo_experiment: u32,
    seed: u64,
    reps: usize,
    users: String,
    population: usize,
    generations: usize,
    pc: f64,
    pm: f64,
    /// The experiments whose files the folder holds.
    experiments: Vec<String>,
}

/// The folder's earlier run, if any, refused unless its settings are this run's: results of
/// two settings side by side (and `runs_above.csv` holding only the last run's rows) could not
/// be told apart afterwards.
fn check_earlier_run(dir: &Path, this: &RunRecord) -> anyhow::Result<Option<RunRecord>> {
    let path = dir.join(RECORD);
    let refuse = |why: String| {
        anyhow::anyhow!(
            "{}: {why}; this run's results would mix with them: write elsewhere with -o, or \
             remove them",
            dir.display()
        )
    };
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let results: Vec<String> = (EXPERIMENT_NAMES.iter())
                .map(|n| format!("{n}.csv"))
                .chain(["runs_above.csv".to_string(), "table4.csv".to_string()])
                .filter(|f| dir.join(f).exists())
                .collect();
            return match results.first() {
                None => Ok(None),
                Some(first) => Err(refuse(format!(
                    "holds {first} from a run whose settings were not recorded (no {RECORD})"
                ))),
            };
        }
        Err(e) => return Err(anyhow::anyhow!("cannot read {}: {e}", path.display())),
    };
    let earlier: RunRecord =
        serde_json::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let mut differ = Vec::new();
    let mut field = |name: &str, was: String, now: String| {
        if was != now {
            differ.push(format!("{name} {was} (now {now})"));
        }
    };
    field("seed", earlier.seed.to_string(), this.seed.to_string());
    field("reps", earlier.reps.to_string(), this.reps.to_string());
    field("users", earlier.users.clone(), this.users.clone());
    field(
        "-N",
        earlier.population.to_string(),
        this.population.to_string(),
    );
    field(
        "-G",
        earlier.generations.to_string(),
        this.generations.to_string(),
    );
    field("pc", earlier.pc.to_string(), this.pc.to_string());
    field("pm", earlier.pm.to_string(), this.pm.to_string());
    if differ.is_empty() {
        Ok(Some(earlier))
    } else {
        Err(refuse(format!(
            "holds results of {} made with {}",
            earlier.experiments.join(", "),
            differ.join(", ")
        )))
    }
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
