//! [`Keywords`]: the keyword arguments of `bench`, `sweep` and `evaluate`, read one by one
//! into the library's types, and [`settings`], the run settings among them
//! (`edhdp::experiment::settings::Settings`). A value of the wrong type raises
//! `OptionTypeError`, a bad value `OptionError`, each naming its keyword in `argument`; a
//! keyword left unread at the end is unknown.

use crate::errors::{library_error, option_error, option_type_error, repr};
use edhdp::error::Error;
use edhdp::experiment::noise::NoiseSpec;
use edhdp::experiment::protocol::{Protocol, Redraw};
use edhdp::experiment::settings::{
    parse_assignments, parse_list, parse_redraw, InitialWeights, Settings,
};
use edhdp::results::read_weights;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt, PyString};
use std::cell::RefCell;
use std::path::{Path, PathBuf};

/// The keyword arguments of a call, taken one by one; whatever is left at the end is an
/// unknown keyword.
pub(crate) struct Keywords<'py> {
    dict: Bound<'py, PyDict>,
    /// Every keyword taken so far, with its value when it is a path: what a library error is
    /// traced back to ([`Keywords::error`]).
    taken: RefCell<Vec<(String, Option<PathBuf>)>>,
}

impl<'py> Keywords<'py> {
    /// The keywords of `options` (a copy: the caller's dict is left as it was).
    pub(crate) fn new(options: &Bound<'py, PyDict>) -> PyResult<Self> {
        Ok(Self {
            dict: options.copy()?,
            taken: RefCell::new(Vec::new()),
        })
    }

    /// The value of `key`, removed; `None` when absent or `None`.
    pub(crate) fn take(&self, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        let v = self.dict.get_item(key)?;
        self.dict.del_item(key).ok();
        self.taken.borrow_mut().push((key.to_string(), None));
        Ok(v.filter(|v| !v.is_none()))
    }

    /// `edhdp.OptionError` for `key`, its message `key: detail`.
    pub(crate) fn bad(&self, key: &str, detail: impl std::fmt::Display) -> PyErr {
        option_error(Some(key), format!("{key}: {detail}"))
    }

    /// `edhdp.OptionTypeError` for `key`: it takes `what`, not `v`.
    fn wrong_type(&self, key: &str, what: &str, v: &Bound<'py, PyAny>) -> PyErr {
        option_type_error(key, format!("{key}: expected {what}, got {}", repr(v)))
    }

    /// `key` as a `T`; a value that does not convert is of the wrong type.
    pub(crate) fn get<T: for<'a> FromPyObject<'a, 'py>>(
        &self,
        key: &str,
        what: &str,
    ) -> PyResult<Option<T>> {
        self.take(key)?
            .map(|v| v.extract::<T>().map_err(|_| self.wrong_type(key, what, &v)))
            .transpose()
    }

    /// A number (an `int`, a `float` or a NumPy number; not a `bool`, not text); an integer
    /// too large for a float is a bad value.
    pub(crate) fn f64(&self, key: &str) -> PyResult<Option<f64>> {
        let Some(v) = self.take(key)? else {
            return Ok(None);
        };
        if is_bool(&v) || v.is_instance_of::<PyString>() {
            return Err(self.wrong_type(key, "a number", &v));
        }
        if v.is_instance_of::<PyInt>() {
            return v
                .extract::<f64>()
                .map(Some)
                .map_err(|_| self.bad(key, format!("{} is too large for a float", repr(&v))));
        }
        v.extract::<f64>()
            .map(Some)
            .map_err(|_| self.wrong_type(key, "a number", &v))
    }

    /// A non-negative integer (an `int` or a NumPy integer): anything else (a `bool`, a
    /// `float`) is the wrong type, a negative or too large one a bad value.
    pub(crate) fn int<T: for<'a> FromPyObject<'a, 'py>>(&self, key: &str) -> PyResult<Option<T>> {
        let Some(v) = self.take(key)? else {
            return Ok(None);
        };
        let Some(i) = index(&v)? else {
            return Err(self.wrong_type(key, "a non-negative integer", &v));
        };
        i.extract::<T>().map(Some).map_err(|_| {
            self.bad(
                key,
                format!("expected a non-negative integer, got {}", repr(&v)),
            )
        })
    }

    pub(crate) fn usize(&self, key: &str) -> PyResult<Option<usize>> {
        self.int(key)
    }

    pub(crate) fn bool(&self, key: &str) -> PyResult<Option<bool>> {
        self.get(key, "True or False")
    }

    /// A list of numbers, given as a sequence or as comma-separated text (read as the library
    /// reads it, `edhdp::experiment::settings::parse_list`); `key` is the library's field. An
    /// item that is not a number (a `bool` too, which `float()` takes) is the wrong type.
    pub(crate) fn list(&self, key: &'static str) -> PyResult<Option<Vec<f64>>> {
        let Some(v) = self.take(key)? else {
            return Ok(None);
        };
        if let Ok(text) = v.extract::<String>() {
            return parse_list(key, &text).map(Some).map_err(|e| self.error(e));
        }
        let wrong = || self.wrong_type(key, "a list of numbers", &v);
        let items: Vec<Bound<'py, PyAny>> = v.extract().map_err(|_| wrong())?;
        items
            .iter()
            .map(|x| {
                if is_bool(x) {
                    return Err(wrong());
                }
                x.extract::<f64>().map_err(|_| wrong())
            })
            .collect::<PyResult<Vec<f64>>>()
            .map(Some)
    }

    /// Text items: one string or a sequence of strings.
    pub(crate) fn texts(&self, key: &str) -> PyResult<Vec<String>> {
        Ok(self.texts_given(key)?.unwrap_or_default())
    }

    /// Text items as [`Keywords::texts`] reads them, `None` when `key` is absent (an empty
    /// list is given, and its callers refuse it).
    pub(crate) fn texts_given(&self, key: &str) -> PyResult<Option<Vec<String>>> {
        let Some(v) = self.take(key)? else {
            return Ok(None);
        };
        if let Ok(text) = v.extract::<String>() {
            return Ok(Some(vec![text]));
        }
        v.extract::<Vec<String>>()
            .map(Some)
            .map_err(|_| self.wrong_type(key, "a string or a list of strings", &v))
    }

    /// A path (a `str` or an `os.PathLike`), remembered as `key`'s; an empty one, or one with
    /// a NUL byte (which no file name holds), is a bad value.
    pub(crate) fn path(&self, key: &str) -> PyResult<Option<PathBuf>> {
        let path: Option<PathBuf> = self.get(key, "a path")?;
        if let Some(p) = &path {
            if let Some(e) = bad_path(p) {
                return Err(self.bad(key, e));
            }
        }
        if let (Some(p), Some(last)) = (&path, self.taken.borrow_mut().last_mut()) {
            last.1 = Some(p.clone());
        }
        Ok(path)
    }

    /// `text` parsed by `parse`, its error led by `key`.
    pub(crate) fn parsed<T>(
        &self,
        key: &str,
        parse: impl Fn(&str) -> Result<T, Error>,
    ) -> PyResult<Option<T>> {
        self.get::<String>(key, "a string")?
            .map(|s| parse(&s).map_err(|e| self.bad(key, e)))
            .transpose()
    }

    /// An `OptionError` naming every keyword not taken (`argument`: the first of them).
    pub(crate) fn finish(&self) -> PyResult<()> {
        let left: Vec<String> = self.dict.keys().iter().map(|k| k.to_string()).collect();
        let Some(first) = left.first() else {
            return Ok(());
        };
        Err(option_error(
            Some(first),
            format!(
                "unexpected keyword argument{} {}",
                if left.len() > 1 { "s" } else { "" },
                left.iter()
                    .map(|k| format!("'{k}'"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ))
    }

    /// The library error `e` as its Python exception, its `argument` the keyword it is about:
    /// for a file's error, the keyword whose path it is (`out`, `trace`, `init`); for a bad
    /// parameter, the keyword of its field ([`keyword`]) when this call takes it, the message
    /// then led by that keyword where the library leads it by the field (`plant_param: …`
    /// where the library says `plant_parameters: …`). `None` when neither is found.
    pub(crate) fn error(&self, e: Error) -> PyErr {
        let taken = self.taken.borrow();
        let by_path = |path: &Path| {
            taken
                .iter()
                .find(|(_, p)| p.as_deref() == Some(path))
                .map(|(k, _)| k.clone())
        };
        let argument = match &e {
            Error::Input { path, .. } | Error::Exists(path) | Error::Io { path, .. } => {
                by_path(path)
            }
            Error::Invalid(bad) => {
                let key = keyword(bad.field);
                if !taken.iter().any(|(k, _)| k == key) {
                    return library_error(e, None);
                }
                if bad.labelled {
                    let cell = bad
                        .cell
                        .as_ref()
                        .map(|c| format!("{c}: "))
                        .unwrap_or_default();
                    return option_error(Some(key), format!("{cell}{key}: {}", bad.msg));
                }
                Some(key.to_string())
            }
            Error::Runtime(_) => None,
        };
        drop(taken);
        library_error(e, argument.as_deref())
    }
}

/// The keyword that sets the library's parameter `field` (`edhdp::error::FIELDS`): the field's
/// own name, but for the ones these functions spell otherwise.
pub(crate) fn keyword(field: &str) -> &str {
    const RENAMED: &[(&str, &str)] = &[("plant_parameters", "plant_param")];
    RENAMED
        .iter()
        .find(|(f, _)| *f == field)
        .map_or(field, |(_, k)| k)
}

/// Whether `v` is a `bool` or a NumPy `bool` (which `float()` and `int()` take, as 0 and 1,
/// where a number is wanted: refused as the wrong type).
pub(crate) fn is_bool(v: &Bound<'_, PyAny>) -> bool {
    if v.is_instance_of::<PyBool>() {
        return true;
    }
    let class = v.get_type();
    let module = class.module().map(|m| m.to_string()).unwrap_or_default();
    let name = class.name().map(|n| n.to_string()).unwrap_or_default();
    module == "numpy" && (name == "bool" || name == "bool_")
}

/// `operator.index(v)`: the `int` of an integer (a Python `int`, a NumPy integer, anything
/// with `__index__`), `None` for anything else and for a `bool`.
pub(crate) fn index<'py>(v: &Bound<'py, PyAny>) -> PyResult<Option<Bound<'py, PyAny>>> {
    if is_bool(v) {
        return Ok(None);
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(Some(v.clone()));
    }
    let operator = v.py().import("operator")?;
    Ok(operator.getattr("index")?.call1((v,)).ok())
}

/// What is wrong with `path` as a file's path: empty, or holding a NUL byte.
pub(crate) fn bad_path(path: &Path) -> Option<&'static str> {
    use std::os::unix::ffi::OsStrExt;
    let bytes = path.as_os_str().as_bytes();
    if bytes.is_empty() {
        Some("an empty path")
    } else if bytes.contains(&0) {
        Some("the path holds a NUL byte, which no file name can")
    } else {
        None
    }
}

/// The plant parameters of `plant_param`: `{name: number}`, `[(name, number), …]` or
/// `"NAME=VALUE,…"`; a `bool` is not a number.
fn plant_parameters(kw: &Keywords<'_>) -> PyResult<Vec<(String, f64)>> {
    const KEY: &str = "plant_param";
    const WHAT: &str = "{name: number} or 'NAME=VALUE,…'";
    let Some(v) = kw.take(KEY)? else {
        return Ok(Vec::new());
    };
    if v.is_instance_of::<PyString>() {
        let text: String = v.extract()?;
        return parse_assignments(&text).map_err(|e| kw.error(e));
    }
    let pairs: Vec<(Bound<'_, PyAny>, Bound<'_, PyAny>)> = match v.cast::<PyDict>() {
        Ok(map) => map.iter().collect(),
        Err(_) => v.extract().map_err(|_| kw.wrong_type(KEY, WHAT, &v))?,
    };
    pairs
        .iter()
        .map(|(k, x)| {
            if is_bool(x) {
                return Err(kw.wrong_type(KEY, WHAT, &v));
            }
            Ok((k.extract::<String>()?, x.extract::<f64>()?))
        })
        .collect::<PyResult<_>>()
        .map_err(|_| kw.wrong_type(KEY, WHAT, &v))
}

/// `redraw`: `(failures, within)`, `"F,W"` or `"off"` (`Some(None)`).
fn redraw(kw: &Keywords<'_>) -> PyResult<Option<Option<Redraw>>> {
    const KEY: &str = "redraw";
    let Some(v) = kw.take(KEY)? else {
        return Ok(None);
    };
    let expected = || {
        format!(
            "expected (failures, within), 'F,W' or 'off', got {}",
            repr(&v)
        )
    };
    if v.is_instance_of::<PyString>() {
        let text: String = v.extract()?;
        return parse_redraw(&text).map(Some).map_err(|e| kw.error(e));
    }
    let pair: (Bound<'_, PyAny>, Bound<'_, PyAny>) = v
        .extract()
        .map_err(|_| option_type_error(KEY, format!("{KEY}: {}", expected())))?;
    let count = |x: &Bound<'_, PyAny>| -> PyResult<usize> {
        let Some(i) = index(x)? else {
            return Err(option_type_error(KEY, format!("{KEY}: {}", expected())));
        };
        i.extract().map_err(|_| kw.bad(KEY, expected()))
    };
    Ok(Some(Some(Redraw {
        failures: count(&pair.0)?,
        within: count(&pair.1)?,
    })))
}

/// The run settings among `kw` (the options every run takes), each taken out of it.
pub(crate) fn settings(kw: &Keywords<'_>) -> PyResult<Settings> {
    let init = match kw.path("init")? {
        None => None,
        Some(path) => Some(InitialWeights {
            weights: read_weights(&path).map_err(|e| kw.error(e))?,
            source: path,
        }),
    };
    let plant_parameters = plant_parameters(kw)?;
    let redraw = redraw(kw)?;
    Ok(Settings {
        protocol: kw.parsed("protocol", |s| s.parse::<Protocol>())?,
        learner: kw.get("learner", "a learner's name (dhdp, lqr, grhdp)")?,
        seeds: kw.usize("seeds")?,
        seed: kw.int::<u64>("seed")?.unwrap_or(0),
        steps: kw.usize("steps")?,
        max_trials: kw.usize("max_trials")?,
        step_budget: kw.usize("step_budget")?,
        failure_cost: kw.f64("failure_cost")?,
        init,
        noise: kw
            .texts("noise")?
            .iter()
            .map(|s| s.parse::<NoiseSpec>().map_err(|e| kw.bad("noise", e)))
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
