//! `edhdp simulate`: an open-loop input sequence through a plant, the states as CSV.

use super::{emit, parse_list, plant};
use crate::error::Error;
use clap::Args;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The plant (see `edhdp plants`).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(crate::plants::NAMES))]
    pub plant: String,
    /// Initial state, comma-separated. [default: the plant's]
    #[arg(long, allow_hyphen_values = true)]
    pub x0: Option<String>,
    /// Controls, one step per line (comma-separated if the plant has several inputs); blank
    /// lines and lines starting with # are skipped.
    #[arg(long)]
    pub inputs: PathBuf,
}

/// Reads the controls of an inputs file: one row of `n` numbers per step.
fn read_inputs(path: &Path, n: usize) -> Result<Vec<Vec<f64>>, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::input(path, format!("cannot read: {e}")))?;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let row = parse_list("inputs", line)
            .map_err(|e| Error::input(path, format!("line {}: {e}", i + 1)))?;
        if row.len() != n {
            return Err(Error::input(
                path,
                format!("line {}: {} values, the plant takes {n}", i + 1, row.len()),
            ));
        }
        rows.push(row);
    }
    Ok(rows)
}

pub fn run(args: SimulateArgs) -> Result<(), Error> {
    let mut p = plant(&args.plant)?;
    let x0 = match &args.x0 {
        Some(s) => parse_list("--x0", s)?,
        None => p.default_x0(),
    };
    p.reset(&x0)
        .map_err(|e| Error::usage(format!("--x0: {e} (plant {})", p.name())))?;
    let inputs = read_inputs(&args.inputs, p.control_dim())?;
    let mut out = p.state_names().join(",");
    out.push('\n');
    let row = |out: &mut String, x: &[f64]| {
        let cells: Vec<String> = x.iter().map(|v| v.to_string()).collect();
        let _ = writeln!(out, "{}", cells.join(","));
    };
    row(&mut out, p.state());
    for (k, u) in inputs.iter().enumerate() {
        p.step(u);
        if p.state().iter().any(|v| !v.is_finite()) {
            return Err(Error::input(
                &args.inputs,
                format!("the state is not finite after step {k}"),
            ));
        }
        row(&mut out, p.state());
    }
    emit(&out);
    Ok(())
}
