//! GrHDP's three networks and their gradients (He, Ni & Fu 2012, §2.3; equation numbers are
//! that paper's): the action network `u = a(x)`, the goal (reference) network
//! `s = g(x, u)` of eqs. 9-12 and the critic `J = c(x, u, s)` of eqs. 17-19, each a
//! three-layer perceptron with bipolar sigmoid hidden units `φ(z) = (1 − e^{−z}) / (1 + e^{−z})`
//! and no bias (the sums of eqs. 12 and 19 run over the inputs only).
//!
//! Every function here is allocation-free: a [`Pass`] holds one forward evaluation's
//! activations, sized once, and the gradients are written into a [`GrhdpWeights`] of the same
//! shape as the weights.

use crate::algorithm::learner::layers::{dot, fill_uniform};
use crate::algorithm::networks::check_arrays;
use crate::algorithm::sigmoid::bipolar_sigmoid;
use crate::error::Error;
use serde::{Deserialize, Serialize};

/// The sizes of GrHDP's networks on a plant with `m` states and `n` controls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GrhdpDims {
    /// `m`, the state dimension.
    pub m: usize,
    /// `n`, the control dimension.
    pub n: usize,
    /// `N_hc`, the critic's hidden units (eq. 17's `N_h`).
    pub critic_hidden: usize,
    /// The goal network's hidden units (eq. 10's `N_h`).
    pub goal_hidden: usize,
    /// The action network's hidden units.
    pub action_hidden: usize,
}

/// Every weight of GrHDP, each matrix row by row (row `i` is hidden unit `i`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GrhdpWeights {
    /// `w_c^(1)`, `N_hc × (m + n + 1)`: the critic's input weights over `[x; u; s]` (eq. 19).
    pub critic_input: Vec<f64>,
    /// `w_c^(2)`, `N_hc`: the critic's output weights (eq. 17).
    pub critic_output: Vec<f64>,
    /// `w_f^(1)`, `N_hg × (m + n)`: the goal network's input weights over `[x; u]` (eq. 12).
    pub goal_input: Vec<f64>,
    /// `w_f^(2)`, `N_hg`: the goal network's output weights (eq. 10).
    pub goal_output: Vec<f64>,
    /// `w_a^(1)`, `N_ha × m`: the action network's input weights.
    pub action_input: Vec<f64>,
    /// `w_a^(2)`, `n × N_ha`: the action network's output weights.
    pub action_output: Vec<f64>,
}

impl GrhdpWeights {
    /// All zeros in the shape of `d` (the gradients' scratch).
    pub fn zeros(d: GrhdpDims) -> Self {
        let (m, n) = (d.m, d.n);
        Self {
            critic_input: vec![0.0; d.critic_hidden * (m + n + 1)],
            critic_output: vec![0.0; d.critic_hidden],
            goal_input: vec![0.0; d.goal_hidden * (m + n)],
            goal_output: vec![0.0; d.goal_hidden],
            action_input: vec![0.0; d.action_hidden * m],
            action_output: vec![0.0; n * d.action_hidden],
        }
    }

    /// Every weight uniform in `[-range, range]` (0 when `range` is 0) from `rng`, in the
    /// order of the fields (critic, goal, action; input weights before output weights; each
    /// row by row).
    pub fn random<R: rand::Rng + ?Sized>(rng: &mut R, d: GrhdpDims, range: f64) -> Self {
        let mut w = Self::zeros(d);
        fill_uniform(&mut w.arrays_mut(), rng, range);
        w
    }

    /// The six arrays in the order of the fields.
    pub fn arrays(&self) -> [&[f64]; 6] {
        [
            &self.critic_input,
            &self.critic_output,
            &self.goal_input,
            &self.goal_output,
            &self.action_input,
            &self.action_output,
        ]
    }

    /// The six arrays in the order of the fields, mutable.
    pub fn arrays_mut(&mut self) -> [&mut Vec<f64>; 6] {
        [
            &mut self.critic_input,
            &mut self.critic_output,
            &mut self.goal_input,
            &mut self.goal_output,
            &mut self.action_input,
            &mut self.action_output,
        ]
    }

    /// The sizes these weights have on a plant with `m` states and `n` controls; the error
    /// names the array that does not fit.
    pub fn dims(&self, m: usize, n: usize) -> Result<GrhdpDims, Error> {
        let nhc = self.critic_output.len();
        let nhg = self.goal_output.len();
        let nha = self.action_output.len().checked_div(n).unwrap_or(0);
        let d = GrhdpDims {
            m,
            n,
            critic_hidden: nhc,
            goal_hidden: nhg,
            action_hidden: nha,
        };
        if nhc == 0 || nhg == 0 || nha == 0 || n == 0 || m == 0 {
            return Err(Error::bad(
                "weights",
                "grhdp needs at least one hidden unit in every network, one state and \
                 one control",
            ));
        }
        let names = [
            "critic_input",
            "critic_output",
            "goal_input",
            "goal_output",
            "action_input",
            "action_output",
        ];
        check_arrays("grhdp", &names, &self.arrays(), &Self::zeros(d).arrays())?;
        Ok(d)
    }
}

/// One forward evaluation of the three networks and its activations.
#[derive(Clone, Debug)]
pub struct Pass {
    /// The sizes.
    pub dims: GrhdpDims,
    /// The critic's inputs `[x; u; s]` as the networks see them (scaled); the goal network's
    /// are its first `m + n`, the action network's its first `m`.
    pub input: Vec<f64>,
    /// The action network's hidden layer `g_i = φ(Σ_j w_a,ij^(1) x_j)`.
    pub action_hidden: Vec<f64>,
    /// The action network's output `u` (before the input scale): `φ(v)` with a bipolar output
    /// (Si & Wang 2001's action network), else `v`, with `v = Σ_i w_a,i^(2) g_i`.
    pub u: Vec<f64>,
    /// The goal network's hidden layer `y_i` (eqs. 11-12).
    pub goal_hidden: Vec<f64>,
    /// `s`, the internal reinforcement (eqs. 9-10), in `(−1, 1)`.
    pub s: f64,
    /// The critic's hidden layer `p_i` (eqs. 18-19).
    pub critic_hidden: Vec<f64>,
    /// `J`, the critic's output (eq. 17).
    pub j: f64,
}

impl Pass {
    /// Buffers for the networks of `dims`.
    pub fn new(dims: GrhdpDims) -> Self {
        Self {
            dims,
            input: vec![0.0; dims.m + dims.n + 1],
            action_hidden: vec![0.0; dims.action_hidden],
            u: vec![0.0; dims.n],
            goal_hidden: vec![0.0; dims.goal_hidden],
            s: 0.0,
            critic_hidden: vec![0.0; dims.critic_hidden],
            j: 0.0,
        }
    }

    /// The action network at the scaled state in `input[..m]`: `action_hidden` and `u`.
    pub fn act(&mut self, w: &GrhdpWeights, bipolar: bool) {
        let (m, nha) = (self.dims.m, self.dims.action_hidden);
        let x = &self.input[..m];
        for (g, row) in self
            .action_hidden
            .iter_mut()
            .zip(w.action_input.chunks_exact(m))
        {
            *g = bipolar_sigmoid(dot(row, x));
        }
        for (u, row) in self.u.iter_mut().zip(w.action_output.chunks_exact(nha)) {
            let v = dot(row, &self.action_hidden);
            *u = if bipolar { bipolar_sigmoid(v) } else { v };
        }
    }

    /// The goal network at the scaled `[x; u]` in `input[..m + n]` (eqs. 9-12), then the
    /// critic at `[x; u; s]` (eqs. 17-19): `s` and `J`.
    pub fn value(&mut self, w: &GrhdpWeights) {
        let k = self.dims.m + self.dims.n;
        let xg = &self.input[..k];
        for (y, row) in self
            .goal_hidden
            .iter_mut()
            .zip(w.goal_input.chunks_exact(k))
        {
            *y = bipolar_sigmoid(dot(row, xg)); // eqs. 11-12
        }
        self.s = bipolar_sigmoid(dot(&w.goal_output, &self.goal_hidden)); // eqs. 9-10
        self.input[k] = self.s;
        self.critic_value(w);
    }

    /// The critic alone at `[x; u; s]` with `s` as it is (eqs. 17-19): `J`.
    pub fn critic_value(&mut self, w: &GrhdpWeights) {
        let c = self.dims.m + self.dims.n + 1;
        for (p, row) in self
            .critic_hidden
            .iter_mut()
            .zip(w.critic_input.chunks_exact(c))
        {
            *p = bipolar_sigmoid(dot(row, &self.input)); // eqs. 18-19
        }
        self.j = dot(&w.critic_output, &self.critic_hidden); // eq. 17
    }

    /// `∂J/∂w_c` into `grad`'s critic arrays: `p_i` (eq. 21 without `α e_c`) and
    /// `w_c,i^(2) ½(1 − p_i²) x_j` (eq. 23 without `α e_c`).
    pub fn critic_gradient(&self, w: &GrhdpWeights, grad: &mut GrhdpWeights) {
        let c = self.input.len();
        grad.critic_output.copy_from_slice(&self.critic_hidden);
        for ((row, p), wc) in grad
            .critic_input
            .chunks_exact_mut(c)
            .zip(&self.critic_hidden)
            .zip(&w.critic_output)
        {
            let b = wc * 0.5 * (1.0 - p * p);
            for (g, x) in row.iter_mut().zip(&self.input) {
                *g = b * x;
            }
        }
    }

    /// `∂J/∂(input j)` of the critic at column `col` of `[x; u; s]`:
    /// `Σ_i w_c,i^(2) ½(1 − p_i²) w_c,ij^(1)`.
    pub fn critic_input_slope(&self, w: &GrhdpWeights, col: usize) -> f64 {
        let c = self.input.len();
        let mut g = 0.0;
        for ((row, p), wc) in w
            .critic_input
            .chunks_exact(c)
            .zip(&self.critic_hidden)
            .zip(&w.critic_output)
        {
            g += wc * 0.5 * (1.0 - p * p) * row[col];
        }
        g
    }

    /// `∂J/∂s`, the critic's slope in its last input (the common factor of eqs. 14 and 16).
    pub fn value_slope_s(&self, w: &GrhdpWeights) -> f64 {
        self.critic_input_slope(w, self.dims.m + self.dims.n)
    }

    /// `∂J/∂w_f = ∂J/∂s ∂s/∂w_f` into `grad`'s goal arrays, `js = ∂J/∂s`: with
    /// `∂s/∂w_f,i^(2) = ½(1 − s²) y_i` (eq. 14 without `α e_f`) and
    /// `∂s/∂w_f,ij^(1) = ½(1 − s²) w_f,i^(2) ½(1 − y_i²) x_j` (eq. 16 without `α e_f`).
    pub fn goal_gradient(&self, w: &GrhdpWeights, js: f64, grad: &mut GrhdpWeights) {
        let k = self.dims.m + self.dims.n;
        let top = js * 0.5 * (1.0 - self.s * self.s);
        for (g, y) in grad.goal_output.iter_mut().zip(&self.goal_hidden) {
            *g = top * y;
        }
        for ((row, y), wf) in grad
            .goal_input
            .chunks_exact_mut(k)
            .zip(&self.goal_hidden)
            .zip(&w.goal_output)
        {
            let b = top * wf * 0.5 * (1.0 - y * y);
            for (g, x) in row.iter_mut().zip(&self.input[..k]) {
                *g = b * x;
            }
        }
    }

    /// `∂s/∂u_l` for the scaled control `u_l`: `½(1 − s²) Σ_i w_f,i^(2) ½(1 − y_i²) w_f,i,m+l^(1)`.
    pub fn goal_slope_u(&self, w: &GrhdpWeights, l: usize) -> f64 {
        let (m, k) = (self.dims.m, self.dims.m + self.dims.n);
        let mut g = 0.0;
        for ((row, y), wf) in w
            .goal_input
            .chunks_exact(k)
            .zip(&self.goal_hidden)
            .zip(&w.goal_output)
        {
            g += wf * 0.5 * (1.0 - y * y) * row[m + l];
        }
        0.5 * (1.0 - self.s * self.s) * g
    }

    /// The total `dJ/du_l` in the plant's units (`inv_u` the inverse input scale of the
    /// controls) into `out`: through the critic's own input `u` and through `s = g(x, u)`,
    /// `(∂J/∂u_l + ∂J/∂s ∂s/∂u_l) / scale_l` (path 1 of eq. 6, the choice `docs/algorithm.md`
    /// explains).
    pub fn value_slope_u(&self, w: &GrhdpWeights, inv_u: &[f64], out: &mut [f64]) {
        let m = self.dims.m;
        let js = self.value_slope_s(w);
        for (l, (o, iu)) in out.iter_mut().zip(inv_u).enumerate() {
            *o = (self.critic_input_slope(w, m + l) + js * self.goal_slope_u(w, l)) * iu;
        }
    }

    /// `dJ/dw_a = Σ_l dJ/du_l ∂u_l/∂w_a` into `grad`'s action arrays (eq. 6 without `e_a`),
    /// `dj_du` from [`Pass::value_slope_u`]: with `d_l = dJ/du_l · u_l'` (`u_l' = ½(1 − u_l²)`
    /// with a bipolar output, else 1), `∂/∂w_a,li^(2) = d_l g_i` and
    /// `∂/∂w_a,ij^(1) = (Σ_l d_l w_a,li^(2)) ½(1 − g_i²) x_j`.
    pub fn action_gradient(
        &self,
        w: &GrhdpWeights,
        dj_du: &[f64],
        bipolar: bool,
        grad: &mut GrhdpWeights,
    ) {
        let (m, nha) = (self.dims.m, self.dims.action_hidden);
        for ((row, &dj), u) in grad
            .action_output
            .chunks_exact_mut(nha)
            .zip(dj_du)
            .zip(&self.u)
        {
            let d = if bipolar {
                dj * 0.5 * (1.0 - u * u)
            } else {
                dj
            };
            for (g, h) in row.iter_mut().zip(&self.action_hidden) {
                *g = d * h;
            }
        }
        for (i, (row, h)) in grad
            .action_input
            .chunks_exact_mut(m)
            .zip(&self.action_hidden)
            .enumerate()
        {
            let mut back = 0.0;
            for (l, (&dj, u)) in dj_du.iter().zip(&self.u).enumerate() {
                let d = if bipolar {
                    dj * 0.5 * (1.0 - u * u)
                } else {
                    dj
                };
                back += d * w.action_output[l * nha + i];
            }
            let b = back * 0.5 * (1.0 - h * h);
            for (g, x) in row.iter_mut().zip(&self.input[..m]) {
                *g = b * x;
            }
        }
    }
}
