//! The protocol's phases of one run, in its words (`docs/algorithm.md`: one step; trials,
//! failures, re-draws): [`Trials::start_trial`], [`Trials::one_step`] (sense, step the learner,
//! check, apply the control, settle `x(k+1)`), [`Trials::failure`] with Si & Wang's re-draw,
//! and [`Trials::end`]. The step's phases are inlined into the loop of each learner and state
//! dimension ([`super::Loop::dispatch`]), so that they cost what one body did.

use crate::algorithm::learner::{Learner, StepInfo};
use crate::algorithm::math::{copy_short, norm};
use crate::algorithm::networks::Weights;
use crate::experiment::config::Config;
use crate::experiment::metrics::{Divergence, RunMetrics};
use crate::experiment::noise::{Noise, Site};
use crate::experiment::protocol::Redraw;
use crate::experiment::runner::{stream_seed, Observer, RunError, RunOutcome, Stream, TINY};
use edhdp_plants::Plant;
use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;

/// What a step leaves.
pub(super) enum After {
    /// The trial goes on: `x(k+1)` is the next step's `x(k)`.
    Step,
    /// The plant failed at `x(k+1)`: the trial ends in a failure.
    Failure,
    /// The run diverged: it ends.
    End,
}

/// The step's buffers, cut to the state's dimension (a constant in an arm of
/// [`Loop::dispatch`]).
pub(super) struct Buffers<'b> {
    /// `x(k)`, the plant's state at the start of the step.
    pub(super) x_now: &'b mut [f64],
    /// `x(k+1)`, read from the plant in the same call that steps it.
    pub(super) x_next: &'b mut [f64],
    /// `x(k)` as the controller sees it, when sensor noise perturbs it.
    pub(super) x_sensed: &'b mut [f64],
    /// The control on its way to the plant, when noise or the actuator map changes it.
    pub(super) u_applied: &'b mut [f64],
}

/// What a run counts as it goes, for its metrics at the end.
pub(super) struct Tally {
    /// Plant steps over all trials; the index of noise windows and of the observer.
    k: usize,
    /// Trials started.
    pub(super) trials: usize,
    /// Steps of the last trial.
    last_trial_steps: usize,
    /// Whether a trial lasted the run's steps.
    pub(super) success: bool,
    /// `J`, the sum of `r(k)`.
    cost: f64,
    /// The largest `‖x‖` seen.
    max_state_norm: f64,
    /// η as of the last update whose weights passed the checks.
    eta: f64,
    /// Why the run diverged, if it did.
    divergence: Option<Divergence>,
    /// Whether the run diverged after the plant moved to a bad `x(k+1)`: its last good state
    /// is then `x(k)`, otherwise the plant's state.
    diverged_moving: bool,
    /// Times the weights were drawn afresh.
    redraws: u64,
    /// The trial at which they last were.
    redraw_trial: u64,
}

impl Tally {
    /// Plant steps over all trials so far.
    #[inline]
    pub(super) fn steps(&self) -> usize {
        self.k
    }
}

/// A run under way: its trials' starts, the noise, the step's buffers, the re-draw rule and
/// the tally.
pub(super) struct Trials<'c, 'b> {
    /// The run's configuration.
    config: &'c Config,
    /// Its divergence limit.
    limit: f64,
    /// The noise samples (borrowed, as is everything of the run that a call outside the step's
    /// inlined code takes by reference: the tally and the flags stay in registers).
    noise: &'b mut Noise,
    /// Whether noise perturbs the sensor.
    sensor: bool,
    /// Whether noise perturbs the action.
    pub(super) action: bool,
    /// Whether noise perturbs the actuator.
    pub(super) actuator: bool,
    /// Whether noise perturbs the process.
    process: bool,
    /// Whether the plant takes the learner's control as it is.
    pub(super) direct: bool,
    /// Where the trials after a failure start, and Si & Wang's re-draw (borrowed).
    restarts: &'b mut Restarts,
    /// `x(k)`, `x(k+1)` and the rest.
    x: Buffers<'b>,
    /// Si & Wang's re-draw, for a learner with weights.
    redraw: Option<Redraw>,
    /// What the run has counted.
    pub(super) tally: Tally,
}

/// What a run needs between trials: their starts and Si & Wang's re-draw.
pub(super) struct Restarts {
    /// The trial starts after a failure.
    resets: Xoshiro256PlusPlus,
    /// The configuration's trial spread, if it overrides the plant's seeded starts.
    spread: Option<Vec<f64>>,
    /// The start of the next trial.
    x_start: Vec<f64>,
    /// The lengths of the latest failed trials, oldest first (at most `failures` of them, and
    /// never more than the run's trials).
    recent: Vec<usize>,
    /// The re-draws' stream, seeded from [`Stream::Redraws`].
    redraw_rng: Xoshiro256PlusPlus,
}

impl Restarts {
    /// The trial starts of `config`'s run seeded `seed`, from `resets` or `spread`, and its
    /// re-draw stream.
    pub(super) fn new(
        config: &Config,
        (resets, spread, x_start): (Xoshiro256PlusPlus, Option<Vec<f64>>, Vec<f64>),
        seed: u64,
    ) -> Self {
        Self {
            resets,
            spread,
            x_start,
            recent: Vec::with_capacity(
                config
                    .redraw
                    .map_or(0, |r| r.failures.min(config.max_trials)),
            ),
            redraw_rng: Xoshiro256PlusPlus::seed_from_u64(stream_seed(seed, Stream::Redraws)),
        }
    }
}

impl<'c, 'b> Trials<'c, 'b> {
    /// The run of `config` seeded `seed` before its first trial, the plant at `config.x0`.
    pub(super) fn new(
        config: &'c Config,
        noise: &'b mut Noise,
        restarts: &'b mut Restarts,
        x: Buffers<'b>,
        redraw: Option<Redraw>,
    ) -> Self {
        Self {
            config,
            limit: config.divergence_limit,
            sensor: noise.has(Site::Sensor),
            action: noise.has(Site::Action),
            actuator: noise.has(Site::Actuator),
            process: noise.has(Site::Process),
            direct: false,
            noise,
            restarts,
            x,
            redraw,
            tally: Tally {
                k: 0,
                trials: 0,
                last_trial_steps: 0,
                success: false,
                cost: 0.0,
                max_state_norm: norm(&config.x0),
                eta: 0.0,
                divergence: None,
                diverged_moving: false,
                redraws: 0,
                redraw_trial: 0,
            },
        }
    }

    /// Starts a trial: the first from `config.x0`, every later one from the plant's own
    /// seeded start or the configuration's spread, the learner told.
    #[inline(always)]
    pub(super) fn start_trial<L: Learner>(
        &mut self,
        plant: &mut dyn Plant,
        agent: &mut L,
    ) -> Result<(), RunError> {
        self.tally.trials += 1;
        if self.tally.trials > 1 {
            let r = &mut *self.restarts;
            match &r.spread {
                Some(h) => edhdp_plants::uniform_start(h, &mut r.resets, &mut r.x_start),
                None => plant.sample_initial_state(&mut r.resets, &mut r.x_start),
            }
            plant.reset(&r.x_start).map_err(RunError::Plant)?;
            Learner::new_trial(agent);
        }
        copy_short(self.x.x_now, plant.state());
        Ok(())
    }

    /// One step at time `k`, the `t`-th of its trial (`docs/algorithm.md`, one step): the
    /// learner sees `x(k)` and steps (the observer sees it), its weights and the cost `r(k)`
    /// are checked, `u(k)` is applied and `x(k+1)` settled.
    #[inline(always)]
    pub(super) fn one_step<L: Learner, O: Observer>(
        &mut self,
        agent: &mut L,
        plant: &mut dyn Plant,
        observer: &mut O,
        t: usize,
    ) -> Result<After, RunError> {
        let k = self.tally.k;
        let x_seen = self.sense(k);
        let info = Learner::step(agent, x_seen);
        observer.observe(k, x_seen, &*agent, &info);
        // Step k counts from here: the agent acted on x(k), even if the run stops before the
        // plant moves (so events <= steps, always).
        self.tally.last_trial_steps = t + 1;
        if let Some(d) = check_weights(&*agent, &info, k, self.limit, &mut self.tally.eta) {
            self.tally.k += 1;
            return Ok(self.diverge(d, false));
        }
        let r = agent.cost_held(self.x.x_now);
        // Both r(k) and the running sum J must stay finite.
        if !(self.tally.cost + r).is_finite() {
            self.tally.k += 1;
            let cause = "cost is not finite".into();
            return Ok(self.diverge(Divergence { step: k, cause }, false));
        }
        self.tally.cost += r;
        let failed = self.apply_control(&*agent, plant, k);
        self.tally.k += 1;
        self.settle(plant, failed, k)
    }

    /// `x(k)` as the learner sees it: the plant's, or with sensor noise.
    #[inline(always)]
    fn sense(&mut self, k: usize) -> &[f64] {
        if self.sensor {
            copy_short(self.x.x_sensed, self.x.x_now);
            self.noise.apply(Site::Sensor, k, self.x.x_sensed);
            self.x.x_sensed
        } else {
            self.x.x_now
        }
    }

    /// Applies `u(k)` (`docs/algorithm.md`, one step, 4): the learner's control, through action
    /// noise, its actuator and actuator noise, moves the plant to `x(k+1)`, read back in the
    /// same call. Whether the plant failed.
    #[inline(always)]
    fn apply_control<L: Learner>(&mut self, agent: &L, plant: &mut dyn Plant, k: usize) -> bool {
        if self.direct {
            return plant.advance(agent.control(), self.x.x_next);
        }
        copy_short(self.x.u_applied, agent.control());
        if self.action {
            self.noise.apply(Site::Action, k, self.x.u_applied);
        }
        agent.actuate(self.x.u_applied);
        if self.actuator {
            self.noise.apply(Site::Actuator, k, self.x.u_applied);
        }
        plant.advance(self.x.u_applied, self.x.x_next)
    }

    /// `x(k+1)` made the next step's `x(k)`: process noise on it, its components below [`TINY`]
    /// set to 0, checked within the limit. What the step leaves.
    #[inline(always)]
    fn settle(
        &mut self,
        plant: &mut dyn Plant,
        mut failed: bool,
        k: usize,
    ) -> Result<After, RunError> {
        if self.process && self.noise.apply(Site::Process, k, self.x.x_next) {
            if plant.reset(self.x.x_next).is_err() {
                let cause = "state is not finite".into();
                return Ok(self.diverge(Divergence { step: k, cause }, true));
            }
            failed = read_back(plant, self.x.x_next);
        }
        // A state component below TINY in magnitude is set to 0 (docs/algorithm.md): a
        // converging run would otherwise reach subnormal numbers, whose arithmetic is many
        // times slower, and stay there.
        if self.x.x_next.iter().any(|v| *v != 0.0 && v.abs() < TINY) {
            for v in self.x.x_next.iter_mut() {
                if v.abs() < TINY {
                    *v = 0.0;
                }
            }
            plant.reset(self.x.x_next).map_err(RunError::Plant)?;
            failed = read_back(plant, self.x.x_next);
        }
        match check_state(self.x.x_next, k, self.limit) {
            Ok(size) => self.tally.max_state_norm = self.tally.max_state_norm.max(size),
            Err(d) => return Ok(self.diverge(d, true)),
        }
        if failed {
            return Ok(After::Failure);
        }
        std::mem::swap(&mut self.x.x_now, &mut self.x.x_next);
        Ok(After::Step)
    }

    /// The run diverged at `d`, after the plant moved (`moving`) or before.
    #[inline(always)]
    fn diverge(&mut self, d: Divergence, moving: bool) -> After {
        self.tally.divergence = Some(d);
        self.tally.diverged_moving = moving;
        After::End
    }

    /// A failure at the end of the `t`-th step of the trial: the failed state `x(k+1)` ends the
    /// trial; the learner learns that its last step led there (at the failure cost), and a
    /// re-draw may follow. Whether the run goes on (its weights stayed within the limit).
    #[inline(always)]
    pub(super) fn failure<L: Learner>(&mut self, agent: &mut L, t: usize) -> bool {
        let k = self.tally.k - 1;
        let info = agent.fail(self.config.failure_cost, self.x.x_next);
        if let Some(d) = check_weights(&*agent, &info, k, self.limit, &mut self.tally.eta) {
            self.diverge(d, false);
            return false;
        }
        self.redraw(agent, t + 1);
        true
    }

    /// Si & Wang's re-draw after a failed trial of `steps` steps: when the last `failures`
    /// failed trials' lengths lie within `within` steps of each other, every weight is drawn
    /// afresh.
    #[inline(always)]
    fn redraw<L: Learner>(&mut self, agent: &mut L, steps: usize) {
        let Some(rule) = self.redraw else {
            return;
        };
        let r = &mut *self.restarts;
        if r.recent.len() == rule.failures {
            r.recent.remove(0);
        }
        r.recent.push(steps);
        let (lo, hi) = r
            .recent
            .iter()
            .fold((usize::MAX, 0), |(lo, hi), &n| (lo.min(n), hi.max(n)));
        if r.recent.len() == rule.failures && hi - lo <= rule.within {
            if agent.redraw(&mut r.redraw_rng, self.config.agent.init_range) {
                self.tally.redraws += 1;
            }
            self.tally.redraw_trial = self.tally.trials as u64;
            r.recent.clear();
        }
    }

    /// The end of a run: its metrics from the tally and the learner's counters, the weights
    /// it ends with and its last good state.
    pub(super) fn end<L: Learner>(
        self,
        agent: L,
        plant: &dyn Plant,
        seed: u64,
        initial_weights: Option<Weights>,
    ) -> RunOutcome {
        let t = self.tally;
        let last_good = if t.diverged_moving {
            self.x.x_now.to_vec()
        } else {
            plant.state().to_vec()
        };
        let counters = agent.counters();
        let k = t.k;
        let metrics = RunMetrics {
            steps: k,
            trials: t.trials,
            trials_since_redraw: t.trials - t.redraw_trial as usize,
            last_trial_steps: t.last_trial_steps,
            success: t.success,
            events: counters.events,
            updates: counters.updates,
            event_ratio: if k > 0 {
                counters.events as f64 / k as f64
            } else {
                0.0
            },
            cost: t.cost,
            final_state_norm: norm(&last_good),
            max_state_norm: t.max_state_norm,
            eta: t.eta,
            lr_violations: counters.lr_violations,
            diverged: t.divergence.is_some(),
            divergence: t.divergence,
            redraws: t.redraws,
            redraw_trial: t.redraw_trial,
            critic_cycles: Some(counters.critic_cycles),
            actor_cycles: Some(counters.actor_cycles),
            cycles_per_step: Some(crate::experiment::metrics::cycles_per_step(
                counters.critic_cycles,
                counters.actor_cycles,
                k,
            )),
        };
        RunOutcome {
            seed,
            initial_weights,
            final_weights: agent.weights(),
            final_state: last_good,
            metrics,
        }
    }
}

/// After an update: the weights must be finite and within `limit`; refreshes `eta` if so.
#[inline(always)]
fn check_weights<L: Learner>(
    agent: &L,
    info: &StepInfo,
    k: usize,
    limit: f64,
    eta: &mut f64,
) -> Option<Divergence> {
    if !info.updated {
        return None;
    }
    let largest = agent.learned_norm_sq();
    if !largest.is_finite() {
        return Some(Divergence {
            step: k,
            cause: "weights are not finite".into(),
        });
    }
    let w = largest.sqrt();
    if w > limit {
        return Some(Divergence {
            step: k,
            cause: format!("weight norm {w:.3e} exceeds the limit {limit:e}"),
        });
    }
    let e = agent.eta();
    if !e.is_finite() {
        return Some(Divergence {
            step: k,
            cause: "weight variation η is not finite".into(),
        });
    }
    *eta = e;
    None
}

/// After a reset inside a step: the plant's state as it now is into `x`, and whether it is a
/// failure ([`Plant::advance`] answered for the state before the reset).
fn read_back(plant: &dyn Plant, x: &mut [f64]) -> bool {
    copy_short(x, plant.state());
    plant.failed()
}

/// The plant's new state `x(k+1)` must be finite and within `limit`; returns its norm. One pass
/// over `x`: [`norm`] is not finite when a component is not, and the cause is told apart only
/// on the way out.
#[inline]
fn check_state(x: &[f64], k: usize, limit: f64) -> Result<f64, Divergence> {
    let size = norm(x);
    if size.is_finite() && size <= limit {
        return Ok(size);
    }
    Err(state_divergence(x, size, k, limit))
}

#[cold]
fn state_divergence(x: &[f64], size: f64, k: usize, limit: f64) -> Divergence {
    let cause = if x.iter().any(|v| !v.is_finite()) {
        "state is not finite".into()
    } else {
        format!("state norm {size:.3e} exceeds the limit {limit:e}")
    };
    Divergence { step: k, cause }
}
