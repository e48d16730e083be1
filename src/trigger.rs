//! The learning-event condition of paper eqs. 2, 3 and 25 (SPEC §2).

use crate::math::{dist_sq, norm_sq};

/// Decides at each step whether the state has moved far enough from the last event.
///
/// Step `k` is an event iff `k = 0`, or `β = 0` (time-driven dHDP), or
/// `‖e(k)‖² > T(k)` with `e(k) = x(δ) - x(k)` (eq. 3) and the threshold of eq. 25,
/// `T(k) = β λ_min(Q) / (2 λ_max(R) ‖ω_a(k)‖_F² L_a²) · ‖x(k)‖²`.
#[derive(Clone, Debug)]
pub struct Trigger {
    /// `β ≥ 0`, the scale of the threshold; `0` is time-driven.
    pub beta: f64,
    /// `λ_min(Q)`.
    lambda_min_q: f64,
    /// `λ_max(R)`.
    lambda_max_r: f64,
    /// `β λ_min(Q) / (2 λ_max(R) L_a²)`: the part of eq. 25 that changes only with `τ_a`.
    gain: f64,
}

/// The verdict of [`Trigger::check`] at one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verdict {
    /// Whether this step is an event.
    pub event: bool,
    /// The threshold `T(k)` used; `0` when `β = 0` or `k = 0`, `+∞` when `‖ω_a‖ L_a = 0`.
    pub threshold: f64,
    /// `‖e(k)‖²`, the squared distance from the state at the last event; 0 when the trigger
    /// did not need it (`k = 0` or `β = 0`).
    pub error_sq: f64,
}

impl Trigger {
    /// A trigger for `β`, `λ_min(Q)`, `λ_max(R)` and the actor's Lipschitz constant `L_a`.
    pub fn new(beta: f64, lambda_min_q: f64, lambda_max_r: f64, lipschitz_a: f64) -> Self {
        let mut t = Self {
            beta,
            lambda_min_q,
            lambda_max_r,
            gain: 0.0,
        };
        t.set_lipschitz(lipschitz_a);
        t
    }

    /// A new `L_a`, when the actor's input weights `τ_a` learn (SPEC §8.1 in
    /// `docs/algorithm.md`): eq. 25 then uses `L_a` of `τ_a` as it is at the start of the step.
    #[inline]
    pub fn set_lipschitz(&mut self, lipschitz_a: f64) {
        self.gain = if self.beta == 0.0 {
            0.0
        } else {
            self.beta * self.lambda_min_q / (2.0 * self.lambda_max_r * lipschitz_a * lipschitz_a)
        };
    }

    /// The threshold `T(k)` of eq. 25 for `‖ω_a(k)‖_F²` and `x(k)`; `+∞` when
    /// `‖ω_a‖ L_a = 0` and `β > 0`, `0` when `β = 0`.
    #[inline]
    pub fn threshold(&self, actor_output_norm_sq: f64, x: &[f64]) -> f64 {
        if self.beta == 0.0 {
            return 0.0;
        }
        if actor_output_norm_sq == 0.0 || !self.gain.is_finite() {
            return f64::INFINITY;
        }
        self.gain / actor_output_norm_sq * norm_sq(x)
    }

    /// Whether step `k` at state `x` is an event, given the state at the last event and
    /// `‖ω_a(k)‖_F²`.
    #[inline]
    pub fn check(
        &self,
        k: usize,
        x: &[f64],
        x_event: &[f64],
        actor_output_norm_sq: f64,
    ) -> Verdict {
        if k == 0 || self.beta == 0.0 {
            return Verdict {
                event: true,
                threshold: 0.0,
                error_sq: 0.0,
            };
        }
        let threshold = self.threshold(actor_output_norm_sq, x);
        let error_sq = dist_sq(x_event, x);
        Verdict {
            event: error_sq > threshold,
            threshold,
            error_sq,
        }
    }
}

/// `L_a = ½ σ_max(τ_a)`: the Lipschitz constant of `x ↦ φ(τ_a x)` (SPEC §2), since the
/// bipolar sigmoid has slope at most ½.
pub fn actor_lipschitz(tau_a: &crate::math::Mat) -> f64 {
    0.5 * tau_a.spectral_norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_driven_fires_every_step() {
        // β = 0 is time-driven dHDP: an event whatever e(k) is, even e(k) = 0.
        let t = Trigger::new(0.0, 1.0, 0.1, 0.3);
        for k in 0..5 {
            assert!(t.check(k, &[1.0, 2.0], &[1.0, 2.0], 0.5).event);
        }
    }

    #[test]
    fn first_step_is_always_an_event() {
        let t = Trigger::new(10.0, 1.0, 0.1, 0.3);
        assert!(t.check(0, &[1.0, 2.0], &[1.0, 2.0], 0.5).event);
        assert!(!t.check(1, &[1.0, 2.0], &[1.0, 2.0], 0.5).event);
    }

    #[test]
    fn zero_actor_weights_never_trigger() {
        // ‖ω_a‖ L_a = 0 makes eq. 25's threshold infinite.
        let t = Trigger::new(0.5, 1.0, 0.1, 0.3);
        let v = t.check(3, &[1.0, 0.0], &[100.0, 0.0], 0.0);
        assert!(!v.event && v.threshold == f64::INFINITY);
    }

    #[test]
    fn threshold_is_eq_25_written_out() {
        let (beta, lq, lr, la, wa2) = (0.3, 0.7, 0.2, 0.45, 1.3);
        let x = [0.4, -2.0, 1.0];
        let direct = lq * beta / (2.0 * lr * wa2 * la * la) * (0.16 + 4.0 + 1.0);
        let t = Trigger::new(beta, lq, lr, la);
        assert!((t.threshold(wa2, &x) - direct).abs() < 1e-14 * direct);
    }
}
