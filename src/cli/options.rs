//! The options every run takes (`bench` and `sweep`): seeds, steps, learning, noise, costs.

use clap::Args;
use edhdp::error::Error;
use edhdp::experiment::noise::NoiseSpec;
use edhdp::experiment::protocol::Protocol;
use edhdp::experiment::settings::{
    parse_assignments, parse_list, parse_redraw, InitialWeights, Settings,
};
use edhdp::results::read_weights;
use std::path::PathBuf;

/// Options shared by `bench` and `sweep`: the library's [`Settings`]. Unset options take the
/// defaults of the protocol: `edhdp protocols` prints every value for every plant.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Start from this protocol's defaults (paper, physics, si-wang); flags below override single
    /// values; `edhdp protocols` prints every value on every plant. [default: paper on
    /// linear, physics on the rapier plants]
    #[arg(long)]
    pub protocol: Option<Protocol>,
    /// The learner in the loop (`edhdp learners` lists them): dhdp, lqr, the known-model
    /// yardstick, grhdp, goal-representation HDP, or idhp, incremental-model DHP. [default: dhdp]
    #[arg(long)]
    pub learner: Option<String>,
    /// Number of independent runs, seeded SEED, SEED+1, … [default: 10]
    #[arg(long, allow_hyphen_values = true)]
    pub seeds: Option<usize>,
    /// The first seed.
    #[arg(long, allow_hyphen_values = true, default_value_t = 0)]
    pub seed: u64,
    /// Steps per run. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub steps: Option<usize>,
    /// On a plant that can fail: the most trials per run. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub max_trials: Option<usize>,
    /// A cap on each run's steps over all its trials: the run ends, without success, once they
    /// have taken this many steps in all (equal environment steps per run). [default: none]
    #[arg(long, allow_hyphen_values = true)]
    pub step_budget: Option<usize>,
    /// On a plant that can fail: extra cost on the step that ends a trial. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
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
    #[arg(long, allow_hyphen_values = true)]
    pub l_c: Option<f64>,
    /// Actor learning rate l_a (eq. 17). [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub l_a: Option<f64>,
    /// Learning rates fall by this every --rate-every steps of a trial. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub rate_decrement: Option<f64>,
    /// Steps between learning-rate decrements. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub rate_every: Option<usize>,
    /// Learning rates never fall below this. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub rate_floor: Option<f64>,
    /// Discount α in the critic's TD error. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub alpha: Option<f64>,
    /// Critic hidden units N_hc. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub critic_hidden: Option<usize>,
    /// Actor hidden units N_ha. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub actor_hidden: Option<usize>,
    /// Feed the critic a constant bias input (beyond the paper). [default: the protocol's]
    #[arg(long)]
    pub critic_bias: Option<bool>,
    /// Typical magnitudes of the state and control components (m + n values): the networks
    /// see each input divided by its scale. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub input_scale: Option<String>,
    /// Initial weights are uniform in [-R, R]. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub init_range: Option<f64>,
    /// Internal critic cycles N_c per update. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub critic_cycles: Option<usize>,
    /// Internal actor cycles N_a per update. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub actor_cycles: Option<usize>,
    /// Critic cycles stop once ½e_c² < T_c. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub critic_tolerance: Option<f64>,
    /// Actor cycles stop once ½V² < T_a. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub actor_tolerance: Option<f64>,
    /// Learn the input weights τ_c, τ_a too (Si & Wang 2001); eq. 25's L_a follows τ_a. [default: the protocol's]
    #[arg(long)]
    pub learn_input_weights: Option<bool>,
    /// Divide ω_c by its largest |entry| whenever that exceeds this (Si & Wang's guard); 0 is off. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub critic_rescale: Option<f64>,
    /// The actor's output through the bipolar sigmoid, u in (-1, 1) (Si & Wang 2001). [default: the protocol's]
    #[arg(long)]
    pub bipolar_output: Option<bool>,
    /// Si & Wang's order: critic first, then the actor; the control applied is the trained actor's. [default: the protocol's]
    #[arg(long)]
    pub critic_first: Option<bool>,
    /// A bang-bang actuator: the plant receives +B if u >= 0, else -B; 0 is off. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub bang_bang: Option<f64>,
    /// The state rules' dead band ε (plant units): eq. 25, relative and absolute fire only when also ‖e(k)‖ > ε; 0 is none, eq. 25 as the paper states it. [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub dead_band: Option<f64>,
    /// Physical parameters of the plant, NAME=VALUE comma-separated (`edhdp plants` lists them), e.g. saturate=0. [default: the protocol's]
    #[arg(long = "plant-param", allow_hyphen_values = true)]
    pub plant_parameters: Option<String>,
    /// Half-widths of the uniform draw of each trial's start after a failure (m values). [default: the protocol's, else the plant's]
    #[arg(long, allow_hyphen_values = true)]
    pub trial_spread: Option<String>,
    /// Draw all weights afresh after F failed trials whose lengths lie within W steps: F,W, or off (Si & Wang: 6,5). [default: the protocol's]
    #[arg(long, allow_hyphen_values = true)]
    pub redraw: Option<String>,
    /// A run diverges when ‖x‖ or a weight norm exceeds this (a finite number > 0). [default: 1e6]
    #[arg(long, allow_hyphen_values = true)]
    pub divergence_limit: Option<f64>,
}

impl RunArgs {
    /// The library's settings these arguments give: every list parsed, the `--init` file read.
    pub fn settings(&self) -> Result<Settings, Error> {
        let list = |field: &'static str, s: &Option<String>| -> Result<Option<Vec<f64>>, Error> {
            s.as_deref().map(|s| parse_list(field, s)).transpose()
        };
        Ok(Settings {
            protocol: self.protocol,
            seeds: self.seeds,
            seed: self.seed,
            steps: self.steps,
            max_trials: self.max_trials,
            step_budget: self.step_budget,
            failure_cost: self.failure_cost,
            init: match &self.init {
                None => None,
                Some(path) => Some(InitialWeights {
                    weights: read_weights(path)?,
                    source: path.clone(),
                }),
            },
            learner: self.learner.clone(),
            noise: self
                .noise
                .iter()
                .map(|s| s.parse::<NoiseSpec>())
                .collect::<Result<_, _>>()?,
            x0: list("x0", &self.x0)?,
            q: list("q", &self.q)?,
            r: list("r", &self.r)?,
            l_c: self.l_c,
            l_a: self.l_a,
            rate_decrement: self.rate_decrement,
            rate_every: self.rate_every,
            rate_floor: self.rate_floor,
            alpha: self.alpha,
            critic_hidden: self.critic_hidden,
            actor_hidden: self.actor_hidden,
            critic_bias: self.critic_bias,
            input_scale: list("input_scale", &self.input_scale)?,
            init_range: self.init_range,
            critic_cycles: self.critic_cycles,
            actor_cycles: self.actor_cycles,
            critic_tolerance: self.critic_tolerance,
            actor_tolerance: self.actor_tolerance,
            learn_input_weights: self.learn_input_weights,
            critic_rescale: self.critic_rescale,
            bipolar_output: self.bipolar_output,
            critic_first: self.critic_first,
            bang_bang: self.bang_bang,
            dead_band: self.dead_band,
            plant_parameters: match &self.plant_parameters {
                Some(s) => parse_assignments(s)?,
                None => Vec::new(),
            },
            trial_spread: list("trial_spread", &self.trial_spread)?,
            redraw: self.redraw.as_deref().map(parse_redraw).transpose()?,
            divergence_limit: self.divergence_limit,
        })
    }
}
