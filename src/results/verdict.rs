//! Verdicts that account for sampling noise: for each cell two results files share and each
//! learning metric, whether the head is better, worse, or not distinguishable from the base
//! given the runs' spread (`docs/sweeps.md`, "Verdicts").
//!
//! A cell's runs are paired when both files ran the same seeds (each seed's runs compared with
//! each other), independent otherwise. Success is compared as a proportion (McNemar's exact
//! test when paired, Fisher's exact test with Newcombe's interval otherwise); trials, cost and
//! updates per step as means (a sign-flip or a permutation test, with a bootstrap interval).
//! Holm's correction runs over every test of one comparison. A cell whose runs are identical
//! in both files is `no change` and is not tested.

use crate::experiment::metrics::RunMetrics;
use crate::results::{Cell, CellKey, ResultsFile};
use crate::stats::significance::{
    bootstrap_difference_ci, fisher_exact_p, holm, mcnemar_exact_p, newcombe_interval,
    permutation_p, permutations_for, sign_flip_p,
};

/// The family-wise level of a comparison's verdicts.
pub const ALPHA: f64 = 0.05;

/// The seed of a comparison's permutations and bootstraps (each test draws from its own stream
/// derived from it).
pub const VERDICT_SEED: u64 = 0xC0_4E_7D_1C;

/// Which way a metric is better.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Better {
    /// More is better (success).
    Higher,
    /// Less is better (trials, cost, updates).
    Lower,
}

/// A metric of one run for the verdicts, `None` where the run does not count for it.
type Value = fn(&RunMetrics) -> Option<f64>;

/// The metrics compared, with the direction each prefers: success up is good; trials, cost and
/// updates per step down are good. A diverged run is a failure for success and counts for
/// nothing else.
pub const METRICS: &[(&str, Better, Value)] = &[
    ("success", Better::Higher, |m| {
        Some(if m.success { 1.0 } else { 0.0 })
    }),
    ("trials", Better::Lower, |m| {
        (!m.diverged).then_some(m.trials as f64)
    }),
    ("cost", Better::Lower, |m| (!m.diverged).then_some(m.cost)),
    ("updates per step", Better::Lower, |m| {
        (!m.diverged && m.steps > 0).then(|| m.updates as f64 / m.steps as f64)
    }),
];

/// How a metric's two samples were compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Test {
    /// Paired success: McNemar's exact test.
    McNemar,
    /// Independent success: Fisher's exact test.
    Fisher,
    /// Paired means: a sign-flip permutation test.
    SignFlip,
    /// Independent means: a permutation test.
    Permutation,
}

impl Test {
    /// Whether the runs were paired by seed.
    pub fn paired(self) -> bool {
        matches!(self, Test::McNemar | Test::SignFlip)
    }

    /// The test's name, as reports print it.
    pub fn name(self) -> &'static str {
        match self {
            Test::McNemar => "paired, McNemar exact",
            Test::Fisher => "independent, Fisher exact",
            Test::SignFlip => "paired, sign-flip permutation",
            Test::Permutation => "independent, permutation",
        }
    }
}

/// What the comparison concludes for one metric of one cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    /// Significantly better in the head (after Holm's correction).
    Improved,
    /// Significantly worse in the head.
    Regressed,
    /// The difference is within what another sample of seeds gives.
    NoEvidence,
    /// Fewer than two runs count in a file: nothing can be told.
    TooFew,
}

impl Call {
    /// The verdict's words.
    pub fn name(self) -> &'static str {
        match self {
            Call::Improved => "improved",
            Call::Regressed => "regressed",
            Call::NoEvidence => "no evidence of change",
            Call::TooFew => "too few runs",
        }
    }
}

/// One metric of one cell, compared.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    /// The cell.
    pub cell: CellKey,
    /// The metric (a name of [`METRICS`]).
    pub metric: &'static str,
    /// Which way it is better.
    pub better: Better,
    /// The test.
    pub test: Test,
    /// The runs that count in the base and in the head (pairs, when paired).
    pub runs: (usize, usize),
    /// The base's mean (a rate, for success) over those runs.
    pub base: f64,
    /// The head's.
    pub head: f64,
    /// `head − base`, with its 95 % interval.
    pub effect: f64,
    /// The 95 % interval of the effect.
    pub interval: (f64, f64),
    /// The test's two-sided p-value.
    pub p: f64,
    /// The p-value after Holm's correction over every test of the comparison.
    pub p_holm: f64,
    /// The verdict.
    pub call: Call,
}

/// The verdicts of a comparison, and what they were drawn over.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Verdicts {
    /// One per (cell whose runs differ, metric), in the base's cell order.
    pub rows: Vec<Verdict>,
    /// Common cells whose runs are identical in both files (`no change`, not tested).
    pub identical: usize,
    /// Permutations of each permutation test.
    pub permutations: usize,
}

/// The columns that say what a verdict compares, as both front ends' tables head them: the
/// cell, the metric, the test, the runs, and the two files' means.
pub const COMPARED: [&str; 6] = ["cell", "metric", "test", "runs", "base", "head"];

impl Verdicts {
    /// How many tests were made: the rows with enough runs to test
    /// (every call but [`Call::TooFew`]), the number Holm's correction is over.
    pub fn tests(&self) -> usize {
        self.rows.iter().filter(|v| v.call != Call::TooFew).count()
    }

    /// The rows that call `call`.
    pub fn count(&self, call: Call) -> usize {
        self.rows.iter().filter(|v| v.call == call).count()
    }
}

/// A stream seed for test `i` of a comparison.
fn stream(i: usize) -> u64 {
    VERDICT_SEED ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// The values of `value` over `cell`'s runs, by seed.
fn values(cell: &Cell, value: Value) -> Vec<(u64, f64)> {
    cell.runs
        .iter()
        .filter_map(|r| value(&r.metrics).map(|v| (r.seed, v)))
        .collect()
}

/// The verdicts for every cell `base` and `head` share.
pub fn verdicts(base: &ResultsFile, head: &ResultsFile) -> Verdicts {
    let mut pairs: Vec<(&Cell, &Cell)> = Vec::new();
    let mut identical = 0;
    for b in &base.cells {
        if let Some(h) = head.cells.iter().find(|h| h.key() == b.key()) {
            if b.same_runs(h) {
                identical += 1;
            } else {
                pairs.push((b, h));
            }
        }
    }
    let permutations = permutations_for(pairs.len() * METRICS.len(), ALPHA);
    let mut rows = Vec::new();
    for (b, h) in pairs {
        let seeds = |c: &Cell| c.runs.iter().map(|r| r.seed).collect::<Vec<_>>();
        let paired = seeds(b) == seeds(h);
        for &(metric, better, value) in METRICS {
            let i = rows.len();
            let (vb, vh) = (values(b, value), values(h, value));
            rows.push(compare_metric(
                b.key(),
                metric,
                better,
                paired,
                &vb,
                &vh,
                permutations,
                stream(i),
            ));
        }
    }
    // Holm over the tests that ran; a row with too few runs keeps p = 1 and its call.
    let tested: Vec<usize> = (0..rows.len())
        .filter(|&i| rows[i].call != Call::TooFew)
        .collect();
    let adjusted = holm(&tested.iter().map(|&i| rows[i].p).collect::<Vec<_>>());
    for (&i, p) in tested.iter().zip(adjusted) {
        let row = &mut rows[i];
        row.p_holm = p;
        let better = match row.better {
            Better::Higher => row.effect > 0.0,
            Better::Lower => row.effect < 0.0,
        };
        row.call = if p >= ALPHA || row.effect == 0.0 {
            Call::NoEvidence
        } else if better {
            Call::Improved
        } else {
            Call::Regressed
        };
    }
    Verdicts {
        rows,
        identical,
        permutations,
    }
}

/// One metric of one cell: the test, the effect and its interval, the raw p-value (the call
/// is made after Holm's correction).
#[allow(clippy::too_many_arguments)]
fn compare_metric(
    cell: CellKey,
    metric: &'static str,
    better: Better,
    paired: bool,
    base: &[(u64, f64)],
    head: &[(u64, f64)],
    permutations: usize,
    seed: u64,
) -> Verdict {
    let success = metric == "success";
    let test = match (success, paired) {
        (true, true) => Test::McNemar,
        (true, false) => Test::Fisher,
        (false, true) => Test::SignFlip,
        (false, false) => Test::Permutation,
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let mut verdict = Verdict {
        cell,
        metric,
        better,
        test,
        runs: (base.len(), head.len()),
        base: 0.0,
        head: 0.0,
        effect: 0.0,
        interval: (0.0, 0.0),
        p: 1.0,
        p_holm: 1.0,
        call: Call::TooFew,
    };
    if paired {
        // The seeds that count in both files, in the base's order.
        let d: Vec<(f64, f64)> = base
            .iter()
            .filter_map(|(s, x)| head.iter().find(|(t, _)| t == s).map(|(_, y)| (*x, *y)))
            .collect();
        verdict.runs = (d.len(), d.len());
        if d.len() < 2 {
            return verdict;
        }
        let (xs, ys): (Vec<f64>, Vec<f64>) = d.iter().copied().unzip();
        let diffs: Vec<f64> = d.iter().map(|(x, y)| y - x).collect();
        verdict.base = mean(&xs);
        verdict.head = mean(&ys);
        verdict.effect = verdict.head - verdict.base;
        verdict.interval = crate::stats::bootstrap_mean_ci(&diffs, seed);
        verdict.p = if success {
            let only_base = d.iter().filter(|(x, y)| *x > *y).count();
            let only_head = d.iter().filter(|(x, y)| *y > *x).count();
            mcnemar_exact_p(only_base, only_head)
        } else {
            sign_flip_p(&diffs, permutations, seed)
        };
    } else {
        let xs: Vec<f64> = base.iter().map(|(_, v)| *v).collect();
        let ys: Vec<f64> = head.iter().map(|(_, v)| *v).collect();
        if xs.len() < 2 || ys.len() < 2 {
            return verdict;
        }
        verdict.base = mean(&xs);
        verdict.head = mean(&ys);
        verdict.effect = verdict.head - verdict.base;
        if success {
            let count = |v: &[f64]| v.iter().filter(|x| **x > 0.5).count();
            let (x1, x2) = (count(&xs), count(&ys));
            verdict.interval = newcombe_interval(x1, xs.len(), x2, ys.len());
            verdict.p = fisher_exact_p(x1, xs.len(), x2, ys.len());
        } else {
            verdict.interval = bootstrap_difference_ci(&xs, &ys, seed);
            verdict.p = permutation_p(&xs, &ys, permutations, seed);
        }
    }
    // A difference of means that is only the rounding of two equal sums is none.
    if verdict.effect.abs() <= 1e-12 * verdict.base.abs().max(verdict.head.abs()) {
        verdict.effect = 0.0;
    }
    verdict.call = Call::NoEvidence;
    verdict
}
