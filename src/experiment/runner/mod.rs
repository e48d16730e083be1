//! One run: plant and learner in closed loop for `K` steps, with noise and divergence checks
//! (`docs/algorithm.md`: one step, 4; noise; metrics). No I/O; an [`Observer`] sees every step.

use crate::algorithm::agent::{Agent, AgentError};
use crate::algorithm::learner::grhdp::{Grhdp, GrhdpWeights};
use crate::algorithm::learner::idhp::{Idhp, IdhpConfig, IdhpWeights};
use crate::algorithm::learner::lqr::Lqr;
use crate::algorithm::learner::{Learner, StepInfo};
use crate::algorithm::networks::{Dims, Weights};
use crate::error::{Error, Invalid};
use crate::experiment::config::Config;
use crate::experiment::metrics::RunMetrics;
use crate::experiment::noise::Noise;
use edhdp_plants::{Plant, PlantError};
use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;
use std::fmt;

mod trials;

use self::trials::{After, Buffers, Restarts, Trials};

/// The independent random streams of a run, each seeded from the run's seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// Initial weights.
    Weights = 1,
    /// Noise samples.
    Noise = 2,
    /// Random initial states of trials.
    Resets = 3,
    /// Weights drawn afresh ([`crate::experiment::protocol::Redraw`]).
    Redraws = 4,
}

/// State components smaller than this in magnitude are set to 0 after every step, so that a
/// run that converges never computes with subnormal numbers (products of two values above it
/// stay normal).
pub const TINY: f64 = 1e-75;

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

/// The initial weights of the run seeded `seed`, drawn as `docs/algorithm.md` says (networks).
pub fn initial_weights(config: &Config, m: usize, n: usize, seed: u64) -> Weights {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(stream_seed(seed, Stream::Weights));
    let dims = Dims {
        m,
        n,
        critic_hidden: config.agent.critic_hidden,
        actor_hidden: config.agent.actor_hidden,
        critic_bias: config.agent.critic_bias,
    };
    Weights::random(&mut rng, dims, config.agent.init_range)
}

/// Sees every step of a run, after the learner's step and before the plant's.
pub trait Observer {
    /// Step `k`: the state the learner saw, the learner after its step, and what the step did.
    fn observe(&mut self, k: usize, x_seen: &[f64], learner: &dyn Learner, info: &StepInfo);
}

/// An observer that does nothing (the benchmark's hot path).
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Observer for Silent {
    #[inline]
    fn observe(&mut self, _: usize, _: &[f64], _: &dyn Learner, _: &StepInfo) {}
}

/// What one run produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// The run's seed.
    pub seed: u64,
    /// The weights the run started from (`None` for a learner without weights).
    pub initial_weights: Option<Weights>,
    /// The weights at the end of the run (`None` for a learner without weights).
    pub final_weights: Option<Weights>,
    /// The plant's state at the end (the last state within the limits, if the run diverged).
    pub final_state: Vec<f64>,
    /// What the run measured: trials, events, updates, cost, η, success, divergence.
    pub metrics: RunMetrics,
}

/// Why a run could not start (a diverging run is not an error: see [`RunMetrics::divergence`]).
#[derive(Clone, Debug, PartialEq)]
pub enum RunError {
    /// The agent refused the configuration or the weights.
    Agent(AgentError),
    /// Another learner could not be built for the configuration and the plant.
    Learner(Invalid),
    /// The plant refused the initial state.
    Plant(PlantError),
    /// The worker threads could not be started.
    Threads(String),
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Agent(e) => write!(f, "{e}"),
            RunError::Learner(e) => write!(f, "{e}"),
            RunError::Plant(e) => write!(f, "the initial state: {e}"),
            RunError::Threads(e) => write!(f, "cannot start the worker threads: {e}"),
        }
    }
}

impl std::error::Error for RunError {}

impl From<RunError> for crate::error::Error {
    /// A run that could not start: a refused configuration or initial state is a bad parameter
    /// naming its field; threads that cannot start are a failure of the machine.
    fn from(e: RunError) -> Self {
        match e {
            RunError::Agent(AgentError::Config(e)) | RunError::Learner(e) => Error::Invalid(e),
            RunError::Agent(e @ AgentError::Weights(_)) => Error::invalid("weights", e.to_string()),
            RunError::Agent(e @ AgentError::Cost(_)) => Error::invalid("cost", e.to_string()),
            RunError::Plant(e) => Error::bad("x0", format!("{e}")),
            RunError::Threads(e) => {
                Error::Runtime(format!("threads: cannot start the worker threads: {e}"))
            }
        }
    }
}

/// Runs `config` on `plant` with the seed `seed`, from `init` or from weights drawn with the
/// seed, trial after trial until one lasts `config.steps` steps, `config.max_trials` have
/// failed, the trials have taken `config.step_budget` steps in all, or the run diverges:
/// [`Episode::new`] then [`Episode::run`].
pub fn run<O: Observer>(
    config: &Config,
    plant: &mut dyn Plant,
    seed: u64,
    init: Option<&Weights>,
    observer: &mut O,
) -> Result<RunOutcome, RunError> {
    Episode::new(config, plant, seed, init)?.run(plant, observer)
}

/// Runs `config` on `plant` with the seed `seed` as [`run`] does, with a learner the caller
/// built and keeps (one from outside the registry, as `study::evaluate` runs). The
/// configuration's own learner is not built; the outcome has no weights.
pub fn run_learner<L: Learner + ?Sized, O: Observer>(
    config: &Config,
    plant: &mut dyn Plant,
    seed: u64,
    learner: &mut L,
    observer: &mut O,
) -> Result<RunOutcome, RunError> {
    let dims = (plant.state_dim(), plant.control_dim());
    Loop::new(config, seed, None, dims).dispatch(learner, plant, observer)
}

/// An arm of [`Episode::run`]'s dispatch on the state dimension `m`: each has its own copy of
/// the step loop, compiled with `m` as a constant so that the loops over `x` unroll; any other
/// dimension runs the same loop with `m` read at run time (the same bits, more slowly). The
/// registered plants' dimensions: 2 (the linear plant, the pendulum and its twins), 4 (the
/// cart-pole and its twins), 6 (the double-pole cart and its twins); the agent's tests check
/// that every registered plant has an arm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum StateArm {
    /// `m = 2`.
    M2 = 2,
    /// `m = 4`.
    M4 = 4,
    /// `m = 6`.
    M6 = 6,
}

impl StateArm {
    /// Every arm.
    const ALL: [StateArm; 3] = [StateArm::M2, StateArm::M4, StateArm::M6];

    /// The arm that runs the state dimension `m`, if one has it as a constant.
    pub(crate) fn of(m: usize) -> Option<Self> {
        Self::ALL.into_iter().find(|a| *a as usize == m)
    }
}

/// The learner of a run, built from its configuration ([`Config::learner`]): an enum, so
/// that the step loop is compiled once for each learner and calls it directly, never through
/// a virtual call per step. (The episode is built once per run, so the size of the larger
/// variant costs nothing.)
#[allow(clippy::large_enum_variant)]
enum Controller {
    /// `dhdp`.
    Dhdp(Agent),
    /// `lqr`.
    Lqr(Lqr),
    /// `grhdp`.
    Grhdp(Grhdp),
    /// `idhp`.
    Idhp(Idhp),
}

/// A run ready to start: weights drawn, learner built, noise seeded, buffers sized.
/// Separating this set-up from [`Episode::run`] lets benches time the step loop alone.
pub struct Episode<'c> {
    /// The learner, built.
    learner: Controller,
    /// Everything else of the run: seeds, streams, buffers.
    run: Loop<'c>,
}

impl<'c> Episode<'c> {
    /// The run of `config` on a plant like `plant` with the seed `seed`, from `init` or from
    /// weights drawn with the seed.
    pub fn new(
        config: &'c Config,
        plant: &dyn Plant,
        seed: u64,
        init: Option<&Weights>,
    ) -> Result<Self, RunError> {
        let (m, n) = (plant.state_dim(), plant.control_dim());
        let name = config.learner.as_str();
        if crate::algorithm::learner::is_external(name) {
            return Err(learner(Error::bad(
                "learner",
                format!("{name} runs from Python only (edhdp.evaluate)"),
            )));
        }
        if init.is_some() {
            crate::algorithm::learner::row(name)
                .and_then(|row| row.starts_from_given_weights())
                .map_err(learner)?;
        }
        let (initial_weights, learner) = match name {
            "lqr" => (None, Controller::Lqr(build_lqr(config, plant)?)),
            "grhdp" => (None, Controller::Grhdp(build_grhdp(config, m, n, seed)?)),
            "idhp" => (None, Controller::Idhp(build_idhp(config, m, n, seed)?)),
            "dhdp" => {
                let weights = match init {
                    Some(w) => w.clone(),
                    None => initial_weights(config, m, n, seed),
                };
                let agent = Agent::new(&config.agent, &config.cost(), &weights, m, n)
                    .map_err(RunError::Agent)?;
                (Some(weights), Controller::Dhdp(agent))
            }
            other => {
                return Err(learner(
                    crate::algorithm::learner::row(other)
                        .err()
                        .unwrap_or_else(|| Error::bad("learner", format!("{other} has no runner"))),
                ))
            }
        };
        Ok(Self {
            learner,
            run: Loop::new(config, seed, initial_weights, (m, n)),
        })
    }

    /// Runs the episode on `plant`, which starts at `config.x0`. The step loop does not
    /// allocate.
    pub fn run<O: Observer>(
        self,
        plant: &mut dyn Plant,
        observer: &mut O,
    ) -> Result<RunOutcome, RunError> {
        let Episode { learner, run } = self;
        match learner {
            Controller::Dhdp(agent) => run.dispatch(agent, plant, observer),
            Controller::Lqr(lqr) => run.dispatch(lqr, plant, observer),
            Controller::Grhdp(g) => run.dispatch(g, plant, observer),
            Controller::Idhp(i) => run.dispatch(i, plant, observer),
        }
    }
}

/// An episode with its learner taken out: the step loop, compiled for each learner `L`.
struct Loop<'c> {
    /// The run's configuration.
    config: &'c Config,
    /// The run's seed.
    seed: u64,
    /// The weights the learner started from, for the outcome (`None` without weights).
    initial_weights: Option<Weights>,
    /// The noise samples, seeded from [`Stream::Noise`].
    noise: Noise,
    /// The trial starts after a failure, seeded from [`Stream::Resets`].
    resets: Xoshiro256PlusPlus,
    /// The configuration's trial spread, if it overrides the plant's seeded starts.
    spread: Option<Vec<f64>>,
    /// `x(k)`, the plant's state at the start of the step.
    x_now: Vec<f64>,
    /// `x(k)` as the controller sees it, when sensor noise perturbs it.
    x_sensed: Vec<f64>,
    /// The control on its way to the plant, when noise or the actuator map changes it.
    u_applied: Vec<f64>,
    /// `x(k+1)`, read from the plant in the same call that steps it.
    x_next: Vec<f64>,
    /// The start of the next trial.
    x_start: Vec<f64>,
}

impl<'c> Loop<'c> {
    /// The run of `config` with the seed `seed` from `initial_weights` (recorded, not used:
    /// the learner has them) on a plant of dimensions `(m, n)`: noise seeded, buffers sized.
    fn new(
        config: &'c Config,
        seed: u64,
        initial_weights: Option<Weights>,
        (m, n): (usize, usize),
    ) -> Self {
        Self {
            config,
            seed,
            initial_weights,
            noise: Noise::new(&config.noise, stream_seed(seed, Stream::Noise)),
            resets: Xoshiro256PlusPlus::seed_from_u64(stream_seed(seed, Stream::Resets)),
            spread: config.trial_spread.clone(),
            x_now: vec![0.0; m],
            x_sensed: vec![0.0; m],
            u_applied: vec![0.0; n],
            x_next: vec![0.0; m],
            x_start: config.x0.clone(),
        }
    }

    /// [`Loop::run_with`] for the state dimension as a constant where an arm has it.
    /// (The state dimensions of the registered plants as constants, so that the step's loops
    /// over x unroll; any other dimension runs the same code with a variable one.)
    #[inline(always)]
    fn dispatch<L: Learner, O: Observer>(
        self,
        learner: L,
        plant: &mut dyn Plant,
        observer: &mut O,
    ) -> Result<RunOutcome, RunError> {
        let m = self.x_now.len();
        match StateArm::of(m) {
            Some(StateArm::M2) => {
                self.run_with(learner, plant, observer, const { StateArm::M2 as usize })
            }
            Some(StateArm::M4) => {
                self.run_with(learner, plant, observer, const { StateArm::M4 as usize })
            }
            Some(StateArm::M6) => {
                self.run_with(learner, plant, observer, const { StateArm::M6 as usize })
            }
            None => self.run_with(learner, plant, observer, m),
        }
    }

    /// The run, trial after trial (`docs/algorithm.md`: one step; the protocol's trials):
    /// [`Trials::start_trial`], then [`Trials::one_step`] until the trial lasts
    /// `config.steps` steps (a success), ends in [`Trials::failure`] (and the next trial
    /// starts), spends the rest of the step budget (the run ends without success) or the run
    /// diverges; [`Trials::end`] makes the outcome.
    #[inline(always)]
    fn run_with<L: Learner, O: Observer>(
        self,
        mut agent: L,
        plant: &mut dyn Plant,
        observer: &mut O,
        m: usize,
    ) -> Result<RunOutcome, RunError> {
        let Loop {
            config,
            seed,
            initial_weights,
            mut noise,
            resets,
            spread,
            mut x_now,
            mut x_sensed,
            mut u_applied,
            mut x_next,
            x_start,
        } = self;
        plant.reset(&config.x0).map_err(RunError::Plant)?;
        let buffers = Buffers {
            x_now: &mut x_now[..m],
            x_next: &mut x_next[..m],
            x_sensed: &mut x_sensed[..m],
            u_applied: &mut u_applied,
        };
        let redraw = config.redraw.filter(|_| initial_weights.is_some());
        let mut restarts = Restarts::new(config, (resets, spread, x_start), seed);
        let mut run = Trials::new(config, &mut noise, &mut restarts, buffers, redraw);
        // Without action or actuator noise and with an actuator that passes the control as it
        // is, the plant takes the agent's control directly.
        run.direct = !run.action && !run.actuator && agent.actuates_as_is();
        'trials: while run.tally.trials < config.max_trials {
            // The steps this trial may take: `steps`, or what is left of the step budget.
            let left = config
                .step_budget
                .map_or(usize::MAX, |b| b.saturating_sub(run.tally.steps()));
            if left == 0 {
                break;
            }
            let limit = config.steps.min(left);
            run.start_trial(plant, &mut agent)?;
            for t in 0..limit {
                match run.one_step(&mut agent, plant, observer, t)? {
                    After::Step => {}
                    After::Failure => {
                        if run.failure(&mut agent, t) {
                            continue 'trials;
                        }
                        break 'trials;
                    }
                    After::End => break 'trials,
                }
            }
            run.tally.success = limit == config.steps;
            break;
        }
        Ok(run.end(agent, plant, seed, initial_weights))
    }
}

/// A learner that could not be built, as the bad parameter it names.
fn learner(e: Error) -> RunError {
    RunError::Learner(e.into_invalid("learner"))
}

/// The `lqr` learner for `config` on `plant`: the DARE's gain on the plant's linear model at
/// the origin ([`crate::algorithm::lqr`]) with the configuration's cost and trigger.
fn build_lqr(config: &Config, plant: &dyn Plant) -> Result<Lqr, RunError> {
    let model = edhdp_plants::linearise(plant).map_err(|e| {
        learner(Error::bad(
            "learner",
            format!("lqr needs the plant's linear model: {e}"),
        ))
    })?;
    let cost = config.cost();
    let gain = crate::algorithm::lqr::solve_dare(&model, &cost.q, &cost.r)
        .map_err(|e| learner(Error::bad("learner", format!("lqr: {e}"))))?;
    Lqr::new(
        &model,
        &gain,
        &cost,
        &config.agent.trigger,
        config.agent.dead_band,
    )
    .map_err(learner)
}

/// The `grhdp` learner for `config` on a plant with `m` states and `n` controls, its weights
/// uniform in `±init_range` from the run's weight stream ([`Stream::Weights`]) in the order of
/// [`GrhdpWeights::random`].
fn build_grhdp(config: &Config, m: usize, n: usize, seed: u64) -> Result<Grhdp, RunError> {
    let goal = config.grhdp.clone().unwrap_or_default();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(stream_seed(seed, Stream::Weights));
    let weights = GrhdpWeights::random(
        &mut rng,
        goal.dims(&config.agent, m, n),
        config.agent.init_range,
    );
    Grhdp::new(&config.agent, &goal, &config.cost(), weights, m, n).map_err(learner)
}

/// The `idhp` learner for `config` on a plant with `m` states and `n` controls, its weights
/// uniform in `±init_range` from the run's weight stream ([`Stream::Weights`]) in the order of
/// [`IdhpWeights::random`].
fn build_idhp(config: &Config, m: usize, n: usize, seed: u64) -> Result<Idhp, RunError> {
    let model = config.idhp.clone().unwrap_or_default();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(stream_seed(seed, Stream::Weights));
    let weights = IdhpWeights::random(
        &mut rng,
        IdhpConfig::dims(&config.agent, m, n),
        config.agent.init_range,
    );
    Idhp::new(&config.agent, &model, &config.cost(), weights, m, n).map_err(learner)
}
