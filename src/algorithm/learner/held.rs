//! [`HeldControl`]: the control a learner other than dHDP's agent holds between its events
//! (the zero-order hold of `docs/algorithm.md`, one step) and what that control costs — its
//! share `uᵀ R u` of `r(k)` (eq. 7), computed once when the control changes rather than at
//! every step — with the actuator that maps it to the plant's input. The agent keeps its own,
//! fused with its update.

use crate::algorithm::math::quad_form;
use crate::algorithm::step::bang_bang;
use edhdp_plants::Cost;

/// The held control `u(k)`, its cost `u(k)ᵀ R u(k)`, the cost's `Q` and `R` (eq. 7), and the
/// actuator.
#[derive(Clone, Debug)]
pub struct HeldControl {
    /// `u(k)`, held between events.
    u: Vec<f64>,
    /// `uᵀ R u` of `u`, refreshed whenever `u` changes.
    control_cost: f64,
    /// `Q`, `m × m` row by row.
    q: Vec<f64>,
    /// `R`, `n × n` row by row.
    r: Vec<f64>,
    /// A bang-bang actuator's magnitude `B` (the plant gets `±B` by the sign of each
    /// component), or 0 or less for none.
    bang_bang: f64,
}

impl HeldControl {
    /// A control of `n` components, 0 until set, under `cost` and the actuator `bang_bang`
    /// ([`crate::algorithm::agent::AgentConfig::bang_bang`]).
    pub fn new(cost: &Cost, n: usize, bang_bang: f64) -> Self {
        Self {
            u: vec![0.0; n],
            control_cost: 0.0,
            q: cost.q.clone(),
            r: cost.r.clone(),
            bang_bang,
        }
    }

    /// `u(k)`.
    #[inline]
    pub fn u(&self) -> &[f64] {
        &self.u
    }

    /// Holds `u` from now on.
    #[inline]
    pub fn hold(&mut self, u: &[f64]) {
        self.u.copy_from_slice(u);
        self.refresh();
    }

    /// Holds the control `write` puts into the buffer (which holds the old control).
    #[inline]
    pub fn hold_with(&mut self, write: impl FnOnce(&mut [f64])) {
        write(&mut self.u);
        self.refresh();
    }

    /// Holds a control that is not a number: for a learner whose control could not be had
    /// (the runner then stops the run at its cost check).
    pub fn hold_nan(&mut self) {
        self.u.fill(f64::NAN);
        self.control_cost = f64::NAN;
    }

    #[inline]
    fn refresh(&mut self) {
        self.control_cost = quad_form(&self.r, &self.u);
    }

    /// `u(k)ᵀ R u(k)`.
    #[inline]
    pub fn control_cost(&self) -> f64 {
        self.control_cost
    }

    /// `xᵀ Q x`, the state's share of `r` (eq. 7).
    #[inline]
    pub fn state_cost(&self, x: &[f64]) -> f64 {
        quad_form(&self.q, x)
    }

    /// `uᵀ R u` of any control `u`.
    #[inline]
    pub fn cost_of_control(&self, u: &[f64]) -> f64 {
        quad_form(&self.r, u)
    }

    /// `r = xᵀ Q x + u(k)ᵀ R u(k)` (eq. 7) of the state `x` under the held control.
    #[inline]
    pub fn cost_held(&self, x: &[f64]) -> f64 {
        quad_form(&self.q, x) + self.control_cost
    }

    /// `r = xᵀ Q x + uᵀ R u` (eq. 7) of any state and control.
    #[inline]
    pub fn cost(&self, x: &[f64], u: &[f64]) -> f64 {
        quad_form(&self.q, x) + quad_form(&self.r, u)
    }

    /// Whether [`HeldControl::actuate`] leaves every action as it is.
    #[inline]
    pub fn actuates_as_is(&self) -> bool {
        self.bang_bang <= 0.0
    }

    /// Maps an action to the plant's input in place: `±B` by sign with a bang-bang actuator,
    /// else unchanged.
    #[inline]
    pub fn actuate(&self, u: &mut [f64]) {
        bang_bang(self.bang_bang, u);
    }
}

/// The [`Learner`](crate::algorithm::learner::Learner) methods of a learner that keeps its
/// control in a [`HeldControl`] field `held` and its counts in a
/// [`Counters`](crate::algorithm::learner::Counters) field `counters`: `control`,
/// `actuates_as_is`, `actuate`, `cost_held` and `counters`, each the field's. Written inside
/// the learner's `impl Learner for …` block.
#[doc(hidden)]
#[macro_export]
macro_rules! __held_control_methods {
    () => {
        fn control(&self) -> &[f64] {
            self.held.u()
        }

        fn actuates_as_is(&self) -> bool {
            self.held.actuates_as_is()
        }

        fn actuate(&self, u: &mut [f64]) {
            self.held.actuate(u);
        }

        fn cost_held(&self, x: &[f64]) -> f64 {
            self.held.cost_held(x)
        }

        fn counters(&self) -> $crate::algorithm::learner::Counters {
            self.counters
        }
    };
}
#[doc(inline)]
pub use __held_control_methods as held_control_methods;
