//! The incremental model of IDHP, identified online by recursive least squares (Zhou, van
//! Kampen & Chu 2018, §2-3; the recursion as Teirlinck's IDHP implements it, `agents/idhp/model.py`
//! of CasperTeirlinck/RLFC-SACIDHP, and as Ljung & Söderström 1983 state RLS with forgetting).
//!
//! The plant's one-step map `x(t+1) = f(x(t), u(t))`, linearised about the last step, gives
//! the incremental model
//!
//! `Δx(t+1) ≈ F(t−1) Δx(t) + G(t−1) Δu(t)`, `Δx(t) = x(t) − x(t−1)`, `Δu(t) = u(t) − u(t−1)`,
//!
//! with `F = ∂f/∂x` and `G = ∂f/∂u` at `(x(t−1), u(t−1))`. With the regressor
//! `X(t) = [Δx(t); Δu(t)]` and the parameters `Θ = [F G]ᵀ` (`(m + n) × m`), each measured
//! transition updates
//!
//! - `ε(t) = Δx(t+1)ᵀ − X(t)ᵀ Θ(t−1)` (the innovation),
//! - `Θ(t) = Θ(t−1) + Cov(t−1) X(t) ε(t) / (γ_RLS + X(t)ᵀ Cov(t−1) X(t))`,
//! - `Cov(t) = [Cov(t−1) − Cov(t−1) X(t) X(t)ᵀ Cov(t−1) / (γ_RLS + X(t)ᵀ Cov(t−1) X(t))] / γ_RLS`,
//!
//! from `Θ(0) = 0` and `Cov(0) = c₀ I`. On a linear plant `x(t+1) = A x(t) + B u(t)` the model
//! is exact with `F = A`, `G = B`. Allocation-free: every buffer is sized once.

use crate::algorithm::learner::layers::dot;

/// The identified model `Θ = [F G]ᵀ`, its covariance and the scratch of an update.
#[derive(Clone, Debug)]
pub struct Rls {
    /// `m`, `n`.
    m: usize,
    n: usize,
    /// `γ_RLS ∈ (0, 1]`, the forgetting factor.
    forgetting: f64,
    /// `Θ`, `(m + n) × m` row by row: rows `0..m` are `Fᵀ`, rows `m..m+n` are `Gᵀ`.
    theta: Vec<f64>,
    /// `Cov`, `(m + n) × (m + n)` row by row, symmetric.
    cov: Vec<f64>,
    /// Scratch: the regressor `X` (length `m + n`).
    x: Vec<f64>,
    /// Scratch: `Cov X` (length `m + n`).
    cov_x: Vec<f64>,
    /// The last innovation `ε` (length `m`).
    epsilon: Vec<f64>,
    /// Updates taken.
    updates: u64,
}

impl Rls {
    /// The model of a plant with `m` states and `n` controls, `Θ = 0`, `Cov = c₀ I`, with the
    /// forgetting factor `forgetting`.
    pub fn new(m: usize, n: usize, forgetting: f64, covariance: f64) -> Self {
        let k = m + n;
        let mut cov = vec![0.0; k * k];
        for i in 0..k {
            cov[i * k + i] = covariance;
        }
        Self {
            m,
            n,
            forgetting,
            theta: vec![0.0; k * m],
            cov,
            x: vec![0.0; k],
            cov_x: vec![0.0; k],
            epsilon: vec![0.0; m],
            updates: 0,
        }
    }

    /// `F_ij = ∂x_i(t+1)/∂x_j(t)` as identified.
    #[inline]
    pub fn f(&self, i: usize, j: usize) -> f64 {
        self.theta[j * self.m + i]
    }

    /// `G_il = ∂x_i(t+1)/∂u_l(t)` as identified.
    #[inline]
    pub fn g(&self, i: usize, l: usize) -> f64 {
        self.theta[(self.m + l) * self.m + i]
    }

    /// `F` (`m × m`) and `G` (`m × n`), row by row. Allocates: for tests and traces.
    pub fn matrices(&self) -> (Vec<f64>, Vec<f64>) {
        let (m, n) = (self.m, self.n);
        let f = (0..m * m).map(|k| self.f(k / m, k % m)).collect();
        let g = (0..m * n).map(|k| self.g(k / n, k % n)).collect();
        (f, g)
    }

    /// `Θ` and `Cov` as they are (row by row).
    pub fn parameters(&self) -> (&[f64], &[f64]) {
        (&self.theta, &self.cov)
    }

    /// The innovation `ε` of the last update.
    pub fn innovation(&self) -> &[f64] {
        &self.epsilon
    }

    /// Updates taken so far.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// One update from the measured increments `Δx(t) = dx`, `Δu(t) = du` and
    /// `Δx(t+1) = dx_next` (the recursion of the module's documentation).
    pub fn update(&mut self, dx: &[f64], du: &[f64], dx_next: &[f64]) {
        let (m, k) = (self.m, self.m + self.n);
        self.x[..m].copy_from_slice(dx);
        self.x[m..].copy_from_slice(du);
        // ε = Δx(t+1) − Θᵀ X.
        for (j, e) in self.epsilon.iter_mut().enumerate() {
            let mut pred = 0.0;
            for (i, xi) in self.x.iter().enumerate() {
                pred += xi * self.theta[i * m + j];
            }
            *e = dx_next[j] - pred;
        }
        // Cov X and the denominator γ + Xᵀ Cov X.
        for (c, row) in self.cov_x.iter_mut().zip(self.cov.chunks_exact(k)) {
            *c = dot(row, &self.x);
        }
        let denom = self.forgetting + dot(&self.x, &self.cov_x);
        for (i, c) in self.cov_x.iter().enumerate() {
            let gain = c / denom;
            for (t, e) in self.theta[i * m..(i + 1) * m].iter_mut().zip(&self.epsilon) {
                *t += gain * e;
            }
        }
        for (i, ci) in self.cov_x.iter().enumerate() {
            for (c, cj) in self.cov[i * k..(i + 1) * k].iter_mut().zip(&self.cov_x) {
                *c = (*c - ci * cj / denom) / self.forgetting;
            }
        }
        self.updates += 1;
    }
}
