//! The event-driven dHDP agent: one step of `docs/algorithm.md` (paper eqs. 2, 7, 14, 17, 18, 25, 26).

use crate::algorithm::math::{
    copy_short, dist_sq, dot, norm_sq, quad_form, spectral_norm_in, symmetric_eigen_range, Mat,
};
use crate::algorithm::networks::{Actor, Critic, Weights};
use crate::algorithm::sigmoid::{bipolar_sigmoid, bipolar_sigmoid_in_place};
use crate::algorithm::trigger::{actor_lipschitz, Rule, Setup, Situation, TriggerSpec, Verdict};
use edhdp_plants::Cost;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use std::fmt;

/// A learning-rate schedule shared by the critic and the actor (`docs/algorithm.md`, options).
///
/// At step `k` of a trial the rate is `max(floor, initial - decrement · ⌊k / every⌋)`; with
/// `decrement = 0` (the default) it is the constant initial rate, as in the paper. Si & Wang 2001
/// used an initial 0.3 with `decrement = 0.05`, `every = 5`, `floor = 0.005`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RateSchedule {
    /// How much the rate falls every `every` steps. Default 0 (constant).
    pub decrement: f64,
    /// Steps between decrements. Default 5.
    pub every: usize,
    /// The rate never falls below this. Default 0.
    pub floor: f64,
}

impl Default for RateSchedule {
    fn default() -> Self {
        Self {
            decrement: 0.0,
            every: 5,
            floor: 0.0,
        }
    }
}

impl RateSchedule {
    /// The rate at step `k` for an initial rate `initial`.
    #[inline]
    pub fn rate(&self, initial: f64, k: usize) -> f64 {
        if self.decrement == 0.0 {
            return initial;
        }
        let drops = (k / self.every.max(1)) as f64;
        (initial - self.decrement * drops).max(self.floor)
    }
}

/// Everything that shapes the agent. Defaults reproduce the paper (§IV).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AgentConfig {
    /// The trigger rule and its parameter (`paper:β`, eq. 25, with `β = 0` time-driven dHDP;
    /// or `periodic:h`, `relative:σ`, `absolute:ε`, `value:ρ`). Default `paper:0`.
    pub trigger: TriggerSpec,
    /// `N_hc`, hidden units of the critic. Default 6.
    pub critic_hidden: usize,
    /// `N_ha`, hidden units of the actor. Default 6.
    pub actor_hidden: usize,
    /// Feed the critic a constant 1 after `[x; u]` (beyond the paper: without it the critic,
    /// an odd function of `[x; u]`, cannot represent an even cost-to-go). Default false.
    #[serde(default)]
    pub critic_bias: bool,
    /// Initial weights are uniform in `[-init_range, init_range]`. Default 0.4.
    pub init_range: f64,
    /// `l_c`, the critic's (initial) learning rate (eq. 14). Default 0.1.
    pub l_c: f64,
    /// `l_a`, the actor's (initial) learning rate (eq. 17). Default 0.1.
    pub l_a: f64,
    /// How both learning rates fall over a trial. Default: constant.
    pub rate_schedule: RateSchedule,
    /// `α`, the discount in the critic's TD error `α V(k) + r(k-1) - V(k-1)`. Default 1.
    pub alpha: f64,
    /// `N_c`, internal critic training cycles per update. Default 1.
    pub critic_cycles: usize,
    /// `N_a`, internal actor training cycles per update. Default 1.
    pub actor_cycles: usize,
    /// `T_c`: critic cycles stop once `½ e_c² < T_c`. Default 0 (run all `N_c`).
    pub critic_tolerance: f64,
    /// `T_a`: actor cycles stop once `½ V² < T_a`. Default 0 (run all `N_a`).
    pub actor_tolerance: f64,
    /// The first this many steps of a run are events whatever β (time-driven learning), as in
    /// the paper's Fig. 4 protocol (100). Default 0.
    #[serde(default)]
    pub time_driven_steps: usize,
    /// Typical magnitudes of `[x; u]` (m + n values): both networks see each input divided by
    /// its scale, so that every input drives the hidden units alike (beyond the paper; Si &
    /// Wang 2001 normalised the cart-pole's inputs). The cost and the trigger use the plant's
    /// units. Default none (the paper: inputs as they are).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input_scale: Option<Vec<f64>>,
    /// Learn the input weights `τ_c`, `τ_a` too, by the same gradients as the output weights
    /// (Si & Wang 2001; `docs/algorithm.md`). The trigger's `L_a` then follows
    /// `τ_a`. Default false (the paper: `τ` fixed).
    #[serde(default)]
    pub learn_input_weights: bool,
    /// A guard against a runaway critic (Si & Wang 2001): after an update, when the largest
    /// `|ω_c|` exceeds this, `ω_c` is divided by that largest magnitude. 0 is off. Default 0.
    #[serde(default)]
    pub critic_rescale: f64,
    /// The actor's output goes through the bipolar sigmoid too, `u = φ(ω_aᵀ φ_a)` in
    /// `(-1, 1)` (Si & Wang 2001's action network); the actor's gradients then carry its slope
    /// `½(1 - u²)`. Default false (the paper's linear output, eq. 11).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub bipolar_output: bool,
    /// Si & Wang 2001's order within an update: the critic trains first, then the actor
    /// against the trained critic, and the control applied at the step is the actor's output
    /// after its training; `V(k-1)` is then the current critic's value of `x(k-1)` and the
    /// control applied there. Default false (the paper's order, `docs/algorithm.md`: the actor
    /// against `ω_c(k)`, the control from the weights before the update).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub critic_first: bool,
    /// A bang-bang actuator: when `> 0` the plant receives `+bang_bang` for a control
    /// component `u ≥ 0` and `-bang_bang` otherwise (Si & Wang 2001: ±10 N); the networks and
    /// the cost still see `u`. Default 0 (the plant receives `u`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub bang_bang: f64,
    /// The dead band ε ≥ 0 of the state rules, in the plant's units: at a parameter > 0,
    /// `paper` (eq. 25), `relative` and `absolute` fire only when also `‖e(k)‖ > ε`, so eq. 25
    /// becomes `‖e(k)‖² > max(T(k), ε²)`: a relative threshold with an absolute floor, the
    /// mixed condition of event-triggered control (Heemels, Johansson & Tabuada 2012). Eq. 25's
    /// `T(k)` shrinks with `‖x(k)‖²`, so without a floor a state that converges keeps firing at
    /// scales no sensor resolves (`docs/algorithm.md`). Default 0: eq. 25 as the paper states it.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub dead_band: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl Default for AgentConfig {
    fn default() -> Self {
        Self {
            trigger: TriggerSpec::paper(0.0),
            critic_hidden: 6,
            actor_hidden: 6,
            critic_bias: false,
            init_range: 0.4,
            l_c: 0.1,
            l_a: 0.1,
            rate_schedule: RateSchedule::default(),
            alpha: 1.0,
            critic_cycles: 1,
            actor_cycles: 1,
            critic_tolerance: 0.0,
            actor_tolerance: 0.0,
            time_driven_steps: 0,
            input_scale: None,
            learn_input_weights: false,
            critic_rescale: 0.0,
            bipolar_output: false,
            critic_first: false,
            bang_bang: 0.0,
            dead_band: 0.0,
        }
    }
}

impl AgentConfig {
    /// Checks every field; the error names the field and what is wrong with it.
    pub fn check(&self) -> Result<(), String> {
        let nonneg = |name: &str, v: f64| -> Result<(), String> {
            if !v.is_finite() || v < 0.0 {
                Err(format!("{name} must be a finite number >= 0, got {v}"))
            } else {
                Ok(())
            }
        };
        self.trigger.check()?;
        nonneg("init_range", self.init_range)?;
        nonneg("l_c", self.l_c)?;
        nonneg("l_a", self.l_a)?;
        nonneg("alpha", self.alpha)?;
        nonneg("critic_tolerance", self.critic_tolerance)?;
        nonneg("actor_tolerance", self.actor_tolerance)?;
        nonneg("critic_rescale", self.critic_rescale)?;
        nonneg("bang_bang", self.bang_bang)?;
        nonneg("dead_band", self.dead_band)?;
        if let Some(s) = &self.input_scale {
            if s.iter().any(|v| !v.is_finite() || *v <= 0.0) {
                return Err(format!(
                    "input_scale must be positive finite numbers (state, then control), got {s:?}"
                ));
            }
        }
        nonneg("rate_schedule.decrement", self.rate_schedule.decrement)?;
        nonneg("rate_schedule.floor", self.rate_schedule.floor)?;
        if self.rate_schedule.every == 0 {
            return Err("rate_schedule.every must be >= 1".into());
        }
        for (name, v) in [
            ("critic_hidden", self.critic_hidden),
            ("actor_hidden", self.actor_hidden),
            ("critic_cycles", self.critic_cycles),
            ("actor_cycles", self.actor_cycles),
        ] {
            if v == 0 || v > 10_000 {
                return Err(format!("{name} must be between 1 and 10000, got {v}"));
            }
        }
        Ok(())
    }
}

/// Why an agent could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum AgentError {
    /// A configuration field is out of range.
    Config(String),
    /// The weights do not fit the plant or the configuration.
    Weights(String),
    /// `Q` or `R` is not usable in eq. 25.
    Cost(String),
}

impl fmt::Display for AgentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AgentError::Config(s) => write!(f, "{s}"),
            AgentError::Weights(s) => write!(f, "weights: {s}"),
            AgentError::Cost(s) => write!(f, "cost: {s}"),
        }
    }
}

impl std::error::Error for AgentError {}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// Whether the step was an event (the actor ran, eq. 2).
    pub event: bool,
    /// Whether the weights were updated (an event with `k > 0`).
    pub updated: bool,
    /// The threshold `T(k)` of eq. 25 (0 when `β = 0` or `k = 0`).
    pub threshold: f64,
    /// `V(k)` with the weights before this step's update, when the step was an event.
    pub value: Option<f64>,
}

/// Running counts kept by the agent.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counters {
    /// Steps at which the actor ran.
    pub events: u64,
    /// Steps at which the weights were updated.
    pub updates: u64,
    /// Updates at which eq. 26 failed for the critic or the actor.
    pub lr_violations: u64,
    /// `Σ_j ‖ω_a(j+1) - ω_a(j)‖² + ‖ω_c(j+1) - ω_c(j)‖²`, the numerator of eq. 39.
    pub weight_variation: f64,
    /// Critic training cycles run in updates (steps of eq. 14 taken: at most
    /// [`AgentConfig::critic_cycles`] an update, fewer when `T_c` stops them): with
    /// `actor_cycles`, the work that an update costs.
    pub critic_cycles: u64,
    /// Actor training cycles run in updates (steps of eq. 17 taken: at most
    /// [`AgentConfig::actor_cycles`] an update, fewer when `T_a` stops them).
    pub actor_cycles: u64,
}

/// The sizes of an event's loops: `m`, `n`, `N_hc`, `N_ha` and the critic's input width
/// `cols` (`m + n`, or `m + n + 1` with a bias input). [`Agent::event`] passes them as constants
/// for the registered plants' default networks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Shape {
    m: usize,
    n: usize,
    nhc: usize,
    nha: usize,
    cols: usize,
}

impl Shape {
    /// The linear plant's and the pendulum's networks (`N_h = 6`, no critic bias).
    const LINEAR: Shape = Shape::new(2, 1, 6, 6, 3);
    /// The cart-pole's under the `physics` protocol (`N_h = 12`).
    const CARTPOLE: Shape = Shape::new(4, 1, 12, 12, 5);
    /// The double-pole cart's under the `physics` protocol (`N_h = 12`).
    const DOUBLE_CARTPOLE: Shape = Shape::new(6, 1, 12, 12, 7);

    const fn new(m: usize, n: usize, nhc: usize, nha: usize, cols: usize) -> Self {
        Self {
            m,
            n,
            nhc,
            nha,
            cols,
        }
    }
}

/// The event-driven dHDP agent: both networks, the trigger, and the memory of the last steps.
///
/// [`Agent::step`] never allocates.
#[derive(Clone, Debug)]
pub struct Agent {
    critic: Critic,
    actor: Actor,
    trigger: Box<dyn Rule>,
    /// The trigger's [`Rule::needs_values`], asked once.
    needs_values: bool,
    /// The trigger's [`Rule::time_driven`], asked once: its test is then not asked.
    time_driven: bool,
    /// The networks' sizes.
    shape: Shape,
    config: AgentConfig,
    q: Vec<f64>,
    r: Vec<f64>,
    m: usize,
    /// Step index within the current trial.
    k: usize,
    /// Steps over the whole run.
    total: usize,
    /// `x(δ)`, the state at the last event.
    x_event: Vec<f64>,
    /// `u(k)`: the control of the last event, held (zero-order hold).
    u: Vec<f64>,
    x_prev: Vec<f64>,
    u_prev: Vec<f64>,
    /// `V(k-1)` with the weights step `k-1` held, when `k-1` was an event.
    v_prev: Option<f64>,
    /// `‖ω_a‖_F²`, refreshed after every update.
    actor_norm_sq: f64,
    /// `‖ω_c‖²`, refreshed wherever `ω_c` changes (an update, a failure, new weights): the
    /// runner's weight check reads it after every update.
    critic_norm_sq: f64,
    /// `uᵀ R u` of the held control `u` (which is also `u_prev` once a step has ended),
    /// refreshed at the end of every event: the control's share of the cost `r`.
    held_cost: f64,
    counters: Counters,
    // Scratch, sized once.
    phi_a: Vec<f64>,
    phi_c: Vec<f64>,
    phi_scratch: Vec<f64>,
    grad: Vec<f64>,
    u_scratch: Vec<f64>,
    critic_before: Vec<f64>,
    actor_before: Vec<f64>,
    critic_base: Vec<f64>,
    /// `1 / input_scale` (all 1 without a scale): the networks see `[x; u] ⊙ inv_scale`.
    inv_scale: Vec<f64>,
    /// Whether `inv_scale` is all 1 (the networks see `[x; u]` as it is).
    unscaled: bool,
    /// The scaled `x(k)` and `u(k)` of the last event.
    xn: Vec<f64>,
    un: Vec<f64>,
    x_scratch: Vec<f64>,
    /// Back-propagated sensitivities of the hidden units (learned input weights).
    back: Vec<f64>,
    /// `τ_aᵀ τ_a`, for `L_a` when `τ_a` learns.
    gram: Vec<f64>,
    /// `∂u/∂(ω_aᵀ φ_a)`: all 1, or `½(1 - u²)` with a bipolar output.
    slope: Vec<f64>,
}

impl Agent {
    /// An agent for a plant with state dimension `m` and control dimension `n`.
    pub fn new(
        config: &AgentConfig,
        cost: &Cost,
        weights: &Weights,
        m: usize,
        n: usize,
    ) -> Result<Self, AgentError> {
        config.check().map_err(AgentError::Config)?;
        let dims = weights.check(m, n).map_err(AgentError::Weights)?;
        let (nhc, nha) = (dims.critic_hidden, dims.actor_hidden);
        if nhc != config.critic_hidden
            || nha != config.actor_hidden
            || dims.critic_bias != config.critic_bias
        {
            return Err(AgentError::Weights(format!(
                "weights have N_hc = {nhc}, N_ha = {nha}, critic bias {}; the configuration asks \
                 for {}, {} and {}",
                dims.critic_bias, config.critic_hidden, config.actor_hidden, config.critic_bias
            )));
        }
        let (lq, _) = symmetric_eigen_range(&cost.q, m).ok_or_else(|| {
            AgentError::Cost(format!("Q must be a finite symmetric {m}x{m} matrix"))
        })?;
        let (lr_min, lr) = symmetric_eigen_range(&cost.r, n).ok_or_else(|| {
            AgentError::Cost(format!("R must be a finite symmetric {n}x{n} matrix"))
        })?;
        if lq < 0.0 {
            return Err(AgentError::Cost(format!(
                "Q must be positive semi-definite, its smallest eigenvalue is {lq}"
            )));
        }
        if lr_min < 0.0 {
            return Err(AgentError::Cost(format!(
                "R must be positive semi-definite, its smallest eigenvalue is {lr_min}"
            )));
        }
        if lr == 0.0 && config.trigger.beta().is_some_and(|b| b > 0.0) {
            return Err(AgentError::Cost(
                "R = 0 leaves eq. 25's threshold undefined (it divides by λ_max(R)): use \
                 paper:0 or another trigger rule"
                    .into(),
            ));
        }
        let (critic, actor) = weights
            .networks()
            .ok_or_else(|| AgentError::Weights("ragged weight rows".into()))?;
        let inv_scale = match &config.input_scale {
            None => vec![1.0; m + n],
            Some(s) if s.len() == m + n => s.iter().map(|v| 1.0 / v).collect(),
            Some(s) => {
                return Err(AgentError::Config(format!(
                    "input_scale has {} values, the plant needs {} (state, then control)",
                    s.len(),
                    m + n
                )))
            }
        };
        // L_a of eq. 25 is the Lipschitz constant of x ↦ φ(τ_a (x ⊘ s)) in the plant's units:
        // ½σ_max(τ_a S⁻¹), which is ½σ_max(τ_a) without an input scale.
        let lipschitz = match &config.input_scale {
            None => actor_lipschitz(&actor.input),
            Some(_) => {
                let mut gram = vec![0.0; m * m];
                0.5 * spectral_norm_in(actor.input.as_slice(), m, &inv_scale[..m], &mut gram)
            }
        };
        let trigger = config.trigger.build(&Setup {
            lambda_min_q: lq,
            lambda_max_r: lr,
            lipschitz_a: lipschitz,
            dead_band: config.dead_band,
        });
        let actor_norm_sq = norm_sq(actor.output.as_slice());
        let critic_norm_sq = norm_sq(&critic.output);
        Ok(Self {
            critic,
            actor,
            needs_values: trigger.needs_values(),
            time_driven: trigger.time_driven(),
            shape: Shape::new(m, n, nhc, nha, m + n + usize::from(dims.critic_bias)),
            trigger,
            config: config.clone(),
            q: cost.q.clone(),
            r: cost.r.clone(),
            m,
            k: 0,
            total: 0,
            x_event: vec![0.0; m],
            u: vec![0.0; n],
            x_prev: vec![0.0; m],
            u_prev: vec![0.0; n],
            v_prev: None,
            actor_norm_sq,
            critic_norm_sq,
            held_cost: 0.0,
            counters: Counters::default(),
            phi_a: vec![0.0; nha],
            phi_c: vec![0.0; nhc],
            phi_scratch: vec![0.0; nhc],
            grad: vec![0.0; n],
            u_scratch: vec![0.0; n],
            critic_before: vec![0.0; nhc],
            actor_before: vec![0.0; nha * n],
            critic_base: vec![0.0; nhc],
            back: vec![0.0; nhc.max(nha)],
            unscaled: inv_scale.iter().all(|v| *v == 1.0),
            inv_scale,
            xn: vec![0.0; m],
            un: vec![0.0; n],
            x_scratch: vec![0.0; m],
            gram: vec![0.0; m * m],
            slope: vec![1.0; n],
        })
    }

    /// Starts a new trial: the next step is `k = 0` (an event, no update); the weights and the
    /// counters are kept.
    pub fn new_trial(&mut self) {
        self.k = 0;
        self.v_prev = None;
    }

    /// One step at the observed state `x(k)` (`docs/algorithm.md`, one step, 1-3). The control to apply is then
    /// [`Agent::control`].
    ///
    /// # Panics
    ///
    /// If `x` does not have the plant's state dimension.
    #[inline(always)]
    pub fn step(&mut self, x: &[f64]) -> StepInfo {
        // Inlined into the caller's loop: the trigger's test is here, the event's work in
        // `Agent::event`, out of line, so that a step without an event stays short, and where
        // the caller knows the length of x (the runner's loop does) the loops over it unroll.
        let m = x.len();
        assert_eq!(m, self.m, "Agent::step: x has the wrong dimension");
        let k = self.k;
        let mut verdict = if k == 0 || self.time_driven {
            Verdict::ALWAYS
        } else {
            let values = if self.needs_values {
                self.held_values(x)
            } else {
                (0.0, 0.0)
            };
            self.trigger.test(&Situation::new(
                k,
                x,
                &self.x_event[..m],
                self.actor_norm_sq,
                values,
            ))
        };
        if self.total < self.config.time_driven_steps {
            verdict.event = true;
        }
        let mut info = StepInfo {
            event: verdict.event,
            updated: false,
            threshold: verdict.threshold,
            value: None,
        };
        if verdict.event {
            self.event(x, k, &mut info);
        } else {
            // u(k) = u(k-1) is held, and u_prev is already u(k-1).
            self.v_prev = None;
        }
        copy_short(&mut self.x_prev[..m], x);
        self.k += 1;
        self.total += 1;
        info
    }

    /// The work of an event at step `k` (`docs/algorithm.md`, one step, 2-3): the actor's
    /// control, the critic's value, the update when `k > 0`. The registered plants' default
    /// networks run it with their [`Shape`] as constants, so that its loops have fixed lengths
    /// and unroll; any other shape runs the same code with variable ones.
    #[inline(never)]
    fn event(&mut self, x: &[f64], k: usize, info: &mut StepInfo) {
        #[cfg(test)]
        if tests::VARIABLE_SHAPE.with(std::cell::Cell::get) {
            let shape = std::hint::black_box(self.shape);
            return self.event_in(x, k, info, shape);
        }
        match self.shape {
            Shape::LINEAR => self.event_in(x, k, info, Shape::LINEAR),
            Shape::CARTPOLE => self.event_in(x, k, info, Shape::CARTPOLE),
            Shape::DOUBLE_CARTPOLE => self.event_in(x, k, info, Shape::DOUBLE_CARTPOLE),
            shape => self.event_in(x, k, info, shape),
        }
    }

    /// [`Agent::event`] for the networks' shape `sh`.
    #[inline(always)]
    fn event_in(&mut self, x: &[f64], k: usize, info: &mut StepInfo, sh: Shape) {
        let Shape {
            m,
            n,
            nhc,
            nha,
            cols,
        } = sh;
        let x = &x[..m];
        let bipolar = self.config.bipolar_output;
        self.counters.events += 1;
        copy_short(&mut self.x_event[..m], x);
        // u(k) = ω_a(k)ᵀ φ_a(x(k)), with the weights before this step's update; the
        // networks see [x; u] divided by the input scale.
        let (inv_x, inv_u) = self.inv_scale[..m + n].split_at(m);
        scale_or_copy(x, inv_x, &mut self.xn[..m], self.unscaled);
        self.actor.hidden(&self.xn[..m], &mut self.phi_a[..nha]);
        act(&self.actor, bipolar, &self.phi_a[..nha], &mut self.u[..n]);
        scale_or_copy(&self.u[..n], inv_u, &mut self.un[..n], self.unscaled);
        self.critic
            .hidden_in(&self.xn[..m], &self.un[..n], &mut self.phi_c[..nhc], cols);
        let v = self.critic.value_of(&self.phi_c[..nhc]);
        info.value = Some(v);
        if k > 0 {
            self.update(v, sh);
            info.updated = true;
            if self.config.critic_first {
                // Si & Wang: the control applied is the trained actor's.
                if self.config.learn_input_weights {
                    self.actor.hidden(&self.xn[..m], &mut self.phi_a[..nha]);
                }
                act(&self.actor, bipolar, &self.phi_a[..nha], &mut self.u[..n]);
            }
        }
        // Critic first, V(k-1) is recomputed at the next step with the critic as it is then.
        self.v_prev = (!self.config.critic_first).then_some(v);
        copy_short(&mut self.u_prev[..n], &self.u[..n]);
        self.held_cost = quad_form(&self.r[..n * n], &self.u[..n]);
    }

    /// `V̂(x(k), u(δ))` and `V̂(x(δ), u(δ))` with the current critic, for the value trigger;
    /// uses the scratch of the update, which has not run yet at this step.
    fn held_values(&mut self, x: &[f64]) -> (f64, f64) {
        let (inv_x, inv_u) = self.inv_scale.split_at(self.m);
        scale_into(&self.u, inv_u, &mut self.u_scratch);
        scale_into(x, inv_x, &mut self.x_scratch);
        self.critic
            .hidden(&self.x_scratch, &self.u_scratch, &mut self.phi_scratch);
        let now = self.critic.value_of(&self.phi_scratch);
        scale_into(&self.x_event, inv_x, &mut self.x_scratch);
        self.critic
            .hidden(&self.x_scratch, &self.u_scratch, &mut self.phi_scratch);
        (now, self.critic.value_of(&self.phi_scratch))
    }

    /// The weight update of an event step `k > 0` (eqs. 14, 17, 18), with the scaled inputs
    /// `x(k)`, `u(k)` and `φ_a(k)`, `φ_c(k)` in scratch and `v = V(k)`, for the networks'
    /// shape `sh`.
    #[inline(always)]
    fn update(&mut self, v: f64, sh: Shape) {
        let Shape {
            m,
            n,
            nhc,
            nha,
            cols,
        } = sh;
        let l_c = self.config.rate_schedule.rate(self.config.l_c, self.k);
        let l_a = self.config.rate_schedule.rate(self.config.l_a, self.k);
        // V(k-1) with ω_c(k-1): cached if k-1 was an event; otherwise ω_c(k-1) = ω_c(k).
        let v_prev = match self.v_prev {
            Some(v) => v,
            None => {
                let (inv_x, inv_u) = self.inv_scale[..m + n].split_at(m);
                scale_into(&self.x_prev[..m], inv_x, &mut self.x_scratch[..m]);
                scale_into(&self.u_prev[..n], inv_u, &mut self.u_scratch[..n]);
                self.critic.hidden_in(
                    &self.x_scratch[..m],
                    &self.u_scratch[..n],
                    &mut self.phi_scratch[..nhc],
                    cols,
                );
                self.critic.value_of(&self.phi_scratch[..nhc])
            }
        };
        let r_prev = quad_form(&self.q[..m * m], &self.x_prev[..m]) + self.held_cost;

        // Eq. 26, checked at every update and counted.
        if l_c * norm_sq(&self.phi_c[..nhc]) >= 1.0 || l_a * norm_sq(&self.phi_a[..nha]) >= 1.0 {
            self.counters.lr_violations += 1;
        }

        copy_short(&mut self.critic_before[..nhc], &self.critic.output[..nhc]);
        copy_short(
            &mut self.actor_before[..nha * n],
            &self.actor.output.as_slice()[..nha * n],
        );

        if self.config.critic_first {
            // Si & Wang: the critic first; the actor then trains against the trained critic,
            // from φ_c, V and ∂V/∂u re-evaluated with it.
            self.train_critic(v, v_prev, r_prev, l_c, sh);
            self.guard_critic(nhc);
            if self.config.learn_input_weights {
                self.critic
                    .hidden_in(&self.xn[..m], &self.un[..n], &mut self.phi_c[..nhc], cols);
            }
            let v_trained = self.critic.value_of(&self.phi_c[..nhc]);
            self.train_actor_any(v_trained, l_a, sh);
        } else {
            // Actor first: eq. 17 uses ω_c(k) from before the critic update, so the actor
            // cycles all train against the critic as it was at the start of the step.
            self.train_actor_any(v, l_a, sh);
            self.train_critic(v, v_prev, r_prev, l_c, sh);
            self.guard_critic(nhc);
        }

        let dc = dist_sq(&self.critic.output[..nhc], &self.critic_before[..nhc]);
        let da = dist_sq(
            &self.actor.output.as_slice()[..nha * n],
            &self.actor_before[..nha * n],
        );
        self.counters.weight_variation += dc + da;
        self.counters.updates += 1;
        self.actor_norm_sq = norm_sq(&self.actor.output.as_slice()[..nha * n]);
        self.critic_norm_sq = norm_sq(&self.critic.output[..nhc]);
        if self.config.learn_input_weights {
            // L_a of eq. 25 follows τ_a: the next step's threshold uses τ_a as it is now.
            self.refresh_lipschitz();
        }
    }

    /// Recomputes the trigger's `L_a = ½σ_max(τ_a S⁻¹)` from `τ_a` as it is now, if the rule
    /// uses it (allocation-free).
    #[inline]
    fn refresh_lipschitz(&mut self) {
        if self.trigger.uses_lipschitz() {
            let m = self.m;
            let sigma = spectral_norm_in(
                self.actor.input.as_slice(),
                m,
                &self.inv_scale[..m],
                &mut self.gram,
            );
            self.trigger.set_lipschitz(0.5 * sigma);
        }
    }

    /// The actor's cycles: [`Agent::train_actor_single`] for one control, the general
    /// [`Agent::train_actor`] otherwise (the same bits for one control).
    #[inline(always)]
    fn train_actor_any(&mut self, v: f64, l_a: f64, sh: Shape) {
        #[cfg(test)]
        let general = tests::GENERAL_ACTOR.with(std::cell::Cell::get);
        #[cfg(not(test))]
        let general = false;
        if sh.n == 1 && !general {
            self.train_actor_single(v, l_a, sh);
        } else {
            self.train_actor(v, l_a);
        }
    }

    /// [`Agent::train_actor`] for a single control (`n = 1`, every plant of the suite): the
    /// same operations in the same order, so the same bits, with the one-element gradient
    /// and control held in scalars instead of slices (a dot product of one element is its
    /// product: `Sum` starts from −0). Most of a physics-protocol step is these cycles.
    #[inline(always)]
    fn train_actor_single(&mut self, v: f64, l_a: f64, sh: Shape) {
        let Shape {
            m, nhc, nha, cols, ..
        } = sh;
        let learn = self.config.learn_input_weights;
        let bipolar = self.config.bipolar_output;
        let inv_u = self.inv_scale[m];
        let bias = cols > m + 1;
        let xn = &self.xn[..m];
        // ∂V̂/∂u = Σ_l ω_c[l] ½(1 − φ_c[l]²) τ_c[l, m], summed from 0 (value_gradient_u).
        #[inline(always)]
        fn gradient(critic: &Critic, phi: &[f64], m: usize, cols: usize) -> f64 {
            let nhc = phi.len();
            let rows = critic.input.as_slice()[..nhc * cols].chunks_exact(cols);
            let mut g = 0.0;
            for ((h, row), w) in phi.iter().zip(rows).zip(&critic.output[..nhc]) {
                let w = w * 0.5 * (1.0 - h * h);
                g += w * row[m];
            }
            g
        }
        let mut v_a = v;
        let mut g = gradient(&self.critic, &self.phi_c[..nhc], m, cols) * inv_u;
        let mut slope = 0.0;
        if bipolar {
            slope = 0.5 * (1.0 - self.u[0] * self.u[0]);
            g *= slope;
        }
        let base = &mut self.critic_base[..nhc];
        if self.config.actor_cycles > 1 {
            self.critic.state_part_in(xn, base, cols);
        }
        let phi_a = &mut self.phi_a[..nha];
        let phi = &mut self.phi_scratch[..nhc];
        let back = &mut self.back[..nha];
        for cycle in 0..self.config.actor_cycles {
            if cycle > 0 {
                if learn {
                    self.actor.hidden(xn, phi_a);
                }
                // u = ω_aᵀ φ_a from 0 (control_of), through the bipolar output.
                let mut u = 0.0;
                for (w, h) in self.actor.output.as_slice()[..nha].iter().zip(phi_a.iter()) {
                    u += w * h;
                }
                if bipolar {
                    u = bipolar_sigmoid(u);
                    slope = 0.5 * (1.0 - u * u);
                }
                u *= inv_u;
                // φ_c at [x; u] from the state's share (hidden_from).
                let rows = self.critic.input.as_slice()[..nhc * cols].chunks_exact(cols);
                for ((h, row), b) in phi.iter_mut().zip(rows).zip(base.iter()) {
                    let mut s = b + row[m] * u;
                    if bias {
                        s += row[m + 1];
                    }
                    *h = s;
                }
                bipolar_sigmoid_in_place(phi);
                v_a = self.critic.value_of(phi);
                g = gradient(&self.critic, phi, m, cols) * inv_u;
                if bipolar {
                    g *= slope;
                }
            }
            if 0.5 * v_a * v_a < self.config.actor_tolerance {
                break;
            }
            self.counters.actor_cycles += 1;
            let omega = &mut self.actor.output.as_mut_slice()[..nha];
            if learn {
                // τ_a ← τ_a − l_a V ((ω_a ∂V/∂u) ⊙ ½(1 − φ_a²)) xᵀ, with this cycle's ω_a.
                for ((b, w), &h) in back.iter_mut().zip(omega.iter()).zip(phi_a.iter()) {
                    *b = l_a * v_a * (w * g) * 0.5 * (1.0 - h * h);
                }
                descend_actor_input(&mut self.actor.input, back, xn);
            }
            // ω_a ← ω_a − l_a φ_a (ω_cᵀ C) V   (eq. 17)
            for (w, &h) in omega.iter_mut().zip(phi_a.iter()) {
                let s = l_a * h * v_a;
                *w -= s * g;
            }
        }
    }

    /// The actor's cycles (eq. 17, and τ_a with learned input weights) from `V = v` with the
    /// scaled `x(k)`, `u(k)`, `φ_a`, `φ_c` in scratch.
    fn train_actor(&mut self, v: f64, l_a: f64) {
        let m = self.m;
        let learn = self.config.learn_input_weights;
        let bipolar = self.config.bipolar_output;
        let mut v_a = v;
        let inv_u = &self.inv_scale[m..];
        // ∂V/∂u in the plant's units: the critic sees u / scale.
        self.critic.value_gradient_u(&self.phi_c, m, &mut self.grad);
        scale_in_place(&mut self.grad, inv_u);
        if bipolar {
            // ∂V/∂(ω_aᵀφ_a) = ∂V/∂u ⊙ ½(1 - u²)
            output_slope(&self.u, &mut self.slope);
            scale_in_place(&mut self.grad, &self.slope);
        }
        if self.config.actor_cycles > 1 {
            self.critic.state_part(&self.xn, &mut self.critic_base);
        }
        for cycle in 0..self.config.actor_cycles {
            if cycle > 0 {
                // Re-evaluate u, φ_c, V and ∂V/∂u with the actor's new weights (x is fixed).
                if learn {
                    self.actor.hidden(&self.xn, &mut self.phi_a);
                }
                act(&self.actor, bipolar, &self.phi_a, &mut self.u_scratch);
                if bipolar {
                    output_slope(&self.u_scratch, &mut self.slope);
                }
                scale_in_place(&mut self.u_scratch, inv_u);
                self.critic.hidden_from(
                    &self.critic_base,
                    m,
                    &self.u_scratch,
                    &mut self.phi_scratch,
                );
                v_a = self.critic.value_of(&self.phi_scratch);
                self.critic
                    .value_gradient_u(&self.phi_scratch, m, &mut self.grad);
                scale_in_place(&mut self.grad, inv_u);
                if bipolar {
                    scale_in_place(&mut self.grad, &self.slope);
                }
            }
            if 0.5 * v_a * v_a < self.config.actor_tolerance {
                break;
            }
            self.counters.actor_cycles += 1;
            let n = self.grad.len();
            if learn {
                // τ_a ← τ_a - l_a V ((ω_a ∂V/∂u) ⊙ ½(1 - φ_a²)) xᵀ   (learned input weights), with the
                // ω_a of this cycle, before its own update below.
                let rows = self.actor.output.as_slice().chunks_exact(n);
                for ((b, row), &h) in self.back.iter_mut().zip(rows).zip(&self.phi_a) {
                    *b = l_a * v_a * dot(row, &self.grad) * 0.5 * (1.0 - h * h);
                }
                let nha = self.phi_a.len();
                descend_actor_input(&mut self.actor.input, &self.back[..nha], &self.xn);
            }
            // ω_a ← ω_a - l_a φ_a (ω_cᵀ C) V   (eq. 17)
            let rows = self.actor.output.as_mut_slice().chunks_exact_mut(n);
            for (row, &h) in rows.zip(&self.phi_a) {
                let s = l_a * h * v_a;
                for (w, g) in row.iter_mut().zip(&self.grad) {
                    *w -= s * g;
                }
            }
        }
    }

    /// The critic's cycles (eq. 14, and τ_c with learned input weights) from `V(k) = v`.
    #[inline(always)]
    fn train_critic(&mut self, v: f64, v_prev: f64, r_prev: f64, l_c: f64, sh: Shape) {
        // Critic: e_c = α V(k) + r(k-1) - V(k-1); ω_c ← ω_c - l_c φ_c e_c   (eq. 14)
        let Shape {
            m, n, nhc, cols, ..
        } = sh;
        let learn = self.config.learn_input_weights;
        let (xn, un, phi_c) = (&self.xn[..m], &self.un[..n], &mut self.phi_c[..nhc]);
        let mut v_c = v;
        for cycle in 0..self.config.critic_cycles {
            if cycle > 0 {
                if learn {
                    self.critic.hidden_in(xn, un, phi_c, cols);
                }
                v_c = self.critic.value_of(phi_c);
            }
            let e_c = self.config.alpha * v_c + r_prev - v_prev;
            if 0.5 * e_c * e_c < self.config.critic_tolerance {
                break;
            }
            self.counters.critic_cycles += 1;
            if learn {
                // τ_c ← τ_c - l_c e_c (ω_c ⊙ ½(1 - φ_c²)) zᵀ, z = [x; u(k)]   (learned input weights)
                descend_critic_input(&mut self.critic, phi_c, xn, un, l_c * e_c, cols);
            }
            for (w, h) in self.critic.output[..nhc].iter_mut().zip(phi_c.iter()) {
                *w -= l_c * h * e_c;
            }
        }
    }

    /// Si & Wang's guard: when the largest `|ω_c|` exceeds [`AgentConfig::critic_rescale`],
    /// `ω_c` is divided by it.
    #[inline(always)]
    fn guard_critic(&mut self, nhc: usize) {
        let limit = self.config.critic_rescale;
        if limit > 0.0 {
            rescale(&mut self.critic.output[..nhc], limit);
        }
    }

    /// Ends a trial in failure (beyond the paper, which has no failure): the last step's
    /// state-action `(x(k), u(k))` led to a failed state, which has no future cost. The
    /// critic's TD error is then `e_c = r(k) + penalty - V(k)` with a terminal value 0, and
    /// since the terminal value is not a network output the critic descends `½ e_c²` through
    /// `V(k)`: `ω_c ← ω_c + l_c φ_c(k) e_c`. The actor does not learn (there is no control at
    /// a failed state). Counts as an update, not an event. Call [`Agent::new_trial`] next.
    pub fn fail(&mut self, penalty: f64) -> StepInfo {
        let l_c = self.config.rate_schedule.rate(self.config.l_c, self.k);
        let (inv_x, inv_u) = self.inv_scale.split_at(self.m);
        scale_into(&self.x_prev, inv_x, &mut self.xn);
        scale_into(&self.u_prev, inv_u, &mut self.un);
        self.critic
            .hidden(&self.xn, &self.un, &mut self.phi_scratch);
        let v = self.critic.value_of(&self.phi_scratch);
        let r = quad_form(&self.q, &self.x_prev) + self.held_cost;
        let e_c = r + penalty - v;
        if l_c * norm_sq(&self.phi_scratch) >= 1.0 {
            self.counters.lr_violations += 1;
        }
        if self.config.learn_input_weights {
            // The same descent through V(k) for τ_c (learned input weights), with ω_c before its update.
            let cols = self.shape.cols;
            descend_critic_input(
                &mut self.critic,
                &self.phi_scratch,
                &self.xn,
                &self.un,
                -l_c * e_c,
                cols,
            );
        }
        let mut change = 0.0;
        for (w, h) in self.critic.output.iter_mut().zip(&self.phi_scratch) {
            let d = l_c * h * e_c;
            *w += d;
            change += d * d;
        }
        self.guard_critic(self.shape.nhc);
        self.critic_norm_sq = norm_sq(&self.critic.output);
        self.counters.weight_variation += change;
        self.counters.updates += 1;
        StepInfo {
            event: false,
            updated: true,
            threshold: 0.0,
            value: Some(v),
        }
    }

    /// What the plant receives for the control `u(k)`: `u(k)` itself, or `±bang_bang` by the
    /// sign of each component ([`AgentConfig::bang_bang`]).
    #[inline]
    pub fn command(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.u);
        self.actuate(out);
    }

    /// Whether [`Agent::actuate`] leaves every action as it is (no bang-bang actuator): the
    /// plant can then take the agent's control directly.
    pub fn actuates_as_is(&self) -> bool {
        self.config.bang_bang <= 0.0
    }

    /// Maps an action `u` to the plant's input in place, as [`Agent::command`] maps the
    /// agent's own (`±B` by sign with a bang-bang actuator, else unchanged): for an action
    /// that noise has perturbed on its way to the actuator.
    pub fn actuate(&self, u: &mut [f64]) {
        if self.actuates_as_is() {
            return;
        }
        let b = self.config.bang_bang;
        for o in u.iter_mut() {
            *o = if *o >= 0.0 { b } else { -b };
        }
    }

    /// Replaces every weight with `weights` (Si & Wang's re-draw), keeping the counters; the
    /// next step starts a trial. Allocates (it happens between trials).
    pub fn set_weights(&mut self, weights: &Weights) -> Result<(), AgentError> {
        let dims = weights
            .check(self.m, self.u.len())
            .map_err(AgentError::Weights)?;
        if dims.critic_hidden != self.critic.hidden_units()
            || dims.actor_hidden != self.actor.hidden_units()
            || dims.critic_bias != self.config.critic_bias
        {
            return Err(AgentError::Weights(
                "new weights must have the shapes of the old".into(),
            ));
        }
        let (critic, actor) = weights
            .networks()
            .ok_or_else(|| AgentError::Weights("ragged weight rows".into()))?;
        self.critic = critic;
        self.actor = actor;
        self.actor_norm_sq = norm_sq(self.actor.output.as_slice());
        self.critic_norm_sq = norm_sq(&self.critic.output);
        self.refresh_lipschitz();
        self.new_trial();
        Ok(())
    }

    /// Draws every weight afresh, uniform in `[-range, range]` (0 when `range` is 0), in
    /// place and in the order of [`Weights::random`] (`τ_c`, `ω_c`, `τ_a`, `ω_a`, each row by
    /// row), then starts a new trial as [`Agent::set_weights`] does. Allocation-free: the
    /// runner's re-draw after repeated quick failures calls it inside the step loop.
    pub fn redraw_weights<R: rand::Rng + ?Sized>(&mut self, rng: &mut R, range: f64) {
        let slices: [&mut [f64]; 4] = [
            self.critic.input.as_mut_slice(),
            &mut self.critic.output,
            self.actor.input.as_mut_slice(),
            self.actor.output.as_mut_slice(),
        ];
        for slice in slices {
            for w in slice.iter_mut() {
                *w = if range > 0.0 {
                    rng.random_range(-range..=range)
                } else {
                    0.0
                };
            }
        }
        self.actor_norm_sq = norm_sq(self.actor.output.as_slice());
        self.critic_norm_sq = norm_sq(&self.critic.output);
        self.refresh_lipschitz();
        self.new_trial();
    }

    /// The control `u(k)` of the last step (held between events).
    pub fn control(&self) -> &[f64] {
        &self.u
    }

    /// The running counts.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// `η` of eq. 39: the accumulated squared weight change over `N_hc + N_ha`.
    pub fn eta(&self) -> f64 {
        self.counters.weight_variation
            / (self.critic.hidden_units() + self.actor.hidden_units()) as f64
    }

    /// The critic.
    pub fn critic(&self) -> &Critic {
        &self.critic
    }

    /// The actor.
    pub fn actor(&self) -> &Actor {
        &self.actor
    }

    /// The trigger rule.
    pub fn trigger(&self) -> &dyn Rule {
        self.trigger.as_ref()
    }

    /// All weights as they are now.
    pub fn weights(&self) -> Weights {
        Weights::of(&self.critic, &self.actor)
    }

    /// `‖ω_c‖²` and `‖ω_a‖_F²` as they are now.
    #[inline]
    pub fn output_norms_sq(&self) -> (f64, f64) {
        (self.critic_norm_sq, self.actor_norm_sq)
    }

    /// The largest squared norm of a learned weight array: `‖ω_c‖²`, `‖ω_a‖_F²`, and with
    /// learned input weights `‖τ_c‖_F²`, `‖τ_a‖_F²` (NaN if one is NaN).
    #[inline]
    pub fn learned_norm_sq(&self) -> f64 {
        let (c, a) = self.output_norms_sq();
        let mut largest = if c.is_nan() || a.is_nan() {
            f64::NAN
        } else {
            c.max(a)
        };
        if self.config.learn_input_weights {
            for t in [
                norm_sq(self.critic.input.as_slice()),
                norm_sq(self.actor.input.as_slice()),
            ] {
                largest = if t.is_nan() { f64::NAN } else { largest.max(t) };
            }
        }
        largest
    }

    /// The cost `r = xᵀ Q x + uᵀ R u` (eq. 7).
    #[inline]
    pub fn cost(&self, x: &[f64], u: &[f64]) -> f64 {
        quad_form(&self.q, x) + quad_form(&self.r, u)
    }

    /// The cost `r(k) = xᵀ Q x + u(k)ᵀ R u(k)` of the state `x` under the control the agent
    /// holds ([`Agent::control`]): the same bits as [`Agent::cost`], with `u(k)ᵀ R u(k)`
    /// computed once per event instead of once per step.
    #[inline]
    pub fn cost_held(&self, x: &[f64]) -> f64 {
        quad_form(&self.q, x) + self.held_cost
    }

    /// `V̂(x, u)` with the critic's current weights. Allocates: for traces and tests, not the loop.
    pub fn critic_value(&self, x: &[f64], u: &[f64]) -> f64 {
        let (inv_x, inv_u) = self.inv_scale.split_at(self.m);
        let (mut xn, mut un) = (vec![0.0; x.len()], vec![0.0; u.len()]);
        scale_into(x, inv_x, &mut xn);
        scale_into(u, inv_u, &mut un);
        let mut h = vec![0.0; self.critic.hidden_units()];
        self.critic.hidden(&xn, &un, &mut h);
        dot(&self.critic.output, &h)
    }
}

/// `τ_a ← τ_a − b xᵀ`: row `l` of the actor's input weights descends by `back[l] · x`.
#[inline(always)]
fn descend_actor_input(tau_a: &mut Mat, back: &[f64], x: &[f64]) {
    let rows = tau_a.as_mut_slice()[..back.len() * x.len()].chunks_exact_mut(x.len());
    for (row, &b) in rows.zip(back) {
        for (t, xj) in row.iter_mut().zip(x) {
            *t -= b * xj;
        }
    }
}

/// `τ_c ← τ_c - s (ω_c ⊙ ½(1 - φ_c²)) zᵀ` with `z = [x; u]` (and a trailing 1 with a bias
/// input), `φ_c` the hidden layer at `z` and `ω_c` as it is before its own update: the input
/// weights' share of a critic step of size `s = l_c e_c` (`docs/algorithm.md`, learned input weights).
#[inline(always)]
fn descend_critic_input(
    critic: &mut Critic,
    phi_c: &[f64],
    x: &[f64],
    u: &[f64],
    s: f64,
    cols: usize,
) {
    debug_assert_eq!(cols, critic.input.cols());
    let (m, n, rows) = (x.len(), u.len(), phi_c.len());
    let input = critic.input.as_mut_slice()[..rows * cols].chunks_exact_mut(cols);
    for ((row, &w), &h) in input.zip(&critic.output[..rows]).zip(phi_c) {
        let b = s * w * 0.5 * (1.0 - h * h);
        let (row_x, rest) = row.split_at_mut(m);
        for (t, xj) in row_x.iter_mut().zip(x) {
            *t -= b * xj;
        }
        for (t, uj) in rest[..n].iter_mut().zip(u) {
            *t -= b * uj;
        }
        if cols > m + n {
            rest[n] -= b;
        }
    }
}

/// Divides `w` by its largest magnitude when that exceeds `limit`.
#[inline(always)]
fn rescale(w: &mut [f64], limit: f64) {
    let largest = w.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    if largest > limit {
        for v in w {
            *v /= largest;
        }
    }
}

/// `dst = src ⊙ inv` (the networks' view of a state or a control).
#[inline(always)]
fn scale_into(src: &[f64], inv: &[f64], dst: &mut [f64]) {
    for ((d, s), i) in dst.iter_mut().zip(src).zip(inv) {
        *d = s * i;
    }
}

/// [`scale_into`], or a copy when every `inv` is 1 (`unscaled`, known to the caller): a
/// division by 1 is the number itself, and the copy is one multiplication less on an event's
/// path from `x(k)` to `V(k)`.
#[inline(always)]
fn scale_or_copy(src: &[f64], inv: &[f64], dst: &mut [f64], unscaled: bool) {
    if unscaled {
        copy_short(dst, src);
    } else {
        scale_into(src, inv, dst);
    }
}

/// `v = v ⊙ inv`.
#[inline]
fn scale_in_place(v: &mut [f64], inv: &[f64]) {
    for (x, i) in v.iter_mut().zip(inv) {
        *x *= i;
    }
}

/// `u = ω_aᵀ φ_a`, through the bipolar sigmoid when `bipolar`.
#[inline(always)]
fn act(actor: &Actor, bipolar: bool, phi_a: &[f64], u: &mut [f64]) {
    actor.control_of(phi_a, u);
    if bipolar {
        for v in u.iter_mut() {
            *v = bipolar_sigmoid(*v);
        }
    }
}

/// The bipolar output's slope `½(1 - u²)` at each output `u`.
#[inline]
fn output_slope(u: &[f64], slope: &mut [f64]) {
    for (d, v) in slope.iter_mut().zip(u) {
        *d = 0.5 * (1.0 - v * v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithm::networks::Dims;
    use rand::rngs::Xoshiro256PlusPlus;
    use rand::SeedableRng;

    thread_local! {
        /// Makes this thread's agents train the actor by the general path (for one control
        /// too), so that the single-control path can be compared with it.
        pub(super) static GENERAL_ACTOR: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
        /// Makes this thread's agents run an event with their shape as a run-time value even
        /// where [`Agent::event`] has it as a constant, so that the two can be compared.
        pub(super) static VARIABLE_SHAPE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    }

    #[test]
    fn fixed_shapes_give_the_bits_of_variable_ones() {
        // An event of a registered shape runs with its sizes as compile-time constants (loops
        // unrolled, bounds checks folded); it must be the same arithmetic in the same order as
        // with the sizes read at run time. For each fixed shape and every combination of the
        // options that change the event's path, 60 steps of a seeded random walk under eq. 25
        // (so events and non-events both occur) give the same controls, weights, counters and
        // thresholds to the bit.
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
        for shape in [Shape::LINEAR, Shape::CARTPOLE, Shape::DOUBLE_CARTPOLE] {
            let Shape { m, n, nhc, nha, .. } = shape;
            let mut q = vec![0.0; m * m];
            for i in 0..m {
                q[i * m + i] = 1.0 + i as f64;
            }
            let cost = Cost { q, r: vec![0.1] };
            for case in 0..16u32 {
                let bit = |i: u32| case & (1 << i) != 0;
                let config = AgentConfig {
                    trigger: crate::algorithm::trigger::TriggerSpec::paper(0.01),
                    critic_hidden: nhc,
                    actor_hidden: nha,
                    learn_input_weights: bit(0),
                    bipolar_output: bit(1),
                    critic_first: bit(2),
                    critic_cycles: if bit(3) { 50 } else { 1 },
                    actor_cycles: if bit(3) { 100 } else { 1 },
                    critic_tolerance: 0.05,
                    actor_tolerance: 0.005,
                    critic_rescale: 1.5,
                    input_scale: Some((1..=m + n).map(|i| 0.5 * i as f64).collect()),
                    l_c: 0.05,
                    l_a: 0.3,
                    alpha: 0.95,
                    ..AgentConfig::default()
                };
                let dims = Dims {
                    m,
                    n,
                    critic_hidden: nhc,
                    actor_hidden: nha,
                    critic_bias: false,
                };
                let w = Weights::random(&mut rng, dims, 0.6);
                let mut fixed = Agent::new(&config, &cost, &w, m, n).unwrap();
                assert_eq!(fixed.shape, shape);
                let mut variable = fixed.clone();
                let (mut events, mut updates) = (0, 0);
                // A random walk: the state drifts, so eq. 25 fires now and then.
                let mut x: Vec<f64> = (0..m).map(|_| rng.random_range(-0.3..0.3)).collect();
                for k in 0..60 {
                    for v in x.iter_mut() {
                        *v += rng.random_range(-0.03..0.03);
                    }
                    let a = fixed.step(&x);
                    VARIABLE_SHAPE.with(|v| v.set(true));
                    let b = variable.step(&x);
                    VARIABLE_SHAPE.with(|v| v.set(false));
                    events += usize::from(a.event);
                    updates += usize::from(a.updated);
                    let bits = |a: &Agent, i: &StepInfo| {
                        let w = a.weights();
                        let mut v: Vec<u64> = a.control().iter().map(|u| u.to_bits()).collect();
                        for m in [&w.critic_input, &w.actor_input, &w.actor_output] {
                            v.extend(m.iter().flatten().map(|x| x.to_bits()));
                        }
                        v.extend(w.critic_output.iter().map(|x| x.to_bits()));
                        let c = a.counters();
                        v.extend([c.events, c.updates, c.lr_violations]);
                        v.extend([c.critic_cycles, c.actor_cycles]);
                        v.extend([c.weight_variation.to_bits(), i.threshold.to_bits()]);
                        v.push(i.value.map_or(1, f64::to_bits));
                        v
                    };
                    assert_eq!(
                        bits(&fixed, &a),
                        bits(&variable, &b),
                        "{shape:?}, case {case:04b}, step {k}"
                    );
                }
                assert!(
                    events > 1 && updates > 0 && events < 60,
                    "{shape:?}, case {case:04b}: {events} events"
                );
            }
        }
    }

    #[test]
    fn cycles_are_counted_as_they_run() {
        // An update runs up to N_c critic and N_a actor cycles and stops early once the error
        // falls below its tolerance: with tolerances of 0 every cycle runs (½e² < 0 never
        // holds), with huge ones none does; for one control and for two (the general actor).
        for n in [1, 2] {
            for (tolerance, per_update) in [(0.0, (3, 5)), (1e300, (0, 0))] {
                let config = AgentConfig {
                    critic_cycles: 3,
                    actor_cycles: 5,
                    critic_tolerance: tolerance,
                    actor_tolerance: tolerance,
                    learn_input_weights: true,
                    ..AgentConfig::default()
                };
                let dims = Dims {
                    m: 2,
                    n,
                    critic_hidden: 6,
                    actor_hidden: 6,
                    critic_bias: false,
                };
                let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
                let w = Weights::random(&mut rng, dims, 0.4);
                let cost = Cost::diagonal(&[1.0, 1.0], &vec![0.1; n]);
                let mut a = Agent::new(&config, &cost, &w, 2, n).unwrap();
                for k in 0..10 {
                    a.step(&[0.3 * (k as f64).sin(), -0.2]);
                }
                let c = a.counters();
                assert_eq!(c.updates, 9, "n = {n}");
                assert_eq!(
                    (c.critic_cycles, c.actor_cycles),
                    (9 * per_update.0, 9 * per_update.1),
                    "n = {n}, tolerance {tolerance:e}"
                );
            }
        }
    }

    #[test]
    fn the_norms_it_holds_are_those_of_its_weights() {
        // The agent keeps ‖ω_c‖² and ‖ω_a‖_F² instead of recomputing them for the runner's
        // weight check after every update: through updates with the guard's rescaling,
        // failures (which move ω_c alone), new weights and re-draws, the kept numbers are the
        // norms of the weights as they are, to the bit, for a fixed shape and a variable one.
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(17);
        for (m, nh) in [(4, 12), (3, 5)] {
            let config = AgentConfig {
                critic_hidden: nh,
                actor_hidden: nh,
                learn_input_weights: true,
                critic_cycles: 20,
                actor_cycles: 20,
                critic_rescale: 1.5,
                l_c: 0.3,
                l_a: 0.3,
                ..AgentConfig::default()
            };
            let cost = Cost::diagonal(&vec![1.0; m], &[0.1]);
            let dims = Dims {
                m,
                n: 1,
                critic_hidden: nh,
                actor_hidden: nh,
                critic_bias: false,
            };
            let w = Weights::random(&mut rng, dims, 0.6);
            let mut a = Agent::new(&config, &cost, &w, m, 1).unwrap();
            let held = |a: &Agent, when: &str| {
                let want = (
                    norm_sq(&a.critic().output),
                    norm_sq(a.actor().output.as_slice()),
                );
                let got = a.output_norms_sq();
                assert_eq!(
                    (got.0.to_bits(), got.1.to_bits()),
                    (want.0.to_bits(), want.1.to_bits()),
                    "m = {m}: {when}"
                );
                let tau =
                    norm_sq(a.critic().input.as_slice()).max(norm_sq(a.actor().input.as_slice()));
                assert_eq!(a.learned_norm_sq(), want.0.max(want.1).max(tau), "{when}");
            };
            held(&a, "new");
            for trial in 0..4 {
                for k in 0..30 {
                    let x: Vec<f64> = (0..m).map(|_| rng.random_range(-2.0..2.0)).collect();
                    a.step(&x);
                    held(&a, &format!("trial {trial}, step {k}"));
                }
                a.fail(1.0);
                held(&a, &format!("trial {trial}, failure"));
                a.new_trial();
            }
            a.set_weights(&Weights::random(&mut rng, dims, 0.6))
                .unwrap();
            held(&a, "set_weights");
            a.redraw_weights(&mut rng, 0.6);
            held(&a, "redraw_weights");
        }
    }

    #[test]
    fn single_control_actor_matches_the_general_one() {
        // The single-control actor training is a rewrite of the general one for n = 1 with
        // the same operations in the same order: over every combination of the options that
        // reach it, 40 time-driven steps of seeded states give the same weights and controls
        // to the bit.
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let cost = Cost::diagonal(&[0.25, 0.1, 25.0, 1.0], &[0.001]);
        for case in 0..32u32 {
            let bit = |i: u32| case & (1 << i) != 0;
            let config = AgentConfig {
                critic_hidden: 7,
                actor_hidden: 5,
                critic_bias: bit(0),
                learn_input_weights: bit(1),
                bipolar_output: bit(2),
                critic_first: bit(3),
                critic_cycles: if bit(4) { 50 } else { 1 },
                actor_cycles: if bit(4) { 100 } else { 1 },
                critic_tolerance: 0.05,
                actor_tolerance: 0.005,
                input_scale: Some(vec![2.4, 2.0, 0.21, 2.0, 10.0]),
                l_c: 0.05,
                l_a: 0.3,
                alpha: 0.95,
                ..AgentConfig::default()
            };
            let dims = Dims {
                m: 4,
                n: 1,
                critic_hidden: 7,
                actor_hidden: 5,
                critic_bias: config.critic_bias,
            };
            let w = Weights::random(&mut rng, dims, 0.6);
            let mut single = Agent::new(&config, &cost, &w, 4, 1).unwrap();
            let mut general = single.clone();
            for k in 0..40 {
                let x: Vec<f64> = (0..4).map(|_| rng.random_range(-0.3..0.3)).collect();
                single.step(&x);
                GENERAL_ACTOR.with(|g| g.set(true));
                general.step(&x);
                GENERAL_ACTOR.with(|g| g.set(false));
                let bits = |a: &Agent| {
                    let w = a.weights();
                    let mut v: Vec<u64> = a.control().iter().map(|u| u.to_bits()).collect();
                    for m in [&w.critic_input, &w.actor_input, &w.actor_output] {
                        v.extend(m.iter().flatten().map(|x| x.to_bits()));
                    }
                    v.extend(w.critic_output.iter().map(|x| x.to_bits()));
                    v
                };
                assert_eq!(bits(&single), bits(&general), "case {case:05b}, step {k}");
            }
        }
    }
}
