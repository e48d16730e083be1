//! `edhdp export`: a results file in github-action-benchmark's or Bencher's format.

use super::emit;
use clap::{Args, ValueEnum};
use edhdp::error::Error;
use edhdp::results;
use std::path::PathBuf;

/// The formats `export` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// github-action-benchmark, tool `customSmallerIsBetter`: `[{name, unit, value, range}]`.
    Github,
    /// Bencher Metric Format: `{benchmark: {measure: {value, lower_value, upper_value}}}`.
    Bencher,
}

/// Arguments of `export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// A results file of `bench`, `sweep` or `merge`.
    pub file: PathBuf,
    /// The format (`--export` is an older spelling of this option).
    #[arg(long, visible_alias = "export", value_enum)]
    pub format: Format,
    /// Write here instead of stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite --out if it exists.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: ExportArgs) -> Result<(), Error> {
    let file = results::read(&args.file)?;
    let value = match args.format {
        Format::Github => edhdp::results::export::github(&file),
        Format::Bencher => edhdp::results::export::bencher(&file),
    };
    match &args.out {
        Some(path) => {
            let _lock = edhdp::results::files::prepare(path, args.force)?;
            Ok(results::write_json(path, &value)?)
        }
        None => {
            let mut text = serde_json::to_string_pretty(&value).unwrap_or_default();
            text.push('\n');
            emit(&text)?;
            Ok(())
        }
    }
}
