//! `edhdp bench`: one configuration over several seeds, a summary table and a JSON results file.

use super::execute::{execute, Plan};
use super::options::RunArgs;
use super::table::{num, Table};
use super::{emit, plant};
use crate::algorithm::trigger::TriggerSpec;
use crate::error::Error;
use crate::experiment::jobs::CellSpec;
use crate::experiment::runner::run as run_one;
use crate::experiment::trace::Trace;
use crate::results::files;
use crate::results::{write_atomic, Cell, ResultsFile};
use clap::Args;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// The plant (see `edhdp plants`).
    #[arg(long, default_value = "linear",
          value_parser = clap::builder::PossibleValuesParser::new(edhdp_plants::NAMES))]
    pub plant: String,
    /// β >= 0, the scale of the event threshold (eq. 25); 0 is time-driven dHDP. Shorthand for
    /// --trigger paper:BETA. [default: 0]
    #[arg(long, allow_negative_numbers = true, conflicts_with = "trigger")]
    pub beta: Option<f64>,
    /// The trigger rule RULE:PARAMETER: paper:β (eq. 25), periodic:h, relative:σ,
    /// absolute:ε, value:ρ (docs/algorithm.md). [default: paper:0]
    #[arg(long, value_parser = clap::value_parser!(TriggerSpec))]
    pub trigger: Option<TriggerSpec>,
    /// The results file. [default: a new runs/bench-PLANT-betaBETA[-N].json, or
    /// runs/bench-PLANT-RULEPARAMETER[-N].json for another rule]
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write a per-step CSV of the first run (k, state, u, event, V, threshold, weight norms).
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Worker threads; 0 is one per core. Results do not depend on it.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0)]
    pub threads: usize,
    /// Overwrite the results file if it exists.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub run: RunArgs,
}

/// The stem of a bench's default results file: `bench-PLANT-betaBETA` for the paper's rule,
/// `bench-PLANT-RULEPARAMETER` for another.
fn default_stem(plant: &str, trigger: &TriggerSpec) -> String {
    match trigger.beta() {
        Some(beta) => format!("bench-{plant}-beta{beta}"),
        None => format!("bench-{plant}-{}{}", trigger.rule, trigger.parameter),
    }
}

pub fn run(args: BenchArgs) -> Result<(), Error> {
    let (_, done) = results(args)?;
    emit(&done)
}

/// Runs the bench and writes its results file; returns the file and the summary to print.
pub fn results(args: BenchArgs) -> Result<(ResultsFile, String), Error> {
    let mut plant = plant(&args.plant)?;
    let trigger = match args.trigger {
        Some(t) => t,
        None => {
            // -0 is 0: one β, one spelling.
            let t = TriggerSpec::paper(args.beta.unwrap_or(0.0) + 0.0);
            t.check()
                .map_err(|e| Error::usage(format!("--beta: {e}")))?;
            t
        }
    };
    let (config, init) = args.run.config(plant.as_ref(), trigger)?;
    // The plant with the configuration's parameters (checked by `config`).
    plant = config.build_plant().map_err(Error::usage)?;
    let same = |a: &Path, b: &Path| match (std::path::absolute(a), std::path::absolute(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    };
    if let (Some(t), Some(o)) = (&args.trace, &args.out) {
        if same(t, o) {
            return Err(Error::usage("--trace: the same file as --out"));
        }
    }
    // Every output is checked and locked before the work starts.
    let (out, _lock) = match &args.out {
        Some(p) => (p.clone(), files::prepare(p, args.force)?),
        None => files::fresh(
            Path::new(files::RUNS_DIR),
            &default_stem(&config.plant, &config.agent.trigger),
            "json",
        )?,
    };
    let _trace_lock = match &args.trace {
        Some(p) => Some(files::prepare(p, args.force)?),
        None => None,
    };
    if let Some(path) = &args.trace {
        // The first run again, observed step by step: runs are deterministic, so it is the
        // run the results file records.
        let mut trace = Trace::new(plant.state_dim(), plant.control_dim(), config.steps);
        run_one(
            &config,
            plant.as_mut(),
            config.seed,
            init.as_ref(),
            &mut trace,
        )?;
        write_atomic(path, trace.to_csv(plant.state_names()).as_bytes())?;
    }
    let file = execute(Plan {
        kind: "bench",
        cells: vec![CellSpec {
            config: config.clone(),
            init,
        }],
        shard: None,
        threads: args.threads,
        out: out.clone(),
        resume: false,
        force: false,
    })?;
    let mut done = summary(&file.cells[0]);
    if let Some(note) = past_useful_range(&file.cells[0]) {
        done.push_str(&note);
    }
    let _ = writeln!(done, "wrote {}", out.display());
    if let Some(t) = &args.trace {
        let _ = writeln!(
            done,
            "wrote {} (trace of seed {})",
            t.display(),
            config.seed
        );
    }
    Ok((file, done))
}

/// One plain line when the events of a cell are essentially only the trial starts (fewer than 2
/// per trial on average): β is then past the plant's useful range of eq. 25.
fn past_useful_range(cell: &Cell) -> Option<String> {
    let c = &cell.config;
    if c.agent.trigger.is_time_driven() {
        return None;
    }
    let events: u64 = cell.runs.iter().map(|o| o.metrics.events).sum();
    let trials: usize = cell.runs.iter().map(|o| o.metrics.trials).sum();
    let per_trial = events as f64 / trials.max(1) as f64;
    if per_trial >= 2.0 {
        return None;
    }
    let preset = crate::experiment::protocol::Protocol::preset(c.protocol, &c.plant);
    let useful: Vec<String> = preset
        .betas
        .iter()
        .filter(|b| **b > 0.0)
        .map(f64::to_string)
        .collect();
    let others: Vec<String> = preset.other_rules.iter().map(ToString::to_string).collect();
    let others = if others.is_empty() {
        String::new()
    } else {
        format!(
            "; fewer updates at equal success come from {}",
            others.join(", ")
        )
    };
    Some(format!(
        "note: {} is past the useful range on {} ({} protocol): {:.2} events per trial, \
         essentially only trial starts, so the networks barely learn; the protocol's sweep grid \
         spans where eq. 25 still learns and where it stops: paper:beta for beta = {}{} (edhdp \
         protocols)\n",
        c.agent.trigger,
        c.plant,
        c.protocol,
        per_trial,
        useful.join(", "),
        others
    ))
}

/// `beta = B` for the paper's rule (as before rules existed), `RULE:P` otherwise.
fn describe(t: &TriggerSpec) -> String {
    match t.beta() {
        Some(b) => format!("beta = {b}"),
        None => format!("trigger {t}"),
    }
}

/// The summary table of a bench: one row per run, then the aggregate.
fn summary(cell: &Cell) -> String {
    let config = &cell.config;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "bench {}: {}, {} steps, seeds {}..{}",
        config.plant,
        describe(&config.agent.trigger),
        config.steps,
        config.seed,
        config.seed + config.seeds as u64 - 1
    );
    let mut t = Table::new(&[
        "seed", "trials", "steps", "events", "updates", "cost", "|x(K)|", "max |x|", "eta",
        "lr viol", "success", "diverged",
    ]);
    for o in &cell.runs {
        let m = &o.metrics;
        t.row(vec![
            o.seed.to_string(),
            m.trials.to_string(),
            m.steps.to_string(),
            m.events.to_string(),
            m.updates.to_string(),
            num(m.cost),
            num(m.final_state_norm),
            num(m.max_state_norm),
            num(m.eta),
            m.lr_violations.to_string(),
            if m.success { "yes" } else { "no" }.into(),
            if m.diverged { "yes" } else { "no" }.into(),
        ]);
    }
    s.push_str(&t.render());
    // Under the table, so that a long cause does not widen it.
    for o in &cell.runs {
        if let Some(d) = &o.metrics.divergence {
            let _ = writeln!(
                s,
                "seed {} diverged at step {}: {}",
                o.seed, d.step, d.cause
            );
        }
    }
    let agg = &cell.aggregate;
    let mut t = Table::new(&["metric", "mean", "median", "std", "min", "max"]);
    for (name, s) in &agg.metrics {
        t.row(vec![
            name.clone(),
            num(s.mean),
            num(s.median),
            num(s.std),
            num(s.min),
            num(s.max),
        ]);
    }
    let _ = writeln!(
        s,
        "success {} of {}; over the {} runs that did not diverge ({} diverged):",
        agg.successes,
        agg.runs,
        agg.runs - agg.diverged,
        agg.diverged,
    );
    s.push_str(&t.render());
    s
}
