//! One run: plant and agent in closed loop for `K` steps, with noise and divergence checks
//! (SPEC §3 step 4, §6, §7). No I/O; an [`Observer`] sees every step.

use crate::agent::{Agent, AgentError, StepInfo};
use crate::config::Config;
use crate::math::norm_sq;
use crate::metrics::{Divergence, RunMetrics};
use crate::networks::Weights;
use crate::noise::{Noise, Site};
use edhdp_plants::{Plant, PlantError};
use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;
use std::fmt;

/// The independent random streams of a run, each seeded from the run's seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// Initial weights.
    Weights = 1,
    /// Noise samples.
    Noise = 2,
    /// Random initial states of trials.
    Resets = 3,
}

/// The seed of `stream` for the run seeded `seed` (SplitMix64 mixing, so that neighbouring
/// seeds and streams are unrelated).
pub fn stream_seed(seed: u64, stream: Stream) -> u64 {
    fn splitmix64(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    splitmix64(seed ^ splitmix64(stream as u64))
}

/// The initial weights of the run seeded `seed`, drawn as SPEC §1 says.
pub fn initial_weights(config: &Config, m: usize, n: usize, seed: u64) -> Weights {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(stream_seed(seed, Stream::Weights));
    Weights::random(
        &mut rng,
        m,
        n,
        config.agent.critic_hidden,
        config.agent.actor_hidden,
        config.agent.init_range,
    )
}

/// Sees every step of a run, after the agent's step and before the plant's.
pub trait Observer {
    /// Step `k`: the state the agent saw, the agent after its step, and what the step did.
    fn observe(&mut self, k: usize, x_seen: &[f64], agent: &Agent, info: &StepInfo);
}

/// An observer that does nothing (the benchmark's hot path).
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Observer for Silent {
    #[inline]
    fn observe(&mut self, _: usize, _: &[f64], _: &Agent, _: &StepInfo) {}
}

/// What one run produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// The run's seed.
    pub seed: u64,
    /// The weights the run started from.
    pub initial_weights: Weights,
    /// The weights at the end of the run.
    pub final_weights: Weights,
    /// The plant's state at the end (the last state within the limits, if the run diverged).
    pub final_state: Vec<f64>,
    /// The metrics.
    pub metrics: RunMetrics,
}

/// Why a run could not start (a diverging run is not an error: see [`RunMetrics::divergence`]).
#[derive(Clone, Debug, PartialEq)]
pub enum RunError {
    /// The agent refused the configuration or the weights.
    Agent(AgentError),
    /// The plant refused the initial state.
    Plant(PlantError),
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Agent(e) => write!(f, "{e}"),
            RunError::Plant(e) => write!(f, "x0: {e}"),
        }
    }
}

impl std::error::Error for RunError {}

/// Runs `config` on `plant` with the seed `seed`, from `init` or from weights drawn with the
/// seed. The step loop does not allocate.
pub fn run<O: Observer>(
    config: &Config,
    plant: &mut dyn Plant,
    seed: u64,
    init: Option<&Weights>,
    observer: &mut O,
) -> Result<RunOutcome, RunError> {
    let (m, n) = (plant.state_dim(), plant.control_dim());
    let initial_weights = match init {
        Some(w) => w.clone(),
        None => initial_weights(config, m, n, seed),
    };
    let mut agent = Agent::new(&config.agent, &config.cost(), &initial_weights, m, n)
        .map_err(RunError::Agent)?;
    plant.reset(&config.x0).map_err(RunError::Plant)?;

    let mut noise = Noise::new(&config.noise, stream_seed(seed, Stream::Noise));
    let (sensor, actuator, process) = (
        noise.has(Site::Sensor),
        noise.has(Site::Actuator),
        noise.has(Site::Process),
    );
    let limit = config.divergence_limit;
    let mut x_seen = vec![0.0; m];
    let mut u_applied = vec![0.0; n];
    let mut x_next = vec![0.0; m];
    let mut last_good = plant.state().to_vec();
    let mut cost = 0.0;
    let mut max_state_norm = norm_sq(plant.state()).sqrt();
    let mut divergence = None;
    let mut steps = 0;
    // η as of the last update whose weights passed the checks.
    let mut eta = 0.0;

    for k in 0..config.steps {
        x_seen.copy_from_slice(plant.state());
        if sensor {
            noise.apply(Site::Sensor, k, &mut x_seen);
        }
        let info = agent.step(&x_seen);
        steps = k + 1;
        observer.observe(k, &x_seen, &agent, &info);
        if info.updated {
            let (c, a) = agent.output_norms_sq();
            if !c.is_finite() || !a.is_finite() {
                divergence = Some(Divergence {
                    step: k,
                    cause: "weights are not finite".into(),
                });
                break;
            }
            let w = c.max(a).sqrt();
            if w > limit {
                divergence = Some(Divergence {
                    step: k,
                    cause: format!("weight norm {w:.3e} exceeds the limit {limit:e}"),
                });
                break;
            }
            eta = agent.eta();
        }
        let r = agent.cost(plant.state(), agent.control());
        if !r.is_finite() {
            divergence = Some(Divergence {
                step: k,
                cause: "cost is not finite".into(),
            });
            break;
        }
        cost += r;

        u_applied.copy_from_slice(agent.control());
        if actuator {
            noise.apply(Site::Actuator, k, &mut u_applied);
        }
        plant.step(&u_applied);
        if process {
            x_next.copy_from_slice(plant.state());
            if noise.apply(Site::Process, k, &mut x_next) && plant.reset(&x_next).is_err() {
                divergence = Some(Divergence {
                    step: k,
                    cause: "state is not finite".into(),
                });
                break;
            }
        }
        let x = plant.state();
        if x.iter().any(|v| !v.is_finite()) {
            divergence = Some(Divergence {
                step: k,
                cause: "state is not finite".into(),
            });
            break;
        }
        let norm = norm_sq(x).sqrt();
        if norm > limit {
            divergence = Some(Divergence {
                step: k,
                cause: format!("state norm {norm:.3e} exceeds the limit {limit:e}"),
            });
            break;
        }
        last_good.copy_from_slice(x);
        max_state_norm = max_state_norm.max(norm);
    }

    let counters = agent.counters();
    let metrics = RunMetrics {
        steps,
        events: counters.events,
        updates: counters.updates,
        event_ratio: if steps > 0 {
            counters.events as f64 / steps as f64
        } else {
            0.0
        },
        cost,
        final_state_norm: norm_sq(&last_good).sqrt(),
        max_state_norm,
        eta,
        lr_violations: counters.lr_violations,
        diverged: divergence.is_some(),
        divergence,
    };
    Ok(RunOutcome {
        seed,
        initial_weights,
        final_weights: agent.weights(),
        final_state: last_good,
        metrics,
    })
}
