//! `edhdp.evaluate`: a learner written in Python run under the suite's own protocol
//! (`edhdp::study::evaluate`), through [`PyLearner`], the adapter that makes a Python object a
//! [`Learner`] of the library.

use crate::errors::{option_error, option_type_error, py_error, short_repr};
use crate::keywords::{is_bool, settings, Keywords};
use crate::runs::{bench_plant, bench_trigger, json, trigger_error};
use edhdp::algorithm::learner::frame::EventFrame;
use edhdp::algorithm::learner::held::HeldControl;
use edhdp::algorithm::learner::{self, is_external, Counters, Learner, StepInfo, EXTERNAL_PREFIX};
use edhdp::algorithm::trigger::Internal;
use edhdp::error::Error;
use edhdp::experiment::jobs::Shard;
use edhdp::plants;
use edhdp::results::files::Output;
use edhdp::study::{evaluate, External};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyFloat, PyInt, PyString};

/// A Python object with `reset(seed)` (optional), `act(x) -> u`, `learn(x, u, r, x_next,
/// failed) -> bool` and `observe(x, u, r, x_next, failed)` (optional) as a [`Learner`]: the
/// trigger rule's frame ([`EventFrame`]) decides the events; at an event the object learns
/// from the last step's transition (as dHDP does, from `x(k-1)`, `u(k-1)`, `r(k-1)` to
/// `x(k)`), then acts; the control is held in between. At a failure it learns from the failed
/// transition (its cost plus the failure cost). An object with `observe` is shown every
/// step's transition, events or not, before `learn`; one without it costs nothing more. An
/// object with `value(x, u) -> float` answers the value rule: at every step after a trial's
/// first, `value(x(k), u(δ))` and `value(x(δ), u(δ))` with the control held.
struct PyLearner<'py> {
    /// The Python learner.
    obj: Bound<'py, PyAny>,
    /// Whether it has `learn` (a fixed policy needs none).
    learns: bool,
    /// Whether it has `observe` (called at every step).
    observes: bool,
    /// Whether it has `value` (called twice a step, only when the rule needs values).
    values: bool,
    /// The trigger rule and the trial's memory.
    frame: EventFrame,
    /// `u(k)`, held between events, and the cost (eq. 7).
    held: HeldControl,
    /// `x(k-1)` and `u(k-1)`: the last step's state and control.
    x_prev: Vec<f64>,
    u_prev: Vec<f64>,
    /// The counts: events, and the `learn` calls that returned true.
    counters: Counters,
    /// The first exception the object raised in the current run.
    error: Option<PyErr>,
}

impl<'py> PyLearner<'py> {
    /// `observe(x, u, r, x_next, failed)` of the last step's transition, when the object has
    /// it; what it returns is ignored.
    fn observe(&mut self, r: f64, x_next: &[f64], failed: bool) {
        if !self.observes || self.error.is_some() {
            return;
        }
        let args = (
            self.x_prev.clone(),
            self.u_prev.clone(),
            r,
            x_next.to_vec(),
            failed,
        );
        if let Err(e) = self.obj.call_method1("observe", args) {
            self.error = Some(e);
        }
    }

    /// `learn(x, u, r, x_next, failed)`; whether it updated.
    fn learn(&mut self, r: f64, x_next: &[f64], failed: bool) -> bool {
        if !self.learns || self.error.is_some() {
            return false;
        }
        let args = (
            self.x_prev.clone(),
            self.u_prev.clone(),
            r,
            x_next.to_vec(),
            failed,
        );
        match self
            .obj
            .call_method1("learn", args)
            .and_then(|v| updated(&v))
        {
            Ok(updated) => updated,
            Err(e) => {
                self.error = Some(e);
                false
            }
        }
    }

    /// `value(x(k), u(δ))` and `value(x(δ), u(δ))` as floats, under the control held; a
    /// failure (an exception, a value that is not a real number) is kept for the caller and
    /// gives NaN, which makes the step an event (the value rule's answer to a NaN), so that
    /// the run goes on to the error.
    fn values(&mut self, x: &[f64]) -> (f64, f64) {
        if !self.values {
            return (f64::NAN, f64::NAN);
        }
        let (obj, u, x_event, error) = (
            &self.obj,
            self.held.u(),
            self.frame.x_event(),
            &mut self.error,
        );
        let mut ask = |at: &[f64]| {
            if error.is_some() {
                return f64::NAN;
            }
            let got = obj
                .call_method1("value", (at.to_vec(), u.to_vec()))
                .and_then(|v| match number(&v) {
                    Some(Some(value)) => Ok(value),
                    _ => Err(option_type_error(
                        "learner",
                        format!("value: expected a number, got {}", short_repr(&v)),
                    )),
                });
            got.unwrap_or_else(|e| {
                *error = Some(e);
                f64::NAN
            })
        };
        (ask(x), ask(x_event))
    }

    /// `act(x)` into the held control; a failure (an exception, a value that is not `n`
    /// finite numbers) leaves the control NaN, so that the run stops as diverged, and the
    /// error is kept for the caller.
    fn act(&mut self, x: &[f64]) {
        let n = self.held.u().len();
        if self.error.is_none() {
            let got = self
                .obj
                .call_method1("act", (x.to_vec(),))
                .and_then(|v| control(&v, n));
            match got {
                Ok(u) => {
                    self.held.hold(&u);
                    return;
                }
                Err(e) => self.error = Some(e),
            }
        }
        self.held.hold_nan();
    }
}

/// What `act` returned, `n` finite numbers: a sequence of numbers (a list, a tuple, a 1-D
/// NumPy array) or, for `n == 1`, a number. Anything else raises an `OptionTypeError` (the
/// wrong type: `None`, text, a `bool`, a nested sequence) or `OptionError` (the wrong length,
/// a value not finite) of `learner` whose message starts with `act:` and shows the value
/// shortened.
fn control(v: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<f64>> {
    let expected = format!(
        "act: expected {n} number{} (a sequence{}), got",
        if n == 1 { "" } else { "s" },
        if n == 1 { " or a number" } else { "" }
    );
    let wrong_type = || option_type_error("learner", format!("{expected} {}", short_repr(v)));
    let u: Vec<f64> = if let Some(x) = number(v) {
        vec![x.ok_or_else(|| {
            option_error(
                Some("learner"),
                format!("{expected} {}, too large for a float", short_repr(v)),
            )
        })?]
    } else if v.is_none()
        || is_bool(v)
        || v.is_instance_of::<PyString>()
        || v.is_instance_of::<PyBytes>()
    {
        return Err(wrong_type());
    } else {
        let Ok(items) = v.try_iter() else {
            return Err(wrong_type());
        };
        let mut u = Vec::new();
        for item in items {
            let item = item.map_err(|_| wrong_type())?;
            match number(&item) {
                Some(Some(x)) if u.len() <= n => u.push(x),
                Some(Some(_)) => break,
                Some(None) => {
                    return Err(option_error(
                        Some("learner"),
                        format!("{expected} {}, too large for a float", short_repr(v)),
                    ))
                }
                None => return Err(wrong_type()),
            }
        }
        u
    };
    if u.len() != n {
        let length = v
            .len()
            .map(|l| l.to_string())
            .unwrap_or_else(|_| "more".into());
        return Err(option_error(
            Some("learner"),
            format!("{expected} {length} of them: {}", short_repr(v)),
        ));
    }
    if u.iter().any(|x| !x.is_finite()) {
        return Err(option_error(
            Some("learner"),
            format!("{expected} a value that is not finite: {}", short_repr(v)),
        ));
    }
    Ok(u)
}

/// `v` as a float if it is one real number (an `int`, a `float`, a NumPy scalar or 0-D array
/// of a real type; not a `bool`): `Some(None)` for an integer too large for a float, `None`
/// for anything else.
fn number(v: &Bound<'_, PyAny>) -> Option<Option<f64>> {
    if is_bool(v) {
        return None;
    }
    if v.is_instance_of::<PyFloat>() || v.is_instance_of::<PyInt>() {
        return Some(v.extract::<f64>().ok());
    }
    // A NumPy scalar or 0-D array: a real dtype (`kind` in "iuf") and no dimensions.
    let real = v
        .getattr("dtype")
        .and_then(|d| d.getattr("kind"))
        .and_then(|k| k.extract::<String>())
        .is_ok_and(|k| matches!(k.as_str(), "i" | "u" | "f"));
    let scalar = v.getattr("ndim").and_then(|d| d.extract::<usize>()).ok() == Some(0);
    (real && scalar).then(|| v.extract::<f64>().ok())
}

/// What `learn` returned, as whether it updated: `True` or `False` (a Python or NumPy
/// `bool`), or `None` (it did not say: not updated). Anything else raises an
/// `OptionTypeError` of `learner` whose message starts with `learn:`.
fn updated(v: &Bound<'_, PyAny>) -> PyResult<bool> {
    if v.is_none() {
        return Ok(false);
    }
    if is_bool(v) {
        return v.is_truthy();
    }
    Err(option_type_error(
        "learner",
        format!(
            "learn: expected True or False (whether it updated), got {}",
            short_repr(v)
        ),
    ))
}

impl Learner for PyLearner<'_> {
    fn step(&mut self, x: &[f64]) -> StepInfo {
        let first = self.frame.k() == 0;
        let values = if self.frame.needs_values() {
            self.values(x)
        } else {
            (0.0, 0.0)
        };
        let verdict = self.frame.step(x, values);
        let mut info = StepInfo::of(verdict);
        if !first && (verdict.event || self.observes) {
            let r = self.held.cost(&self.x_prev, &self.u_prev);
            self.observe(r, x, false);
            if verdict.event {
                info.updated = self.learn(r, x, false);
                if info.updated {
                    self.counters.updates += 1;
                }
            }
        }
        if verdict.event {
            self.act(x);
            self.counters.events += 1;
        }
        self.x_prev.copy_from_slice(x);
        self.u_prev.copy_from_slice(self.held.u());
        info
    }

    fn fail(&mut self, penalty: f64, x_failed: &[f64]) -> StepInfo {
        let r = self.held.cost(&self.x_prev, &self.u_prev) + penalty;
        self.observe(r, x_failed, true);
        let updated = self.learn(r, x_failed, true);
        if updated {
            self.counters.updates += 1;
        }
        StepInfo::failure(updated, None)
    }

    fn new_trial(&mut self) {
        self.frame.new_trial();
    }

    edhdp::algorithm::learner::held::held_control_methods!();
}

impl External for PyLearner<'_> {
    fn reset(&mut self, seed: u64) -> Result<(), Error> {
        self.counters = Counters::default();
        self.error = None;
        self.frame.new_trial();
        if has_method(&self.obj, "reset").unwrap_or(false) {
            if let Err(e) = self.obj.call_method1("reset", (seed,)) {
                self.error = Some(e);
                return Err(Error::Runtime("learner: reset raised".into()));
            }
        }
        Ok(())
    }

    fn take_error(&mut self) -> Option<Error> {
        self.error
            .as_ref()
            .map(|_| Error::Runtime("learner: the Python learner raised".into()))
    }
}

/// The qualified name of `obj`'s class, `module.Class`.
fn qualified_name(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    let class = obj.get_type();
    let module: String = class.getattr("__module__")?.extract()?;
    let name: String = class.getattr("__qualname__")?.extract()?;
    Ok(if module == "builtins" {
        name
    } else {
        format!("{module}.{name}")
    })
}

/// The name `obj` is recorded under in results: its `learner_name`, when it has one (a str
/// naming a learner from outside the registry, `python:<name>` or `sb3:<name>`: an
/// `edhdp.baselines` adapter's `sb3:SAC`), else `python:<module.Class>`. A `learner_name`
/// that is not a str is an `OptionTypeError` of `learner`, one of another form an
/// `OptionError`.
fn learner_name(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    if !obj.hasattr("learner_name")? {
        return Ok(format!("{EXTERNAL_PREFIX}{}", qualified_name(obj)?));
    }
    let value = obj.getattr("learner_name")?;
    let Ok(name) = value.extract::<String>() else {
        return Err(option_type_error(
            "learner",
            format!(
                "learner: its learner_name is not a str, it is {}",
                short_repr(&value)
            ),
        ));
    };
    if !is_external(&name) || learner::row(&name).is_err() {
        return Err(option_error(
            Some("learner"),
            format!(
                "learner: its learner_name {} names no learner from outside the registry \
                 (python:<name> or sb3:<name>)",
                short_repr(&value)
            ),
        ));
    }
    Ok(name)
}

/// Whether `obj` has the method `name`: absent is `false`; present but not callable (`act =
/// 5`, `reset = None`) raises an `OptionTypeError` of `learner` naming it.
fn has_method(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<bool> {
    if !obj.hasattr(name)? {
        return Ok(false);
    }
    let method = obj.getattr(name)?;
    if !method.is_callable() {
        return Err(option_type_error(
            "learner",
            format!(
                "learner: its {name} is not a method, it is {}",
                short_repr(&method)
            ),
        ));
    }
    Ok(true)
}

/// `edhdp.evaluate`: `learner` (an object with `act`, and optionally `reset`, `learn`,
/// `observe` and `setup`) under the suite's protocol on one plant, one run per seed on this
/// thread with the GIL held (the learner is Python). `options` are `bench`'s keyword arguments
/// (`plant`, `beta` or `trigger`, `out` and `force`, and every run setting; no `trace` or
/// `threads`) and a sweep's `shard` (every `N`-th seed), all checked and `out` prepared (`Output::prepare`, as a bench's) before the
/// first run; then `setup(plant, params)`, when the object has it, is called once with the
/// plant's name and its parameters set (a dict, name to value). Returns the results file as
/// JSON text, its learner [`learner_name`], written to `out` when given. An exception the
/// learner raises is raised again, as it was.
#[pyfunction]
pub(crate) fn run_evaluate(
    py: Python<'_>,
    learner: Bound<'_, PyAny>,
    options: Bound<'_, PyDict>,
) -> PyResult<String> {
    let kw = Keywords::new(&options)?;
    let plant = bench_plant(&kw)?;
    let (trigger, source) = bench_trigger(&kw)?;
    let out = kw.path("out")?;
    let force = kw.bool("force")?.unwrap_or(false);
    let shard = kw.parsed("shard", |s| s.parse::<Shard>())?;
    let settings = settings(&kw)?;
    kw.finish()?;
    if settings.learner.is_some() {
        return Err(option_error(
            Some("learner"),
            "learner: evaluate runs the learner object it is given; pass no learner= name",
        ));
    }
    if !has_method(&learner, "act")? {
        return Err(option_error(
            Some("learner"),
            format!(
                "learner: expected an object with act(x) -> u (and optionally reset(seed), \
                 learn(x, u, r, x_next, failed) -> bool, observe(x, u, r, x_next, failed), \
                 value(x, u) -> float, setup(plant, params)), got {}",
                short_repr(&learner)
            ),
        ));
    }
    let learns = has_method(&learner, "learn")?;
    let observes = has_method(&learner, "observe")?;
    let values = has_method(&learner, "value")?;
    let sets_up = has_method(&learner, "setup")?;
    has_method(&learner, "reset")?;
    let (mut config, _) = settings
        .config(plant.as_ref(), trigger)
        .map_err(|e| kw.error(e))?;
    config.learner = learner_name(&learner)?;
    config
        .check(plant.as_ref())
        .map_err(|e| trigger_error(&kw, e, source))?;
    let trigger = &config.agent.trigger;
    if !values && !trigger.is_time_driven() && trigger.row().needs.contains(&Internal::Value) {
        return Err(option_error(
            Some(source),
            format!(
                "{source}: rule {trigger} needs a value V̂(x, u) of a state and a control: give \
                 the learner a value(x, u) -> float method, or use a rule that needs only the \
                 state"
            ),
        ));
    }
    let out = out
        .map(|o| py.detach(|| Output::prepare(&o, force)))
        .transpose()
        .map_err(|e| kw.error(e))?;
    if sets_up {
        let params = PyDict::new(py);
        for (name, value) in &config.plant_parameters {
            params.set_item(name, value)?;
        }
        learner.call_method1("setup", (config.plant.as_str(), params))?;
    }
    let cost = config.cost();
    let (m, n) = (plant.state_dim(), plant.control_dim());
    let mut adapter = PyLearner {
        learns,
        observes,
        values,
        obj: learner,
        frame: EventFrame::new(&config.agent.trigger, &cost, m, config.agent.dead_band)
            .map_err(|e| kw.error(e))?,
        held: HeldControl::new(&cost, n, 0.0),
        x_prev: vec![0.0; m],
        u_prev: vec![0.0; n],
        counters: Counters::default(),
        error: None,
    };
    let file = evaluate(&config, &mut adapter, shard);
    if let Some(e) = adapter.error.take() {
        return Err(e);
    }
    let file = file.map_err(|e| kw.error(e))?;
    if let Some(out) = &out {
        py.detach(|| edhdp::results::write_json(out.path(), &file))
            .map_err(|e| kw.error(e))?;
    }
    json(&file)
}

/// A matrix as a list of its rows.
type Rows = Vec<Vec<f64>>;

/// `edhdp.lqr_gain`: the `lqr` learner's gain `K` (`n` rows of `m`, `u = −K x`) and `P`
/// (`m` rows of `m`, the cost to go `xᵀ P x`) for the plant `plant` with its default cost:
/// the discrete algebraic Riccati equation of its linear model at the origin.
#[pyfunction]
pub(crate) fn lqr_gain(plant: &Bound<'_, PyAny>) -> PyResult<(Rows, Rows)> {
    let Ok(plant) = plant.extract::<String>() else {
        return Err(option_type_error(
            "plant",
            format!(
                "plant: expected a plant name (a str), got {}",
                short_repr(plant)
            ),
        ));
    };
    let p = plants::by_name(&plant).ok_or_else(|| {
        option_error(
            Some("plant"),
            format!(
                "plant: unknown plant '{plant}' (known: {})",
                plants::NAMES.join(", ")
            ),
        )
    })?;
    let model = plants::linearise(p.as_ref())
        .map_err(|e| option_error(Some("plant"), format!("plant: {e}")))?;
    let cost = p.default_cost();
    let gain = edhdp::algorithm::lqr::solve_dare(&model, &cost.q, &cost.r).map_err(py_error)?;
    let rows = |v: &[f64], cols: usize| v.chunks(cols).map(<[f64]>::to_vec).collect();
    Ok((rows(&gain.k, model.m), rows(&gain.p, model.m)))
}
