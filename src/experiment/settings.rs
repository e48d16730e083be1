//! [`Settings`]: the choices a caller makes over a protocol's defaults (seeds, steps, learning
//! rates, noise, costs, …), and the checked [`Config`] they give on a plant and a trigger rule.
//!
//! The command line fills one from its flags, the Python package from keyword arguments; each
//! unset field keeps the protocol's default ([`Config::with_protocol`]; `edhdp protocols` prints
//! every value on every plant). Errors name the field as it is spelled here (`l_c`, `x0`).

use crate::algorithm::agent::AgentConfig;
use crate::algorithm::networks::Weights;
use crate::algorithm::trigger::TriggerSpec;
use crate::error::Error;
use crate::experiment::config::{matrix_from_values, Config};
use crate::experiment::noise::NoiseSpec;
use crate::experiment::protocol::{Protocol, Redraw};
use edhdp_plants::Plant;
use std::path::PathBuf;

/// Initial weights given for every run instead of weights drawn from each seed.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialWeights {
    /// The weights.
    pub weights: Weights,
    /// Where they were read from: named in errors and recorded in the results
    /// (`config.init_file`).
    pub source: PathBuf,
}

/// Overrides of a protocol's defaults for every run of a bench or a sweep; `None` (or empty)
/// keeps the default.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Settings {
    /// The protocol whose defaults the other fields override (default: the plant's own,
    /// [`Protocol::default_for`]).
    pub protocol: Option<Protocol>,
    /// The learner in the loop, a name of [`crate::algorithm::learner::LEARNERS`] (default
    /// `dhdp`).
    pub learner: Option<String>,
    /// Number of independent runs, seeded `seed`, `seed + 1`, …
    pub seeds: Option<usize>,
    /// The first seed.
    pub seed: u64,
    /// Steps per run.
    pub steps: Option<usize>,
    /// On a plant that can fail: the most trials per run.
    pub max_trials: Option<usize>,
    /// A cap on each run's plant steps over all its trials (default: none).
    pub step_budget: Option<usize>,
    /// On a plant that can fail: extra cost on the step that ends a trial.
    pub failure_cost: Option<f64>,
    /// Initial weights for every run, instead of weights drawn from each seed.
    pub init: Option<InitialWeights>,
    /// Noise sources.
    pub noise: Vec<NoiseSpec>,
    /// Initial state x(0).
    pub x0: Option<Vec<f64>>,
    /// State cost Q: m values (diagonal) or m² values (row by row).
    pub q: Option<Vec<f64>>,
    /// Control cost R: n values (diagonal) or n² values (row by row).
    pub r: Option<Vec<f64>>,
    /// Critic learning rate l_c (eq. 14).
    pub l_c: Option<f64>,
    /// Actor learning rate l_a (eq. 17).
    pub l_a: Option<f64>,
    /// Learning rates fall by this every `rate_every` steps of a trial.
    pub rate_decrement: Option<f64>,
    /// Steps between learning-rate decrements.
    pub rate_every: Option<usize>,
    /// Learning rates never fall below this.
    pub rate_floor: Option<f64>,
    /// Discount α in the critic's TD error (eq. 12).
    pub alpha: Option<f64>,
    /// Critic hidden units N_hc.
    pub critic_hidden: Option<usize>,
    /// Actor hidden units N_ha.
    pub actor_hidden: Option<usize>,
    /// Feed the critic a constant bias input (beyond the paper).
    pub critic_bias: Option<bool>,
    /// Typical magnitudes of the state and control components (m + n values): the networks see
    /// each input divided by its scale.
    pub input_scale: Option<Vec<f64>>,
    /// Initial weights are uniform in [-R, R].
    pub init_range: Option<f64>,
    /// Internal critic cycles N_c per update.
    pub critic_cycles: Option<usize>,
    /// Internal actor cycles N_a per update.
    pub actor_cycles: Option<usize>,
    /// Critic cycles stop once ½e_c² < T_c.
    pub critic_tolerance: Option<f64>,
    /// Actor cycles stop once ½V² < T_a.
    pub actor_tolerance: Option<f64>,
    /// Learn the input weights τ_c, τ_a too (Si & Wang 2001); eq. 25's L_a follows τ_a.
    pub learn_input_weights: Option<bool>,
    /// Divide ω_c by its largest |entry| whenever that exceeds this (Si & Wang's guard); 0 is
    /// off.
    pub critic_rescale: Option<f64>,
    /// The actor's output through the bipolar sigmoid, u in (-1, 1) (Si & Wang 2001).
    pub bipolar_output: Option<bool>,
    /// Si & Wang's order: critic first, then the actor.
    pub critic_first: Option<bool>,
    /// A bang-bang actuator: the plant receives +B if u >= 0, else -B; 0 is off.
    pub bang_bang: Option<f64>,
    /// The state rules' dead band ε (plant units); 0 is none.
    pub dead_band: Option<f64>,
    /// Physical parameters of the plant, name → value, in the order given.
    pub plant_parameters: Vec<(String, f64)>,
    /// Half-widths of the uniform draw of each trial's start after a failure (m values).
    pub trial_spread: Option<Vec<f64>>,
    /// Weight re-draws: `Some(None)` turns them off, `Some(Some(r))` sets them.
    pub redraw: Option<Option<Redraw>>,
    /// A run diverges when ‖x‖ or a weight norm exceeds this.
    pub divergence_limit: Option<f64>,
}

impl Settings {
    /// The protocol of a run on `plant`: [`Settings::protocol`], or the plant's default.
    pub fn protocol_for(&self, plant: &str) -> Protocol {
        self.protocol
            .unwrap_or_else(|| Protocol::default_for(plant))
    }

    /// The configuration these settings describe for `plant` and `trigger`, checked
    /// ([`Config::check`]), and the initial weights of [`Settings::init`], checked against the
    /// plant's dimensions.
    pub fn config(
        &self,
        plant: &dyn Plant,
        trigger: TriggerSpec,
    ) -> Result<(Config, Option<Weights>), Error> {
        let (m, n) = (plant.state_dim(), plant.control_dim());
        let mut c = Config::with_protocol(plant, self.protocol_for(plant.name()));
        c.agent.trigger = trigger;
        if let Some(learner) = &self.learner {
            let learner = learner.trim();
            if crate::algorithm::learner::is_external(learner) {
                return Err(Error::bad(
                    "learner",
                    format!("{learner} runs from Python only (edhdp.evaluate)"),
                ));
            }
            c.learner = crate::algorithm::learner::row(learner)?.name.to_string();
        }
        c.seed = self.seed;
        set(&mut c.seeds, self.seeds);
        set(&mut c.steps, self.steps);
        set(&mut c.max_trials, self.max_trials);
        c.step_budget = self.step_budget;
        set(&mut c.failure_cost, self.failure_cost);
        self.set_agent(&mut c.agent);
        for (name, value) in &self.plant_parameters {
            c.plant_parameters.insert(name.clone(), *value);
        }
        if let Some(spread) = &self.trial_spread {
            c.trial_spread = Some(spread.clone());
        }
        set(&mut c.redraw, self.redraw);
        set(&mut c.divergence_limit, self.divergence_limit);
        if let Some(scale) = &self.input_scale {
            c.agent.input_scale = Some(scale.clone());
        }
        if let Some(x0) = &self.x0 {
            c.x0 = x0.clone();
        }
        if let Some(q) = &self.q {
            c.q = matrix_from_values(q, m).ok_or_else(|| {
                Error::bad(
                    "q",
                    format!("give {m} values (diagonal) or {} (row by row)", m * m),
                )
            })?;
        }
        if let Some(r) = &self.r {
            c.r = matrix_from_values(r, n).ok_or_else(|| {
                Error::bad(
                    "r",
                    format!("give {n} values (diagonal) or {} (row by row)", n * n),
                )
            })?;
        }
        c.noise = self.noise.clone();

        let init = match &self.init {
            None => None,
            Some(InitialWeights { weights, source }) => {
                let path = source.as_path();
                let dims = weights
                    .check(m, n)
                    .map_err(|e| Error::input(path, e.to_string()))?;
                let (nhc, nha) = (dims.critic_hidden, dims.actor_hidden);
                if let Some(asked) = self.critic_bias.filter(|b| *b != dims.critic_bias) {
                    return Err(Error::input_against(
                        path,
                        "critic_bias",
                        format!(
                            "critic_bias is {asked}, but the critic of these weights has {} \
                             bias column",
                            if dims.critic_bias { "a" } else { "no" }
                        ),
                    ));
                }
                c.agent.critic_bias = dims.critic_bias;
                for (field, given, have) in [
                    ("critic_hidden", self.critic_hidden, nhc),
                    ("actor_hidden", self.actor_hidden, nha),
                ] {
                    if given.is_some_and(|g| g != have) {
                        return Err(Error::input_against(
                            path,
                            field,
                            format!(
                                "{field} asks for {} hidden units, but these weights have {have}",
                                given.unwrap_or(0)
                            ),
                        ));
                    }
                }
                c.agent.critic_hidden = nhc;
                c.agent.actor_hidden = nha;
                if let Err(e) = c.agent.check() {
                    if matches!(e.field(), Some("critic_hidden" | "actor_hidden")) {
                        return Err(Error::input(path, format!("its weights: {e}")));
                    }
                }
                c.init_file = Some(path.display().to_string());
                Some(weights.clone())
            }
        };
        c.check(plant)?;
        Ok((c, init))
    }
    /// The agent's overrides among these settings, set on `agent`.
    fn set_agent(&self, agent: &mut AgentConfig) {
        set(&mut agent.l_c, self.l_c);
        set(&mut agent.l_a, self.l_a);
        set(&mut agent.rate_schedule.decrement, self.rate_decrement);
        set(&mut agent.rate_schedule.every, self.rate_every);
        set(&mut agent.rate_schedule.floor, self.rate_floor);
        set(&mut agent.alpha, self.alpha);
        set(&mut agent.critic_hidden, self.critic_hidden);
        set(&mut agent.actor_hidden, self.actor_hidden);
        set(&mut agent.init_range, self.init_range);
        set(&mut agent.critic_bias, self.critic_bias);
        set(&mut agent.critic_cycles, self.critic_cycles);
        set(&mut agent.actor_cycles, self.actor_cycles);
        set(&mut agent.critic_tolerance, self.critic_tolerance);
        set(&mut agent.actor_tolerance, self.actor_tolerance);
        set(&mut agent.learn_input_weights, self.learn_input_weights);
        set(&mut agent.critic_rescale, self.critic_rescale);
        set(&mut agent.bipolar_output, self.bipolar_output);
        set(&mut agent.critic_first, self.critic_first);
        set(&mut agent.bang_bang, self.bang_bang);
        set(&mut agent.dead_band, self.dead_band);
    }
}

/// A comma-separated list of finite numbers, the value of the list parameter `field` (`x0`,
/// `q`, `r`, `input_scale`, `trial_spread`, `betas`) as a front end is given it in text.
pub fn parse_list(field: &'static str, text: &str) -> Result<Vec<f64>, Error> {
    text.split(',')
        .map(|p| {
            p.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    Error::bad(
                        field,
                        format!(
                            "'{}' is not a finite number (expected a comma-separated list)",
                            p.trim()
                        ),
                    )
                })
        })
        .collect()
}

/// The physical parameters of the plant as a front end is given them in text:
/// `NAME=VALUE,…` (`saturate=0`).
pub fn parse_assignments(text: &str) -> Result<Vec<(String, f64)>, Error> {
    text.split(',')
        .map(|item| {
            let (name, value) = item.split_once('=').ok_or_else(|| {
                Error::bad(
                    "plant_parameters",
                    format!("'{}' is not NAME=VALUE (e.g. saturate=0)", item.trim()),
                )
            })?;
            let v: f64 = value.trim().parse().map_err(|_| {
                Error::bad(
                    "plant_parameters",
                    format!("'{}' is not a number (in '{}')", value.trim(), item.trim()),
                )
            })?;
            Ok((name.trim().to_string(), v))
        })
        .collect()
}

/// Weight re-draws as a front end is given them in text: `F,W` (`Some(Some(_))`) or `off`
/// (`Some(None)`), [`Settings::redraw`].
pub fn parse_redraw(text: &str) -> Result<Option<Redraw>, Error> {
    if text.trim() == "off" {
        return Ok(None);
    }
    let bad = || {
        Error::bad(
            "redraw",
            format!("'{text}' is not F,W (failed trials, steps apart; e.g. 6,5) or off"),
        )
    };
    let (f, w) = text.split_once(',').ok_or_else(bad)?;
    let failures = f.trim().parse().map_err(|_| bad())?;
    let within = w.trim().parse().map_err(|_| bad())?;
    Ok(Some(Redraw { failures, within }))
}

fn set<T: Clone>(field: &mut T, value: Option<T>) {
    if let Some(v) = value {
        *field = v;
    }
}
