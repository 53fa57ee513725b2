//! Batch progress on stderr: a bar on a terminal, plain log lines otherwise, nothing when quiet.

use facevo::batch::{Outcome, Progress};
use std::io::IsTerminal;

pub enum BatchProgress {
    Quiet,
    Bar(indicatif::ProgressBar),
    Lines { total: usize, done: usize },
}

impl BatchProgress {
    pub fn new(quiet: bool) -> Self {
        if quiet {
            BatchProgress::Quiet
        } else if std::io::stderr().is_terminal() {
            BatchProgress::Bar(indicatif::ProgressBar::hidden())
        } else {
            BatchProgress::Lines { total: 0, done: 0 }
        }
    }

    pub fn finish(&mut self) {
        if let BatchProgress::Bar(b) = self {
            b.finish_and_clear();
        }
    }
}

impl Progress for BatchProgress {
    fn start(&mut self, total: usize) {
        match self {
            BatchProgress::Bar(b) => {
                *b = indicatif::ProgressBar::new(total as u64).with_style(
                    indicatif::ProgressStyle::with_template(
                        "{elapsed_precise} [{bar:40}] {pos}/{len} {msg} (eta {eta})",
                    )
                    .expect("valid template")
                    .progress_chars("=> "),
                );
            }
            BatchProgress::Lines { total: t, .. } => *t = total,
            BatchProgress::Quiet => {}
        }
    }

    fn waiting(&mut self, lock: &std::path::Path) {
        if !matches!(self, BatchProgress::Quiet) {
            eprintln!(
                "waiting for another facevo run writing into the same directory to finish ({} is locked)",
                lock.display()
            );
        }
    }

    fn done(&mut self, name: &str, outcome: &Outcome) {
        let what = outcome_text(outcome);
        match self {
            BatchProgress::Bar(b) => {
                b.set_message(name.to_string());
                b.inc(1);
                if let Outcome::Failed(_) = outcome {
                    b.println(format!("{name}: {what}"));
                }
            }
            BatchProgress::Lines { total, done } => {
                *done += 1;
                eprintln!("[{done}/{total}] {name}: {what}");
            }
            BatchProgress::Quiet => {}
        }
    }
}

/// One arm's render progress as log lines naming the arm (arms render at once, so a bar per
/// arm would overwrite the others); nothing when quiet.
pub struct ArmLines {
    arm: String,
    quiet: bool,
    total: usize,
    done: usize,
}

impl ArmLines {
    pub fn new(arm: &str, quiet: bool) -> Self {
        ArmLines {
            arm: arm.to_string(),
            quiet,
            total: 0,
            done: 0,
        }
    }
}

impl Progress for ArmLines {
    fn start(&mut self, total: usize) {
        self.total = total;
    }

    fn done(&mut self, name: &str, outcome: &Outcome) {
        self.done += 1;
        if self.quiet {
            return;
        }
        let what = outcome_text(outcome);
        eprintln!("[{} {}/{}] {name}: {what}", self.arm, self.done, self.total);
    }
}

/// What happened to one animation, in words.
fn outcome_text(outcome: &Outcome) -> String {
    match outcome {
        Outcome::Rendered { frames } => format!("rendered ({frames} frames)"),
        Outcome::Skipped => "up to date, skipped".to_string(),
        Outcome::Failed(e) => format!("FAILED: {e}"),
    }
}
