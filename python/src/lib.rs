//! The native module `edhdp._edhdp`: a plant of the suite behind a Python class, and the
//! library's `bench` and `sweep` (`edhdp::study`) as functions of keyword arguments that
//! return their results file as JSON text.
//! The Gymnasium environments are written in Python on top of it (`python/edhdp/`).
//!
//! No Rust error or panic reaches Python as such: bad arguments raise `ValueError`, an
//! output that cannot be written raises `OSError`, a non-finite state `RuntimeError`.

#![warn(missing_docs)]

mod evaluate;
mod vector;

use edhdp::algorithm::math::quad_form;
use edhdp::algorithm::trigger::{parse_groups, TriggerSpec};
use edhdp::error::{Error, ErrorKind};
use edhdp::experiment::config::Config;
use edhdp::experiment::config::Redraw;
use edhdp::experiment::jobs::{jobs, Shard};
use edhdp::experiment::noise::NoiseSpec;
use edhdp::experiment::protocol::Protocol;
use edhdp::experiment::runner::{stream_seed, Stream};
use edhdp::experiment::settings::{InitialWeights, Settings};
use edhdp::plants::{self, Plant};
use edhdp::results::files::Output;
use edhdp::results::meta::Meta;
use edhdp::results::{self, read_weights, ResultsFile};
use edhdp::study::{bench, execute, sweep_cells, Bench, Plan, Quiet};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

/// A plant and what an environment needs beside it.
struct Inner {
    plant: Box<dyn Plant>,
    /// The default cost, row-major.
    q: Vec<f64>,
    r: Vec<f64>,
    /// The trial-start stream of the runner ([`Stream::Resets`]).
    resets: Xoshiro256PlusPlus,
    spread: Vec<f64>,
}

/// One plant of the suite, stepped from Python. `NativePlant(name, params)` builds the plant
/// registered as `name` (`plant_names()`), with the physical parameters in `params` (a list
/// of `(name, value)`) instead of their defaults.
#[pyclass(module = "edhdp._edhdp")]
struct NativePlant {
    inner: Mutex<Inner>,
    name: &'static str,
    description: &'static str,
    state_names: Vec<&'static str>,
    control_dim: usize,
}

impl NativePlant {
    fn lock(&self) -> MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// `v` if it is `len` finite numbers, a `ValueError` naming `what` otherwise.
fn check_vector(what: &str, v: &[f64], len: usize) -> PyResult<()> {
    if v.len() != len {
        return Err(PyValueError::new_err(format!(
            "{what} has {} components, the plant takes {len}",
            v.len()
        )));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{what} is not finite")));
    }
    Ok(())
}

#[pymethods]
impl NativePlant {
    #[new]
    #[pyo3(signature = (name, params = Vec::new()))]
    fn new(name: &str, params: Vec<(String, f64)>) -> PyResult<Self> {
        let overrides: Vec<(&str, f64)> = params.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        let plant = plants::with_parameters(name, &overrides)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let cost = plant.default_cost();
        let spread = plant.initial_spread();
        Ok(Self {
            name: plant.name(),
            description: plant.description(),
            state_names: plant.state_names().to_vec(),
            control_dim: plant.control_dim(),
            inner: Mutex::new(Inner {
                plant,
                q: cost.q,
                r: cost.r,
                resets: Xoshiro256PlusPlus::seed_from_u64(stream_seed(0, Stream::Resets)),
                spread,
            }),
        })
    }

    /// The plant's registered name.
    #[getter]
    fn name(&self) -> &'static str {
        self.name
    }

    /// The plant's one-line description.
    #[getter]
    fn description(&self) -> &'static str {
        self.description
    }

    /// Names of the state components, in order.
    #[getter]
    fn state_names(&self) -> Vec<&'static str> {
        self.state_names.clone()
    }

    /// Dimension of the control.
    #[getter]
    fn control_dim(&self) -> usize {
        self.control_dim
    }

    /// The plant's default initial state (the first trial's start in the suite's runs).
    #[getter]
    fn default_x0(&self) -> Vec<f64> {
        self.lock().plant.default_x0()
    }

    /// Half-widths of the box from which a new trial starts (0 for plants that never fail).
    #[getter]
    fn initial_spread(&self) -> Vec<f64> {
        self.lock().spread.clone()
    }

    /// Half-widths of the actuator's range (inf without a limit).
    #[getter]
    fn control_bounds(&self) -> Vec<f64> {
        self.lock().plant.control_bounds()
    }

    /// Half-widths of the box of states that are not a failure (inf where none).
    #[getter]
    fn failure_bounds(&self) -> Vec<f64> {
        self.lock().plant.failure_bounds()
    }

    /// The steps a trial lasts to succeed under the plant's default protocol (`edhdp
    /// protocols`): the environments' default time limit.
    #[getter]
    fn default_steps(&self) -> usize {
        Config::for_plant(self.lock().plant.as_ref()).steps
    }

    /// The rapier plant this plant is an analytic twin of (the registry's `twin_of`), or
    /// `None` for a plant that is no twin.
    #[getter]
    fn twin_of(&self) -> Option<&'static str> {
        plants::row(self.name).and_then(|r| r.twin_of)
    }

    /// The time one step covers, s, or `None` for a plant defined in discrete time (the
    /// linear plant).
    #[getter]
    fn dt(&self) -> Option<f64> {
        self.lock().plant.dt()
    }

    /// The physical parameters as `(name, value, unit)`.
    #[getter]
    fn parameters(&self) -> Vec<(&'static str, f64, &'static str)> {
        self.lock()
            .plant
            .parameters()
            .iter()
            .map(|p| (p.name, p.value, p.unit))
            .collect()
    }

    /// The default cost's `Q` (row-major, m × m).
    #[getter]
    fn q(&self) -> Vec<f64> {
        self.lock().q.clone()
    }

    /// The default cost's `R` (row-major, n × n).
    #[getter]
    fn r(&self) -> Vec<f64> {
        self.lock().r.clone()
    }

    /// The current state.
    fn state(&self) -> Vec<f64> {
        self.lock().plant.state().to_vec()
    }

    /// Whether the current state is a failure.
    fn failed(&self) -> bool {
        self.lock().plant.failed()
    }

    /// Puts the plant in exactly `state`; a `ValueError` for a state of the wrong length or
    /// not finite.
    fn reset(&self, state: Vec<f64>) -> PyResult<()> {
        let mut inner = self.lock();
        inner
            .plant
            .reset(&state)
            .map_err(|e| PyValueError::new_err(format!("state: {e} (plant {})", self.name)))
    }

    /// Restarts the trial-start stream as the suite's run seeded `seed` does; `seed` is an
    /// integer in `[0, 2**64)` (a `TypeError` or `ValueError` naming it otherwise).
    fn seed(&self, seed: &Bound<'_, PyAny>) -> PyResult<()> {
        if seed.is_instance_of::<pyo3::types::PyBool>()
            || !seed.is_instance_of::<pyo3::types::PyInt>()
        {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "seed: expected an integer in [0, 2**64), got {}",
                repr(seed)
            )));
        }
        let seed: u64 = seed.extract().map_err(|_| {
            PyValueError::new_err(format!("seed: {} is not in [0, 2**64)", repr(seed)))
        })?;
        self.lock().resets = Xoshiro256PlusPlus::seed_from_u64(stream_seed(seed, Stream::Resets));
        Ok(())
    }

    /// The next trial start of the stream: each component uniform in `[-h, h]` with `h` the
    /// plant's initial spread, as the suite's runner draws the start of every trial after the
    /// first. For a plant with no spread (it never fails), the default initial state.
    fn sample_start(&self) -> Vec<f64> {
        let mut inner = self.lock();
        let Inner {
            plant,
            resets,
            spread,
            ..
        } = &mut *inner;
        if spread.iter().all(|h| *h <= 0.0) {
            return plant.default_x0();
        }
        let mut x = vec![0.0; plant.state_dim()];
        plant.sample_initial_state(resets, &mut x);
        x
    }

    /// The control the actuator applies for the command `u`.
    fn applied(&self, u: Vec<f64>) -> PyResult<Vec<f64>> {
        check_vector("the action", &u, self.control_dim)?;
        let mut out = vec![0.0; u.len()];
        self.lock().plant.applied(&u, &mut out);
        Ok(out)
    }

    /// One step under the command `u`: returns the new state, the cost `xᵀQx + uᵀRu` of the
    /// state the step started from and the command, and whether the new state is a failure.
    fn step(&self, u: Vec<f64>) -> PyResult<(Vec<f64>, f64, bool)> {
        check_vector("the action", &u, self.control_dim)?;
        let mut inner = self.lock();
        let cost = quad_form(&inner.q, inner.plant.state()) + quad_form(&inner.r, &u);
        inner.plant.step(&u);
        let x = inner.plant.state();
        if x.iter().any(|v| !v.is_finite()) {
            return Err(PyRuntimeError::new_err(format!(
                "the state of plant {} is not finite after the step; reset it",
                self.name
            )));
        }
        Ok((x.to_vec(), cost, inner.plant.failed()))
    }
}

/// The registered plant names, in listing order.
#[pyfunction]
fn plant_names() -> Vec<&'static str> {
    plants::NAMES.to_vec()
}

/// A library error as the Python exception its kind calls for: an output that cannot be
/// written is an `OSError`, a failure of the machine a `RuntimeError`, anything else (a bad
/// argument, an unusable input file, an output that exists) a `ValueError`.
fn py_error(e: Error) -> PyErr {
    match e.kind() {
        ErrorKind::Io => PyOSError::new_err(e.to_string()),
        ErrorKind::Runtime => PyRuntimeError::new_err(e.to_string()),
        ErrorKind::Exists => PyValueError::new_err(format!("{e}: pass force=True to overwrite it")),
        ErrorKind::Invalid | ErrorKind::Input => PyValueError::new_err(e.to_string()),
    }
}

/// The keyword arguments of `bench` or `sweep`, taken one by one; whatever is left at the end
/// is an unknown keyword.
struct Keywords<'py> {
    dict: Bound<'py, PyDict>,
}

impl<'py> Keywords<'py> {
    /// The value of `key`, removed; `None` when absent or `None`.
    fn take(&self, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        let v = self.dict.get_item(key)?;
        self.dict.del_item(key).ok();
        Ok(v.filter(|v| !v.is_none()))
    }

    /// `key` as a `T`, with a `ValueError` naming it and what it takes.
    fn get<T: for<'a> FromPyObject<'a, 'py>>(&self, key: &str, what: &str) -> PyResult<Option<T>> {
        self.take(key)?
            .map(|v| {
                v.extract::<T>().map_err(|_| {
                    PyValueError::new_err(format!("{key}: expected {what}, got {}", repr(&v)))
                })
            })
            .transpose()
    }

    fn f64(&self, key: &str) -> PyResult<Option<f64>> {
        self.get(key, "a number")
    }

    fn usize(&self, key: &str) -> PyResult<Option<usize>> {
        self.get(key, "a non-negative integer")
    }

    fn bool(&self, key: &str) -> PyResult<Option<bool>> {
        self.get(key, "True or False")
    }

    /// A list of numbers, given as a sequence or as comma-separated text.
    fn list(&self, key: &str) -> PyResult<Option<Vec<f64>>> {
        let Some(v) = self.take(key)? else {
            return Ok(None);
        };
        let bad = || {
            PyValueError::new_err(format!(
                "{key}: expected a list of numbers, got {}",
                repr(&v)
            ))
        };
        if let Ok(text) = v.extract::<String>() {
            return text
                .split(',')
                .map(|p| p.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
                .collect::<Option<Vec<f64>>>()
                .map(Some)
                .ok_or_else(bad);
        }
        v.extract::<Vec<f64>>().map(Some).map_err(|_| bad())
    }

    /// Text items: one string or a sequence of strings.
    fn texts(&self, key: &str) -> PyResult<Vec<String>> {
        let Some(v) = self.take(key)? else {
            return Ok(Vec::new());
        };
        if let Ok(text) = v.extract::<String>() {
            return Ok(vec![text]);
        }
        v.extract::<Vec<String>>().map_err(|_| {
            PyValueError::new_err(format!(
                "{key}: expected a string or a list of strings, got {}",
                repr(&v)
            ))
        })
    }

    /// A path.
    fn path(&self, key: &str) -> PyResult<Option<PathBuf>> {
        self.get(key, "a path")
    }

    /// `text` parsed by `parse`, its error led by `key`.
    fn parsed<T>(
        &self,
        key: &str,
        parse: impl Fn(&str) -> Result<T, Error>,
    ) -> PyResult<Option<T>> {
        self.get::<String>(key, "a string")?
            .map(|s| parse(&s).map_err(|e| PyValueError::new_err(format!("{key}: {e}"))))
            .transpose()
    }

    /// A `ValueError` naming every keyword not taken.
    fn finish(&self) -> PyResult<()> {
        let left: Vec<String> = self.dict.keys().iter().map(|k| k.to_string()).collect();
        if left.is_empty() {
            Ok(())
        } else {
            Err(PyValueError::new_err(format!(
                "unexpected keyword argument{} {}",
                if left.len() > 1 { "s" } else { "" },
                left.iter()
                    .map(|k| format!("'{k}'"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )))
        }
    }
}

fn repr(v: &Bound<'_, PyAny>) -> String {
    v.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// The run settings among `kw` (the options every run takes), each taken out of it.
fn settings(kw: &Keywords<'_>) -> PyResult<Settings> {
    let init = match kw.path("init")? {
        None => None,
        Some(path) => Some(InitialWeights {
            weights: read_weights(&path).map_err(py_error)?,
            source: path,
        }),
    };
    let plant_parameters = match kw.take("plant_param")? {
        None => Vec::new(),
        Some(v) => {
            if let Ok(map) = v.extract::<Vec<(String, f64)>>() {
                map
            } else if let Ok(map) = v.cast::<PyDict>() {
                map.iter()
                    .map(|(k, x)| Ok((k.extract::<String>()?, x.extract::<f64>()?)))
                    .collect::<PyResult<_>>()
                    .map_err(|_| PyValueError::new_err("plant_param: expected {name: number}"))?
            } else {
                let text = v.extract::<String>().map_err(|_| {
                    PyValueError::new_err(format!(
                        "plant_param: expected {{name: number}} or 'NAME=VALUE,…', got {}",
                        repr(&v)
                    ))
                })?;
                text.split(',')
                    .map(|item| {
                        item.split_once('=')
                            .and_then(|(n, x)| {
                                Some((n.trim().to_string(), x.trim().parse::<f64>().ok()?))
                            })
                            .ok_or_else(|| {
                                PyValueError::new_err(format!(
                                    "plant_param: '{}' is not NAME=VALUE",
                                    item.trim()
                                ))
                            })
                    })
                    .collect::<PyResult<_>>()?
            }
        }
    };
    let redraw = match kw.take("redraw")? {
        None => None,
        Some(v) => {
            if v.extract::<String>().is_ok_and(|s| s.trim() == "off") {
                Some(None)
            } else if let Ok((failures, within)) = v.extract::<(usize, usize)>() {
                Some(Some(Redraw { failures, within }))
            } else if let Some((f, w)) = v.extract::<String>().ok().and_then(|s| {
                let (f, w) = s.split_once(',')?;
                Some((f.trim().parse().ok()?, w.trim().parse().ok()?))
            }) {
                Some(Some(Redraw {
                    failures: f,
                    within: w,
                }))
            } else {
                return Err(PyValueError::new_err(format!(
                    "redraw: expected (failures, within), 'F,W' or 'off', got {}",
                    repr(&v)
                )));
            }
        }
    };
    Ok(Settings {
        protocol: kw.parsed("protocol", |s| s.parse::<Protocol>())?,
        learner: kw.get("learner", "a learner's name (dhdp, lqr)")?,
        seeds: kw.usize("seeds")?,
        seed: kw.get("seed", "a non-negative integer")?.unwrap_or(0),
        steps: kw.usize("steps")?,
        max_trials: kw.usize("max_trials")?,
        failure_cost: kw.f64("failure_cost")?,
        init,
        noise: kw
            .texts("noise")?
            .iter()
            .map(|s| {
                s.parse::<NoiseSpec>()
                    .map_err(|e| PyValueError::new_err(format!("noise: {e}")))
            })
            .collect::<PyResult<_>>()?,
        x0: kw.list("x0")?,
        q: kw.list("q")?,
        r: kw.list("r")?,
        l_c: kw.f64("l_c")?,
        l_a: kw.f64("l_a")?,
        rate_decrement: kw.f64("rate_decrement")?,
        rate_every: kw.usize("rate_every")?,
        rate_floor: kw.f64("rate_floor")?,
        alpha: kw.f64("alpha")?,
        critic_hidden: kw.usize("critic_hidden")?,
        actor_hidden: kw.usize("actor_hidden")?,
        critic_bias: kw.bool("critic_bias")?,
        input_scale: kw.list("input_scale")?,
        init_range: kw.f64("init_range")?,
        critic_cycles: kw.usize("critic_cycles")?,
        actor_cycles: kw.usize("actor_cycles")?,
        critic_tolerance: kw.f64("critic_tolerance")?,
        actor_tolerance: kw.f64("actor_tolerance")?,
        learn_input_weights: kw.bool("learn_input_weights")?,
        critic_rescale: kw.f64("critic_rescale")?,
        bipolar_output: kw.bool("bipolar_output")?,
        critic_first: kw.bool("critic_first")?,
        bang_bang: kw.f64("bang_bang")?,
        dead_band: kw.f64("dead_band")?,
        plant_parameters,
        trial_spread: kw.list("trial_spread")?,
        redraw,
        divergence_limit: kw.f64("divergence_limit")?,
    })
}

/// The results file as JSON text.
fn json(file: &ResultsFile) -> PyResult<String> {
    serde_json::to_value(file)
        .and_then(|v| serde_json::to_string(&v))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The plant of a bench's keyword arguments (`plant`, default `linear`), built.
fn bench_plant(kw: &Keywords<'_>) -> PyResult<Box<dyn Plant>> {
    let name: String = kw
        .get("plant", "a plant name")?
        .unwrap_or_else(|| "linear".into());
    plants::by_name(&name).ok_or_else(|| {
        PyValueError::new_err(format!(
            "plant: unknown plant '{name}' (known: {})",
            plants::NAMES.join(", ")
        ))
    })
}

/// The trigger of a bench's keyword arguments: `trigger` (`RULE:P`) or `beta` (the paper's
/// rule), at most one; `paper:0` without either.
fn bench_trigger(kw: &Keywords<'_>) -> PyResult<TriggerSpec> {
    let beta = kw.f64("beta")?;
    let trigger = kw.parsed("trigger", |s| s.parse::<TriggerSpec>())?;
    Ok(match (beta, trigger) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err("beta and trigger: give one of them"))
        }
        (_, Some(t)) => t,
        (b, None) => {
            let t = TriggerSpec::paper(b.unwrap_or(0.0) + 0.0);
            t.check()
                .map_err(|e| PyValueError::new_err(format!("beta: {e}")))?;
            t
        }
    })
}

/// `edhdp.bench`: one configuration over several seeds (the library's `study::bench`), with
/// the GIL released; writes `out` and returns the results file as JSON text. `options` are
/// the keyword arguments (`plant`, `beta` or `trigger`, `out`, `trace`, `force`, `threads`,
/// and every run setting).
#[pyfunction]
fn run_bench(py: Python<'_>, options: Bound<'_, PyDict>) -> PyResult<String> {
    let kw = Keywords {
        dict: options.copy()?,
    };
    let plant = bench_plant(&kw)?;
    let trigger = bench_trigger(&kw)?;
    let out = kw
        .path("out")?
        .ok_or_else(|| PyValueError::new_err("out: a results file is required"))?;
    let trace = kw.path("trace")?;
    let force = kw.bool("force")?.unwrap_or(false);
    let threads = kw.usize("threads")?.unwrap_or(0);
    let settings = settings(&kw)?;
    kw.finish()?;
    let (config, init) = settings.config(plant.as_ref(), trigger).map_err(py_error)?;
    let file = py.detach(|| -> Result<ResultsFile, Error> {
        let out = Output::prepare(&out, force)?;
        let trace = trace.map(|t| Output::prepare(&t, force)).transpose()?;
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
    json(&file.map_err(py_error)?)
}

/// The plants and the trigger rules of a sweep's keyword arguments (`plant`, `betas` or
/// `triggers`), taken from `kw`.
fn sweep_choice(kw: &Keywords<'_>) -> PyResult<(Vec<String>, Option<Vec<TriggerSpec>>)> {
    let names: Vec<String> = kw
        .texts("plant")?
        .iter()
        .flat_map(|s| s.split(',').map(str::to_string).collect::<Vec<_>>())
        .collect();
    let names = if names.is_empty() {
        vec!["all".to_string()]
    } else {
        names
    };
    let plants = edhdp::study::plant_names(&names).map_err(py_error)?;
    let betas = kw.list("betas")?;
    let triggers = kw.texts("triggers")?;
    let given = match (betas, triggers.is_empty()) {
        (Some(_), false) => {
            return Err(PyValueError::new_err(
                "betas and triggers: give one of them",
            ))
        }
        (Some(betas), true) => {
            let mut out: Vec<TriggerSpec> = Vec::new();
            for b in betas {
                let t = TriggerSpec::paper(b + 0.0);
                t.check()
                    .map_err(|e| PyValueError::new_err(format!("betas: {e}")))?;
                if out.contains(&t) {
                    return Err(PyValueError::new_err(format!(
                        "betas: {b} is given twice (a sweep runs each cell once)"
                    )));
                }
                out.push(t);
            }
            Some(out)
        }
        (None, false) => {
            let t = parse_groups(&triggers.join(" "))
                .map_err(|e| PyValueError::new_err(format!("triggers: {e}")))?;
            if t.is_empty() {
                return Err(PyValueError::new_err("triggers: no rule given"));
            }
            Some(t)
        }
        (None, true) => None,
    };
    Ok((plants, given))
}

/// `edhdp.sweep`: every (plant, trigger) cell over the same seeds (the library's
/// `study::execute` of `study::sweep_cells`), with the GIL released; writes `out` and returns
/// the results file as JSON text. `options` are the keyword arguments (`plant`, `betas` or
/// `triggers`, `out`, `shard`, `resume`, `force`, `threads`, and every run setting).
#[pyfunction]
fn run_sweep(py: Python<'_>, options: Bound<'_, PyDict>) -> PyResult<String> {
    let kw = Keywords {
        dict: options.copy()?,
    };
    let (plants, given) = sweep_choice(&kw)?;
    let out = kw
        .path("out")?
        .ok_or_else(|| PyValueError::new_err("out: a results file is required"))?;
    let shard = kw.parsed("shard", |s| s.parse::<Shard>())?;
    let resume = kw.bool("resume")?.unwrap_or(false);
    let force = kw.bool("force")?.unwrap_or(false);
    let threads = kw.usize("threads")?.unwrap_or(0);
    let settings = settings(&kw)?;
    kw.finish()?;
    let file = py.detach(|| -> Result<ResultsFile, Error> {
        let cells = sweep_cells(&plants, given.as_deref(), &settings)?;
        let out = Output::prepare(&out, force || resume)?;
        execute(
            &Plan {
                kind: "sweep",
                cells,
                shard,
                threads,
                out,
                resume,
                force,
            },
            &Quiet,
        )
    });
    json(&file.map_err(py_error)?)
}

/// `edhdp.distributed`'s check of a sweep's keyword arguments before anything is submitted:
/// the same checks as `run_sweep` (every keyword known and valid, every cell's configuration
/// valid), without running anything. Returns the number of (cell, seed) jobs of the sweep (of
/// its `shard` when one is given); raises `ValueError` naming a bad argument. `out`,
/// `resume`, `force` and `threads` are checked and ignored.
#[pyfunction]
fn check_sweep(options: Bound<'_, PyDict>) -> PyResult<usize> {
    let kw = Keywords {
        dict: options.copy()?,
    };
    let (plants, given) = sweep_choice(&kw)?;
    kw.path("out")?;
    let shard = kw.parsed("shard", |s| s.parse::<Shard>())?;
    kw.bool("resume")?;
    kw.bool("force")?;
    kw.usize("threads")?;
    let settings = settings(&kw)?;
    kw.finish()?;
    let cells = sweep_cells(&plants, given.as_deref(), &settings).map_err(py_error)?;
    Ok(jobs(&cells, shard).len())
}

/// A results file given as JSON text, parsed and checked as the library reads a file
/// (`results::parse`); `name` names it in errors.
fn parse_results(name: &str, text: &str) -> PyResult<ResultsFile> {
    results::parse(std::path::Path::new(name), text.as_bytes()).map_err(py_error)
}

/// `edhdp merge` of results files given as JSON texts (shard files from `run_sweep` with
/// `shard`): the library's `results::merge::merge`, refusing a missing or unfinished shard by
/// name. Returns the merged file as JSON text.
#[pyfunction]
fn merge(py: Python<'_>, texts: Vec<String>) -> PyResult<String> {
    let merged = py.detach(|| -> PyResult<ResultsFile> {
        let files = texts
            .iter()
            .enumerate()
            .map(|(i, text)| {
                let name = format!("results #{}", i + 1);
                Ok((name.clone(), parse_results(&name, text)?))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let threads = files.iter().map(|(_, f)| f.meta.threads).max().unwrap_or(1);
        edhdp::results::merge::merge(&files, Meta::now(threads)).map_err(py_error)
    })?;
    json(&merged)
}

/// Reads and checks the results file at `path` (schema, consistency) as the library does;
/// returns it as JSON text. Raises `ValueError` naming the file when it is unusable.
#[pyfunction]
fn read_results(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    let file = py.detach(|| results::read(&path)).map_err(py_error)?;
    json(&file)
}

/// Writes a results file given as JSON text to `path`, checked, locked and atomically (the
/// library's output files); refuses an existing file unless `force`.
#[pyfunction]
#[pyo3(signature = (text, path, force = false))]
fn write_results(py: Python<'_>, text: String, path: PathBuf, force: bool) -> PyResult<()> {
    let file = parse_results(&path.display().to_string(), &text)?;
    py.detach(|| -> Result<(), Error> {
        let _lock = edhdp::results::files::prepare(&path, force)?;
        results::write_json(&path, &file)
    })
    .map_err(py_error)
}

/// The native part of the `edhdp` package.
#[pymodule]
fn _edhdp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativePlant>()?;
    m.add_class::<vector::NativeVectorPlant>()?;
    m.add_function(wrap_pyfunction!(plant_names, m)?)?;
    m.add_function(wrap_pyfunction!(run_bench, m)?)?;
    m.add_function(wrap_pyfunction!(run_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::run_evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::lqr_gain, m)?)?;
    m.add_function(wrap_pyfunction!(check_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(read_results, m)?)?;
    m.add_function(wrap_pyfunction!(write_results, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
