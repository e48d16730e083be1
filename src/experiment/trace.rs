//! A per-step trace of one run, kept in memory during the run and written as CSV after it.

use crate::algorithm::agent::{Agent, StepInfo};
use crate::experiment::runner::Observer;

/// Records, at every step: `k`, the state the agent saw, `u(k)`, whether `k` was an event,
/// `V(k)` (critic value at `(x(k), u(k))` with the weights before the step's update), the
/// threshold `T(k)`, and `‖ω_c‖`, `‖ω_a‖_F` after the step's update.
#[derive(Clone, Debug)]
pub struct Trace {
    m: usize,
    n: usize,
    values: Vec<f64>,
}

impl Trace {
    /// An empty trace for a plant with dimensions `m`, `n`, with room for `steps` steps so that
    /// recording does not allocate.
    pub fn new(m: usize, n: usize, steps: usize) -> Self {
        Self {
            m,
            n,
            values: Vec::with_capacity(steps.min(10_000_000) * (m + n + 6)),
        }
    }

    fn width(&self) -> usize {
        self.m + self.n + 6
    }

    /// Steps recorded.
    pub fn len(&self) -> usize {
        self.values.len() / self.width()
    }

    /// Whether no step was recorded.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The trace as CSV, with a header naming the state components.
    pub fn to_csv(&self, state_names: &[&str]) -> String {
        let mut out = String::from("k");
        for s in state_names {
            out.push(',');
            out.push_str(s);
        }
        for i in 0..self.n {
            if self.n == 1 {
                out.push_str(",u");
            } else {
                out.push_str(&format!(",u{}", i + 1));
            }
        }
        out.push_str(",event,V,threshold,critic_norm,actor_norm\n");
        for row in self.values.chunks(self.width()) {
            for (j, v) in row.iter().enumerate() {
                if j > 0 {
                    out.push(',');
                }
                if j == 0 || j == self.m + self.n + 1 {
                    out.push_str(&format!("{}", *v as u64));
                } else {
                    out.push_str(&format!("{v}"));
                }
            }
            out.push('\n');
        }
        out
    }
}

impl Observer for Trace {
    fn observe(&mut self, k: usize, x_seen: &[f64], agent: &Agent, info: &StepInfo) {
        let u = agent.control();
        let v = match info.value {
            Some(v) => v,
            None => {
                // Not an event: the weights did not change, so the current critic gives V(k).
                agent.critic_value(x_seen, u)
            }
        };
        let (c, a) = agent.output_norms_sq();
        self.values.push(k as f64);
        self.values.extend_from_slice(x_seen);
        self.values.extend_from_slice(u);
        self.values.push(if info.event { 1.0 } else { 0.0 });
        self.values
            .extend_from_slice(&[v, info.threshold, c.sqrt(), a.sqrt()]);
    }
}
