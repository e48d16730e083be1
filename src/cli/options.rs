//! The options every run takes (`bench` and `sweep`): seeds, steps, learning, noise, costs.

use super::parse_list;
use crate::algorithm::networks::Weights;
use crate::algorithm::trigger::TriggerSpec;
use crate::error::Error;
use crate::experiment::config::{matrix_from_values, Config};
use crate::experiment::noise::NoiseSpec;
use crate::experiment::protocol::Protocol;
use clap::Args;
use edhdp_plants::Plant;
use std::path::{Path, PathBuf};

/// Options shared by `bench` and `sweep`. Unset options take the defaults of the protocol
/// ([`Config::with_protocol`]): `edhdp protocols` prints every value for every plant.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Start from this protocol's defaults (paper, physics, si-wang); flags below override single
    /// values; `edhdp protocols` prints every value on every plant. [default: paper on
    /// linear, physics on the rapier plants]
    #[arg(long)]
    pub protocol: Option<Protocol>,
    /// Number of independent runs, seeded SEED, SEED+1, … [default: 10]
    #[arg(long, allow_negative_numbers = true)]
    pub seeds: Option<usize>,
    /// The first seed.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0)]
    pub seed: u64,
    /// Steps per run. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub steps: Option<usize>,
    /// On a plant that can fail: the most trials per run. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub max_trials: Option<usize>,
    /// On a plant that can fail: extra cost on the step that ends a trial. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub failure_cost: Option<f64>,
    /// Initial weights (a JSON object like a results file's `initial_weights`) for every run,
    /// instead of weights drawn from each seed.
    #[arg(long)]
    pub init: Option<PathBuf>,
    /// Noise source SITE[.INDEX]:KIND:A,B[@START..END], repeatable; e.g. process:gauss:0.1,1@100..300.
    #[arg(long, allow_hyphen_values = true)]
    pub noise: Vec<String>,
    /// Initial state, comma-separated. [default: the plant's]
    #[arg(long, allow_hyphen_values = true)]
    pub x0: Option<String>,
    /// State cost Q: m values (diagonal) or m² values (row by row). [default: the plant's]
    #[arg(long, allow_hyphen_values = true)]
    pub q: Option<String>,
    /// Control cost R: n values (diagonal) or n² values (row by row). [default: the plant's]
    #[arg(long, allow_hyphen_values = true)]
    pub r: Option<String>,
    /// Critic learning rate l_c (eq. 14). [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub l_c: Option<f64>,
    /// Actor learning rate l_a (eq. 17). [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub l_a: Option<f64>,
    /// Learning rates fall by this every --rate-every steps of a trial. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub rate_decrement: Option<f64>,
    /// Steps between learning-rate decrements. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub rate_every: Option<usize>,
    /// Learning rates never fall below this. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub rate_floor: Option<f64>,
    /// Discount α in the critic's TD error. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub alpha: Option<f64>,
    /// Critic hidden units N_hc. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub critic_hidden: Option<usize>,
    /// Actor hidden units N_ha. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub actor_hidden: Option<usize>,
    /// Feed the critic a constant bias input (beyond the paper). [default: the protocol's]
    #[arg(long)]
    pub critic_bias: Option<bool>,
    /// Typical magnitudes of the state and control components (m + n values): the networks
    /// see each input divided by its scale. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub input_scale: Option<String>,
    /// Initial weights are uniform in [-R, R]. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub init_range: Option<f64>,
    /// Internal critic cycles N_c per update. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub critic_cycles: Option<usize>,
    /// Internal actor cycles N_a per update. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub actor_cycles: Option<usize>,
    /// Critic cycles stop once ½e_c² < T_c. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub critic_tolerance: Option<f64>,
    /// Actor cycles stop once ½V² < T_a. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub actor_tolerance: Option<f64>,
    /// Learn the input weights τ_c, τ_a too (Si & Wang 2001); eq. 25's L_a follows τ_a. [default: the protocol's]
    #[arg(long)]
    pub learn_input_weights: Option<bool>,
    /// Divide ω_c by its largest |entry| whenever that exceeds this (Si & Wang's guard); 0 is off. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub critic_rescale: Option<f64>,
    /// The actor's output through the bipolar sigmoid, u in (-1, 1) (Si & Wang 2001). [default: the protocol's]
    #[arg(long)]
    pub bipolar_output: Option<bool>,
    /// Si & Wang's order: critic first, then the actor; the control applied is the trained actor's. [default: the protocol's]
    #[arg(long)]
    pub critic_first: Option<bool>,
    /// A bang-bang actuator: the plant receives +B if u >= 0, else -B; 0 is off. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub bang_bang: Option<f64>,
    /// The state rules' dead band ε (plant units): eq. 25, relative and absolute fire only when also ‖e(k)‖ > ε; 0 is none, eq. 25 as the paper states it. [default: the protocol's]
    #[arg(long, allow_negative_numbers = true)]
    pub dead_band: Option<f64>,
    /// Physical parameters of the plant, NAME=VALUE comma-separated (`edhdp plants` lists them), e.g. saturate=0. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub plant_param: Option<String>,
    /// Half-widths of the uniform draw of each trial's start after a failure (m values). [default: the protocol's, else the plant's]
    #[arg(long, allow_hyphen_values = true)]
    pub trial_spread: Option<String>,
    /// Draw all weights afresh after F failed trials whose lengths lie within W steps: F,W, or off (Si & Wang: 6,5). [default: the protocol's]
    #[arg(long)]
    pub redraw: Option<String>,
    /// A run diverges when ‖x‖ or a weight norm exceeds this (a finite number > 0). [default: 1e6]
    #[arg(long, allow_negative_numbers = true)]
    pub divergence_limit: Option<f64>,
}

impl RunArgs {
    /// The configuration these arguments describe for `plant` and `trigger`, checked, and the
    /// initial weights read from `--init`.
    pub fn config(
        &self,
        plant: &dyn Plant,
        trigger: TriggerSpec,
    ) -> Result<(Config, Option<Weights>), Error> {
        let (m, n) = (plant.state_dim(), plant.control_dim());
        let mut c = Config::with_protocol(plant, self.protocol_for(plant.name()));
        c.agent.trigger = trigger;
        c.seed = self.seed;
        set(&mut c.seeds, self.seeds);
        set(&mut c.steps, self.steps);
        set(&mut c.max_trials, self.max_trials);
        set(&mut c.failure_cost, self.failure_cost);
        set(&mut c.agent.l_c, self.l_c);
        set(&mut c.agent.l_a, self.l_a);
        set(&mut c.agent.rate_schedule.decrement, self.rate_decrement);
        set(&mut c.agent.rate_schedule.every, self.rate_every);
        set(&mut c.agent.rate_schedule.floor, self.rate_floor);
        set(&mut c.agent.alpha, self.alpha);
        set(&mut c.agent.critic_hidden, self.critic_hidden);
        set(&mut c.agent.actor_hidden, self.actor_hidden);
        set(&mut c.agent.init_range, self.init_range);
        set(&mut c.agent.critic_bias, self.critic_bias);
        set(&mut c.agent.critic_cycles, self.critic_cycles);
        set(&mut c.agent.actor_cycles, self.actor_cycles);
        set(&mut c.agent.critic_tolerance, self.critic_tolerance);
        set(&mut c.agent.actor_tolerance, self.actor_tolerance);
        set(&mut c.agent.learn_input_weights, self.learn_input_weights);
        set(&mut c.agent.critic_rescale, self.critic_rescale);
        set(&mut c.agent.bipolar_output, self.bipolar_output);
        set(&mut c.agent.critic_first, self.critic_first);
        set(&mut c.agent.bang_bang, self.bang_bang);
        set(&mut c.agent.dead_band, self.dead_band);
        if let Some(s) = &self.plant_param {
            for (name, value) in parse_assignments("--plant-param", s)? {
                c.plant_parameters.insert(name, value);
            }
        }
        if let Some(s) = &self.trial_spread {
            c.trial_spread = Some(parse_list("--trial-spread", s)?);
        }
        if let Some(s) = &self.redraw {
            c.redraw = parse_redraw(s)?;
        }
        set(&mut c.divergence_limit, self.divergence_limit);
        if let Some(s) = &self.input_scale {
            c.agent.input_scale = Some(parse_list("--input-scale", s)?);
        }
        if let Some(s) = &self.x0 {
            c.x0 = parse_list("--x0", s)?;
        }
        if let Some(s) = &self.q {
            c.q = matrix_from_values(&parse_list("--q", s)?, m).ok_or_else(|| {
                Error::usage(format!(
                    "--q: give {m} values (diagonal) or {} (row by row)",
                    m * m
                ))
            })?;
        }
        if let Some(s) = &self.r {
            c.r = matrix_from_values(&parse_list("--r", s)?, n).ok_or_else(|| {
                Error::usage(format!(
                    "--r: give {n} values (diagonal) or {} (row by row)",
                    n * n
                ))
            })?;
        }
        c.noise = self
            .noise
            .iter()
            .map(|s| {
                s.parse::<NoiseSpec>()
                    .map_err(|e| Error::usage(format!("--noise: {e}")))
            })
            .collect::<Result<_, _>>()?;

        let init = match &self.init {
            None => None,
            Some(path) => {
                let w = read_weights(path, m, n)?;
                let dims = w.check(m, n).map_err(|e| Error::input(path, e))?;
                let (nhc, nha) = (dims.critic_hidden, dims.actor_hidden);
                if let Some(asked) = self.critic_bias.filter(|b| *b != dims.critic_bias) {
                    return Err(Error::input(
                        path,
                        format!(
                            "--critic-bias {asked}, but the critic of these weights has {} bias \
                             column",
                            if dims.critic_bias { "a" } else { "no" }
                        ),
                    ));
                }
                c.agent.critic_bias = dims.critic_bias;
                for (flag, given, have) in [
                    ("--critic-hidden", self.critic_hidden, nhc),
                    ("--actor-hidden", self.actor_hidden, nha),
                ] {
                    if given.is_some_and(|g| g != have) {
                        return Err(Error::input(
                            path,
                            format!(
                                "has {have} hidden units where {flag} asks for {}",
                                given.unwrap_or(0)
                            ),
                        ));
                    }
                }
                c.agent.critic_hidden = nhc;
                c.agent.actor_hidden = nha;
                if let Err(e) = c.agent.check() {
                    if e.starts_with("critic_hidden") || e.starts_with("actor_hidden") {
                        return Err(Error::input(path, format!("its weights: {e}")));
                    }
                }
                c.init_file = Some(path.display().to_string());
                Some(w)
            }
        };
        c.check(plant).map_err(|e| Error::usage(with_flag(&e)))?;
        Ok((c, init))
    }
}

/// The flag that sets each configuration field [`Config::check`] names.
const FLAGS: &[(&str, &str)] = &[
    ("beta", "--beta"),
    ("trigger", "--trigger"),
    ("critic_rescale", "--critic-rescale"),
    ("init_range", "--init-range"),
    ("l_c", "--l-c"),
    ("l_a", "--l-a"),
    ("alpha", "--alpha"),
    ("critic_tolerance", "--critic-tolerance"),
    ("actor_tolerance", "--actor-tolerance"),
    ("rate_schedule.decrement", "--rate-decrement"),
    ("rate_schedule.floor", "--rate-floor"),
    ("rate_schedule.every", "--rate-every"),
    ("critic_hidden", "--critic-hidden"),
    ("actor_hidden", "--actor-hidden"),
    ("critic_cycles", "--critic-cycles"),
    ("actor_cycles", "--actor-cycles"),
    ("steps", "--steps"),
    ("max_trials", "--max-trials"),
    ("failure_cost", "--failure-cost"),
    ("seeds", "--seeds"),
    ("seed", "--seed"),
    ("q", "--q"),
    ("r", "--r"),
    ("x0", "--x0"),
    ("input_scale", "--input-scale"),
    ("bang_bang", "--bang-bang"),
    ("dead_band", "--dead-band"),
    ("plant_parameters", "--plant-param"),
    ("trial_spread", "--trial-spread"),
    ("redraw.failures", "--redraw"),
    ("noise", "--noise"),
    ("divergence_limit", "--divergence-limit"),
];

/// A message of [`Config::check`], which starts with a field's name, led by the flag that
/// sets the field: `--l-c: l_c must be …`.
fn with_flag(msg: &str) -> String {
    for (field, flag) in FLAGS {
        if let Some(rest) = msg.strip_prefix(field) {
            if rest.starts_with(' ') {
                return format!("{flag}: {msg}");
            }
            // `field: what` names the field only to say where: the flag says it better.
            if rest.starts_with(':') {
                return format!("{flag}{rest}");
            }
        }
    }
    msg.to_string()
}

impl RunArgs {
    /// The protocol of a run on `plant`: `--protocol`, or the plant's default.
    pub fn protocol_for(&self, plant: &str) -> Protocol {
        self.protocol
            .unwrap_or_else(|| Protocol::default_for(plant))
    }
}

/// `NAME=VALUE,...` for `flag`.
fn parse_assignments(flag: &str, s: &str) -> Result<Vec<(String, f64)>, Error> {
    s.split(',')
        .map(|item| {
            let (name, value) = item.split_once('=').ok_or_else(|| {
                Error::usage(format!(
                    "{flag}: '{}' is not NAME=VALUE (e.g. saturate=0)",
                    item.trim()
                ))
            })?;
            let v: f64 = value.trim().parse().map_err(|_| {
                Error::usage(format!(
                    "{flag}: '{}' is not a number (in '{}')",
                    value.trim(),
                    item.trim()
                ))
            })?;
            Ok((name.trim().to_string(), v))
        })
        .collect()
}

/// `F,W` or `off` for `--redraw`.
fn parse_redraw(s: &str) -> Result<Option<crate::experiment::config::Redraw>, Error> {
    if s.trim() == "off" {
        return Ok(None);
    }
    let bad = || {
        Error::usage(format!(
            "--redraw: '{s}' is not F,W (failed trials, steps apart; e.g. 6,5) or off"
        ))
    };
    let (f, w) = s.split_once(',').ok_or_else(bad)?;
    let failures = f.trim().parse().map_err(|_| bad())?;
    let within = w.trim().parse().map_err(|_| bad())?;
    Ok(Some(crate::experiment::config::Redraw { failures, within }))
}

fn set<T>(field: &mut T, value: Option<T>) {
    if let Some(v) = value {
        *field = v;
    }
}

/// Reads an `--init` file: a weights object with the shapes of a plant with dimensions `m`, `n`.
pub fn read_weights(path: &Path, m: usize, n: usize) -> Result<Weights, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::input(path, format!("cannot read: {e}")))?;
    let w: Weights = serde_json::from_str(&text).map_err(|e| {
        Error::input(
            path,
            format!("not a weights object {{critic_input, critic_output, actor_input, actor_output}}: {e}"),
        )
    })?;
    w.check(m, n).map_err(|e| Error::input(path, e))?;
    Ok(w)
}
