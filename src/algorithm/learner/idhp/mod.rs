//! `idhp` — incremental-model dual heuristic programming: Zhou, van Kampen & Chu,
//! "Incremental model based online dual heuristic programming for nonlinear adaptive control",
//! Control Engineering Practice 73, 2018, 13-25 (doi:10.1016/j.conengprac.2017.12.011), with
//! the event-triggered frame of Sun, Liu, Dally & van Kampen, CEAS EuroGNC 2022 (the suite's
//! `etdhp` rule). The paper's text was not at hand when this was written: its equations are
//! stated here in words and symbols, not by the paper's numbers, from the DHP literature it
//! builds on (Werbos 1992; Prokhorov & Wunsch, IEEE TNN 8(5), 1997, §III) and from two public
//! IDHP implementations after it (Teirlinck's, CasperTeirlinck/RLFC-SACIDHP `agents/idhp/`;
//! TensorAeroSpace's `im_gdhp` and `iadp` RLS identifiers).
//!
//! Three parts, none of which sees the plant's equations or its Jacobians:
//!
//! - the incremental model `Δx(t+1) ≈ F(t−1) Δx(t) + G(t−1) Δu(t)`, identified online by
//!   recursive least squares with a forgetting factor `γ_RLS` from `Θ = 0`, `Cov = c₀ I`
//!   (`rls.rs`), from every measured transition: at every step, not only at events;
//! - the critic `λ̂(x) ≈ ∂J/∂x` (`nets.rs`), `J(x(t)) = r(t) + γ J(x(t+1))` the discounted cost
//!   to go, `r(t) = x(t)ᵀ Q x(t) + u(t)ᵀ R u(t)` the suite's cost (eq. 7 of the seed paper);
//! - the actor `u = π(x)`.
//!
//! At an event `k > 0` the learner learns from the last measured transition
//! `(x(k−1), u(k−1)) → x(k)` (`x_t = x(k−1)`, `x_{t+1} = x(k)`), with `π_t = π(x_t)` and
//! `∂π/∂x` at `x_t`, and `λ̂_{t+1} = λ̂(x_{t+1})`, all with the weights before this update:
//!
//! 1. the actor's loss gradient, `∂/∂u [r(x_t, u) + γ J(x_{t+1})] = 2 R π_t + γ Gᵀ λ̂_{t+1}`
//!    (`∂x_{t+1}/∂u = G`, the identified model's);
//! 2. the critic's DHP target, the total derivative of `r(x_t, π(x_t)) + γ J(x_{t+1})` in
//!    `x_t` through the model,
//!    `λ*_t = 2 Q x_t + (∂π/∂x)ᵀ 2 R π_t + γ (F + G ∂π/∂x)ᵀ λ̂_{t+1}`;
//!    the critic descends `½ ‖λ̂(x_t) − λ*_t‖²`, the target held, at the rate `l_c`;
//! 3. the actor descends `r + γ J` through `G`: `Δw_a = −l_a (2 R π_t + γ Gᵀ λ̂_{t+1}) ∂π/∂w_a`.
//!
//! Then it acts, `u(k) = π(x(k))` with the updated weights, held until the next event (Zhou
//! et al.'s loop: measure, update the model, update critic and actor, act).
//!
//! # Choices where the sources differ or are silent
//!
//! - The cost: Zhou et al. track a reference with a reward of the next state's error only; the
//!   suite's learners all minimise `r = xᵀQx + uᵀRu` of the configuration, so `∂r/∂u` enters
//!   both the target (through `∂π/∂x`) and the actor's gradient. `Q`, `R` are symmetrised in
//!   the derivatives (`∂(xᵀQx)/∂x = (Q + Qᵀ) x`).
//! - The discount `γ` is the protocol's `α` (the physics protocol's 0.95, the paper
//!   protocol's 1), as for GrHDP.
//! - One gradient step for each network per update (Zhou et al.; Teirlinck), whatever the
//!   agent's cycles and tolerances; the rates are the protocol's `l_c`, `l_a` and schedule.
//!   No target network (Teirlinck's addition), no covariance reset.
//! - At an event under a state rule the control `u(k−1)` was held from an earlier event, not
//!   `π(x(k−1))`: the update trains the policy at `x(k−1)` with its own action and the
//!   measured `x(k)`. The model is identified from the held controls too, so `Δu = 0` between
//!   events, and only events excite `G`: one reason for `γ_RLS = 1` (no forgetting, so no
//!   covariance wind-up while the input is not exciting).
//! - At a failure (beyond the paper): the model takes the last transition, and the critic one
//!   step towards the terminal target `2 Q x + (∂π/∂x)ᵀ 2 R π` (the failed state has no
//!   future; a constant penalty has no gradient, so DHP does not see the failure cost).
//!
//! Defaults (`IdhpConfig`): `γ_RLS = 1`, `c₀ = 10⁸`, the values of Teirlinck's IDHP
//! (`scripts/train_idhp.py`: `"gamma": 1.0`, `"cov0": 1.0e8`); networks, initial range, rates
//! and input scale are the protocol's, so that idhp, dhdp and grhdp run under one protocol.

mod nets;
mod rls;

pub use nets::{IdhpDims, IdhpWeights, Pass};
pub use rls::Rls;

use super::frame::EventFrame;
use super::held::HeldControl;
use super::layers::{descend, largest_norm_sq};
use super::{Counters, Learner, LearnerRow, StepInfo};
use crate::algorithm::agent::AgentConfig;
use crate::algorithm::math::{copy_short, dist_sq, norm_sq};
use crate::error::Error;
use edhdp_plants::Cost;
use serde::{Deserialize, Serialize};

/// The registry row.
pub const ROW: LearnerRow = LearnerRow {
    name: "idhp",
    doc: "incremental-model DHP: a critic of λ = ∂J/∂x and an actor trained through a model Δx(t+1) ≈ F Δx(t) + G Δu(t) identified online by RLS (Zhou, van Kampen & Chu 2018), learned at the trigger's events",
    parameters: "the agent's l_c, l_a, alpha (the discount γ), N_hc, N_ha, rate schedule, \
                 input_scale, init_range, bipolar output, bang-bang (flags of bench and sweep; \
                 the protocol sets the defaults); the model's forgetting factor and initial \
                 covariance in the configuration's `idhp` (defaults γ_RLS = 1, Cov(0) = 1e8 I)",
    sources: "Zhou, van Kampen & Chu, Incremental model based online dual heuristic \
              programming for nonlinear adaptive control, Control Engineering Practice 73, \
              2018, 13-25; Sun, Liu, Dally & van Kampen, Intelligent aircraft stabilization \
              control with event-triggered scheme, CEAS EuroGNC 2022 (its trigger: etdhp)",
    provides: &[],
    has_weights: false,
};

/// The incremental model's configuration (the rest of IDHP's is the agent's, [`AgentConfig`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdhpConfig {
    /// `γ_RLS ∈ (0, 1]`, the RLS forgetting factor. Default 1 (Teirlinck's IDHP).
    pub forgetting: f64,
    /// `c₀ > 0`, the initial covariance `Cov(0) = c₀ I`. Default 1e8 (Teirlinck's IDHP).
    pub covariance: f64,
}

impl Default for IdhpConfig {
    fn default() -> Self {
        Self {
            forgetting: 1.0,
            covariance: 1e8,
        }
    }
}

impl IdhpConfig {
    /// Checks every field with the agent's configuration it goes with; the error names the
    /// field.
    pub fn check(&self, agent: &AgentConfig) -> Result<(), Error> {
        agent.check()?;
        if !(self.forgetting > 0.0 && self.forgetting <= 1.0) {
            return Err(Error::invalid(
                "idhp",
                format!("idhp.forgetting must be in (0, 1], got {}", self.forgetting),
            ));
        }
        if !(self.covariance.is_finite() && self.covariance > 0.0) {
            return Err(Error::invalid(
                "idhp",
                format!(
                    "idhp.covariance must be a finite number > 0, got {}",
                    self.covariance
                ),
            ));
        }
        Ok(())
    }

    /// The networks' sizes on a plant with `m` states and `n` controls under `agent`.
    pub fn dims(agent: &AgentConfig, m: usize, n: usize) -> IdhpDims {
        IdhpDims {
            m,
            n,
            critic_hidden: agent.critic_hidden,
            actor_hidden: agent.actor_hidden,
        }
    }
}

/// The IDHP learner: the networks, the incremental model, the trigger's frame and the memory
/// of the last two steps. [`Learner::step`] never allocates.
#[derive(Clone, Debug)]
pub struct Idhp {
    /// Every weight.
    w: IdhpWeights,
    /// Scratch for a gradient, in the weights' shape.
    grad: IdhpWeights,
    /// The pass at the training state `x_t` (and at an event's state when it acts).
    pass: Pass,
    /// The pass at `x_{t+1}`: `λ̂_{t+1}`.
    next: Pass,
    /// The incremental model.
    model: Rls,
    /// Scratch: `∂π/∂x` (`n × m`), the actor's loss gradient (`n`), the critic's error (`m`).
    jac: Vec<f64>,
    act_grad: Vec<f64>,
    err: Vec<f64>,
    /// Scratch for the model's increments `Δx(t)`, `Δu(t)`, `Δx(t+1)`.
    dx: Vec<f64>,
    du: Vec<f64>,
    dx_next: Vec<f64>,
    /// The output weights before an update (critic, actor), for eq. 39's numerator.
    before: [Vec<f64>; 2],
    /// `Q` (`m × m`) and `R` (`n × n`), row by row.
    q: Vec<f64>,
    r: Vec<f64>,
    /// The agent's configuration (rates, schedule, γ = α, actuator).
    agent: AgentConfig,
    /// `m`, `n`.
    m: usize,
    n: usize,
    /// `1 / input_scale` of the state.
    inv_x: Vec<f64>,
    /// The trigger rule and the trial's memory.
    frame: EventFrame,
    /// `u(k)`, held between events, the cost (eq. 7) and the actuator.
    held: HeldControl,
    /// `x(k−1)`, `x(k−2)` after a step: the states the learner saw.
    x_prev: Vec<f64>,
    x_prev2: Vec<f64>,
    /// `u(k−2)` at the start of step `k`, and scratch for `u(k−1)`.
    u_prev2: Vec<f64>,
    u_last: Vec<f64>,
    /// The running counts.
    counters: Counters,
}

impl Idhp {
    /// The learner for a plant with `m` states and `n` controls, from `weights`, under the
    /// agent's configuration `agent` (its trigger, whose needs are checked against [`ROW`])
    /// and the model's `model`.
    pub fn new(
        agent: &AgentConfig,
        model: &IdhpConfig,
        cost: &Cost,
        weights: IdhpWeights,
        m: usize,
        n: usize,
    ) -> Result<Self, Error> {
        model.check(agent)?;
        let (frame, inv) = EventFrame::for_learner(&ROW, agent, cost, m, n)?;
        let dims = weights.dims(m, n)?;
        let want = IdhpConfig::dims(agent, m, n);
        if dims != want {
            return Err(Error::bad(
                "weights",
                format!(
                    "idhp's weights have N_hc = {}, N_ha = {}; the configuration asks for \
                 {}, {}",
                    dims.critic_hidden, dims.actor_hidden, want.critic_hidden, want.actor_hidden
                ),
            ));
        }
        Ok(Self {
            grad: IdhpWeights::zeros(dims),
            before: [weights.critic_output.clone(), weights.actor_output.clone()],
            w: weights,
            pass: Pass::new(dims),
            next: Pass::new(dims),
            model: Rls::new(m, n, model.forgetting, model.covariance),
            jac: vec![0.0; n * m],
            act_grad: vec![0.0; n],
            err: vec![0.0; m],
            dx: vec![0.0; m],
            du: vec![0.0; n],
            dx_next: vec![0.0; m],
            q: cost.q.clone(),
            r: cost.r.clone(),
            agent: agent.clone(),
            m,
            n,
            inv_x: inv[..m].to_vec(),
            frame,
            held: HeldControl::new(cost, n, agent.bang_bang),
            x_prev: vec![0.0; m],
            x_prev2: vec![0.0; m],
            u_prev2: vec![0.0; n],
            u_last: vec![0.0; n],
            counters: Counters::default(),
        })
    }

    /// The weights as they are now.
    pub fn idhp_weights(&self) -> &IdhpWeights {
        &self.w
    }

    /// The incremental model as it is now.
    pub fn model(&self) -> &Rls {
        &self.model
    }

    /// `λ̂(x)` and `π(x)` with the weights as they are now. Allocates: for traces and tests.
    pub fn evaluate(&self, x: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let mut p = Pass::new(self.pass.dims);
        p.load(x, &self.inv_x);
        p.critic(&self.w);
        p.actor(&self.w, self.agent.bipolar_output);
        (p.lambda, p.u)
    }

    /// The two directions of an update from the transition `x_t → x_next` with the weights
    /// and the model as they are: the actor's loss gradient `2Rπ_t + γ Gᵀ λ̂(x_next)` (length
    /// `n`) and the critic's DHP target `λ*_t` (length `m`). Changes nothing but scratch.
    /// Allocates: for tests.
    pub fn directions(&mut self, x_t: &[f64], x_next: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let kept = self.x_prev.clone();
        self.x_prev.copy_from_slice(x_t);
        self.prepare(x_next);
        let target = self
            .pass
            .lambda
            .iter()
            .zip(&self.err)
            .map(|(l, e)| l - e)
            .collect();
        self.x_prev = kept;
        (self.act_grad.clone(), target)
    }

    /// Steps 1 and 2 of an update from `x_t = x_prev` to `x_next`, the weights before it:
    /// `λ̂_{t+1}`, the pass at `x_t`, the actor's loss gradient into `act_grad` and the
    /// critic's error into `err`.
    fn prepare(&mut self, x_next: &[f64]) {
        self.next.load(x_next, &self.inv_x);
        self.next.critic(&self.w);
        self.at_training_state();
        // 1. ∂/∂u [r + γ J(x_{t+1})] = 2Rπ_t + γ Gᵀ λ̂_{t+1}.
        let gamma = self.agent.alpha;
        for l in 0..self.n {
            let mut s = 0.0;
            for i in 0..self.m {
                s += self.next.lambda[i] * self.model.g(i, l);
            }
            self.act_grad[l] += gamma * s;
        }
        // 2. The critic's error against the DHP target through the model.
        self.critic_error(true);
    }

    /// One RLS update from the transition that ends at `x_new`: `Δx(t) = x(k−1) − x(k−2)`,
    /// `Δu(t) = u_held − u(k−2)`, `Δx(t+1) = x_new − x(k−1)`.
    fn identify(&mut self, x_new: &[f64]) {
        for (((d, dn), (a, b)), c) in self
            .dx
            .iter_mut()
            .zip(self.dx_next.iter_mut())
            .zip(self.x_prev.iter().zip(&self.x_prev2))
            .zip(x_new)
        {
            *d = a - b;
            *dn = c - a;
        }
        for ((d, u), u0) in self.du.iter_mut().zip(self.held.u()).zip(&self.u_prev2) {
            *d = u - u0;
        }
        self.model.update(&self.dx, &self.du, &self.dx_next);
    }

    /// The pass at `x_t = x_prev`: `λ̂(x_t)`, `π(x_t)` and `∂π/∂x` into `jac`; and
    /// `2 R π_t` into `act_grad`.
    fn at_training_state(&mut self) {
        let bipolar = self.agent.bipolar_output;
        self.pass.load(&self.x_prev, &self.inv_x);
        self.pass.critic(&self.w);
        self.pass.actor(&self.w, bipolar);
        self.pass
            .actor_jacobian(&self.w, &self.inv_x, bipolar, &mut self.jac);
        let n = self.n;
        for (l, a) in self.act_grad.iter_mut().enumerate() {
            let mut s = 0.0;
            for j in 0..n {
                s += (self.r[l * n + j] + self.r[j * n + l]) * self.pass.u[j];
            }
            *a = s;
        }
    }

    /// The critic's error `λ̂(x_t) − λ*_t` into `err`, with `act_grad` the actor's loss
    /// gradient (`2Rπ_t + γ Gᵀλ̂_{t+1}`, or `2Rπ_t` at a failure) and `future` whether
    /// `γ Fᵀ λ̂_{t+1}` counts.
    fn critic_error(&mut self, future: bool) {
        let (m, n) = (self.m, self.n);
        let gamma = self.agent.alpha;
        for p in 0..m {
            let mut t = 0.0;
            for j in 0..m {
                t += (self.q[p * m + j] + self.q[j * m + p]) * self.x_prev[j];
            }
            if future {
                let mut f = 0.0;
                for i in 0..m {
                    f += self.next.lambda[i] * self.model.f(i, p);
                }
                t += gamma * f;
            }
            for l in 0..n {
                t += self.act_grad[l] * self.jac[l * m + p];
            }
            self.err[p] = self.pass.lambda[p] - t;
        }
    }

    /// The critic's step at the rate `l_c`, `err` set.
    fn critic_step(&mut self, l_c: f64) {
        self.pass
            .critic_gradient(&self.w, &self.err, &mut self.grad);
        descend(&mut self.w.critic_input, &self.grad.critic_input, l_c);
        descend(&mut self.w.critic_output, &self.grad.critic_output, l_c);
        self.counters.critic_cycles += 1;
    }

    /// The update at an event `k > 0` from the transition `(x(k−1), u(k−1)) → x(k) = x`.
    fn update(&mut self, x: &[f64], k: usize) {
        let sched = self.agent.rate_schedule;
        let (l_c, l_a) = (sched.rate(self.agent.l_c, k), sched.rate(self.agent.l_a, k));
        let bipolar = self.agent.bipolar_output;
        self.before[0].copy_from_slice(&self.w.critic_output);
        self.before[1].copy_from_slice(&self.w.actor_output);
        // λ̂_{t+1}, everything at x_t, with the weights before the update; steps 1 and 2.
        self.prepare(x);
        if l_c * norm_sq(&self.pass.critic_hidden) >= 1.0
            || l_a * norm_sq(&self.pass.actor_hidden) >= 1.0
        {
            self.counters.lr_violations += 1;
        }
        // 3. The actor (its gradient from the pass before the critic's step).
        self.pass
            .actor_gradient(&self.w, &self.act_grad, bipolar, &mut self.grad);
        self.critic_step(l_c);
        descend(&mut self.w.actor_input, &self.grad.actor_input, l_a);
        descend(&mut self.w.actor_output, &self.grad.actor_output, l_a);
        self.counters.actor_cycles += 1;
        self.counters.weight_variation += dist_sq(&self.w.critic_output, &self.before[0])
            + dist_sq(&self.w.actor_output, &self.before[1]);
        self.counters.updates += 1;
    }

    /// After a step at `x`: `x(k−2) ← x(k−1)`, `x(k−1) ← x`, `u(k−2) ← u(k−1)`.
    fn shift(&mut self, x: &[f64]) {
        std::mem::swap(&mut self.x_prev2, &mut self.x_prev);
        copy_short(&mut self.x_prev, x);
        std::mem::swap(&mut self.u_prev2, &mut self.u_last);
    }
}

impl Learner for Idhp {
    fn step(&mut self, x: &[f64]) -> StepInfo {
        assert_eq!(x.len(), self.m, "Idhp::step: x has the wrong dimension");
        let k = self.frame.k();
        // u(k−1), the control held into this step.
        copy_short(&mut self.u_last, self.held.u());
        // The model learns from every measured transition x(k−2), x(k−1) → x(k).
        if k >= 2 {
            self.identify(x);
        }
        let verdict = self.frame.step(x, (0.0, 0.0));
        let mut info = StepInfo::of(verdict);
        if verdict.event {
            self.counters.events += 1;
            if k > 0 {
                self.update(x, k);
                info.updated = true;
            }
            // Act with the updated weights.
            self.pass.load(x, &self.inv_x);
            self.pass.actor(&self.w, self.agent.bipolar_output);
            self.held.hold(&self.pass.u);
        }
        self.shift(x);
        info
    }

    fn fail(&mut self, _penalty: f64, x_failed: &[f64]) -> StepInfo {
        // The last step k−1 (x_prev, the control held) led to x_failed.
        let k = self.frame.k();
        if k >= 2 {
            // Δx(t) = x(k−1) − x(k−2), Δu(t) = u(k−1) − u(k−2), Δx(t+1) = x_failed − x(k−1).
            self.identify(x_failed);
        }
        let l_c = self.agent.rate_schedule.rate(self.agent.l_c, k);
        self.before[0].copy_from_slice(&self.w.critic_output);
        self.at_training_state();
        if l_c * norm_sq(&self.pass.critic_hidden) >= 1.0 {
            self.counters.lr_violations += 1;
        }
        self.critic_error(false);
        self.critic_step(l_c);
        self.counters.weight_variation += dist_sq(&self.w.critic_output, &self.before[0]);
        self.counters.updates += 1;
        StepInfo::failure(true, None)
    }

    fn new_trial(&mut self) {
        self.frame.new_trial();
    }

    super::held::held_control_methods!();

    /// `η` of eq. 39 over both networks: the accumulated squared change of the output weights
    /// over `N_hc + N_ha`.
    fn eta(&self) -> f64 {
        let d = self.pass.dims;
        self.counters.weight_variation / (d.critic_hidden + d.actor_hidden) as f64
    }

    fn learned_norm_sq(&self) -> f64 {
        largest_norm_sq(&self.w.arrays())
    }

    fn output_norms_sq(&self) -> Option<(f64, f64)> {
        Some((
            norm_sq(&self.w.critic_output),
            norm_sq(&self.w.actor_output),
        ))
    }
}
