//! Progress on stderr when it is a terminal: a bar of runs for `bench` and `sweep`, a bar of
//! stages for `reproduce` (whose `wrote …` lines go to stdout).

use super::emit;
use edhdp::error::Error;
use edhdp::study::{Progress, Reporter};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

/// A bar on stderr, hidden when stderr is not a terminal.
pub struct Bar {
    bar: ProgressBar,
}

impl Bar {
    /// A bar drawn with `template` (indicatif's syntax).
    fn new(template: &str) -> Self {
        let bar = if std::io::stderr().is_terminal() {
            ProgressBar::new(0)
        } else {
            ProgressBar::hidden()
        };
        bar.set_style(
            ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Self { bar }
    }

    /// The bar of a bench or a sweep: runs done of runs to do.
    pub fn runs() -> Self {
        Self::new("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ~{eta} left")
    }

    /// The bar of `reproduce`: stages done, and the current stage.
    pub fn stages() -> Self {
        let bar = Self::new("{bar:30} {pos}/{len} {msg}, {elapsed} elapsed");
        bar.bar
            .enable_steady_tick(std::time::Duration::from_millis(500));
        bar
    }
}

impl Progress for Bar {
    fn start(&self, runs: u64) {
        self.bar.set_length(runs);
    }

    fn run_done(&self) {
        self.bar.inc(1);
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Reporter for Bar {
    fn start(&self, stages: u64) {
        self.bar.set_length(stages);
    }

    fn stage(&self, what: String) {
        self.bar.set_message(what);
    }

    fn step(&self) {
        self.bar.inc(1);
    }

    fn say(&self, line: String) -> Result<(), Error> {
        self.bar.suspend(|| emit(&format!("{line}\n")))
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}
