//! The library's `bench` and `sweep` (`edhdp::study`) as functions of keyword arguments that
//! return their results file as JSON text, writing it only to the `out` they are given; the
//! check of a sweep's arguments, and results files read, merged and written.

use crate::errors::{library_error, option_error};
use crate::keywords::{settings, Keywords};
use edhdp::algorithm::trigger::TriggerSpec;
use edhdp::error::Error;
use edhdp::experiment::jobs::{jobs, Shard};
use edhdp::plants::Plant;
use edhdp::results::files::Output;
use edhdp::results::meta::Meta;
use edhdp::results::{self, ResultsFile};
use edhdp::study::{
    bench, bench_outputs, execute, plant_names, sweep_cells, sweep_triggers, Bench, Plan, Quiet,
};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The results file as JSON text.
pub(crate) fn json(file: &ResultsFile) -> PyResult<String> {
    serde_json::to_value(file)
        .and_then(|v| serde_json::to_string(&v))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The plant of a bench's keyword arguments (`plant`, default `linear`), built.
pub(crate) fn bench_plant(kw: &Keywords<'_>) -> PyResult<Box<dyn Plant>> {
    let name: String = kw
        .get("plant", "a plant name")?
        .unwrap_or_else(|| "linear".into());
    edhdp::study::plant(&name).map_err(|e| kw.error(e))
}

/// The trigger of a bench's keyword arguments: `trigger` (`RULE:P`) or `beta` (the paper's
/// rule), at most one (the library's `study::bench_trigger`). With it, the keyword that gave
/// it (`beta` when neither did: `paper:0` is `beta`'s default), which [`trigger_error`] names.
pub(crate) fn bench_trigger(kw: &Keywords<'_>) -> PyResult<(TriggerSpec, &'static str)> {
    let beta = kw.f64("beta")?;
    let trigger = kw.parsed("trigger", |s| s.parse::<TriggerSpec>())?;
    let source = if trigger.is_some() { "trigger" } else { "beta" };
    let t = edhdp::study::bench_trigger(beta, trigger).map_err(|e| kw.error(e))?;
    Ok((t, source))
}

/// A library error of a configuration as its Python exception ([`Keywords::error`]), except
/// that a refusal of the trigger rule (field `trigger`: `rule paper:0.1 needs …`) given by
/// `beta` names `beta`, the keyword the caller wrote.
pub(crate) fn trigger_error(kw: &Keywords<'_>, e: Error, source: &str) -> PyErr {
    match &e {
        Error::Invalid(bad) if source == "beta" && bad.field == "trigger" => {
            if bad.labelled {
                kw.bad("beta", &bad.msg)
            } else {
                option_error(Some("beta"), e.to_string())
            }
        }
        _ => kw.error(e),
    }
}

/// `edhdp.bench`: one configuration over several seeds (the library's `study::bench`), with
/// the GIL released; returns the results file as JSON text, and writes it to `out` only when
/// `out` is given. `options` are the keyword arguments (`plant`, `beta` or `trigger`, `out`,
/// `trace`, `force`, `threads`, and every run setting).
#[pyfunction]
pub(crate) fn run_bench(py: Python<'_>, options: Bound<'_, PyDict>) -> PyResult<String> {
    let kw = Keywords::new(&options)?;
    let plant = bench_plant(&kw)?;
    let (trigger, source) = bench_trigger(&kw)?;
    let out = kw.path("out")?;
    let trace = kw.path("trace")?;
    let force = kw.bool("force")?.unwrap_or(false);
    let threads = kw.usize("threads")?.unwrap_or(0);
    let settings = settings(&kw)?;
    kw.finish()?;
    let (config, init) = settings
        .config(plant.as_ref(), trigger)
        .map_err(|e| trigger_error(&kw, e, source))?;
    let file = py.detach(|| -> Result<ResultsFile, Error> {
        let (out, trace) = bench_outputs(out.as_deref(), trace.as_deref(), force)?;
        bench(
            Bench {
                config,
                init,
                threads,
                out,
                trace,
            },
            &Quiet,
        )
    });
    json(&file.map_err(|e| kw.error(e))?)
}

/// The plants and the trigger rules of a sweep's keyword arguments (`plant`, `betas` or
/// `triggers`), taken from `kw`.
fn sweep_choice(kw: &Keywords<'_>) -> PyResult<(Vec<String>, Option<Vec<TriggerSpec>>)> {
    let given = kw
        .texts_given("plant")?
        .unwrap_or_else(|| vec!["all".to_string()]);
    let plants = plant_names(&given).map_err(|e| kw.error(e))?;
    let betas = kw.list("betas")?;
    let triggers = kw.texts_given("triggers")?.map(|t| t.join(" "));
    let given = sweep_triggers(betas.as_deref(), triggers.as_deref()).map_err(|e| kw.error(e))?;
    Ok((plants, given))
}

/// A sweep's output arguments (`out`, `shard`, `resume`, `force`, `threads`), taken from `kw`.
/// That `resume` needs `out` is the library's check (`study::execute`), named `resume`.
struct SweepOutput {
    out: Option<PathBuf>,
    shard: Option<Shard>,
    resume: bool,
    force: bool,
    threads: usize,
}

fn sweep_output(kw: &Keywords<'_>) -> PyResult<SweepOutput> {
    let out = kw.path("out")?;
    let shard = kw.parsed("shard", |s| s.parse::<Shard>())?;
    Ok(SweepOutput {
        out,
        shard,
        resume: kw.bool("resume")?.unwrap_or(false),
        force: kw.bool("force")?.unwrap_or(false),
        threads: kw.usize("threads")?.unwrap_or(0),
    })
}

/// `edhdp.sweep`: every (plant, trigger) cell over the same seeds (the library's
/// `study::execute` of `study::sweep_cells`), with the GIL released; returns the results file
/// as JSON text, and writes it to `out` (with a checkpoint after finished cells) only when
/// `out` is given. `options` are the keyword arguments (`plant`, `betas` or `triggers`,
/// `out`, `shard`, `resume`, `force`, `threads`, and every run setting).
#[pyfunction]
pub(crate) fn run_sweep(py: Python<'_>, options: Bound<'_, PyDict>) -> PyResult<String> {
    let kw = Keywords::new(&options)?;
    let (plants, given) = sweep_choice(&kw)?;
    let o = sweep_output(&kw)?;
    let settings = settings(&kw)?;
    kw.finish()?;
    let file = py.detach(|| -> Result<ResultsFile, Error> {
        let cells = sweep_cells(&plants, given.as_deref(), &settings)?;
        let out = o
            .out
            .map(|out| Output::prepare(&out, o.force || o.resume))
            .transpose()?;
        execute(
            &Plan {
                kind: "sweep",
                cells,
                shard: o.shard,
                threads: o.threads,
                out,
                resume: o.resume,
                force: o.force,
            },
            &Quiet,
        )
    });
    json(&file.map_err(|e| kw.error(e))?)
}

/// `edhdp.distributed`'s check of a sweep's keyword arguments before anything is submitted:
/// the same checks as `run_sweep` (every keyword known and valid, every cell's configuration
/// valid), without running anything. Returns the number of (cell, seed) jobs of the sweep (of
/// its `shard` when one is given); raises `OptionError` naming a bad argument. `out`,
/// `resume`, `force` and `threads` are checked and ignored: a `resume` without `out`, which
/// the library refuses when the plan runs, is not seen here (`edhdp.distributed` sets both).
#[pyfunction]
pub(crate) fn check_sweep(options: Bound<'_, PyDict>) -> PyResult<usize> {
    let kw = Keywords::new(&options)?;
    let (plants, given) = sweep_choice(&kw)?;
    let o = sweep_output(&kw)?;
    let settings = settings(&kw)?;
    kw.finish()?;
    let cells = sweep_cells(&plants, given.as_deref(), &settings).map_err(|e| kw.error(e))?;
    Ok(jobs(&cells, o.shard).len())
}

/// A results file given as JSON text, parsed and checked as the library reads a file
/// (`results::parse`); `name` names it in errors, `argument` is the argument that gave it.
fn parse_results(name: &str, text: &str, argument: &str) -> PyResult<ResultsFile> {
    results::parse(std::path::Path::new(name), text.as_bytes())
        .map_err(|e| library_error(e, Some(argument)))
}

/// `edhdp merge` of results files given as JSON texts (shard files from `run_sweep` with
/// `shard`): the library's `results::merge::merge`, refusing a missing or unfinished shard by
/// name. Returns the merged file as JSON text.
#[pyfunction]
pub(crate) fn merge(py: Python<'_>, texts: Vec<String>) -> PyResult<String> {
    let merged = py.detach(|| -> PyResult<ResultsFile> {
        let files = texts
            .iter()
            .enumerate()
            .map(|(i, text)| {
                let name = format!("results #{}", i + 1);
                Ok((name.clone(), parse_results(&name, text, "texts")?))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let threads = files.iter().map(|(_, f)| f.meta.threads).max().unwrap_or(1);
        edhdp::results::merge::merge(&files, Meta::now(threads))
            .map_err(|e| library_error(e, Some("texts")))
    })?;
    json(&merged)
}

/// Reads and checks the results file at `path` (schema, consistency) as the library does;
/// returns it as JSON text. Raises `OptionError` (`argument` `"path"`) naming the file when it
/// is unusable.
#[pyfunction]
pub(crate) fn read_results(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    let file = py
        .detach(|| results::read(&path))
        .map_err(|e| library_error(e, Some("path")))?;
    json(&file)
}

/// `edhdp.distributed`'s check of an output before anything is submitted: the library's own
/// preparation of an output (`Output::prepare`: not a folder, not under a file, an existing
/// file only with `force`, a device written in place; missing folders created), then let go.
/// Raises `OptionError` or `OSError` naming `argument`, as a run given `out` would before its
/// work.
#[pyfunction]
pub(crate) fn check_output(
    py: Python<'_>,
    path: &Bound<'_, PyAny>,
    force: &Bound<'_, PyAny>,
    argument: &str,
) -> PyResult<()> {
    let options = PyDict::new(py);
    options.set_item(argument, path)?;
    options.set_item("force", force)?;
    let kw = Keywords::new(&options)?;
    let Some(out) = kw.path(argument)? else {
        return Err(kw.bad(argument, "expected a path, got None"));
    };
    let force = kw.bool("force")?.unwrap_or(false);
    py.detach(|| Output::prepare(&out, force).map(drop))
        .map_err(|e| kw.error(e))
}

/// Writes a results file given as JSON text to `path`, checked, locked and atomically (the
/// library's output files); refuses an existing file unless `force`.
#[pyfunction]
#[pyo3(signature = (text, path, force = false))]
pub(crate) fn write_results(
    py: Python<'_>,
    text: String,
    path: PathBuf,
    force: bool,
) -> PyResult<()> {
    let file = parse_results(&path.display().to_string(), &text, "text")?;
    py.detach(|| -> Result<(), Error> {
        let _lock = edhdp::results::files::prepare(&path, force)?;
        results::write_json(&path, &file)
    })
    .map_err(|e| library_error(e, Some("path")))
}
