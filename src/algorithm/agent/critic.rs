//! dHDP's critic update: eq. 14's cycles at an event, the failure's terminal step, Si & Wang
//! 2001's learned input weights `τ_c` and their guard against a runaway critic
//! (`docs/algorithm.md`: one step, 3; options beyond the paper).

use super::shape::Shape;
use super::Agent;
use crate::algorithm::networks::Critic;

impl Agent {
    /// The critic's cycles (eq. 14, and τ_c with learned input weights) from `V(k) = v`.
    #[inline(always)]
    pub(super) fn train_critic(&mut self, v: f64, v_prev: f64, r_prev: f64, l_c: f64, sh: Shape) {
        // Critic: e_c = α V(k) + r(k-1) - V(k-1); ω_c ← ω_c - l_c φ_c e_c   (eq. 14)
        let Shape {
            m, n, nhc, cols, ..
        } = sh;
        let learn = self.config.learn_input_weights;
        let ws = &mut self.ws;
        let (xn, un, phi_c) = (&ws.xn[..m], &ws.un[..n], &mut ws.phi_c[..nhc]);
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

    /// The failure's critic step (beyond the paper; [`Agent::fail`]): with the hidden layer
    /// `φ_c(k)` of the failing step's scaled `x(k)`, `u(k)` in scratch and its error
    /// `e_c = r(k) + penalty - V(k)` against a terminal value 0, the critic descends `½ e_c²`
    /// through `V(k)`: `ω_c ← ω_c + l_c φ_c e_c` (and `τ_c` by the same rule when it learns),
    /// then the guard. Returns `‖Δω_c‖²`, the step's share of eq. 39's numerator.
    pub(super) fn train_critic_terminal(&mut self, e_c: f64, l_c: f64) -> f64 {
        let ws = &self.ws;
        if self.config.learn_input_weights {
            // The same descent through V(k) for τ_c (learned input weights), with ω_c before its update.
            let cols = self.shape.cols;
            descend_critic_input(
                &mut self.critic,
                &ws.phi_scratch,
                &ws.xn,
                &ws.un,
                -l_c * e_c,
                cols,
            );
        }
        let mut change = 0.0;
        for (w, h) in self.critic.output.iter_mut().zip(&ws.phi_scratch) {
            let d = l_c * h * e_c;
            *w += d;
            change += d * d;
        }
        self.guard_critic(self.shape.nhc);
        change
    }

    /// Si & Wang's guard: when the largest `|ω_c|` exceeds [`AgentConfig::critic_rescale`],
    /// `ω_c` is divided by it.
    ///
    /// [`AgentConfig::critic_rescale`]: super::AgentConfig::critic_rescale
    #[inline(always)]
    pub(super) fn guard_critic(&mut self, nhc: usize) {
        let limit = self.config.critic_rescale;
        if limit > 0.0 {
            rescale(&mut self.critic.output[..nhc], limit);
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
