//! Statistics over seeds: interquartile mean, a seeded bootstrap confidence interval for the
//! mean, and the Wilson interval for a rate.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

/// Resamples of the bootstrap.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// The interquartile mean of `sorted` (ascending): the mean of the middle half, with the
/// boundary observations weighted fractionally so that it is defined for any `n ≥ 1`.
pub fn interquartile_mean(sorted: &[f64]) -> f64 {
    let n = sorted.len() as f64;
    let (lo, hi) = (0.25 * n, 0.75 * n);
    let mut sum = 0.0;
    for (i, v) in sorted.iter().enumerate() {
        // The share of observation i (covering [i, i+1)) inside [lo, hi).
        let w = ((i + 1) as f64).min(hi) - (i as f64).max(lo);
        if w > 0.0 {
            sum += w * v;
        }
    }
    sum / (hi - lo)
}

/// A 95 % percentile-bootstrap confidence interval for the mean of `values`, from
/// [`BOOTSTRAP_RESAMPLES`] resamples drawn with the given `seed` (so the interval is
/// reproducible). A single value gives a zero-width interval.
///
/// When every value has the same bits, every resample sums the same terms in the same order,
/// so each resampled mean is exactly `Σ values / n` and the interval is that point: it is
/// returned without drawing (the same bits as drawing; most metrics of a one-step bench are
/// constant, and the draws were most of its time).
pub fn bootstrap_mean_ci(values: &[f64], seed: u64) -> (f64, f64) {
    let n = values.len();
    if n <= 1 {
        let v = values.first().copied().unwrap_or(0.0);
        return (v, v);
    }
    if values.iter().all(|v| v.to_bits() == values[0].to_bits()) {
        let m = values.iter().sum::<f64>() / n as f64;
        return (m, m);
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    // Resample r is the r-th run of n draws, summed in draw order from −0 (as `Sum` does).
    // LANES resamples are drawn, then summed side by side: the same sums in the same order,
    // without one long chain of dependent additions.
    const LANES: usize = 4;
    let mut draws = vec![0usize; LANES * n];
    let mut means = Vec::with_capacity(BOOTSTRAP_RESAMPLES);
    while means.len() < BOOTSTRAP_RESAMPLES {
        let lanes = LANES.min(BOOTSTRAP_RESAMPLES - means.len());
        for d in draws[..lanes * n].iter_mut() {
            *d = rng.random_range(0..n);
        }
        let mut sums = [-0.0f64; LANES];
        for i in 0..n {
            for (lane, sum) in sums[..lanes].iter_mut().enumerate() {
                *sum += values[draws[lane * n + i]];
            }
        }
        means.extend(sums[..lanes].iter().map(|s| s / n as f64));
    }
    means.sort_by(f64::total_cmp);
    let at = |q: f64| {
        let i = (q * (BOOTSTRAP_RESAMPLES - 1) as f64).round() as usize;
        means[i]
    };
    (at(0.025), at(0.975))
}

/// The Wilson score interval (95 %) for `successes` out of `n`; `(0, 1)` when `n = 0`.
pub fn wilson_interval(successes: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.959_963_984_540_054_f64;
    let n = n as f64;
    let p = successes as f64 / n;
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    // At 0 or n successes the bound is exactly 0 or 1; rounding would leave 1 - ε.
    let lo = if successes == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if successes as f64 == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iqm_of_a_multiple_of_four_is_the_mean_of_the_middle_half() {
        let v: Vec<f64> = (1..=8).map(f64::from).collect();
        assert_eq!(interquartile_mean(&v), (3.0 + 4.0 + 5.0 + 6.0) / 4.0);
        // Outliers do not move it.
        let w = [1.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 1e9];
        assert_eq!(interquartile_mean(&w), (4.0 + 5.0 + 6.0 + 7.0) / 4.0);
        assert_eq!(interquartile_mean(&[2.5]), 2.5);
    }

    #[test]
    fn wilson_matches_a_known_value() {
        // 15 of 20: Wilson 95 % interval (0.5313, 0.8881).
        let (lo, hi) = wilson_interval(15, 20);
        assert!(
            (lo - 0.5313).abs() < 1e-4 && (hi - 0.8881).abs() < 1e-4,
            "{lo} {hi}"
        );
        assert_eq!(wilson_interval(0, 0), (0.0, 1.0));
        assert_eq!(wilson_interval(0, 10).0, 0.0);
        assert_eq!(wilson_interval(10, 10).1, 1.0);
    }

    #[test]
    fn bootstrap_is_seeded_and_brackets_the_mean() {
        let v: Vec<f64> = (0..30).map(|i| (i * i % 17) as f64).collect();
        let mean = v.iter().sum::<f64>() / 30.0;
        let (lo, hi) = bootstrap_mean_ci(&v, 9);
        assert!(lo < mean && mean < hi);
        assert_eq!((lo, hi), bootstrap_mean_ci(&v, 9));
    }

    #[test]
    fn bootstrap_sums_in_lanes_give_the_one_chain_bits() {
        // Summing LANES resamples side by side must not change a bit of the interval: each
        // resample is still its own draws summed in order from −0. Signed zeros, ties and a
        // huge value (whose sums round) included; n not a multiple of anything.
        let one_chain = |values: &[f64], seed: u64| {
            let n = values.len();
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
                .map(|_| (0..n).map(|_| values[rng.random_range(0..n)]).sum::<f64>() / n as f64)
                .collect();
            means.sort_by(f64::total_cmp);
            let at = |q: f64| means[(q * (BOOTSTRAP_RESAMPLES - 1) as f64).round() as usize];
            (at(0.025).to_bits(), at(0.975).to_bits())
        };
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        for n in [2, 3, 7, 41, 1000] {
            let values: Vec<f64> = (0..n)
                .map(|i| match i % 5 {
                    0 => -0.0,
                    1 => 0.0,
                    2 => 1e300,
                    _ => rng.random_range(-1.0..1.0),
                })
                .collect();
            let (lo, hi) = bootstrap_mean_ci(&values, 11);
            assert_eq!(
                (lo.to_bits(), hi.to_bits()),
                one_chain(&values, 11),
                "n = {n}"
            );
        }
    }

    #[test]
    fn bootstrap_of_a_constant_is_what_drawing_gives() {
        // The shortcut for equal values must return the bits the resampling would: 0.1 summed
        // n times and divided by n is not 0.1, and the drawn means are all that same sum.
        for (v, n) in [(0.1, 1000), (1.0, 7), (-0.0, 5), (3e-300, 40), (2.5, 2)] {
            let values = vec![v; n];
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
            let drawn = (0..n).map(|_| values[rng.random_range(0..n)]).sum::<f64>() / n as f64;
            let (lo, hi) = bootstrap_mean_ci(&values, 4);
            assert_eq!(
                (lo.to_bits(), hi.to_bits()),
                (drawn.to_bits(), drawn.to_bits())
            );
        }
    }
}
