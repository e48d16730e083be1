//! What one finished run leaves: its record (seed, initial weights, final state, metrics, the
//! time it took) and the timing of a cell's runs.

use crate::algorithm::networks::Weights;
use crate::experiment::metrics::RunMetrics;
use crate::experiment::runner::RunOutcome;
use serde::{Deserialize, Serialize};

/// One run: deterministic, given its cell's configuration and its seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The run's seed.
    pub seed: u64,
    /// The weights the run started from; `--init` reads this same object. Absent for a
    /// learner without weights (`lqr`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_weights: Option<Weights>,
    /// The plant's state at the end.
    pub final_state: Vec<f64>,
    /// What the run measured: trials, events, updates, cost, η, success, divergence.
    pub metrics: RunMetrics,
    /// The yardstick: the cost `J` of the `lqr` learner, time-driven, on the same seed,
    /// configuration and noise ([`crate::experiment::jobs::lqr_cost`]); absent for a run of
    /// `lqr` itself, on a plant without a linear model, or where the regulator diverged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lqr_cost: Option<f64>,
    /// How long the run took, wall and CPU ([`crate::experiment::clock`]): machine-dependent,
    /// so never part of [`RunRecord::same_measurements`]. Absent in a file of schema 3 or
    /// older, which did not record it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing: Option<RunTiming>,
}

impl RunRecord {
    /// Whether `self` and `other` are the same run, over the fields both hold
    /// ([`RunMetrics::same_measurements`]: a run of a schema-2 file has no cycles, nor an LQR
    /// cost). The run's [`RunRecord::timing`] never counts: it is the machine's, not the run's.
    pub fn same_measurements(&self, other: &Self) -> bool {
        self.seed == other.seed
            && self.initial_weights == other.initial_weights
            && self.final_state == other.final_state
            && self.metrics.same_measurements(&other.metrics)
            && (self.lqr_cost.is_none()
                || other.lqr_cost.is_none()
                || self.lqr_cost == other.lqr_cost)
    }
}

impl From<RunOutcome> for RunRecord {
    fn from(o: RunOutcome) -> Self {
        Self {
            seed: o.seed,
            initial_weights: o.initial_weights,
            final_state: o.final_state,
            metrics: o.metrics,
            lqr_cost: None,
            timing: None,
        }
    }
}

/// How long one run took: machine-dependent, never a deterministic metric.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunTiming {
    /// Wall seconds of the run (its LQR yardstick not included).
    pub wall_seconds: f64,
    /// CPU seconds of the run: the thread's for a Rust learner, the process's for a learner
    /// from outside the registry ([`crate::experiment::clock::CpuClock`]). Absent when the
    /// clock could not be read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cpu_seconds: Option<f64>,
}

/// Wall-clock and CPU time of a cell's runs: machine-dependent, never a deterministic metric.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Wall seconds spent in the runs (summed over runs, whatever the threads).
    pub seconds: f64,
    /// CPU seconds spent in the runs (summed over runs, [`RunTiming::cpu_seconds`]); absent
    /// when a run lacks its own (a file of schema 3 or older, a clock that failed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cpu_seconds: Option<f64>,
    /// Plant steps of the runs.
    pub steps: u64,
    /// `seconds / steps`, in nanoseconds (0 without steps).
    pub ns_per_step: f64,
}

/// No runs yet: no time, no steps (the CPU seconds 0, not absent, so that adding runs' timings
/// up ([`Timing::plus`]) keeps them).
impl Default for Timing {
    fn default() -> Self {
        Self::new(0.0, Some(0.0), 0)
    }
}

impl Timing {
    /// The timing of `steps` steps in `seconds` of wall time and `cpu_seconds` of CPU time.
    pub fn new(seconds: f64, cpu_seconds: Option<f64>, steps: u64) -> Self {
        Self {
            seconds,
            cpu_seconds,
            steps,
            ns_per_step: if steps > 0 {
                seconds * 1e9 / steps as f64
            } else {
                0.0
            },
        }
    }

    /// The timing of one run of `steps` steps that took `run`.
    pub fn of_run(run: &RunTiming, steps: usize) -> Self {
        Self::new(run.wall_seconds, run.cpu_seconds, steps as u64)
    }

    /// Two timings added up (the CPU seconds only where both have them).
    pub fn plus(&self, other: &Timing) -> Self {
        let cpu = self.cpu_seconds.zip(other.cpu_seconds).map(|(a, b)| a + b);
        Self::new(self.seconds + other.seconds, cpu, self.steps + other.steps)
    }
}
