//! `grhdp` — goal-representation heuristic dynamic programming: He, Ni & Fu, "A three-network
//! architecture for on-line learning and optimization based on adaptive dynamic programming",
//! Neurocomputing 78(1), 2012, 3-13 (doi:10.1016/j.neucom.2011.05.031), where the goal
//! network is called the reference network; named GrHDP by Ni, He, Wen & Xu, IEEE TNNLS 24(12),
//! 2013, 2038-2050. Equation numbers are He, Ni & Fu's.
//!
//! Three networks (`nets.rs`): the action network `u(t) = a(x(t))`, the goal network
//! `s(t) = g(x(t), u(t))` (eqs. 9-12, a bipolar sigmoid output in `(−1, 1)`), the critic
//! `J(t) = c(x(t), u(t), s(t))` (eqs. 17-19, a linear output). At an event `k > 0`, with
//! `J(k−1)` the value the critic gave the last step and `r(k−1)` that step's cost (eq. 7 of
//! the seed paper; this suite's costs are positive and minimised, He et al.'s reinforcement
//! is `0`/`−1`; the errors have the same form, `U_c = 0`):
//!
//! 1. the goal network descends `E_f = ½ e_f²`, `e_f = α J(k) − [J(k−1) − r(k−1)]` (eq. 4)
//!    through `s`: `Δw_f = −l_g α e_f ∂J/∂s ∂s/∂w_f` (eqs. 7, 13-16), at most `N_g` cycles,
//!    until `E_f < T_g`;
//! 2. the critic descends `E_c = ½ e_c²`, `e_c = α J(k) − [J(k−1) − s(k)]` (eq. 5), `s(k)`
//!    from the trained goal network: `Δw_c = −l_c α e_c ∂J/∂w_c` (eqs. 8, 20-23), at most
//!    `N_c` cycles, until `E_c < T_c`;
//! 3. the action network descends `E_a = ½ e_a²`, `e_a = J(k) − U_c`, `U_c = 0` (eq. 3):
//!    `Δw_a = −l_a e_a dJ/du ∂u/∂w_a` (eq. 6), at most `N_a` cycles, until `E_a < T_a`.
//!
//! `J(k−1)` is held from the previous step and not differentiated (He et al. p. 5: "stores the
//! previous cost-to-go value"). The order goal → critic → action is Fig. 2's paths 2, 3, 1 as
//! Zhong & He, IEEE CIM 13(3) 2018, Algorithm 1, runs them; the paper does not state it.
//!
//! # Choices where the paper is silent or ambiguous
//!
//! - Eq. 6 writes `∂J/∂u` without saying whether it includes the path through `s`: the action
//!   network's `u` is an input of both the critic and the goal network, so the total
//!   derivative is `∂J/∂u + ∂J/∂s ∂s/∂u`, which is what this learner descends.
//! - The paper's action network is Si & Wang 2001's (its §2.3 defers to it): a bipolar output
//!   there; here it follows the protocol's [`AgentConfig::bipolar_output`] (the physics
//!   protocol's actor has a linear output scaled by `input_scale`) and its bang-bang actuator.
//! - Both layers of every network learn (eqs. 13-16, 20-23), whatever
//!   [`AgentConfig::learn_input_weights`]; no bias (eqs. 12, 19); Si & Wang's critic guard
//!   ([`AgentConfig::critic_rescale`]) is not applied (the paper has none).
//! - Eq. 21 keeps the factor `α` in the critic's gradient (the seed paper's eq. 14 has none).
//! - At a failure (beyond the paper): the failed state has no future, `J = 0`; the goal
//!   network takes one step of `e_f = r(k) + penalty − J(k)` through `J(k)` of the last
//!   state-action, then the critic one step of `e_c = s(k) − J(k)` (Zhong & He 2018's `e_c`,
//!   which pairs `J(t−1)` with `s(t−1)`, at `J(t) = 0`).
//! - The control applied at an event is the action network's before the update (the seed
//!   paper's order, as dHDP's default); `critic_first` is refused.
//!
//! The trigger is [`EventFrame`]'s: a trial's first step is an event, the rule tests every
//! other step, the control is held in between, and the learner learns at events only.

mod nets;

pub use nets::{GrhdpDims, GrhdpWeights, Pass};

use super::frame::EventFrame;
use super::held::HeldControl;
use super::layers::{descend, largest_norm_sq};
use super::{Counters, Learner, LearnerRow, StepInfo};
use crate::algorithm::agent::AgentConfig;
use crate::algorithm::math::{copy_short, dist_sq, norm_sq};
use crate::algorithm::trigger::Internal;
use crate::error::Error;
use edhdp_plants::Cost;
use serde::{Deserialize, Serialize};

/// The registry row.
pub const ROW: LearnerRow = LearnerRow {
    name: "grhdp",
    doc: "goal-representation HDP: dHDP with a goal network whose internal reinforcement s(t) the critic learns from (He, Ni & Fu eqs. 3-23), learned at the trigger's events",
    parameters: "the agent's l_c, l_a, alpha, N_hc, N_ha, cycles, tolerances, rate schedule, \
                 input_scale, init_range, bipolar output, bang-bang (flags of bench and sweep; \
                 the protocol sets the defaults); the goal network's N_hg, l_g, N_g, T_g in the \
                 configuration's `grhdp` (defaults: N_hg = N_hc, He et al.'s l_r = 0.3, N_r = 50, \
                 T_r = 0.05)",
    sources: "He, Ni & Fu, A three-network architecture for on-line learning and optimization \
              based on adaptive dynamic programming, Neurocomputing 78(1), 2012, 3-13; Ni, He, \
              Wen & Xu, Goal representation heuristic dynamic programming on maze navigation, \
              IEEE TNNLS 24(12), 2013",
    provides: &[Internal::Value],
    has_weights: false,
};

/// The goal network's configuration (the rest of GrHDP's is the agent's, [`AgentConfig`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrhdpConfig {
    /// `N_hg`, the goal network's hidden units (eq. 10's `N_h`); `None`: the critic's `N_hc`
    /// (He et al.'s cart-pole networks are Si & Wang's, with the same hidden layer). Default
    /// `None`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_hidden: Option<usize>,
    /// `l_g`, the goal network's learning rate `η_f` of eqs. 13 and 15 at a trial's first
    /// step (lowered by the agent's rate schedule). Default 0.3 (He et al. Table 1, `l_r(0)`).
    pub l_g: f64,
    /// `N_g`, the most goal-network steps an update takes. Default 50 (Table 1, `N_r`).
    pub goal_cycles: usize,
    /// `T_g`: the goal network's cycles stop once `E_f < T_g`. Default 0.05 (Table 1, `T_r`).
    pub goal_tolerance: f64,
}

impl Default for GrhdpConfig {
    fn default() -> Self {
        Self {
            goal_hidden: None,
            l_g: 0.3,
            goal_cycles: 50,
            goal_tolerance: 0.05,
        }
    }
}

impl GrhdpConfig {
    /// Checks every field with the agent's configuration it goes with; the error names the
    /// field.
    pub fn check(&self, agent: &AgentConfig) -> Result<(), Error> {
        agent.check()?;
        if !self.l_g.is_finite() || self.l_g < 0.0 {
            return Err(Error::invalid(
                "grhdp",
                format!("grhdp.l_g must be a finite number >= 0, got {}", self.l_g),
            ));
        }
        if !self.goal_tolerance.is_finite() || self.goal_tolerance < 0.0 {
            return Err(Error::invalid(
                "grhdp",
                format!(
                    "grhdp.goal_tolerance must be a finite number >= 0, got {}",
                    self.goal_tolerance
                ),
            ));
        }
        for (name, v) in [
            ("grhdp.goal_hidden", self.goal_hidden.unwrap_or(1)),
            ("grhdp.goal_cycles", self.goal_cycles),
        ] {
            if v == 0 || v > 10_000 {
                return Err(Error::invalid(
                    "grhdp",
                    format!("{name} must be between 1 and 10000, got {v}"),
                ));
            }
        }
        if agent.critic_bias {
            return Err(Error::bad(
                "critic_bias",
                "learner grhdp has no bias input (He et al. eqs. 12, 19)",
            ));
        }
        if agent.critic_first {
            return Err(Error::bad(
                "critic_first",
                "learner grhdp trains goal, critic, then action, and applies the \
                 control of the weights before the update",
            ));
        }
        Ok(())
    }

    /// The networks' sizes on a plant with `m` states and `n` controls under `agent`.
    pub fn dims(&self, agent: &AgentConfig, m: usize, n: usize) -> GrhdpDims {
        GrhdpDims {
            m,
            n,
            critic_hidden: agent.critic_hidden,
            goal_hidden: self.goal_hidden.unwrap_or(agent.critic_hidden),
            action_hidden: agent.actor_hidden,
        }
    }
}

/// The GrHDP learner: three networks, the trigger's frame, and the memory of the last step.
/// [`Learner::step`] never allocates.
#[derive(Clone, Debug)]
pub struct Grhdp {
    /// Every weight.
    w: GrhdpWeights,
    /// Scratch for a gradient, in the weights' shape.
    grad: GrhdpWeights,
    /// The event's forward pass.
    pass: Pass,
    /// A second pass: `J(k−1)`, the trigger's values, the failure.
    aside: Pass,
    /// Scratch for `dJ/du` (length `n`).
    dj_du: Vec<f64>,
    /// The output weights before an update (critic, goal, action), for eq. 39's numerator.
    before: [Vec<f64>; 3],
    /// The agent's configuration (rates, cycles, tolerances, α, scales, actuator).
    agent: AgentConfig,
    /// The goal network's configuration.
    goal: GrhdpConfig,
    /// `m`, `n`.
    m: usize,
    n: usize,
    /// `1 / input_scale` of the state and of the control (all 1 without a scale).
    inv_x: Vec<f64>,
    inv_u: Vec<f64>,
    /// The trigger rule and the trial's memory.
    frame: EventFrame,
    /// `u(k)`, held between events, the cost (eq. 7) and the actuator.
    held: HeldControl,
    /// `x(k−1)`, `u(k−1)`: the last step's state and control.
    x_prev: Vec<f64>,
    u_prev: Vec<f64>,
    /// Scratch for a copy of `x(δ)` (length `m`).
    x_event: Vec<f64>,
    /// `J(k−1)` with the weights step `k−1` held, when `k−1` was an event.
    j_prev: Option<f64>,
    /// The running counts.
    counters: Counters,
    /// Goal-network cycles run in updates (beside [`Counters::critic_cycles`] and
    /// [`Counters::actor_cycles`]).
    goal_cycles: u64,
}

impl Grhdp {
    /// The learner for a plant with `m` states and `n` controls, from `weights`, under the
    /// agent's configuration `agent` (its trigger, whose needs are checked against [`ROW`])
    /// and the goal network's `goal`.
    pub fn new(
        agent: &AgentConfig,
        goal: &GrhdpConfig,
        cost: &Cost,
        weights: GrhdpWeights,
        m: usize,
        n: usize,
    ) -> Result<Self, Error> {
        goal.check(agent)?;
        let (frame, inv) = EventFrame::for_learner(&ROW, agent, cost, m, n)?;
        let dims = weights.dims(m, n)?;
        let want = goal.dims(agent, m, n);
        if dims != want {
            return Err(Error::bad(
                "weights",
                format!(
                    "grhdp's weights have N_hc = {}, N_hg = {}, N_ha = {}; the \
                 configuration asks for {}, {}, {}",
                    dims.critic_hidden,
                    dims.goal_hidden,
                    dims.action_hidden,
                    want.critic_hidden,
                    want.goal_hidden,
                    want.action_hidden
                ),
            ));
        }
        let w_out = |w: &GrhdpWeights| {
            [
                w.critic_output.clone(),
                w.goal_output.clone(),
                w.action_output.clone(),
            ]
        };
        Ok(Self {
            grad: GrhdpWeights::zeros(dims),
            before: w_out(&weights),
            w: weights,
            pass: Pass::new(dims),
            aside: Pass::new(dims),
            dj_du: vec![0.0; n],
            agent: agent.clone(),
            goal: goal.clone(),
            m,
            n,
            inv_x: inv[..m].to_vec(),
            inv_u: inv[m..].to_vec(),
            frame,
            held: HeldControl::new(cost, n, agent.bang_bang),
            x_prev: vec![0.0; m],
            u_prev: vec![0.0; n],
            x_event: vec![0.0; m],
            j_prev: None,
            counters: Counters::default(),
            goal_cycles: 0,
        })
    }

    /// The weights as they are now.
    pub fn grhdp_weights(&self) -> &GrhdpWeights {
        &self.w
    }

    /// Goal-network cycles run in updates so far.
    pub fn goal_cycles(&self) -> u64 {
        self.goal_cycles
    }

    /// The internal reinforcement `s = g(x, u)` and the value `J = c(x, u, s)` with the weights
    /// as they are now. Allocates: for traces and tests.
    pub fn evaluate(&self, x: &[f64], u: &[f64]) -> (f64, f64) {
        let mut p = Pass::new(self.pass.dims);
        load(&mut p, x, &self.inv_x, u, &self.inv_u);
        p.value(&self.w);
        (p.s, p.j)
    }

    /// `J` of `x` under the control `u` into `aside` (allocation-free).
    fn aside_value(&mut self, x_is_prev: bool, x: &[f64], u_held: bool) -> f64 {
        let (xs, us): (&[f64], &[f64]) = match (x_is_prev, u_held) {
            (true, _) => (&self.x_prev, &self.u_prev),
            (false, true) => (x, self.held.u()),
            (false, false) => (x, &self.u_prev),
        };
        load(&mut self.aside, xs, &self.inv_x, us, &self.inv_u);
        self.aside.value(&self.w);
        self.aside.j
    }

    /// The work of an event at step `k`: act, value, and after a trial's first step learn.
    fn event(&mut self, x: &[f64], k: usize, info: &mut StepInfo) {
        self.counters.events += 1;
        let bipolar = self.agent.bipolar_output;
        for ((d, s), i) in self.pass.input[..self.m].iter_mut().zip(x).zip(&self.inv_x) {
            *d = s * i;
        }
        self.pass.act(&self.w, bipolar);
        // r(k−1) under u(k−1), before u(k) is held.
        let r_prev = self.held.cost_held(&self.x_prev);
        self.held.hold(&self.pass.u);
        self.load_control();
        self.pass.value(&self.w);
        let j = self.pass.j;
        info.value = Some(j);
        if k > 0 {
            self.update(k, r_prev);
            info.updated = true;
        }
        self.j_prev = Some(j);
        copy_short(&mut self.u_prev, self.held.u());
    }

    /// `input[m..m+n] = u ⊙ inv_u` of the event's pass, from the pass's own `u`.
    fn load_control(&mut self) {
        let (m, n) = (self.m, self.n);
        for l in 0..n {
            self.pass.input[m + l] = self.pass.u[l] * self.inv_u[l];
        }
    }

    /// The update at an event `k > 0` (the module's steps 1-3), the event's pass loaded and
    /// `r_prev = r(k−1)`, the cost of the last step.
    fn update(&mut self, k: usize, r_prev: f64) {
        let sched = self.agent.rate_schedule;
        let (l_c, l_a, l_g) = (
            sched.rate(self.agent.l_c, k),
            sched.rate(self.agent.l_a, k),
            sched.rate(self.goal.l_g, k),
        );
        let alpha = self.agent.alpha;
        let bipolar = self.agent.bipolar_output;
        let j_prev = match self.j_prev {
            Some(j) => j,
            // k−1 was not an event: the weights are those it held.
            None => self.aside_value(true, &[], false),
        };
        if l_c * norm_sq(&self.pass.critic_hidden) >= 1.0
            || l_a * norm_sq(&self.pass.action_hidden) >= 1.0
            || l_g * norm_sq(&self.pass.goal_hidden) >= 1.0
        {
            self.counters.lr_violations += 1;
        }
        self.before[0].copy_from_slice(&self.w.critic_output);
        self.before[1].copy_from_slice(&self.w.goal_output);
        self.before[2].copy_from_slice(&self.w.action_output);

        // 1. The goal network (eqs. 4, 7, 13-16).
        for cycle in 0..self.goal.goal_cycles {
            if cycle > 0 {
                self.pass.value(&self.w);
            }
            let e_f = alpha * self.pass.j - (j_prev - r_prev);
            if 0.5 * e_f * e_f < self.goal.goal_tolerance {
                break;
            }
            self.goal_cycles += 1;
            let js = self.pass.value_slope_s(&self.w);
            self.pass.goal_gradient(&self.w, js, &mut self.grad);
            let step = l_g * alpha * e_f;
            descend(&mut self.w.goal_input, &self.grad.goal_input, step);
            descend(&mut self.w.goal_output, &self.grad.goal_output, step);
        }
        self.pass.value(&self.w);

        // 2. The critic (eqs. 5, 8, 20-23), s(k) from the trained goal network.
        let s = self.pass.s;
        for cycle in 0..self.agent.critic_cycles {
            if cycle > 0 {
                self.pass.critic_value(&self.w);
            }
            let e_c = alpha * self.pass.j - (j_prev - s);
            if 0.5 * e_c * e_c < self.agent.critic_tolerance {
                break;
            }
            self.counters.critic_cycles += 1;
            self.pass.critic_gradient(&self.w, &mut self.grad);
            let step = l_c * alpha * e_c;
            descend(&mut self.w.critic_input, &self.grad.critic_input, step);
            descend(&mut self.w.critic_output, &self.grad.critic_output, step);
        }
        self.pass.critic_value(&self.w);

        // 3. The action network (eqs. 3, 6), through the critic and the goal network.
        for cycle in 0..self.agent.actor_cycles {
            if cycle > 0 {
                self.pass.act(&self.w, bipolar);
                self.load_control();
                self.pass.value(&self.w);
            }
            let e_a = self.pass.j; // U_c = 0
            if 0.5 * e_a * e_a < self.agent.actor_tolerance {
                break;
            }
            self.counters.actor_cycles += 1;
            self.pass
                .value_slope_u(&self.w, &self.inv_u, &mut self.dj_du);
            self.pass
                .action_gradient(&self.w, &self.dj_du, bipolar, &mut self.grad);
            let step = l_a * e_a;
            descend(&mut self.w.action_input, &self.grad.action_input, step);
            descend(&mut self.w.action_output, &self.grad.action_output, step);
        }

        self.counters.weight_variation += dist_sq(&self.w.critic_output, &self.before[0])
            + dist_sq(&self.w.goal_output, &self.before[1])
            + dist_sq(&self.w.action_output, &self.before[2]);
        self.counters.updates += 1;
    }
}

/// `p.input = [x ⊙ inv_x; u ⊙ inv_u; ·]`.
fn load(p: &mut Pass, x: &[f64], inv_x: &[f64], u: &[f64], inv_u: &[f64]) {
    let m = x.len();
    for ((d, s), i) in p.input[..m].iter_mut().zip(x).zip(inv_x) {
        *d = s * i;
    }
    for ((d, s), i) in p.input[m..m + u.len()].iter_mut().zip(u).zip(inv_u) {
        *d = s * i;
    }
}

impl Learner for Grhdp {
    fn step(&mut self, x: &[f64]) -> StepInfo {
        assert_eq!(x.len(), self.m, "Grhdp::step: x has the wrong dimension");
        let values = if self.frame.needs_values() {
            // Both under the control held since the last event.
            let now = self.aside_value(false, x, true);
            let mut x_event = std::mem::take(&mut self.x_event);
            x_event.copy_from_slice(self.frame.x_event());
            load(
                &mut self.aside,
                &x_event,
                &self.inv_x,
                self.held.u(),
                &self.inv_u,
            );
            self.x_event = x_event;
            self.aside.value(&self.w);
            (now, self.aside.j)
        } else {
            (0.0, 0.0)
        };
        let verdict = self.frame.step(x, values);
        let k = self.frame.k() - 1;
        let mut info = StepInfo::of(verdict);
        if verdict.event {
            self.event(x, k, &mut info);
        } else {
            // u(k) = u(k−1) is held; u_prev is already u(k−1).
            self.j_prev = None;
        }
        copy_short(&mut self.x_prev, x);
        info
    }

    fn fail(&mut self, penalty: f64, _x_failed: &[f64]) -> StepInfo {
        let k = self.frame.k();
        let sched = self.agent.rate_schedule;
        let (l_c, l_g) = (sched.rate(self.agent.l_c, k), sched.rate(self.goal.l_g, k));
        self.before[0].copy_from_slice(&self.w.critic_output);
        self.before[1].copy_from_slice(&self.w.goal_output);
        let j = self.aside_value(true, &[], false);
        if l_c * norm_sq(&self.aside.critic_hidden) >= 1.0 {
            self.counters.lr_violations += 1;
        }
        // The goal network: e_f = r(k) + penalty − J(k), descending ½ e_f² through J(k).
        let r = self.held.cost_held(&self.x_prev);
        let e_f = r + penalty - j;
        let js = self.aside.value_slope_s(&self.w);
        self.aside.goal_gradient(&self.w, js, &mut self.grad);
        descend(&mut self.w.goal_input, &self.grad.goal_input, -l_g * e_f);
        descend(&mut self.w.goal_output, &self.grad.goal_output, -l_g * e_f);
        // The critic: e_c = s(k) − J(k) with the trained goal network.
        self.aside.value(&self.w);
        let e_c = self.aside.s - self.aside.j;
        self.aside.critic_gradient(&self.w, &mut self.grad);
        descend(
            &mut self.w.critic_input,
            &self.grad.critic_input,
            -l_c * e_c,
        );
        descend(
            &mut self.w.critic_output,
            &self.grad.critic_output,
            -l_c * e_c,
        );
        self.counters.weight_variation += dist_sq(&self.w.critic_output, &self.before[0])
            + dist_sq(&self.w.goal_output, &self.before[1]);
        self.counters.updates += 1;
        StepInfo::failure(true, Some(j))
    }

    fn new_trial(&mut self) {
        self.frame.new_trial();
        self.j_prev = None;
    }

    super::held::held_control_methods!();

    /// `η` of eq. 39 over the three networks: the accumulated squared change of the output
    /// weights over `N_hc + N_hg + N_ha`.
    fn eta(&self) -> f64 {
        let d = self.pass.dims;
        self.counters.weight_variation / (d.critic_hidden + d.goal_hidden + d.action_hidden) as f64
    }

    fn learned_norm_sq(&self) -> f64 {
        largest_norm_sq(&self.w.arrays())
    }

    fn value(&self, x: &[f64], u: &[f64]) -> Option<f64> {
        Some(self.evaluate(x, u).1)
    }

    fn output_norms_sq(&self) -> Option<(f64, f64)> {
        Some((
            norm_sq(&self.w.critic_output),
            norm_sq(&self.w.action_output),
        ))
    }
}
