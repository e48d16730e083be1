//! `edhdp.evaluate`: a learner written in Python run under the suite's own protocol
//! (`edhdp::study::evaluate`), through [`PyLearner`], the adapter that makes a Python object a
//! [`Learner`] of the library.

use crate::errors::{option_error, py_error};
use crate::keywords::{settings, Keywords};
use crate::runs::{bench_plant, bench_trigger, json};
use edhdp::algorithm::learner::frame::EventFrame;
use edhdp::algorithm::learner::held::HeldControl;
use edhdp::algorithm::learner::{Counters, Learner, StepInfo, EXTERNAL_PREFIX};
use edhdp::error::Error;
use edhdp::plants;
use edhdp::study::{evaluate, External};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A Python object with `reset(seed)` (optional), `act(x) -> u` and `learn(x, u, r, x_next,
/// failed) -> bool` as a [`Learner`]: the trigger rule's frame ([`EventFrame`]) decides the
/// events; at an event the object learns from the last step's transition (as dHDP does, from
/// `x(k-1)`, `u(k-1)`, `r(k-1)` to `x(k)`), then acts; the control is held in between. At a
/// failure it learns from the failed transition (its cost plus the failure cost).
struct PyLearner<'py> {
    /// The Python learner.
    obj: Bound<'py, PyAny>,
    /// Whether it has `learn` (a fixed policy needs none).
    learns: bool,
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
            .and_then(|v| v.is_truthy())
        {
            Ok(updated) => updated,
            Err(e) => {
                self.error = Some(e);
                false
            }
        }
    }

    /// `act(x)` into the held control; a failure (an exception, a wrong length, a value that
    /// is not finite) leaves the control NaN, so that the run stops as diverged, and the error
    /// is kept for the caller.
    fn act(&mut self, x: &[f64]) {
        let n = self.held.u().len();
        let got = if self.error.is_some() {
            Err(None)
        } else {
            self.obj
                .call_method1("act", (x.to_vec(),))
                .and_then(|v| {
                    v.extract::<Vec<f64>>()
                        .or_else(|_| v.extract::<f64>().map(|u| vec![u]))
                })
                .map_err(Some)
        };
        match got {
            Ok(u) if u.len() == n && u.iter().all(|v| v.is_finite()) => {
                self.held.hold(&u);
                return;
            }
            Ok(u) => {
                self.error = Some(PyValueError::new_err(format!(
                    "act: expected {n} finite number(s), got {u:?}"
                )));
            }
            Err(Some(e)) => self.error = Some(e),
            Err(None) => {}
        }
        self.held.hold_nan();
    }
}

impl Learner for PyLearner<'_> {
    fn step(&mut self, x: &[f64]) -> StepInfo {
        let first = self.frame.k() == 0;
        let verdict = self.frame.step(x, (0.0, 0.0));
        let mut info = StepInfo::of(verdict);
        if verdict.event {
            if !first {
                let r = self.held.cost(&self.x_prev, &self.u_prev);
                info.updated = self.learn(r, x, false);
                if info.updated {
                    self.counters.updates += 1;
                }
            }
            self.act(x);
            self.counters.events += 1;
        }
        self.x_prev.copy_from_slice(x);
        self.u_prev.copy_from_slice(self.held.u());
        info
    }

    fn fail(&mut self, penalty: f64, x_failed: &[f64]) -> StepInfo {
        let r = self.held.cost(&self.x_prev, &self.u_prev) + penalty;
        let updated = self.learn(r, x_failed, true);
        if updated {
            self.counters.updates += 1;
        }
        StepInfo::failure(updated, None)
    }

    fn new_trial(&mut self) {
        self.frame.new_trial();
    }

    fn control(&self) -> &[f64] {
        self.held.u()
    }

    fn cost_held(&self, x: &[f64]) -> f64 {
        self.held.cost_held(x)
    }

    fn counters(&self) -> Counters {
        self.counters
    }
}

impl External for PyLearner<'_> {
    fn reset(&mut self, seed: u64) -> Result<(), Error> {
        self.counters = Counters::default();
        self.error = None;
        self.frame.new_trial();
        if self.obj.hasattr("reset").unwrap_or(false) {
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

/// `edhdp.evaluate`: `learner` (an object with `act`, and optionally `reset` and `learn`)
/// under the suite's protocol on one plant, one run per seed on this thread with the GIL held
/// (the learner is Python). `options` are `bench`'s keyword arguments (`plant`, `beta` or
/// `trigger`, and every run setting; no `out`, `trace` or `threads`). Returns the results file
/// as JSON text, its learner `python:<module.Class>`. An exception the learner raises is
/// raised again, as it was.
#[pyfunction]
pub(crate) fn run_evaluate(
    learner: Bound<'_, PyAny>,
    options: Bound<'_, PyDict>,
) -> PyResult<String> {
    let kw = Keywords::new(&options)?;
    let plant = bench_plant(&kw)?;
    let trigger = bench_trigger(&kw)?;
    let settings = settings(&kw)?;
    kw.finish()?;
    if settings.learner.is_some() {
        return Err(option_error(
            Some("learner"),
            "learner: evaluate runs the learner object it is given; pass no learner= name",
        ));
    }
    if !learner.hasattr("act")? {
        return Err(option_error(
            Some("learner"),
            "learner: expected an object with act(x) -> u (and optionally reset(seed), \
             learn(x, u, r, x_next, failed) -> bool)",
        ));
    }
    let (mut config, _) = settings
        .config(plant.as_ref(), trigger)
        .map_err(|e| kw.error(e))?;
    config.learner = format!("{EXTERNAL_PREFIX}{}", qualified_name(&learner)?);
    config.check(plant.as_ref()).map_err(|e| kw.error(e))?;
    let cost = config.cost();
    let (m, n) = (plant.state_dim(), plant.control_dim());
    let mut adapter = PyLearner {
        learns: learner.hasattr("learn")?,
        obj: learner,
        frame: EventFrame::new(&config.agent.trigger, &cost, m, config.agent.dead_band)
            .map_err(|e| kw.error(e))?,
        held: HeldControl::new(&cost, n, 0.0),
        x_prev: vec![0.0; m],
        u_prev: vec![0.0; n],
        counters: Counters::default(),
        error: None,
    };
    let file = evaluate(&config, &mut adapter);
    if let Some(e) = adapter.error.take() {
        return Err(e);
    }
    json(&file.map_err(|e| kw.error(e))?)
}

/// A matrix as a list of its rows.
type Rows = Vec<Vec<f64>>;

/// `edhdp.lqr_gain`: the `lqr` learner's gain `K` (`n` rows of `m`, `u = −K x`) and `P`
/// (`m` rows of `m`, the cost to go `xᵀ P x`) for the plant `plant` with its default cost:
/// the discrete algebraic Riccati equation of its linear model at the origin.
#[pyfunction]
pub(crate) fn lqr_gain(plant: &str) -> PyResult<(Rows, Rows)> {
    let p = plants::by_name(plant).ok_or_else(|| {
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
