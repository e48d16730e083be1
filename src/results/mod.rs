//! Results files: the JSON schema of a bench, written atomically and never with a NaN.

pub mod compare;
pub mod export;
pub mod files;
pub mod merge;
pub mod meta;
pub mod verdict;

use crate::error::Error;
use crate::experiment::config::Config;
use crate::experiment::jobs::Shard;
use crate::experiment::metrics::Aggregate;
use crate::experiment::record::{RunRecord, Timing};
use crate::results::meta::Meta;
use edhdp_plants::Plant;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub use crate::results::files::write_atomic;

/// The version of the results schema; it changes whenever a field changes meaning or goes away.
pub const SCHEMA_VERSION: u32 = 4;

/// One physical parameter of the plant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParameterRecord {
    /// The parameter's name as the plant gives it (`cart_friction`), the key of `--plant-param`.
    pub name: String,
    /// Value in SI units.
    pub value: f64,
    /// Unit; empty for dimensionless.
    pub unit: String,
}

/// The plant a cell was measured on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlantRecord {
    /// Command-line name.
    pub name: String,
    /// Names of the state components.
    pub state_names: Vec<String>,
    /// Control dimension.
    pub control_dim: usize,
    /// Physical parameters.
    pub parameters: Vec<ParameterRecord>,
}

impl PlantRecord {
    /// The record of `plant`.
    pub fn of(plant: &dyn Plant) -> Self {
        Self {
            name: plant.name().into(),
            state_names: plant.state_names().iter().map(|s| s.to_string()).collect(),
            control_dim: plant.control_dim(),
            parameters: plant
                .parameters()
                .into_iter()
                .map(|p| ParameterRecord {
                    name: p.name.into(),
                    value: p.value,
                    unit: p.unit.into(),
                })
                .collect(),
        }
    }
}

/// One cell: a plant and a configuration (β among it) over seeds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// The plant.
    pub plant: PlantRecord,
    /// Everything needed to rerun the cell.
    pub config: Config,
    /// One record per seed, in seed order (in a shard, the shard's seeds only).
    pub runs: Vec<RunRecord>,
    /// Summaries over the runs.
    pub aggregate: Aggregate,
    /// How long the runs took.
    pub timing: Timing,
    /// The cell's cost beside the LQR yardstick's on the same seeds, where the runs have one
    /// ([`RunRecord::lqr_cost`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yardstick: Option<Yardstick>,
}

/// A cell's cost against the `lqr` learner's on the same seeds: how far from the known-model
/// regulator the learner's cost is (`J / J_LQR`; 1 is as good as LQR).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Yardstick {
    /// The runs compared: those that did not diverge and have an LQR cost.
    pub runs: usize,
    /// Mean `J` of those runs.
    pub cost: f64,
    /// Mean `J_LQR` of the same seeds.
    pub lqr_cost: f64,
    /// `cost / lqr_cost`, the cell's `J / J_LQR` (of the means: a few runs with a large cost
    /// weigh in full).
    pub ratio: f64,
    /// The median over those runs of each run's own `J / J_LQR` (robust to those few runs).
    pub median_ratio: f64,
}

impl Yardstick {
    /// The yardstick of `runs`, if any run has an LQR cost (and the ratio is finite).
    pub fn of(runs: &[RunRecord]) -> Option<Self> {
        let pairs: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| !r.metrics.diverged)
            .filter_map(|r| r.lqr_cost.map(|l| (r.metrics.cost, l)))
            .collect();
        if pairs.is_empty() {
            return None;
        }
        let k = pairs.len() as f64;
        let cost = pairs.iter().map(|p| p.0).sum::<f64>() / k;
        let lqr_cost = pairs.iter().map(|p| p.1).sum::<f64>() / k;
        let ratio = cost / lqr_cost;
        let mut each: Vec<f64> = pairs.iter().map(|(j, l)| j / l).collect();
        if !ratio.is_finite() || each.iter().any(|r| !r.is_finite()) {
            return None;
        }
        each.sort_by(f64::total_cmp);
        let mid = each.len() / 2;
        let median_ratio = if each.len() % 2 == 1 {
            each[mid]
        } else {
            0.5 * (each[mid - 1] + each[mid])
        };
        Some(Self {
            runs: pairs.len(),
            cost,
            lqr_cost,
            ratio,
            median_ratio,
        })
    }
}

impl Cell {
    /// A cell of `runs` of `config` on `plant`, with the aggregate and the yardstick computed.
    pub fn new(plant: PlantRecord, config: Config, runs: Vec<RunRecord>, timing: Timing) -> Self {
        let aggregate = Aggregate::of(&runs.iter().map(|r| &r.metrics).collect::<Vec<_>>());
        let yardstick = Yardstick::of(&runs);
        Self {
            plant,
            config,
            runs,
            aggregate,
            timing,
            yardstick,
        }
    }

    /// The key that matches cells across files: plant, trigger rule and its parameter.
    pub fn key(&self) -> CellKey {
        CellKey {
            plant: self.config.plant.clone(),
            trigger: self.config.agent.trigger,
        }
    }

    /// Whether `self` and `other` hold the same runs, over the fields both hold
    /// ([`RunRecord::same_measurements`]: the runs of a schema-2 file have no cycles).
    pub fn same_runs(&self, other: &Cell) -> bool {
        self.runs.len() == other.runs.len()
            && self
                .runs
                .iter()
                .zip(&other.runs)
                .all(|(x, y)| x.same_measurements(y))
    }

    /// The CPU seconds of all the cell's runs over its successes: the compute one success
    /// costs (machine-dependent). `None` without successes or where the runs did not record
    /// their CPU time (a file of schema 3 or older).
    pub fn cpu_seconds_per_success(&self) -> Option<f64> {
        let successes = self.aggregate.successes;
        self.timing
            .cpu_seconds
            .filter(|_| successes > 0)
            .map(|cpu| cpu / successes as f64)
    }

    /// Whether the cell holds a run for every configured seed.
    pub fn is_complete(&self) -> bool {
        self.runs.len() == self.config.seeds
    }
}

/// What matches cells across files.
#[derive(Clone, Debug, PartialEq)]
pub struct CellKey {
    /// The plant's name.
    pub plant: String,
    /// The trigger rule and its parameter.
    pub trigger: crate::algorithm::trigger::TriggerSpec,
}

impl std::fmt::Display for CellKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.plant, self.trigger)
    }
}

/// A results file (`docs/results-format.md` documents every field): a bench is one cell, a sweep
/// many.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResultsFile {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// `"bench"` or `"sweep"`.
    pub kind: String,
    /// Where and how the file was made.
    pub meta: Meta,
    /// The slice of the sweep this file holds, when sharded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// Whether every cell holds every seed (false in a checkpoint of a sweep in progress).
    pub complete: bool,
    /// The cells.
    pub cells: Vec<Cell>,
}

impl ResultsFile {
    /// A file of `kind` holding `cells`.
    pub fn new(kind: &str, meta: Meta, shard: Option<Shard>, cells: Vec<Cell>) -> Self {
        let complete = shard.is_none() && cells.iter().all(Cell::is_complete);
        Self {
            schema_version: SCHEMA_VERSION,
            kind: kind.into(),
            meta,
            shard,
            complete,
            cells,
        }
    }
}

/// The JSON path of the first `null` in `v` (where serde_json put a NaN or an infinity).
fn find_null(v: &serde_json::Value, path: &mut String) -> bool {
    match v {
        serde_json::Value::Null => true,
        serde_json::Value::Array(items) => items.iter().enumerate().any(|(i, item)| {
            let len = path.len();
            path.push_str(&format!("[{i}]"));
            let found = find_null(item, path);
            if !found {
                path.truncate(len);
            }
            found
        }),
        serde_json::Value::Object(map) => map.iter().any(|(k, item)| {
            let len = path.len();
            path.push('.');
            path.push_str(k);
            let found = find_null(item, path);
            if !found {
                path.truncate(len);
            }
            found
        }),
        _ => false,
    }
}

/// Writes `value` as pretty JSON to `path`, atomically ([`write_atomic`]). Refuses a value
/// holding a NaN or an infinity (which JSON cannot carry), naming the field. Creates missing
/// parent folders.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), Error> {
    let v = serde_json::to_value(value).map_err(|e| Error::input(path, e.to_string()))?;
    let mut at = String::new();
    if find_null(&v, &mut at) {
        return Err(Error::input(
            path,
            format!("refusing to write a non-finite number at {at}"),
        ));
    }
    let mut text =
        serde_json::to_string_pretty(&v).map_err(|e| Error::input(path, e.to_string()))?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Reads a weights object (`{critic_input, critic_output, actor_input, actor_output}`, a
/// results file's `initial_weights`) from `path`; its shapes are checked against a plant later
/// ([`crate::experiment::settings::Settings::config`]).
pub fn read_weights(path: &Path) -> Result<crate::algorithm::networks::Weights, Error> {
    let bytes = read_input(path)?;
    let text = std::str::from_utf8(&bytes)
        .map_err(|e| Error::input(path, format!("not UTF-8 text: {e}")))?;
    serde_json::from_str(text).map_err(|e| {
        Error::input(
            path,
            format!(
                "not a weights object {{critic_input, critic_output, actor_input, \
                 actor_output}}: {e}"
            ),
        )
    })
}

/// Schema 1 → 2: a cell's `beta` becomes its trigger `paper:β` (schema 1 had no other rule).
fn upgrade_v1(v: &mut serde_json::Value) -> Result<(), String> {
    use serde_json::Value;
    if let Some(cells) = v.get_mut("cells").and_then(Value::as_array_mut) {
        for (i, cell) in cells.iter_mut().enumerate() {
            let Some(config) = cell.get_mut("config").and_then(Value::as_object_mut) else {
                continue;
            };
            if config.contains_key("trigger") {
                continue;
            }
            let beta = config
                .remove("beta")
                .and_then(|b| b.as_f64())
                .ok_or_else(|| format!("schema 1 cell {i} has no numeric config.beta"))?;
            let spec = crate::algorithm::trigger::TriggerSpec::paper(beta);
            spec.check()
                .map_err(|e| format!("schema 1 cell {i}: {e}"))?;
            config.insert("trigger".into(), Value::String(spec.to_string()));
        }
    }
    v["schema_version"] = Value::from(2);
    Ok(())
}

/// Schema 2 → 3: what a schema-2 file implies is filled in, what it did not record stays
/// absent. Each run's `trials_since_redraw` is `trials - redraw_trial`; each aggregate's
/// successes without a re-draw and their share come from its runs. The runs' training cycles
/// (and the aggregate's summaries of them and of `trials_since_redraw`) stay absent: never
/// read as zeros.
fn upgrade_v2(v: &mut serde_json::Value) -> Result<(), String> {
    use serde_json::Value;
    if let Some(cells) = v.get_mut("cells").and_then(Value::as_array_mut) {
        for (i, cell) in cells.iter_mut().enumerate() {
            let (mut successes, mut without) = (0, 0);
            if let Some(runs) = cell.get_mut("runs").and_then(Value::as_array_mut) {
                for run in runs {
                    let Some(m) = run.get_mut("metrics").and_then(Value::as_object_mut) else {
                        continue;
                    };
                    let count = |key: &str| m.get(key).and_then(Value::as_u64);
                    let trials = count("trials")
                        .ok_or_else(|| format!("schema 2 cell {i}: a run has no numeric trials"))?;
                    let since = trials
                        .checked_sub(count("redraw_trial").unwrap_or(0))
                        .ok_or_else(|| format!("schema 2 cell {i}: redraw_trial exceeds trials"))?;
                    let success = m.get("success").and_then(Value::as_bool) == Some(true);
                    successes += usize::from(success);
                    without += usize::from(success && count("redraws").unwrap_or(0) == 0);
                    m.insert("trials_since_redraw".into(), Value::from(since));
                }
            }
            if let Some(a) = cell.get_mut("aggregate").and_then(Value::as_object_mut) {
                let (share, ci) =
                    crate::experiment::metrics::without_redraw_share(without, successes);
                a.insert("successes_without_redraw".into(), Value::from(without));
                a.insert("without_redraw_share".into(), Value::from(share));
                a.insert("without_redraw_ci95".into(), Value::from(ci.to_vec()));
            }
        }
    }
    v["schema_version"] = Value::from(3);
    Ok(())
}

/// Schema 3 → 4, on the file read: each aggregate's summary of the steps to success
/// ([`crate::experiment::metrics::STEPS_TO_SUCCESS`]) comes from its runs, as a file of
/// schema 4 computes it. The runs' timing (and the cells' CPU seconds) stay absent: a file of
/// schema 3 did not record them.
fn upgrade_v3(file: &mut ResultsFile) {
    use crate::experiment::metrics::{steps_to_success, STEPS_TO_SUCCESS};
    for cell in &mut file.cells {
        let runs: Vec<&crate::experiment::metrics::RunMetrics> =
            cell.runs.iter().map(|r| &r.metrics).collect();
        match steps_to_success(&runs) {
            Some(s) => cell.aggregate.metrics.insert(STEPS_TO_SUCCESS.into(), s),
            None => cell.aggregate.metrics.remove(STEPS_TO_SUCCESS),
        };
    }
    file.schema_version = SCHEMA_VERSION;
}

/// Reads a results file, checking its schema version first (files of schema 1, 2 and 3 are
/// read as schema 4: β becomes the trigger `paper:β`, and what schemas 3 and 4 added is
/// derived from the runs where they imply it, absent where they do not); every error names
/// the file.
pub fn read(path: &Path) -> Result<ResultsFile, Error> {
    let bytes = read_input(path)?;
    parse(path, &bytes)
}

/// The largest input file read ([`read`], [`read_weights`]): 1 GiB, far beyond any results
/// file (a sweep of 100,000 seeds of 30 cells is about 300 MB).
pub const MAX_INPUT_BYTES: u64 = 1 << 30;

/// The bytes of the JSON file at `path`, in bounded memory: a regular file or a FIFO (a pipe,
/// `<(…)`), never a folder or a device (`/dev/zero`, `/dev/urandom` would be read until memory
/// runs out); at most [`MAX_INPUT_BYTES`]; the read stops at the first byte that cannot be in
/// JSON text (invalid UTF-8, a control character other than tab, CR, LF). Errors name the file.
pub fn read_input(path: &Path) -> Result<Vec<u8>, Error> {
    use std::io::Read;
    let cannot = |e: std::io::Error| Error::input(path, format!("cannot read: {e}"));
    let file = std::fs::File::open(path).map_err(cannot)?;
    let kind = file.metadata().map_err(cannot)?.file_type();
    let fifo = {
        use std::os::unix::fs::FileTypeExt;
        kind.is_fifo()
    };
    if !kind.is_file() && !fifo {
        let what = if kind.is_dir() {
            "a folder"
        } else {
            "a device or a socket"
        };
        return Err(Error::input(
            path,
            format!("is {what}, not a file: a JSON file is required"),
        ));
    }
    let mut bytes = Vec::new();
    let mut limited = file.take(MAX_INPUT_BYTES + 1);
    let mut chunk = vec![0u8; 1 << 16];
    // `bytes[..valid]` is checked UTF-8; a character cut by the end of a chunk waits.
    let mut valid = 0;
    loop {
        let got = match limited.read(&mut chunk) {
            Ok(0) => break,
            Ok(got) => got,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(cannot(e)),
        };
        if let Some(i) = chunk[..got]
            .iter()
            .position(|&b| b < 0x20 && !matches!(b, b'\t' | b'\n' | b'\r'))
        {
            return Err(Error::input(
                path,
                format!(
                    "not JSON: control byte {:#04x} at byte {}",
                    chunk[i],
                    bytes.len() + i
                ),
            ));
        }
        // The buffer grows as `Vec` grows it (doubling), but an allocation that fails is an
        // error naming the file, not an abort: a large file under a memory limit.
        if bytes.try_reserve(got).is_err() {
            return Err(Error::input(path, "cannot read: out of memory"));
        }
        bytes.extend_from_slice(&chunk[..got]);
        if bytes.len() as u64 > MAX_INPUT_BYTES {
            return Err(Error::input(
                path,
                format!(
                    "larger than {} MiB, the most this program reads",
                    MAX_INPUT_BYTES >> 20
                ),
            ));
        }
        match std::str::from_utf8(&bytes[valid..]) {
            Ok(_) => valid = bytes.len(),
            Err(e) if e.error_len().is_none() => valid += e.valid_up_to(),
            Err(e) => {
                return Err(Error::input(
                    path,
                    format!(
                        "not UTF-8 text: invalid byte at byte {}",
                        valid + e.valid_up_to()
                    ),
                ))
            }
        }
    }
    Ok(bytes)
}

/// Parses the bytes of a results file read from `path` (named in errors): UTF-8 JSON of this
/// schema version with every field present, and consistent ([`check`]).
pub fn parse(path: &Path, bytes: &[u8]) -> Result<ResultsFile, Error> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| Error::input(path, format!("not UTF-8 text: {e}")))?;
    let v: serde_json::Value =
        serde_json::from_str(text).map_err(|e| Error::input(path, format!("not JSON: {e}")))?;
    let mut v = v;
    let version = v.get("schema_version").and_then(serde_json::Value::as_u64);
    match version {
        Some(n) if n == u64::from(SCHEMA_VERSION) => {}
        Some(1) => upgrade_v1(&mut v)
            .and_then(|()| upgrade_v2(&mut v))
            .map_err(|e| Error::input(path, e))?,
        Some(2) => upgrade_v2(&mut v).map_err(|e| Error::input(path, e))?,
        Some(3) => {}
        Some(n) => {
            return Err(Error::input(
                path,
                format!("schema_version {n}, this program reads 1 to {SCHEMA_VERSION}"),
            ))
        }
        None => return Err(Error::input(path, "no schema_version: not a results file")),
    }
    let mut file: ResultsFile = serde_json::from_value(v)
        .map_err(|e| Error::input(path, format!("not a results file: {e}")))?;
    if version.is_some_and(|n| n < 4) {
        upgrade_v3(&mut file);
    }
    check(&file).map_err(|e| Error::input(path, e.to_string()))?;
    Ok(file)
}

/// The kinds of results file.
pub const KINDS: &[&str] = &["bench", "sweep"];

/// Checks what the schema cannot say: a known `kind` (a bench holds one cell), a valid shard,
/// one cell per (plant, β), runs in seed order within each cell's seeds, each run's
/// `trials_since_redraw` being `trials - redraw_trial`, and `complete` and the aggregates
/// agreeing with the runs.
pub fn check(file: &ResultsFile) -> Result<(), Error> {
    check_text(file).map_err(|e| Error::invalid("results", e))
}

/// [`check`], its error in words.
fn check_text(file: &ResultsFile) -> Result<(), String> {
    if !KINDS.contains(&file.kind.as_str()) {
        return Err(format!(
            "kind {:?}: a results file is of kind \"bench\" or \"sweep\"",
            file.kind
        ));
    }
    if file.kind == "bench" && file.cells.len() != 1 {
        return Err(format!(
            "a bench file holds one cell, this one {}",
            file.cells.len()
        ));
    }
    if let Some(s) = file.shard {
        if s.index == 0 || s.count == 0 || s.index > s.count {
            return Err(format!(
                "shard {}/{} is not I/N with 1 <= I <= N",
                s.index, s.count
            ));
        }
    }
    for (i, cell) in file.cells.iter().enumerate() {
        let key = cell.key();
        if file.cells[..i].iter().any(|c| c.key() == key) {
            return Err(format!("two cells for {key}"));
        }
        let c = &cell.config;
        if cell.runs.len() > c.seeds {
            return Err(format!(
                "cell {key} has {} runs for {} seeds",
                cell.runs.len(),
                c.seeds
            ));
        }
        let mut last = None;
        for r in &cell.runs {
            let inside = r.seed >= c.seed && r.seed - c.seed < c.seeds as u64;
            if !inside || last.is_some_and(|l| r.seed <= l) {
                return Err(format!(
                    "cell {key}: run of seed {} is not in seed order within seeds {}..{}",
                    r.seed,
                    c.seed,
                    c.seed.saturating_add(c.seeds as u64)
                ));
            }
            last = Some(r.seed);
            let m = &r.metrics;
            if (m.trials as u64).checked_sub(m.redraw_trial) != Some(m.trials_since_redraw as u64) {
                return Err(format!(
                    "cell {key}: run of seed {} has trials_since_redraw {}, not trials {} \
                     minus redraw_trial {}",
                    r.seed, m.trials_since_redraw, m.trials, m.redraw_trial
                ));
            }
        }
        if cell.aggregate.runs != cell.runs.len() {
            return Err(format!(
                "cell {key}: aggregate.runs is {}, the cell has {} runs",
                cell.aggregate.runs,
                cell.runs.len()
            ));
        }
        if file.complete && !cell.is_complete() {
            return Err(format!(
                "complete is true but cell {key} has {} of {} seeds",
                cell.runs.len(),
                c.seeds
            ));
        }
    }
    Ok(())
}
