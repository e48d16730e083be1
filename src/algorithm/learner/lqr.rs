//! `lqr` — the linear-quadratic regulator of the plant's linear model: the known-model
//! yardstick, which never learns. At an event of its trigger rule the control is
//! `u(k) = −K x(k)`, held until the next event (event-triggered LQR; under a time-driven rule,
//! the plain regulator), with `K` from the discrete algebraic Riccati equation of the plant's
//! `A`, `B` and cost `Q`, `R` ([`crate::algorithm::lqr`]).

use super::frame::EventFrame;
use super::held::HeldControl;
use super::{Counters, Learner, LearnerRow, StepInfo};
use crate::algorithm::lqr::Gain;
use crate::algorithm::math::quad_form;
use crate::algorithm::trigger::{Internal, TriggerSpec};
use crate::error::Error;
use edhdp_plants::{Cost, LinearModel};

/// The registry row.
pub const ROW: LearnerRow = LearnerRow {
    name: "lqr",
    doc: "the LQR of the plant's linearisation at the origin (u = −K x from the DARE), held between events; never learns",
    parameters: "none: K comes from the plant's A, B (exact for the linear plant, the analytic \
                 model's Jacobians for the others) and its cost Q, R",
    sources: "Kalman 1960; the DARE by Anderson & Moore, Optimal Control (1990), §2.4",
    provides: &[Internal::Value],
    has_weights: false,
};

/// The regulator in the loop: the gain, the plant's model for its value, and the trigger.
#[derive(Clone, Debug)]
pub struct Lqr {
    /// `K`, `n × m` row by row: `u = −K x`.
    gain: Vec<f64>,
    /// `P`, `m × m`: the cost to go `xᵀ P x` of the regulator on the linear model.
    p: Vec<f64>,
    /// `A`, `m × m`, and `B`, `m × n`, of the linear model (for [`Lqr::q_value`]).
    a: Vec<f64>,
    b: Vec<f64>,
    /// The trigger rule and the trial's memory.
    frame: EventFrame,
    /// `m`, `n`.
    m: usize,
    n: usize,
    /// `u(k)`, held between events, and the cost (eq. 7).
    held: HeldControl,
    /// Scratch for `A x + B u` (length `m`).
    next: Vec<f64>,
    /// Scratch for a copy of `x(δ)` (length `m`).
    x_event: Vec<f64>,
    /// The counts: events only (it never updates).
    counters: Counters,
}

impl Lqr {
    /// The regulator `u = −K x` of `gain` ([`crate::algorithm::lqr::solve_dare`] of `model` and `cost`) on the
    /// linear model `model`, under `trigger` (refused unless [`ROW`] answers it) with the
    /// state rules' dead band `dead_band`.
    pub fn new(
        model: &LinearModel,
        gain: &Gain,
        cost: &Cost,
        trigger: &TriggerSpec,
        dead_band: f64,
    ) -> Result<Self, Error> {
        let (m, n) = (model.m, model.n);
        let (gain, p, a, b) = (&gain.k, &gain.p, &model.a, &model.b);
        let sizes = [
            ("K", gain.len(), n * m),
            ("P", p.len(), m * m),
            ("A", a.len(), m * m),
            ("B", b.len(), m * n),
            ("Q", cost.q.len(), m * m),
            ("R", cost.r.len(), n * n),
        ];
        if let Some((what, got, want)) = sizes.iter().find(|(_, got, want)| got != want) {
            return Err(Error::bad(
                "learner",
                format!("lqr's {what} has {got} entries, the plant needs {want}"),
            ));
        }
        ROW.answers(trigger)?;
        let frame = EventFrame::new(trigger, cost, m, dead_band)?;
        Ok(Self {
            gain: gain.to_vec(),
            p: p.to_vec(),
            a: a.to_vec(),
            b: b.to_vec(),
            frame,
            m,
            n,
            held: HeldControl::new(cost, n, 0.0),
            next: vec![0.0; m],
            x_event: vec![0.0; m],
            counters: Counters::default(),
        })
    }

    /// `K`, `n × m` row by row.
    pub fn gain(&self) -> &[f64] {
        &self.gain
    }

    /// The regulator's state-action value on its linear model,
    /// `Q(x, u) = xᵀ Q x + uᵀ R u + (A x + B u)ᵀ P (A x + B u)`: the cost of `u` now and of the
    /// regulator from the next state on; `control_cost` is `uᵀ R u`. Allocation-free (`next`
    /// is scratch of length `m`).
    fn q_value(&self, x: &[f64], u: &[f64], control_cost: f64, next: &mut [f64]) -> f64 {
        let (m, n) = (self.m, self.n);
        for (i, next) in next.iter_mut().enumerate() {
            let a = &self.a[i * m..(i + 1) * m];
            let b = &self.b[i * n..(i + 1) * n];
            *next = a.iter().zip(x).map(|(a, x)| a * x).sum::<f64>()
                + b.iter().zip(u).map(|(b, u)| b * u).sum::<f64>();
        }
        self.held.state_cost(x) + control_cost + quad_form(&self.p, next)
    }

    /// [`Lqr::q_value`] of `x` under the held control, with the scratch taken out and put back.
    fn held_value(&mut self, x: &[f64]) -> f64 {
        let mut next = std::mem::take(&mut self.next);
        let v = self.q_value(x, self.held.u(), self.held.control_cost(), &mut next);
        self.next = next;
        v
    }
}

impl Learner for Lqr {
    fn step(&mut self, x: &[f64]) -> StepInfo {
        let m = self.m;
        assert_eq!(x.len(), m, "Lqr::step: x has the wrong dimension");
        let values = if self.frame.needs_values() {
            // Both with the control held since the last event.
            let mut x_event = std::mem::take(&mut self.x_event);
            x_event.copy_from_slice(self.frame.x_event());
            let at_event = self.held_value(&x_event);
            self.x_event = x_event;
            (self.held_value(x), at_event)
        } else {
            (0.0, 0.0)
        };
        let verdict = self.frame.step(x, values);
        let mut info = StepInfo::of(verdict);
        if verdict.event {
            let gain = &self.gain;
            self.held.hold_with(|u| {
                for (i, u) in u.iter_mut().enumerate() {
                    let row = &gain[i * m..(i + 1) * m];
                    *u = -row.iter().zip(x).map(|(k, x)| k * x).sum::<f64>();
                }
            });
            self.counters.events += 1;
            info.value = Some(self.held_value(x));
        }
        info
    }

    fn fail(&mut self, _penalty: f64, _x_failed: &[f64]) -> StepInfo {
        StepInfo::failure(false, None)
    }

    fn new_trial(&mut self) {
        self.frame.new_trial();
    }

    super::held::held_control_methods!();

    fn value(&self, x: &[f64], u: &[f64]) -> Option<f64> {
        let mut next = vec![0.0; self.m];
        Some(self.q_value(x, u, self.held.cost_of_control(u), &mut next))
    }
}
