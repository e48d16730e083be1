//! Tests of significance for two samples of runs, and their intervals: what `compare` needs to
//! tell a change of behaviour from a different sample of seeds.
//!
//! Why these tests: a cell holds tens to hundreds of runs whose metrics are skewed (costs),
//! bounded (rates), discrete with many ties (trials, successes), sometimes constant (every run
//! succeeds). Tests that assume normality are unreliable there, so:
//!
//! - a difference of means, independent samples: a **permutation test** of the pooled values
//!   (exchangeable under the null hypothesis of one distribution), two-sided, Monte Carlo with
//!   the `+1` correction, which keeps it valid at any number of permutations (Phipson & Smyth
//!   2010); ties and constant samples need no special case;
//! - a difference of means, paired samples (the same seeds in both files): a **sign-flip
//!   permutation test** of the per-seed differences (symmetric about 0 under the null);
//! - a difference of proportions (success), independent: **Fisher's exact test**, with
//!   **Newcombe's hybrid score interval** (his method 10, from two Wilson intervals);
//! - paired proportions: **McNemar's exact test** (a binomial test of the discordant pairs);
//! - intervals of a difference of means: the **percentile bootstrap** (each sample resampled
//!   on its own, or the differences for paired samples), seeded;
//! - many tests at once: **Holm's step-down correction** of the p-values, which controls the
//!   family-wise error rate without assuming independence between tests.
//!
//! Every random draw is seeded: the same inputs give the same bits.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{Rng, SeedableRng};

/// The fewest Monte Carlo permutations of a test.
pub const MIN_PERMUTATIONS: usize = 9_999;

/// The most Monte Carlo permutations of a test.
pub const MAX_PERMUTATIONS: usize = 99_999;

/// Resamples of a bootstrap interval of a difference.
pub const BOOTSTRAP_RESAMPLES: usize = 2_000;

/// Permutations for one of `tests` tests at family-wise level `alpha`: enough that the smallest
/// attainable p-value, `1 / (B + 1)`, is a twentieth of Holm's first threshold `alpha / tests`,
/// between [`MIN_PERMUTATIONS`] and [`MAX_PERMUTATIONS`].
pub fn permutations_for(tests: usize, alpha: f64) -> usize {
    let wanted = (20.0 * tests.max(1) as f64 / alpha).ceil();
    (wanted as usize).clamp(MIN_PERMUTATIONS, MAX_PERMUTATIONS)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// A uniform index in `[0, n)` (`n ≥ 1`), unbiased (Lemire's multiply-and-shift with
/// rejection).
fn below(rng: &mut Xoshiro256PlusPlus, n: usize) -> usize {
    let n = n as u64;
    loop {
        let m = u128::from(rng.next_u64()) * u128::from(n);
        if (m as u64) >= n.wrapping_neg() % n {
            return (m >> 64) as usize;
        }
    }
}

/// The two-sided p-value of `mean(b) − mean(a)` under the hypothesis that `a` and `b` are
/// samples of one distribution: a permutation test with `permutations` random relabellings of
/// the pooled values, `p = (1 + #{|T*| ≥ |T|}) / (1 + B)`. Both samples need a value.
pub fn permutation_p(a: &[f64], b: &[f64], permutations: usize, seed: u64) -> f64 {
    assert!(
        !a.is_empty() && !b.is_empty(),
        "permutation_p: an empty sample"
    );
    let observed = (mean(b) - mean(a)).abs();
    let mut pooled: Vec<f64> = a.iter().chain(b).copied().collect();
    let total: f64 = pooled.iter().sum();
    let (na, n) = (a.len(), pooled.len());
    // A relative tolerance, so that a relabelling with the same difference up to rounding
    // counts as at least as extreme (ties are the rule with discrete metrics).
    let tolerance = 1e-12 * (observed.abs() + total.abs() / n as f64 + f64::MIN_POSITIVE);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut extreme = 0usize;
    for _ in 0..permutations {
        // The first `na` places of a partial Fisher-Yates shuffle are a uniform subset.
        let mut sum_a = 0.0;
        for i in 0..na {
            let j = i + below(&mut rng, n - i);
            pooled.swap(i, j);
            sum_a += pooled[i];
        }
        let ma = sum_a / na as f64;
        let mb = (total - sum_a) / (n - na) as f64;
        if (mb - ma).abs() >= observed - tolerance {
            extreme += 1;
        }
    }
    (1 + extreme) as f64 / (1 + permutations) as f64
}

/// The two-sided p-value of `mean(d)` under the hypothesis that each difference `d_i` is as
/// likely `+d_i` as `−d_i` (paired samples of one distribution): a sign-flip permutation test,
/// `p = (1 + #{|T*| ≥ |T|}) / (1 + B)`. An all-zero `d` gives 1.
pub fn sign_flip_p(d: &[f64], permutations: usize, seed: u64) -> f64 {
    assert!(!d.is_empty(), "sign_flip_p: no difference");
    let observed = mean(d).abs();
    if d.iter().all(|v| *v == 0.0) {
        return 1.0;
    }
    let scale: f64 = d.iter().map(|v| v.abs()).sum::<f64>() / d.len() as f64;
    let tolerance = 1e-12 * (scale + f64::MIN_POSITIVE);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut extreme = 0usize;
    for _ in 0..permutations {
        let mut sum = 0.0;
        let mut bits = 0u64;
        for (i, v) in d.iter().enumerate() {
            if i % 64 == 0 {
                bits = rng.next_u64();
            }
            sum += if bits & 1 == 1 { *v } else { -*v };
            bits >>= 1;
        }
        if (sum / d.len() as f64).abs() >= observed - tolerance {
            extreme += 1;
        }
    }
    (1 + extreme) as f64 / (1 + permutations) as f64
}

/// `ln(k!)`, summed exactly enough for the hypergeometric tails of a few thousand runs.
fn ln_factorial(k: usize) -> f64 {
    (2..=k).map(|i| (i as f64).ln()).sum()
}

/// The two-sided p-value of Fisher's exact test of `x1` successes in `n1` against `x2` in
/// `n2`: the probability, given both margins, of every table no more likely than the one
/// observed.
pub fn fisher_exact_p(x1: usize, n1: usize, x2: usize, n2: usize) -> f64 {
    assert!(
        x1 <= n1 && x2 <= n2,
        "fisher_exact_p: more successes than runs"
    );
    let (n, k) = (n1 + n2, x1 + x2);
    if n1 == 0 || n2 == 0 || k == 0 || k == n {
        return 1.0;
    }
    let ln_choose = |a: usize, b: usize| ln_factorial(a) - ln_factorial(b) - ln_factorial(a - b);
    let total = ln_choose(n, k);
    let ln_p = |x: usize| ln_choose(n1, x) + ln_choose(n2, k - x) - total;
    let observed = ln_p(x1);
    let (lo, hi) = (k.saturating_sub(n2), k.min(n1));
    let mut p = 0.0;
    for x in lo..=hi {
        let l = ln_p(x);
        // Tables as likely as the observed one up to rounding count with it.
        if l <= observed + 1e-7 {
            p += l.exp();
        }
    }
    p.min(1.0)
}

/// The two-sided p-value of McNemar's exact test of paired successes: `b` pairs succeeded in
/// the base only, `c` in the head only; under the null hypothesis each discordant pair is
/// either with probability ½, so `p = min(1, 2 · P(Bin(b + c, ½) ≤ min(b, c)))`.
pub fn mcnemar_exact_p(b: usize, c: usize) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    let ln_choose = |a: usize, k: usize| ln_factorial(a) - ln_factorial(k) - ln_factorial(a - k);
    let tail: f64 = (0..=b.min(c))
        .map(|k| (ln_choose(n, k) - n as f64 * std::f64::consts::LN_2).exp())
        .sum();
    (2.0 * tail).min(1.0)
}

/// Newcombe's hybrid score interval (95 %) for `x2/n2 − x1/n1` (his method 10, 1998), built
/// from the two Wilson intervals; it stays within `[-1, 1]` and behaves at 0 and at `n`
/// successes, where the plain Wald interval collapses.
pub fn newcombe_interval(x1: usize, n1: usize, x2: usize, n2: usize) -> (f64, f64) {
    let (l1, u1) = super::wilson_interval(x1, n1);
    let (l2, u2) = super::wilson_interval(x2, n2);
    let (p1, p2) = (x1 as f64 / n1.max(1) as f64, x2 as f64 / n2.max(1) as f64);
    let d = p2 - p1;
    let lo = d - ((p2 - l2).powi(2) + (u1 - p1).powi(2)).sqrt();
    let hi = d + ((u2 - p2).powi(2) + (p1 - l1).powi(2)).sqrt();
    (lo.max(-1.0), hi.min(1.0))
}

/// A 95 % percentile-bootstrap interval for `mean(b) − mean(a)`, each sample resampled on its
/// own ([`BOOTSTRAP_RESAMPLES`] times, seeded).
pub fn bootstrap_difference_ci(a: &[f64], b: &[f64], seed: u64) -> (f64, f64) {
    assert!(
        !a.is_empty() && !b.is_empty(),
        "bootstrap_difference_ci: an empty sample"
    );
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut draws: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| {
            let ma = (0..a.len())
                .map(|_| a[below(&mut rng, a.len())])
                .sum::<f64>()
                / a.len() as f64;
            let mb = (0..b.len())
                .map(|_| b[below(&mut rng, b.len())])
                .sum::<f64>()
                / b.len() as f64;
            mb - ma
        })
        .collect();
    draws.sort_by(f64::total_cmp);
    let at = |q: f64| draws[(q * (BOOTSTRAP_RESAMPLES - 1) as f64).round() as usize];
    (at(0.025), at(0.975))
}

/// Holm's step-down adjustment of `p` (in any order): the adjusted p-value of the i-th
/// smallest is `max_{j ≤ i} min(1, (m − j + 1) · p_(j))`; a test is significant at family-wise
/// level α when its adjusted p-value is below α.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let mut adjusted = vec![0.0; m];
    let mut running = 0.0f64;
    for (rank, &i) in order.iter().enumerate() {
        running = running.max(((m - rank) as f64 * p[i]).min(1.0));
        adjusted[i] = running;
    }
    adjusted
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fisher_matches_known_tables() {
        // The tea-tasting table (3 of 4 against 1 of 4): p = 0.4857 two-sided.
        assert!((fisher_exact_p(3, 4, 1, 4) - 0.485_714_285_714).abs() < 1e-9);
        // 10/10 against 0/10: p = 2 / C(20, 10) = 1.0825e-5.
        assert!((fisher_exact_p(10, 10, 0, 10) - 2.0 / 184_756.0).abs() < 1e-15);
        assert_eq!(fisher_exact_p(5, 10, 5, 10), 1.0);
        assert_eq!(fisher_exact_p(10, 10, 10, 10), 1.0);
    }

    #[test]
    fn mcnemar_is_a_binomial_test_of_the_discordant_pairs() {
        // 0 against 6 discordant pairs: 2 · 0.5^6.
        assert!((mcnemar_exact_p(0, 6) - 2.0 / 64.0).abs() < 1e-15);
        assert_eq!(mcnemar_exact_p(3, 3), 1.0);
        assert_eq!(mcnemar_exact_p(0, 0), 1.0);
    }

    #[test]
    fn newcombe_brackets_the_difference_and_stays_in_range() {
        let (lo, hi) = newcombe_interval(99, 100, 100, 100);
        assert!(
            lo < 0.01 && hi > 0.01 && lo > -1.0 && hi <= 1.0,
            "{lo} {hi}"
        );
        // Newcombe (1998), table II, example (a): 56/70 − 48/80 = 0.2, [0.0524, 0.3339].
        let (lo, hi) = newcombe_interval(48, 80, 56, 70);
        assert!(
            (lo - 0.0524).abs() < 5e-4 && (hi - 0.3339).abs() < 5e-4,
            "{lo} {hi}"
        );
    }

    #[test]
    fn holm_adjusts_step_down_and_stays_monotone() {
        let adjusted = holm(&[0.01, 0.04, 0.03, 0.005]);
        assert_eq!(adjusted, vec![0.03, 0.06, 0.06, 0.02]);
        assert_eq!(holm(&[]), Vec::<f64>::new());
    }

    #[test]
    fn permutation_tests_see_a_shift_and_not_a_relabelling() {
        let a: Vec<f64> = (0..20).map(|i| i as f64).collect();
        let b: Vec<f64> = a.iter().map(|v| v + 15.0).collect();
        assert!(permutation_p(&a, &b, 9_999, 1) < 1e-3);
        assert_eq!(permutation_p(&a, &a, 9_999, 1), 1.0);
        let constant = vec![3.0; 10];
        assert_eq!(permutation_p(&constant, &constant, 999, 2), 1.0);
        let d: Vec<f64> = (0..20).map(|i| 1.0 + (i % 3) as f64).collect();
        assert!(sign_flip_p(&d, 9_999, 3) < 1e-3);
        assert_eq!(sign_flip_p(&[0.0; 5], 999, 3), 1.0);
    }

    /// Samples drawn from one distribution are called different at most at the nominal rate;
    /// a shifted one is called different nearly always.
    #[test]
    fn false_alarms_stay_at_the_nominal_level_and_shifts_are_found() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(42);
        // A skewed, tied distribution like a cell's trials: exponential, rounded.
        let mut draw = |shift: f64| -> Vec<f64> {
            (0..20)
                .map(|_| {
                    let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
                    (-(1.0 - u).ln() * 10.0).round() + shift
                })
                .collect()
        };
        let trials = 300;
        let (mut false_alarms, mut paired_false, mut found) = (0, 0, 0);
        for t in 0..trials {
            let (a, b) = (draw(0.0), draw(0.0));
            if permutation_p(&a, &b, 999, t) < 0.05 {
                false_alarms += 1;
            }
            let d: Vec<f64> = a.iter().zip(&b).map(|(x, y)| y - x).collect();
            if sign_flip_p(&d, 999, t) < 0.05 {
                paired_false += 1;
            }
            let shifted = draw(12.0);
            if permutation_p(&a, &shifted, 999, t) < 0.05 {
                found += 1;
            }
        }
        // At most the nominal 5 % plus three binomial standard errors (3.8 %) over 300 trials.
        let limit = (0.05 + 3.0 * (0.05f64 * 0.95 / trials as f64).sqrt()) * trials as f64;
        assert!(
            (false_alarms as f64) <= limit,
            "{false_alarms} false alarms of {trials}"
        );
        assert!((paired_false as f64) <= limit, "{paired_false} of {trials}");
        assert!(
            found as f64 >= 0.9 * trials as f64,
            "{found} of {trials} shifts found"
        );
        // Fisher's exact test is conservative: at most the nominal rate for equal rates.
        let mut fisher_false = 0;
        let mut rate = |p: f64| {
            (0..50)
                .filter(|_| ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64) < p)
                .count()
        };
        for _ in 0..trials {
            if fisher_exact_p(rate(0.8), 50, rate(0.8), 50) < 0.05 {
                fisher_false += 1;
            }
        }
        assert!((fisher_false as f64) <= limit, "{fisher_false} of {trials}");
    }

    #[test]
    fn the_bootstrap_interval_covers_the_difference() {
        let a: Vec<f64> = (0..30).map(|i| (i % 7) as f64).collect();
        let b: Vec<f64> = a.iter().map(|v| v + 2.0).collect();
        let (lo, hi) = bootstrap_difference_ci(&a, &b, 5);
        assert!(lo < 2.0 && hi > 2.0 && lo > 0.0, "{lo} {hi}");
        assert_eq!(bootstrap_difference_ci(&a, &b, 5), (lo, hi), "seeded");
    }

    #[test]
    fn permutations_grow_with_the_number_of_tests() {
        assert_eq!(permutations_for(1, 0.05), MIN_PERMUTATIONS);
        assert_eq!(
            permutations_for(1_000, 0.05),
            400_000usize.min(MAX_PERMUTATIONS)
        );
        assert_eq!(permutations_for(128, 0.05), 51_200);
    }
}
