//! What a run measured (`docs/algorithm.md`, metrics), and summaries of a metric over seeds.

use serde::{Deserialize, Serialize};

/// The seed of a cell's bootstrap: one resampling of its runs serves every metric.
pub const AGGREGATE_SEED: u64 = 0x5EED_0000;

/// Why a run was stopped as diverged.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Divergence {
    /// The step `k` at which it was detected (the state `x(k+1)` or the update of step `k`).
    pub step: usize,
    /// What was detected, e.g. `"state norm 1.2e6 exceeds the limit 1e6"`.
    pub cause: String,
}

/// The metrics of one run. Everything is finite; a diverged run's metrics cover the steps
/// before the divergence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunMetrics {
    /// Steps taken, over all trials: the states `x(k)` the agent acted on. A diverged run
    /// counts the step at which the divergence was detected, so `events <= steps` always.
    pub steps: usize,
    /// Trials taken, counted from the run's start (1 on a plant that cannot fail). A re-draw
    /// of the weights does not start a new run, so its trials count on (Si & Wang 2001's
    /// trial count).
    pub trials: usize,
    /// Trials since the last re-draw of the weights (`trials` without one): the trials that
    /// learned from the weights the run ended with, `trials - redraw_trial`.
    pub trials_since_redraw: usize,
    /// Steps of the last trial, counted as `steps` is.
    pub last_trial_steps: usize,
    /// Whether a trial lasted the configured steps (without diverging).
    pub success: bool,
    /// States at which the actor ran (eq. 2).
    pub events: u64,
    /// States at which the weights were updated (events other than a trial's first step).
    pub updates: u64,
    /// `events / steps`, in `[0, 1]` (0 without steps).
    pub event_ratio: f64,
    /// `J = Σ_k r(k)` with `r = xᵀQx + uᵀRu` on the plant's true state and the controller's `u`.
    pub cost: f64,
    /// `‖x‖` at the end of the run.
    pub final_state_norm: f64,
    /// The largest `‖x(k)‖` over the run, `x(0)` included.
    pub max_state_norm: f64,
    /// `η` of eq. 39 at the end of the run.
    pub eta: f64,
    /// Updates at which the learning-rate condition of eq. 26 failed.
    pub lr_violations: u64,
    /// Whether the run diverged.
    pub diverged: bool,
    /// Where and why it diverged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub divergence: Option<Divergence>,
    /// How many times the weights were drawn afresh ([`crate::experiment::protocol::Redraw`]; 0 without).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub redraws: u64,
    /// Trials run before the last re-draw (0 without one): `trials - redraw_trial` trials
    /// learned from the weights the run ended with.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub redraw_trial: u64,
    /// Critic training cycles over the run (steps of eq. 14 taken: at most
    /// `critic_cycles` of the configuration an update, fewer when `T_c` stops them); absent in
    /// a file of schema 2, which did not record them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub critic_cycles: Option<u64>,
    /// Actor training cycles over the run (steps of eq. 17 taken: at most `actor_cycles` of the
    /// configuration an update, fewer when `T_a` stops them); absent in a file of schema 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actor_cycles: Option<u64>,
    /// `(critic_cycles + actor_cycles) / steps` ([`cycles_per_step`]; 0 without steps): the
    /// compute an update budget costs; absent in a file of schema 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycles_per_step: Option<f64>,
}

/// `(critic + actor) / steps`, the training cycles per step of a run (0 without steps).
pub fn cycles_per_step(critic: u64, actor: u64, steps: usize) -> f64 {
    if steps > 0 {
        (critic + actor) as f64 / steps as f64
    } else {
        0.0
    }
}

impl RunMetrics {
    /// Whether `self` and `other` measured the same, over the fields both hold: every field
    /// but the training cycles, which a run of a schema-2 file lacks and which are compared
    /// only where both runs have them (an absent count is not a zero).
    pub fn same_measurements(&self, other: &Self) -> bool {
        let (mut a, mut b) = (self.clone(), other.clone());
        if a.critic_cycles.is_none() || b.critic_cycles.is_none() {
            (a.critic_cycles, b.critic_cycles) = (None, None);
        }
        if a.actor_cycles.is_none() || b.actor_cycles.is_none() {
            (a.actor_cycles, b.actor_cycles) = (None, None);
        }
        if a.cycles_per_step.is_none() || b.cycles_per_step.is_none() {
            (a.cycles_per_step, b.cycles_per_step) = (None, None);
        }
        a == b
    }

    /// Whether the run succeeded without a re-draw of its weights: its first weights learned
    /// to succeed.
    pub fn succeeded_without_redraw(&self) -> bool {
        self.success && self.redraws == 0
    }
}

/// Mean, median and spread of one metric over runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Runs summarised.
    pub n: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Median (mean of the two middle values for an even count).
    pub median: f64,
    /// Sample standard deviation (`n - 1` in the denominator; 0 for one run).
    pub std: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Interquartile mean: the mean of the middle half.
    pub iqm: f64,
    /// A 95 % bootstrap confidence interval for the mean, `[low, high]` (seeded: reproducible).
    pub ci95: [f64; 2],
}

impl Summary {
    /// The summary of `values`, its bootstrap drawn with `seed`; `None` when empty or when any
    /// value is not finite.
    ///
    /// Where a sum over the values overflows (values near `f64::MAX`), the summary is that of
    /// the values scaled by a power of two, scaled back, so that it stays finite; otherwise it
    /// is the plain computation, bit for bit. `None` if even that is not finite.
    pub fn of(values: &[f64], seed: u64) -> Option<Self> {
        if !Self::summarisable(values) {
            return None;
        }
        Self::with_interval(values, seed, crate::stats::bootstrap_mean_ci(values, seed))
    }

    /// Whether [`Summary::of`] can summarise `values`: some, all finite.
    fn summarisable(values: &[f64]) -> bool {
        !values.is_empty() && values.iter().all(|v| v.is_finite())
    }

    /// [`Summary::of`], given the bootstrap interval `ci` of the plain values (drawn with
    /// `seed`, which the scaled fallback draws with again).
    fn with_interval(values: &[f64], seed: u64, ci: (f64, f64)) -> Option<Self> {
        let s = Self::plain(values, ci);
        if s.is_finite() {
            return Some(s);
        }
        let big = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let k = libm::log2(big).ceil() as i32;
        let scaled: Vec<f64> = values.iter().map(|v| ldexp(*v, -k)).collect();
        let t = Self::plain(&scaled, crate::stats::bootstrap_mean_ci(&scaled, seed));
        let back = |x: f64| ldexp(x, k);
        let s = Self {
            n: t.n,
            mean: back(t.mean),
            median: back(t.median),
            std: back(t.std),
            min: back(t.min),
            max: back(t.max),
            iqm: back(t.iqm),
            ci95: [back(t.ci95[0]), back(t.ci95[1])],
        };
        s.is_finite().then_some(s)
    }

    fn is_finite(&self) -> bool {
        [
            self.mean,
            self.median,
            self.std,
            self.min,
            self.max,
            self.iqm,
            self.ci95[0],
            self.ci95[1],
        ]
        .iter()
        .all(|v| v.is_finite())
    }

    /// Every field computed directly, the interval given.
    fn plain(values: &[f64], (lo, hi): (f64, f64)) -> Self {
        let n = values.len();
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let mean = values.iter().sum::<f64>() / n as f64;
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        let std = if n > 1 {
            (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        Self {
            n,
            mean,
            median,
            std,
            min: sorted[0],
            max: sorted[n - 1],
            iqm: crate::stats::interquartile_mean(&sorted),
            ci95: [lo, hi],
        }
    }
}

/// `x · 2^k`, exact unless the result is subnormal, without overflowing on the way.
fn ldexp(x: f64, k: i32) -> f64 {
    let half = k / 2;
    x * 2f64.powi(half) * 2f64.powi(k - half)
}

/// The summaries of every metric over the runs of a bench.
///
/// Metric summaries cover the runs that did not diverge (a diverged run's metrics are partial);
/// they are absent when every run diverged.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aggregate {
    /// Number of runs.
    pub runs: usize,
    /// Number of runs that diverged.
    pub diverged: usize,
    /// `diverged / runs`.
    pub diverged_rate: f64,
    /// Number of runs that succeeded (a trial lasted the configured steps).
    pub successes: usize,
    /// `successes / runs`.
    pub success_rate: f64,
    /// Wilson 95 % interval of the success rate.
    pub success_ci95: [f64; 2],
    /// Wilson 95 % interval of the divergence rate.
    pub diverged_ci95: [f64; 2],
    /// Runs that succeeded without a re-draw of their weights
    /// ([`RunMetrics::succeeded_without_redraw`]).
    pub successes_without_redraw: usize,
    /// `successes_without_redraw / successes`: the share of the successes that needed no
    /// re-draw (0 without successes).
    pub without_redraw_share: f64,
    /// Wilson 95 % interval of that share, over the successes (`[0, 1]` without successes).
    pub without_redraw_ci95: [f64; 2],
    /// Summaries, keyed by metric name, over the runs that did not diverge; and
    /// [`STEPS_TO_SUCCESS`], over the runs that succeeded.
    pub metrics: std::collections::BTreeMap<String, Summary>,
}

/// The summaries of [`Aggregate::metrics`] that a file of schema 2 lacks: compared only where
/// both aggregates hold them ([`Aggregate::same_measurements`]).
pub const SINCE_SCHEMA_3: [&str; 4] = [
    "trials_since_redraw",
    "critic_cycles",
    "actor_cycles",
    "cycles_per_step",
];

/// The summary of [`Aggregate::metrics`] over the runs that succeeded (not the runs that did
/// not diverge): their `steps`, the environment steps a success took
/// ([`steps_to_success`]). Computed from the runs when a file of schema 3 or older is read.
pub const STEPS_TO_SUCCESS: &str = "steps_to_success";

/// The summary of the steps (over all trials, [`RunMetrics::steps`]) of the runs of `runs` that
/// succeeded, its bootstrap drawn with [`AGGREGATE_SEED`]; `None` without successes.
pub fn steps_to_success(runs: &[&RunMetrics]) -> Option<Summary> {
    let steps: Vec<f64> = runs
        .iter()
        .filter(|r| r.success)
        .map(|r| r.steps as f64)
        .collect();
    Summary::of(&steps, AGGREGATE_SEED)
}

/// The share of `successes` that needed no re-draw (`without` of them) and its Wilson 95 %
/// interval: `(0, [0, 1])` without successes.
pub fn without_redraw_share(without: usize, successes: usize) -> (f64, [f64; 2]) {
    let (lo, hi) = crate::stats::wilson_interval(without, successes);
    let share = if successes > 0 {
        without as f64 / successes as f64
    } else {
        0.0
    };
    (share, [lo, hi])
}

impl Aggregate {
    /// The aggregate of `runs`.
    pub fn of(runs: &[&RunMetrics]) -> Self {
        let ok: Vec<&RunMetrics> = runs.iter().copied().filter(|r| !r.diverged).collect();
        let mut metrics = std::collections::BTreeMap::new();
        // A metric a run may lack (the cycles of a run of schema 2) is summarised only when
        // every run summarised has it. The metrics since schema 3 come last, so the others'
        // resampling is what it was.
        type Getter = fn(&RunMetrics) -> Option<f64>;
        let fields: [(&str, Getter); 14] = [
            ("trials", |r| Some(r.trials as f64)),
            ("steps", |r| Some(r.steps as f64)),
            ("events", |r| Some(r.events as f64)),
            ("updates", |r| Some(r.updates as f64)),
            ("event_ratio", |r| Some(r.event_ratio)),
            ("cost", |r| Some(r.cost)),
            ("final_state_norm", |r| Some(r.final_state_norm)),
            ("max_state_norm", |r| Some(r.max_state_norm)),
            ("eta", |r| Some(r.eta)),
            ("lr_violations", |r| Some(r.lr_violations as f64)),
            ("trials_since_redraw", |r| {
                Some(r.trials_since_redraw as f64)
            }),
            ("critic_cycles", |r| r.critic_cycles.map(|c| c as f64)),
            ("actor_cycles", |r| r.actor_cycles.map(|c| c as f64)),
            ("cycles_per_step", |r| r.cycles_per_step),
        ];
        // One resampling of the runs for every metric (seeded, so reproducible).
        let columns: Vec<Vec<f64>> = fields
            .iter()
            .map(|(_, get)| ok.iter().filter_map(|r| get(r)).collect())
            .collect();
        let summarised: Vec<usize> = (0..fields.len())
            .filter(|&i| columns[i].len() == ok.len() && Summary::summarisable(&columns[i]))
            .collect();
        let intervals = crate::stats::bootstrap_mean_cis(
            &summarised
                .iter()
                .map(|&i| &columns[i][..])
                .collect::<Vec<_>>(),
            AGGREGATE_SEED,
        );
        for (&i, ci) in summarised.iter().zip(intervals) {
            if let Some(s) = Summary::with_interval(&columns[i], AGGREGATE_SEED, ci) {
                metrics.insert(fields[i].0.to_string(), s);
            }
        }
        // Over other runs (the successes), with a bootstrap of its own: the others' are what
        // they were before it.
        if let Some(s) = steps_to_success(runs) {
            metrics.insert(STEPS_TO_SUCCESS.to_string(), s);
        }
        let diverged = runs.len() - ok.len();
        let successes = runs.iter().filter(|r| r.success).count();
        let rate = |count: usize| {
            if runs.is_empty() {
                0.0
            } else {
                count as f64 / runs.len() as f64
            }
        };
        let (sl, sh) = crate::stats::wilson_interval(successes, runs.len());
        let (dl, dh) = crate::stats::wilson_interval(diverged, runs.len());
        let without = runs.iter().filter(|r| r.succeeded_without_redraw()).count();
        let (share, share_ci) = without_redraw_share(without, successes);
        Self {
            runs: runs.len(),
            diverged,
            diverged_rate: rate(diverged),
            successes,
            success_rate: rate(successes),
            success_ci95: [sl, sh],
            diverged_ci95: [dl, dh],
            successes_without_redraw: without,
            without_redraw_share: share,
            without_redraw_ci95: share_ci,
            metrics,
        }
    }

    /// Whether `self` and `other` summarise the same, over what both hold: every field, but
    /// a summary of [`SINCE_SCHEMA_3`] only where both have it (a file of schema 2 has none,
    /// which is not a change).
    pub fn same_measurements(&self, other: &Self) -> bool {
        let (mut a, mut b) = (self.clone(), other.clone());
        for name in SINCE_SCHEMA_3 {
            if !(a.metrics.contains_key(name) && b.metrics.contains_key(name)) {
                a.metrics.remove(name);
                b.metrics.remove(name);
            }
        }
        a == b
    }
}

fn is_zero(v: &u64) -> bool {
    *v == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_known_values() {
        let s = Summary::of(&[4.0, 1.0, 3.0, 2.0], 1).unwrap();
        assert_eq!(
            (s.n, s.mean, s.median, s.min, s.max),
            (4, 2.5, 2.5, 1.0, 4.0)
        );
        assert!((s.std - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(s.iqm, 2.5);
        assert!(s.ci95[0] <= s.mean && s.mean <= s.ci95[1]);
        assert_eq!(Summary::of(&[7.0], 1).unwrap().std, 0.0);
        assert!(Summary::of(&[], 1).is_none());
        assert!(Summary::of(&[1.0, f64::NAN], 1).is_none());
    }

    #[test]
    fn summary_of_huge_values_stays_finite() {
        let big = [f64::MAX, f64::MAX / 2.0, 0.0];
        let s = Summary::of(&big, 1).unwrap();
        assert!(s.mean > 0.4 * f64::MAX && s.mean.is_finite() && s.std.is_finite());
        assert_eq!(s.max, f64::MAX);
    }
}
