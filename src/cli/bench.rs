//! `edhdp bench`: one configuration over several seeds, a summary table and a JSON results file.

use super::options::RunArgs;
use super::progress::Bar;
use super::runs::{fresh, RUNS_DIR};
use super::table::{num, Table};
use super::{emit, plant};
use clap::Args;
use edhdp::algorithm::trigger::TriggerSpec;
use edhdp::error::Error;
use edhdp::experiment::metrics::STEPS_TO_SUCCESS;
use edhdp::results::Cell;
use edhdp::study::{bench, bench_outputs, bench_trigger, Bench};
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
    #[arg(long, allow_hyphen_values = true, conflicts_with = "trigger")]
    pub beta: Option<f64>,
    /// The trigger rule RULE:PARAMETER (the rules of the registry; docs/algorithm.md).
    #[arg(long, value_parser = clap::value_parser!(TriggerSpec),
          help = format!("The trigger rule RULE:PARAMETER: {} (docs/algorithm.md). [default: paper:0]",
                         super::rules_with_parameters()))]
    pub trigger: Option<TriggerSpec>,
    /// The results file. [default: a new runs/bench-PLANT-betaBETA[-N].json, or
    /// runs/bench-PLANT-RULEPARAMETER[-N].json for another rule]
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write a per-step CSV of the first run (k, state, u, event, V, threshold, weight norms).
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Worker threads; 0 is one per core. Results do not depend on it.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0)]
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
    let plant = plant(&args.plant)?;
    let trigger = bench_trigger(args.beta, args.trigger)?;
    let (config, init) = args.run.settings()?.config(plant.as_ref(), trigger)?;
    // Every output is checked and locked before the work starts.
    let (out, trace) = bench_outputs(args.out.as_deref(), args.trace.as_deref(), args.force)?;
    let out = match out {
        Some(out) => out,
        None => fresh(
            Path::new(RUNS_DIR),
            &default_stem(&config.plant, &config.agent.trigger),
            "json",
        )?,
    };
    let (seed, out_path) = (config.seed, out.path().to_path_buf());
    let file = bench(
        Bench {
            config,
            init,
            threads: args.threads,
            out: Some(out),
            trace,
        },
        &Bar::runs(),
    )?;
    let mut done = summary(&file.cells[0]);
    if let Some(note) = past_useful_range(&file.cells[0]) {
        done.push_str(&note);
    }
    let _ = writeln!(done, "wrote {}", out_path.display());
    if let Some(t) = &args.trace {
        let _ = writeln!(done, "wrote {} (trace of seed {seed})", t.display());
    }
    emit(&done)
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
    let preset = edhdp::experiment::protocol::Protocol::preset(c.protocol, &c.plant);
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
        "bench {}: {}{}, {} steps{}, seeds {}..{}",
        config.plant,
        if config.learner == edhdp::algorithm::learner::DEFAULT {
            String::new()
        } else {
            format!("learner {}, ", config.learner)
        },
        describe(&config.agent.trigger),
        config.steps,
        config
            .step_budget
            .map_or(String::new(), |b| format!(", step budget {b}")),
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
    if let Some(st) = agg.metrics.get(STEPS_TO_SUCCESS) {
        let _ = writeln!(
            s,
            "steps to success: median {} over the {} runs that succeeded ({} in the table)",
            st.median, st.n, STEPS_TO_SUCCESS
        );
    }
    if let Some(cpu) = cell.cpu_seconds_per_success() {
        let _ = writeln!(
            s,
            "CPU seconds per success: {} ({} s of CPU over {} successes; machine-dependent)",
            num(cpu),
            num(cell.timing.cpu_seconds.unwrap_or_default()),
            agg.successes
        );
    }
    if let Some(y) = &cell.yardstick {
        let _ = writeln!(
            s,
            "J / J_LQR = {} (median over {} runs; of the means {}: cost {} against the LQR's {} on the same seeds)",
            num(y.median_ratio),
            y.runs,
            num(y.ratio),
            num(y.cost),
            num(y.lqr_cost)
        );
    }
    s
}
