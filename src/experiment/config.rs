//! The configuration of a benchmark: everything needed to rerun it, with documented defaults.

use crate::algorithm::agent::AgentConfig;
use crate::algorithm::learner::grhdp::GrhdpConfig;
use crate::algorithm::learner::idhp::IdhpConfig;
use crate::algorithm::math::symmetric_eigen_range;
use crate::error::Error;
use crate::experiment::noise::NoiseSpec;
use crate::experiment::protocol::{Protocol, Redraw};
use edhdp_plants::{Cost, Plant};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A benchmark configuration; a results file records it in full.
///
/// [`Config::for_plant`] gives the defaults: the plant's own cost and initial state, and the
/// values of the plant's default [`Protocol`]: the paper's agent (§IV) on the linear plant,
/// the physics protocol on the rapier plants, where the paper's agent does not learn to
/// balance. [`Config::with_protocol`] starts from another protocol.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The plant's command-line name.
    pub plant: String,
    /// The protocol whose defaults this configuration started from (files written before
    /// protocols existed read as `paper`). Every value it set is recorded below in full.
    #[serde(default = "paper")]
    pub protocol: Protocol,
    /// The learner in the loop, a name of [`crate::algorithm::learner::LEARNERS`] (files
    /// written before learners existed read as `dhdp`). Default `dhdp`.
    #[serde(default = "dhdp")]
    pub learner: String,
    /// The agent: β, network sizes, learning rates, α, internal cycles.
    #[serde(flatten)]
    pub agent: AgentConfig,
    /// The goal network of learner `grhdp` ([`GrhdpConfig`]); `None`: its defaults. Read only
    /// by `grhdp`, and written only when set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grhdp: Option<GrhdpConfig>,
    /// The incremental model of learner `idhp` ([`IdhpConfig`]); `None`: its defaults. Read
    /// only by `idhp`, and written only when set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub idhp: Option<IdhpConfig>,
    /// Steps per run `K`; on a plant that can fail, the steps a trial must last to succeed,
    /// which ends the run. Default: the protocol's (paper 1000, physics 5000).
    pub steps: usize,
    /// On a plant that can fail: the most trials a run may take (`docs/algorithm.md`). After a failure the
    /// plant restarts from a seeded random state near the equilibrium (the plant's
    /// `initial_spread`) and learning goes on with the same weights. Default: the protocol's
    /// (paper 100, physics 1000).
    pub max_trials: usize,
    /// A cap on the run's plant steps over all its trials: once its trials have taken this many
    /// steps in all, the run ends, without success unless the trial that took the last step
    /// lasted `steps` steps (deep-RL comparisons give every run the same number of environment
    /// steps). Default: none, no cap; written only when set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_budget: Option<usize>,
    /// Extra cost added to `r` of the step that ends a trial in failure. Default: the
    /// protocol's (paper 0, physics 1).
    pub failure_cost: f64,
    /// Number of independent runs (seeds `seed, seed + 1, …`). Default 10.
    pub seeds: usize,
    /// The first seed. Default 0.
    pub seed: u64,
    /// `Q`, `m × m`, row by row. Default: the plant's.
    pub q: Vec<Vec<f64>>,
    /// `R`, `n × n`, row by row. Default: the plant's.
    pub r: Vec<Vec<f64>>,
    /// The initial state `x(0)`. Default: the plant's.
    pub x0: Vec<f64>,
    /// Noise sources. Default none.
    pub noise: Vec<NoiseSpec>,
    /// A run diverges when `‖x‖` or a weight norm exceeds this, or anything is not finite.
    /// Default 1e6.
    pub divergence_limit: f64,
    /// The file the initial weights were read from, when not drawn at random.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub init_file: Option<String>,
    /// Physical parameters set on the plant, name → value ([`Plant::set_parameter`]), e.g.
    /// `saturate = 0` for an ideal actuator. Default: none (the plant's own values).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub plant_parameters: BTreeMap<String, f64>,
    /// Half-widths of the uniform draw of every trial's start after the first: component `i`
    /// of the start is uniform in `[-h_i, h_i]`, 0 where `h_i = 0`. Default: the plant's
    /// `initial_spread` (Si & Wang 2001: all 0, every trial starts at the origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trial_spread: Option<Vec<f64>>,
    /// Si & Wang 2001's re-draw: all weights are drawn afresh when the last few trials all
    /// failed quickly at about the same step. Default: off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub redraw: Option<Redraw>,
}

/// Most trials a run may have.
pub const MAX_TRIALS: usize = 1_000_000;
/// Largest step budget: the most steps a run may take in all, [`MAX_TRIALS`] trials of
/// [`MAX_STEPS`] steps.
pub const MAX_STEP_BUDGET: usize = MAX_STEPS.saturating_mul(MAX_TRIALS);
/// Default number of seeds.
pub const DEFAULT_SEEDS: usize = 10;
/// Default divergence limit.
pub const DEFAULT_DIVERGENCE_LIMIT: f64 = 1e6;
/// Most steps a run may have (a results file must stay readable).
pub const MAX_STEPS: usize = 100_000_000;
/// Most seeds a bench may have.
pub const MAX_SEEDS: usize = 100_000;
/// Largest `init_range`: weights are drawn uniform in `[-R, R]`, whose width `2R` must stay a
/// finite number (beyond about 9e307 it overflows and the draw cannot be made).
pub const MAX_INIT_RANGE: f64 = 1e300;

impl Config {
    /// The defaults for `plant`: its default protocol ([`Protocol::default_for`]).
    pub fn for_plant(plant: &dyn Plant) -> Self {
        Self::with_protocol(plant, Protocol::default_for(plant.name()))
    }

    /// The defaults of `protocol` on `plant`, with the plant's own cost and initial state.
    pub fn with_protocol(plant: &dyn Plant, protocol: Protocol) -> Self {
        let cost = plant.default_cost();
        let preset = protocol.preset(plant.name());
        Self {
            plant: plant.name().to_string(),
            protocol,
            learner: crate::algorithm::learner::DEFAULT.to_string(),
            agent: preset.agent.clone(),
            grhdp: None,
            idhp: None,
            steps: preset.steps,
            max_trials: preset.max_trials,
            step_budget: None,
            failure_cost: preset.failure_cost,
            seeds: DEFAULT_SEEDS,
            seed: 0,
            q: rows(&cost.q, plant.state_dim()),
            r: rows(&cost.r, plant.control_dim()),
            x0: plant.default_x0(),
            noise: Vec::new(),
            divergence_limit: DEFAULT_DIVERGENCE_LIMIT,
            init_file: None,
            plant_parameters: BTreeMap::new(),
            trial_spread: None,
            redraw: None,
        }
        .with_preset_extras(&preset)
    }

    /// The run-level values a preset sets beyond the agent and the trials.
    fn with_preset_extras(mut self, preset: &crate::experiment::protocol::Preset) -> Self {
        if let Some(cost) = &preset.cost {
            self.q = rows(&cost.q, self.q.len());
            self.r = rows(&cost.r, self.r.len());
        }
        if let Some(x0) = &preset.x0 {
            self.x0 = x0.clone();
        }
        self.plant_parameters = preset.plant_parameters.clone();
        self.trial_spread = preset.trial_spread.clone();
        self.redraw = preset.redraw;
        self
    }

    /// A fresh plant of this configuration: [`Config::plant`] by name, with
    /// [`Config::plant_parameters`] set; the error names the plant or the parameter.
    pub fn build_plant(&self) -> Result<Box<dyn Plant>, Error> {
        let mut plant = edhdp_plants::by_name(&self.plant).ok_or_else(|| {
            Error::invalid(
                "plant",
                format!(
                    "unknown plant '{}' (known: {})",
                    self.plant,
                    edhdp_plants::NAMES.join(", ")
                ),
            )
        })?;
        for (name, value) in &self.plant_parameters {
            plant
                .set_parameter(name, *value)
                .map_err(|e| Error::bad("plant_parameters", e.to_string()))?;
        }
        Ok(plant)
    }

    /// The cost `Q`, `R` as the plants crate holds it.
    pub fn cost(&self) -> Cost {
        Cost {
            q: self.q.concat(),
            r: self.r.concat(),
        }
    }

    /// Checks the configuration against `plant`; the error names the field.
    pub fn check(&self, plant: &dyn Plant) -> Result<(), Error> {
        let (m, n) = (plant.state_dim(), plant.control_dim());
        if !self.protocol.supports(plant.name()) {
            return Err(invalid(
                "protocol",
                format!(
                    "protocol {} is defined for the cart-pole plants only (cartpole, \
                 cartpole-analytic, cartpole-rk4), not {}",
                    self.protocol,
                    plant.name()
                ),
            ));
        }
        self.agent.check()?;
        let learner = crate::algorithm::learner::row(&self.learner)?;
        learner.answers(&self.agent.trigger)?;
        if learner.name == crate::algorithm::learner::grhdp::ROW.name {
            self.grhdp.clone().unwrap_or_default().check(&self.agent)?;
        }
        if learner.name == crate::algorithm::learner::idhp::ROW.name {
            self.idhp.clone().unwrap_or_default().check(&self.agent)?;
        }
        if self.init_file.is_some() {
            learner.starts_from_given_weights()?;
        }
        self.check_run()?;
        self.check_cost(m, n)?;
        if !self.divergence_limit.is_finite() || self.divergence_limit <= 0.0 {
            return Err(invalid(
                "divergence_limit",
                format!(
                    "divergence_limit must be a finite number > 0, got {}",
                    self.divergence_limit
                ),
            ));
        }
        if self.x0.len() != m || self.x0.iter().any(|v| !v.is_finite()) {
            return Err(invalid(
                "x0",
                format!(
                    "x0 must be {m} finite numbers for plant {}, got {:?}",
                    plant.name(),
                    self.x0
                ),
            ));
        }
        // A start the run could only diverge from.
        let norm = crate::algorithm::math::norm(&self.x0);
        if norm > self.divergence_limit {
            return Err(invalid(
                "x0",
                format!(
                    "x0 has norm {norm:e}, beyond divergence_limit {:e}: the run would diverge at \
                 once",
                    self.divergence_limit
                ),
            ));
        }
        if !crate::algorithm::math::quad_form(&self.cost().q, &self.x0).is_finite() {
            return Err(invalid(
                "x0",
                format!(
                    "x0 {:?} has a cost x0ᵀ Q x0 that is not a finite number (with q {:?})",
                    self.x0, self.q
                ),
            ));
        }
        if let Some(s) = &self.agent.input_scale {
            if s.len() != m + n || s.iter().any(|v| !v.is_finite() || *v <= 0.0) {
                return Err(invalid(
                    "input_scale",
                    format!(
                        "input_scale must be {} positive numbers (state, then control), got {s:?}",
                        m + n
                    ),
                ));
            }
        }
        for spec in &self.noise {
            spec.check(m, n)
                .map_err(|e| invalid("noise", format!("noise '{spec}': {e}")))?;
        }
        if let Some(h) = &self.trial_spread {
            if h.len() != m || h.iter().any(|v| !v.is_finite() || *v < 0.0) {
                return Err(invalid(
                    "trial_spread",
                    format!("trial_spread must be {m} finite numbers >= 0, got {h:?}"),
                ));
            }
        }
        if let Some(r) = &self.redraw {
            if r.failures < 2 || r.failures > MAX_TRIALS {
                return Err(invalid(
                    "redraw",
                    format!(
                    "redraw.failures must be between 2 and {MAX_TRIALS} (the most trials a run \
                     may have), got {}",
                    r.failures
                ),
                ));
            }
        }
        // The parameters are checked by setting them on a fresh plant of the registry (a
        // plant outside it, such as a library user's own, takes none here).
        if !self.plant_parameters.is_empty() {
            self.build_plant()?;
        }
        Ok(())
    }

    /// The cost's `Q` (`m × m`) and `R` (`n × n`): finite, symmetric positive semi-definite,
    /// and an `R` that eq. 25's threshold can divide by when β > 0.
    fn check_cost(&self, m: usize, n: usize) -> Result<(), Error> {
        square("q", &self.q, m)?;
        square("r", &self.r, n)?;
        let cost = self.cost();
        match symmetric_eigen_range(&cost.q, m) {
            Some((lo, _)) if lo >= 0.0 => {}
            _ => return Err(invalid("q", "q must be symmetric positive semi-definite")),
        }
        match symmetric_eigen_range(&cost.r, n) {
            Some((lo, _)) if lo >= 0.0 => {}
            _ => return Err(invalid("r", "r must be symmetric positive semi-definite")),
        }
        if cost.r.iter().all(|v| *v == 0.0) && self.agent.trigger.beta().is_some_and(|b| b > 0.0) {
            return Err(invalid(
                "r",
                "r = 0 leaves eq. 25's threshold undefined (it divides by λ_max(R)): use \
                 paper:0 or another trigger rule",
            ));
        }
        Ok(())
    }

    /// The run's own numbers (the weights' range, steps, trials, the step budget, the failure
    /// cost, seeds), each error naming its field.
    fn check_run(&self) -> Result<(), Error> {
        if self.agent.init_range > MAX_INIT_RANGE {
            return Err(invalid(
                "init_range",
                format!(
                    "init_range must be a finite number between 0 and {MAX_INIT_RANGE:e}, got {}",
                    self.agent.init_range
                ),
            ));
        }
        if self.steps == 0 || self.steps > MAX_STEPS {
            return Err(invalid(
                "steps",
                format!(
                    "steps must be between 1 and {MAX_STEPS}, got {}",
                    self.steps
                ),
            ));
        }
        if self.max_trials == 0 || self.max_trials > MAX_TRIALS {
            return Err(invalid(
                "max_trials",
                format!(
                    "max_trials must be between 1 and {MAX_TRIALS}, got {}",
                    self.max_trials
                ),
            ));
        }
        if let Some(budget) = self.step_budget {
            if budget == 0 || budget > MAX_STEP_BUDGET {
                return Err(invalid(
                    "step_budget",
                    format!("step_budget must be between 1 and {MAX_STEP_BUDGET}, got {budget}"),
                ));
            }
        }
        if !self.failure_cost.is_finite() || self.failure_cost < 0.0 {
            return Err(invalid(
                "failure_cost",
                format!(
                    "failure_cost must be a finite number >= 0, got {}",
                    self.failure_cost
                ),
            ));
        }
        if self.seeds == 0 || self.seeds > MAX_SEEDS {
            return Err(invalid(
                "seeds",
                format!(
                    "seeds must be between 1 and {MAX_SEEDS}, got {}",
                    self.seeds
                ),
            ));
        }
        // The last seed is seed + seeds - 1.
        if self.seed.checked_add(self.seeds as u64 - 1).is_none() {
            return Err(invalid(
                "seed",
                format!(
                    "seed {} with {} seeds passes the largest 64-bit seed {}",
                    self.seed,
                    self.seeds,
                    u64::MAX
                ),
            ));
        }
        Ok(())
    }
}

fn invalid(field: &'static str, msg: impl Into<String>) -> Error {
    Error::invalid(field, msg)
}

fn paper() -> Protocol {
    Protocol::Paper
}

fn dhdp() -> String {
    crate::algorithm::learner::DEFAULT.to_string()
}

fn rows(flat: &[f64], n: usize) -> Vec<Vec<f64>> {
    flat.chunks(n.max(1)).map(<[f64]>::to_vec).collect()
}

fn square(name: &'static str, m: &[Vec<f64>], n: usize) -> Result<(), Error> {
    if m.len() != n || m.iter().any(|r| r.len() != n) {
        return Err(invalid(name, format!("{name} must be {n}x{n}")));
    }
    if m.iter().flatten().any(|v| !v.is_finite()) {
        return Err(invalid(
            name,
            format!("{name} has a value that is not finite"),
        ));
    }
    Ok(())
}

/// A `k × k` matrix from `k` values (its diagonal) or `k²` values (row by row); `None` otherwise.
pub fn matrix_from_values(values: &[f64], k: usize) -> Option<Vec<Vec<f64>>> {
    if values.len() == k {
        Some(
            (0..k)
                .map(|i| {
                    (0..k)
                        .map(|j| if i == j { values[i] } else { 0.0 })
                        .collect()
                })
                .collect(),
        )
    } else if values.len() == k * k {
        Some(rows(values, k))
    } else {
        None
    }
}
