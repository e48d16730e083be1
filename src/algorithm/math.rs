//! Small dense linear algebra for the per-step loop, and the setup-time spectra (via nalgebra).

use nalgebra::DMatrix;

/// A dense row-major matrix. Row `l` is hidden unit `l` wherever it holds network weights (`docs/algorithm.md`).
#[derive(Clone, Debug, PartialEq)]
pub struct Mat {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl Mat {
    /// A `rows × cols` matrix of zeros.
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Self {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    /// A matrix from its rows; `None` if the rows are ragged.
    pub fn from_rows(rows: &[Vec<f64>]) -> Option<Self> {
        let cols = rows.first().map_or(0, Vec::len);
        if rows.iter().any(|r| r.len() != cols) {
            return None;
        }
        Some(Self {
            rows: rows.len(),
            cols,
            data: rows.concat(),
        })
    }

    /// The rows as nested vectors (the results-file layout).
    pub fn to_rows(&self) -> Vec<Vec<f64>> {
        self.data
            .chunks(self.cols.max(1))
            .map(<[f64]>::to_vec)
            .collect()
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Row `i`.
    #[inline]
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.cols..(i + 1) * self.cols]
    }

    /// Row `i`, mutable.
    #[inline]
    pub fn row_mut(&mut self, i: usize) -> &mut [f64] {
        &mut self.data[i * self.cols..(i + 1) * self.cols]
    }

    /// Entry `(i, j)`.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i * self.cols + j]
    }

    /// All entries, row-major.
    #[inline]
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// All entries, row-major, mutable.
    #[inline]
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.data
    }

    /// The largest singular value `σ_max` (spectral norm).
    pub fn spectral_norm(&self) -> f64 {
        if self.data.is_empty() {
            return 0.0;
        }
        DMatrix::from_row_slice(self.rows, self.cols, &self.data)
            .singular_values()
            .max()
    }
}

/// The largest eigenvalue of the symmetric `n × n` matrix `a` (row-major), by cyclic Jacobi
/// rotations in place (`a` is overwritten). No allocation: for the per-step loop, where the
/// trigger's `L_a` follows learned input weights (`docs/algorithm.md`). Accurate to rounding.
pub fn symmetric_max_eigen_in_place(a: &mut [f64], n: usize) -> f64 {
    debug_assert_eq!(a.len(), n * n);
    for _sweep in 0..64 {
        let mut off = 0.0;
        let mut diag = 0.0;
        for i in 0..n {
            diag += a[i * n + i] * a[i * n + i];
            for j in i + 1..n {
                off += a[i * n + j] * a[i * n + j];
            }
        }
        if off <= 1e-32 * diag || off == 0.0 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                let (app, aqq) = (a[p * n + p], a[q * n + q]);
                let theta = (aqq - app) / (2.0 * apq);
                let t = 1.0_f64.copysign(theta) / (theta.abs() + theta.hypot(1.0));
                let c = 1.0 / t.hypot(1.0);
                let s = t * c;
                for k in 0..n {
                    if k != p && k != q {
                        let (akp, akq) = (a[k * n + p], a[k * n + q]);
                        let kp = c * akp - s * akq;
                        let kq = s * akp + c * akq;
                        a[k * n + p] = kp;
                        a[p * n + k] = kp;
                        a[k * n + q] = kq;
                        a[q * n + k] = kq;
                    }
                }
                a[p * n + p] = app - t * apq;
                a[q * n + q] = aqq + t * apq;
                a[p * n + q] = 0.0;
                a[q * n + p] = 0.0;
            }
        }
    }
    (0..n)
        .map(|i| a[i * n + i])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// `σ_max(τ D)` of a `rows × cols` row-major matrix `τ` with its columns scaled by
/// `D = diag(col_scale)`, without allocating: the square root of the top eigenvalue of
/// `D τᵀ τ D`, built in `gram` (`cols²` entries).
pub fn spectral_norm_in(tau: &[f64], cols: usize, col_scale: &[f64], gram: &mut [f64]) -> f64 {
    if tau.is_empty() || cols == 0 {
        return 0.0;
    }
    gram.fill(0.0);
    for row in tau.chunks_exact(cols) {
        for i in 0..cols {
            for j in i..cols {
                gram[i * cols + j] += row[i] * row[j];
            }
        }
    }
    for i in 0..cols {
        for j in i..cols {
            gram[i * cols + j] *= col_scale[i] * col_scale[j];
        }
        for j in 0..i {
            gram[i * cols + j] = gram[j * cols + i];
        }
    }
    symmetric_max_eigen_in_place(gram, cols).max(0.0).sqrt()
}

/// `dst ← src` for the short vectors of a step (states, controls): element by element up to
/// 8 elements, where `copy_from_slice` calls `memcpy`, which costs more than the copy.
#[inline(always)]
pub fn copy_short(dst: &mut [f64], src: &[f64]) {
    assert_eq!(dst.len(), src.len(), "copy_short: lengths differ");
    match dst.len() {
        1 => dst[0] = src[0],
        2 => {
            dst[0] = src[0];
            dst[1] = src[1];
        }
        3..=8 => {
            for (d, s) in dst.iter_mut().zip(src) {
                *d = *s;
            }
        }
        _ => dst.copy_from_slice(src),
    }
}

/// Dot product.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Squared Euclidean norm.
#[inline]
pub fn norm_sq(a: &[f64]) -> f64 {
    dot(a, a)
}

/// Euclidean norm `‖a‖`, safe from overflow and underflow: `norm_sq(a).sqrt()`, bit for bit,
/// whenever that is a positive finite number (or `a` is zero); otherwise (`Σ a²` overflowed to
/// infinity, or underflowed to 0 for a nonzero `a`) the same norm computed on `a` scaled by
/// its largest magnitude. A NaN or an infinity in `a` gives a NaN or an infinity.
#[inline]
pub fn norm(a: &[f64]) -> f64 {
    let plain = norm_sq(a).sqrt();
    if plain.is_finite() && (plain > 0.0 || a.iter().all(|v| *v == 0.0)) {
        return plain;
    }
    scaled_norm(a)
}

#[cold]
fn scaled_norm(a: &[f64]) -> f64 {
    let big = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if !big.is_finite() || big == 0.0 || a.iter().any(|v| v.is_nan()) {
        return norm_sq(a).sqrt();
    }
    let s: f64 = a.iter().map(|v| (v / big) * (v / big)).sum();
    big * s.sqrt()
}

/// Squared Euclidean distance `‖a - b‖²`.
#[inline]
pub fn dist_sq(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The quadratic form `vᵀ M v` for a square row-major `M` of side `v.len()`.
#[inline]
pub fn quad_form(m: &[f64], v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mut s = 0.0;
    for (row, vi) in m.chunks_exact(v.len()).zip(v) {
        s += vi * dot(row, v);
    }
    s
}

/// The extreme eigenvalues `(λ_min, λ_max)` of a symmetric row-major matrix of side `n`;
/// `None` if it is empty, not square or not symmetric (to 1e-12 relative).
pub fn symmetric_eigen_range(m: &[f64], n: usize) -> Option<(f64, f64)> {
    if n == 0 || m.len() != n * n || m.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let scale = m.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1.0);
    for i in 0..n {
        for j in 0..i {
            if (m[i * n + j] - m[j * n + i]).abs() > 1e-12 * scale {
                return None;
            }
        }
    }
    let e = DMatrix::from_row_slice(n, n, m).symmetric_eigenvalues();
    Some((e.min(), e.max()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithm::sigmoid::bipolar_sigmoid;

    #[test]
    fn bipolar_sigmoid_is_tanh_of_half_the_input() {
        // (1 - e^-s)/(1 + e^-s) = tanh(s/2), to rounding, odd, and saturating without NaN
        // where e^-s overflows.
        for i in -2000..=2000 {
            let s = i as f64 / 50.0;
            assert!(
                (bipolar_sigmoid(s) - (0.5 * s).tanh()).abs() < 4e-16,
                "s = {s}"
            );
            assert_eq!(bipolar_sigmoid(-s), -bipolar_sigmoid(s));
        }
        assert_eq!(bipolar_sigmoid(-1e6), -1.0);
        assert_eq!(bipolar_sigmoid(1e300), 1.0);
        assert_eq!(bipolar_sigmoid(0.0), 0.0);
    }

    #[test]
    fn bipolar_sigmoid_keeps_small_arguments() {
        // Near the origin φ(s) ≈ s/2: the controller's output must not round to 0 while the
        // state is small but nonzero. Relative error against tanh(s/2) at most 1e-15 for |s|
        // from 1e-300 to 1, on a logarithmic grid (the paper's form gives exactly 0 below
        // 1.1e-16, a relative error of 1).
        let mut worst = 0.0f64;
        for i in 0..=3000 {
            let s = 10f64.powf(-300.0 + 0.1 * i as f64);
            for s in [s, -s] {
                let rel = ((bipolar_sigmoid(s) - (0.5 * s).tanh()) / (0.5 * s).tanh()).abs();
                worst = worst.max(rel);
            }
        }
        assert!(worst <= 1e-15, "worst relative error {worst:e}");
        assert_eq!(bipolar_sigmoid(f64::MIN_POSITIVE), 0.5 * f64::MIN_POSITIVE);
    }

    #[test]
    fn norm_is_the_plain_norm_unless_it_overflows() {
        // The same bits as the plain formula wherever that works, so results do not move.
        for x in [
            [3.0, 4.0],
            [-1.0, 1.0],
            [1e-3, 2.5e2],
            [1e150, 1e150],
            [0.0, 0.0],
        ] {
            assert_eq!(norm(&x).to_bits(), norm_sq(&x).sqrt().to_bits());
        }
        // Past √Σx² ≈ 1.3e154 the plain formula overflows; below ~1e-162 it underflows.
        assert_eq!(norm(&[1e160, 0.0]), 1e160);
        assert!((norm(&[3e200, 4e200]) / 5e200 - 1.0).abs() < 1e-15);
        assert!((norm(&[3e-200, 4e-200]) / 5e-200 - 1.0).abs() < 1e-15);
        assert_eq!(norm(&[f64::MAX, f64::MAX]), f64::INFINITY);
        assert!(norm(&[f64::NAN, 1.0]).is_nan());
        assert_eq!(norm(&[f64::INFINITY, 1.0]), f64::INFINITY);
    }

    #[test]
    fn spectral_norm_of_a_diagonal_matrix_is_its_largest_entry() {
        let m = Mat::from_rows(&[vec![3.0, 0.0], vec![0.0, -5.0], vec![0.0, 0.0]]).unwrap();
        assert!((m.spectral_norm() - 5.0).abs() < 1e-12);
    }

    #[test]
    fn eigen_range_rejects_asymmetric_matrices() {
        assert_eq!(symmetric_eigen_range(&[1.0, 2.0, 0.0, 1.0], 2), None);
        let (lo, hi) = symmetric_eigen_range(&[2.0, 1.0, 1.0, 2.0], 2).unwrap();
        assert!((lo - 1.0).abs() < 1e-12 && (hi - 3.0).abs() < 1e-12);
    }

    #[test]
    fn quad_form_matches_expansion() {
        let m = [1.0, 2.0, 2.0, 5.0];
        let v = [0.5, -1.5];
        let direct = 0.5 * 0.5 * 1.0 + 2.0 * 2.0 * 0.5 * -1.5 + 5.0 * 1.5 * 1.5;
        assert!((quad_form(&m, &v) - direct).abs() < 1e-15);
    }
}
