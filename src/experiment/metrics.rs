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
    /// Trials taken (1 on a plant that cannot fail).
    pub trials: usize,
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
    /// How many times the weights were drawn afresh ([`crate::experiment::config::Redraw`]; 0 without).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub redraws: u64,
    /// Trials run before the last re-draw (0 without one): `trials - redraw_trial` trials
    /// learned from the weights the run ended with.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub redraw_trial: u64,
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
    /// Summaries, keyed by metric name, over the runs that did not diverge.
    pub metrics: std::collections::BTreeMap<String, Summary>,
}

impl Aggregate {
    /// The aggregate of `runs`.
    pub fn of(runs: &[&RunMetrics]) -> Self {
        let ok: Vec<&RunMetrics> = runs.iter().copied().filter(|r| !r.diverged).collect();
        let mut metrics = std::collections::BTreeMap::new();
        type Getter = fn(&RunMetrics) -> f64;
        let fields: [(&str, Getter); 10] = [
            ("trials", |r| r.trials as f64),
            ("steps", |r| r.steps as f64),
            ("events", |r| r.events as f64),
            ("updates", |r| r.updates as f64),
            ("event_ratio", |r| r.event_ratio),
            ("cost", |r| r.cost),
            ("final_state_norm", |r| r.final_state_norm),
            ("max_state_norm", |r| r.max_state_norm),
            ("eta", |r| r.eta),
            ("lr_violations", |r| r.lr_violations as f64),
        ];
        // One resampling of the runs for every metric (seeded, so reproducible).
        let columns: Vec<Vec<f64>> = fields
            .iter()
            .map(|(_, get)| ok.iter().map(|r| get(r)).collect())
            .collect();
        let summarised: Vec<usize> = (0..fields.len())
            .filter(|&i| Summary::summarisable(&columns[i]))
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
        Self {
            runs: runs.len(),
            diverged,
            diverged_rate: rate(diverged),
            successes,
            success_rate: rate(successes),
            success_ci95: [sl, sh],
            diverged_ci95: [dl, dh],
            metrics,
        }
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
