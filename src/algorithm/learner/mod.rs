//! Learners: the controller in the loop, one of several. A [`Learner`] acts at every step and
//! may learn at the events of its trigger rule; the runner (`experiment::runner`) drives any
//! of them through the same trials, noise, failure rules and metrics.
//!
//! A learner is one file with a [`LearnerRow`]; [`LEARNERS`] registers it. The registered
//! learners:
//!
//! - `dhdp` (`dhdp.rs`): event-driven dHDP, [`crate::algorithm::agent::Agent`] (the paper's
//!   learner and its variants, which are dHDP's own configuration, `AgentConfig`);
//! - `lqr` (`lqr.rs`): the linear-quadratic regulator of the plant's linearisation, which
//!   never learns: the known-model yardstick;
//! - `grhdp` (`grhdp/`): goal-representation HDP (He, Ni & Fu 2012), a dHDP whose critic
//!   learns from the internal reinforcement of a third, goal network;
//! - `idhp` (`idhp/`): incremental-model dual heuristic programming (Zhou, van Kampen & Chu
//!   2018), a critic of `λ = ∂J/∂x` and an actor trained through a linear model identified
//!   online by recursive least squares.
//!
//! # The seam
//!
//! What the runner needs of a learner, in the order of one step (`docs/algorithm.md`, one
//! step): [`Learner::step`] at the state it sees (the trigger's test, the control, learning
//! at an event), [`Learner::control`] to apply (mapped by [`Learner::actuate`]),
//! [`Learner::cost_held`] for the cost `r(k)` of eq. 7, [`Learner::fail`] when the plant fails,
//! [`Learner::new_trial`] before the next trial; after an update, [`Learner::learned_norm_sq`]
//! and [`Learner::eta`] for the divergence checks; at the end, [`Learner::counters`] and
//! [`Learner::weights`] for the results. A trigger rule that needs a learner's insides (eq. 25
//! needs `ω_a` and `L_a`, `value` needs `V̂`) says so in its row
//! ([`crate::algorithm::trigger::RuleRow::needs`]); the learner's row says what it can answer
//! ([`LearnerRow::provides`]), and a configuration that pairs a rule with a learner that cannot
//! answer it is refused with both named ([`LearnerRow::answers`]).

pub mod dhdp;
pub mod frame;
pub mod grhdp;
pub mod held;
pub mod idhp;
pub mod layers;
pub mod lqr;

pub use crate::algorithm::step::{Counters, StepInfo};

use crate::algorithm::networks::Weights;
use crate::algorithm::trigger::{Internal, TriggerSpec};
use crate::error::Error;
use rand::rngs::Xoshiro256PlusPlus;

/// A controller in the loop that acts at every step and may learn at its trigger's events.
///
/// The runner calls these in the order the module's documentation gives; [`Learner::step`]
/// runs at every step and should neither allocate nor do I/O.
pub trait Learner {
    /// One step at the observed state `x(k)`: the trigger's test, the control to apply
    /// ([`Learner::control`] after it), and at an event the learner's update.
    fn step(&mut self, x: &[f64]) -> StepInfo;

    /// The trial ended in failure: the last step's state-action led to the failed state
    /// `x_failed`, whose cost is `penalty`. A learner may learn from it
    /// ([`StepInfo::updated`]).
    fn fail(&mut self, penalty: f64, x_failed: &[f64]) -> StepInfo;

    /// A new trial starts: the next step is its first (an event).
    fn new_trial(&mut self);

    /// The control `u(k)` of the last step (held between events).
    fn control(&self) -> &[f64];

    /// Whether [`Learner::actuate`] leaves every action as it is: the plant can then take
    /// [`Learner::control`] directly.
    fn actuates_as_is(&self) -> bool {
        true
    }

    /// Maps an action to the plant's input in place (a bang-bang actuator, say); by default
    /// the action itself.
    fn actuate(&self, _u: &mut [f64]) {}

    /// The cost `r(k) = xᵀ Q x + u(k)ᵀ R u(k)` (eq. 7) of the state `x` under the control held.
    fn cost_held(&self, x: &[f64]) -> f64;

    /// The running counts.
    fn counters(&self) -> Counters;

    /// `η` of eq. 39 (0 for a learner without weights).
    fn eta(&self) -> f64 {
        0.0
    }

    /// The largest squared norm of a learned weight array, for the runner's divergence check
    /// after an update (0 for a learner without weights; NaN if a weight is NaN).
    fn learned_norm_sq(&self) -> f64 {
        0.0
    }

    /// The weights as they are now, for the results; `None` for a learner without weights.
    fn weights(&self) -> Option<Weights> {
        None
    }

    /// Draws every weight afresh, uniform in `[-range, range]` from `rng`, and starts a new
    /// trial (Si & Wang's re-draw, `experiment::protocol::Redraw`). Returns false, drawing
    /// nothing, for a learner without weights (the default).
    fn redraw(&mut self, _rng: &mut Xoshiro256PlusPlus, _range: f64) -> bool {
        false
    }

    /// `V̂(x, u)` as the learner values the state under the control now, for traces; `None`
    /// for a learner without a value. May allocate.
    fn value(&self, _x: &[f64], _u: &[f64]) -> Option<f64> {
        None
    }

    /// `‖ω_c‖²` and `‖ω_a‖_F²` as they are now, for traces; `None` without networks.
    fn output_norms_sq(&self) -> Option<(f64, f64)> {
        None
    }
}

/// A learner borrowed: what the runner drives when the caller keeps the learner (a learner
/// from outside the registry, `study::evaluate`).
impl<L: Learner + ?Sized> Learner for &mut L {
    #[inline(always)]
    fn step(&mut self, x: &[f64]) -> StepInfo {
        (**self).step(x)
    }
    fn fail(&mut self, penalty: f64, x_failed: &[f64]) -> StepInfo {
        (**self).fail(penalty, x_failed)
    }
    fn new_trial(&mut self) {
        (**self).new_trial()
    }
    #[inline(always)]
    fn control(&self) -> &[f64] {
        (**self).control()
    }
    fn actuates_as_is(&self) -> bool {
        (**self).actuates_as_is()
    }
    fn actuate(&self, u: &mut [f64]) {
        (**self).actuate(u)
    }
    #[inline(always)]
    fn cost_held(&self, x: &[f64]) -> f64 {
        (**self).cost_held(x)
    }
    fn counters(&self) -> Counters {
        (**self).counters()
    }
    fn eta(&self) -> f64 {
        (**self).eta()
    }
    fn learned_norm_sq(&self) -> f64 {
        (**self).learned_norm_sq()
    }
    fn weights(&self) -> Option<Weights> {
        (**self).weights()
    }
    fn redraw(&mut self, rng: &mut Xoshiro256PlusPlus, range: f64) -> bool {
        (**self).redraw(rng, range)
    }
    fn value(&self, x: &[f64], u: &[f64]) -> Option<f64> {
        (**self).value(x, u)
    }
    fn output_norms_sq(&self) -> Option<(f64, f64)> {
        (**self).output_norms_sq()
    }
}

/// One registered learner.
#[derive(Clone, Copy, Debug)]
pub struct LearnerRow {
    /// The name on the command line and in results files (`dhdp`).
    pub name: &'static str,
    /// One line: what it is.
    pub doc: &'static str,
    /// Its parameters and where they are set, for `edhdp learners`.
    pub parameters: &'static str,
    /// Where it comes from (papers), for `edhdp learners` and the docs.
    pub sources: &'static str,
    /// What of its insides a trigger rule may ask of it ([`crate::algorithm::trigger::RuleRow::needs`]).
    pub provides: &'static [Internal],
    /// Whether it has weights that a run starts from (`--init`, `initial_weights` in results,
    /// re-draws).
    pub has_weights: bool,
}

impl LearnerRow {
    /// Whether a run of this learner can start from given weights (`--init`, `init=`): only
    /// if it [has weights](LearnerRow::has_weights); the error names the learner.
    pub fn starts_from_given_weights(&self) -> Result<(), Error> {
        if self.has_weights {
            Ok(())
        } else {
            Err(Error::bad(
                "init",
                format!("learner {} has no weights to start from", self.name),
            ))
        }
    }

    /// Whether this learner can run under `trigger`: every need of the rule, unless the rule
    /// is time-driven at its parameter, is one this learner provides. The error names both.
    pub fn answers(&self, trigger: &TriggerSpec) -> Result<(), Error> {
        if trigger.is_time_driven() {
            return Ok(());
        }
        match trigger
            .row()
            .needs
            .iter()
            .find(|need| !self.provides.contains(need))
        {
            None => Ok(()),
            Some(need) => Err(Error::bad(
                "trigger",
                format!(
                    "rule {trigger} needs {}, which learner {} does not have (rules that \
                 need only the state: {})",
                    need.describe(),
                    self.name,
                    state_rules()
                ),
            )),
        }
    }
}

/// The rules that need nothing from a learner, as a list for messages.
fn state_rules() -> String {
    crate::algorithm::trigger::RULES
        .iter()
        .filter(|r| r.needs.is_empty())
        .map(|r| r.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Every learner, in listing order: the registry.
pub const LEARNERS: &[LearnerRow] = &[dhdp::ROW, lqr::ROW, grhdp::ROW, idhp::ROW];

/// The prefix of a learner from outside the registry, run by `edhdp.evaluate` from Python:
/// `python:<qualified name>` in results files.
pub const EXTERNAL_PREFIX: &str = "python:";

/// The prefixes of every learner from outside the registry: [`EXTERNAL_PREFIX`], and `sb3:` for
/// `edhdp.baselines`' adapters of Stable-Baselines3's algorithms (`sb3:SAC`), which the
/// Python learner names itself (its `learner_name`).
pub const EXTERNAL_PREFIXES: &[&str] = &[EXTERNAL_PREFIX, "sb3:"];

/// Whether `name` names a learner from outside the registry (one of [`EXTERNAL_PREFIXES`]).
pub fn is_external(name: &str) -> bool {
    EXTERNAL_PREFIXES.iter().any(|p| name.starts_with(p))
}

/// The row of every learner from outside the registry (`python:…`, `sb3:…`): it answers the
/// rules that need only the state, and the value rule through its own `value(x, u)` (the
/// bindings refuse the value rule for an object without that method); it has no weights the
/// suite knows of.
pub const EXTERNAL: LearnerRow = LearnerRow {
    name: "python",
    doc: "a learner from Python (edhdp.evaluate): reset(seed), act(x) -> u, learn(x, u, r, x_next, failed) -> bool, observe(x, u, r, x_next, failed), value(x, u) -> float",
    parameters: "its own",
    sources: "its author's",
    provides: &[Internal::Value],
    has_weights: false,
};

/// The learner's name when a configuration does not give one.
pub const DEFAULT: &str = "dhdp";

/// The row of the learner `name` ([`EXTERNAL`] for `python:<qualified name>` and
/// `sb3:<algorithm>`); the error lists the registered ones.
pub fn row(name: &str) -> Result<&'static LearnerRow, Error> {
    if let Some(qualified) = EXTERNAL_PREFIXES.iter().find_map(|p| name.strip_prefix(p)) {
        if qualified.trim().is_empty() || qualified.chars().any(char::is_control) {
            return Err(Error::bad(
                "learner",
                format!(
                    "'{name}' names no Python learner (python:<qualified name> or \
                 sb3:<algorithm>)"
                ),
            ));
        }
        return Ok(&EXTERNAL);
    }
    LEARNERS.iter().find(|r| r.name == name).ok_or_else(|| {
        Error::bad(
            "learner",
            format!(
                "unknown learner '{name}' (learners: {})",
                LEARNERS
                    .iter()
                    .map(|r| r.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
    })
}
