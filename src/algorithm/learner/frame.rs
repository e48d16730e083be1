//! [`EventFrame`]: the event-triggered frame a learner other than dHDP's agent keeps (the agent
//! keeps its own, fused with its update): the first step of every trial is an event, the
//! trigger rule tests every other step against the state at the last event, and the control
//! is held in between (`docs/algorithm.md`, trigger rules).

use crate::algorithm::agent::{inverse_scale, AgentConfig};
use crate::algorithm::learner::LearnerRow;
use crate::algorithm::math::{copy_short, symmetric_eigen_range};
use crate::algorithm::trigger::{Rule, Setup, Situation, TriggerSpec, Verdict};
use crate::error::Error;
use edhdp_plants::Cost;

/// A trigger rule and its memory of the trial: the step index and the state at the last event.
#[derive(Clone, Debug)]
pub struct EventFrame {
    /// The rule, built once.
    rule: Box<dyn Rule>,
    /// [`Rule::needs_values`], asked once.
    needs_values: bool,
    /// [`Rule::time_driven`], asked once: its test is then not asked.
    time_driven: bool,
    /// The step's index within the trial.
    k: usize,
    /// `x(δ)`, the state at the last event.
    x_event: Vec<f64>,
    /// `k_δ`, the step of the last event within the trial (for a rule's `Δk = k − k_δ`).
    k_event: usize,
}

impl EventFrame {
    /// The frame of a learner of `row` on a plant with `m` states and `n` controls under
    /// `agent`'s trigger and `cost`, with the inverse input scale its networks see
    /// ([`inverse_scale`]). Refuses a trigger the learner does not answer and a cost that is
    /// not `m × m` and `n × n`.
    pub fn for_learner(
        row: &LearnerRow,
        agent: &AgentConfig,
        cost: &Cost,
        m: usize,
        n: usize,
    ) -> Result<(Self, Vec<f64>), Error> {
        row.answers(&agent.trigger)?;
        if cost.q.len() != m * m || cost.r.len() != n * n {
            return Err(Error::invalid(
                "cost",
                format!("q, r: the cost must be {m}x{m} and {n}x{n}"),
            ));
        }
        let inv = inverse_scale(agent.input_scale.as_deref(), m, n)?;
        let frame = Self::new(&agent.trigger, cost, m, agent.dead_band)?;
        Ok((frame, inv))
    }

    /// The frame of `trigger` on a plant with state dimension `m` and cost `cost` (for the
    /// rules' `λ_min(Q)`, `λ_max(R)`), with the state rules' dead band `dead_band`. The caller
    /// has checked that the learner answers the rule
    /// ([`crate::algorithm::learner::LearnerRow::answers`]): no rule that reads `L_a` or
    /// `‖ω_a‖` runs here.
    pub fn new(
        trigger: &TriggerSpec,
        cost: &Cost,
        m: usize,
        dead_band: f64,
    ) -> Result<Self, Error> {
        let n = cost.r.len().isqrt();
        let (lq, _) = symmetric_eigen_range(&cost.q, m).ok_or_else(|| {
            Error::bad("q", format!("Q must be a finite symmetric {m}x{m} matrix"))
        })?;
        let (_, lr) = symmetric_eigen_range(&cost.r, n).ok_or_else(|| {
            Error::bad("r", format!("R must be a finite symmetric {n}x{n} matrix"))
        })?;
        let rule = trigger.build(&Setup {
            lambda_min_q: lq,
            lambda_max_r: lr,
            // No rule that reads L_a passes `answers`.
            lipschitz_a: f64::NAN,
            dead_band,
        });
        Ok(Self {
            needs_values: rule.needs_values(),
            time_driven: rule.time_driven(),
            rule,
            k: 0,
            x_event: vec![0.0; m],
            k_event: 0,
        })
    }

    /// Whether [`EventFrame::step`] needs the values `V̂(x(k), u(δ))`, `V̂(x(δ), u(δ))`.
    pub fn needs_values(&self) -> bool {
        self.needs_values && !self.time_driven && self.k > 0
    }

    /// `x(δ)`, the state at the last event.
    pub fn x_event(&self) -> &[f64] {
        &self.x_event
    }

    /// The step index within the trial.
    pub fn k(&self) -> usize {
        self.k
    }

    /// The verdict at `x(k)`: an event at a trial's first step and under a time-driven rule,
    /// else the rule's test (`values` as [`EventFrame::needs_values`] asks, else ignored).
    /// Then, at an event, `x(δ) = x(k)`, and the step index moves on.
    #[inline]
    pub fn step(&mut self, x: &[f64], values: (f64, f64)) -> Verdict {
        let verdict = if self.k == 0 || self.time_driven {
            Verdict::ALWAYS
        } else {
            self.rule.test(
                &Situation::new(self.k, x, &self.x_event, 0.0, values).since(self.k - self.k_event),
            )
        };
        if verdict.event {
            copy_short(&mut self.x_event, x);
            self.k_event = self.k;
        }
        self.k += 1;
        verdict
    }

    /// A new trial: its next step is the first.
    pub fn new_trial(&mut self) {
        self.k = 0;
    }
}
