//! IDHP's two networks and their gradients: the critic `λ̂(x) ≈ ∂J/∂x`, a vector of the state's
//! size (dual heuristic programming's critic: Werbos 1992; Prokhorov & Wunsch 1997, §III; Zhou,
//! van Kampen & Chu 2018, §3), and the actor `u = π(x)`. Each is a three-layer perceptron with
//! bipolar sigmoid hidden units `φ(z) = (1 − e^{−z}) / (1 + e^{−z})` (the suite's, as the
//! agent's eqs. 10-11), no bias, and a linear output (the actor's through `φ` too with a bipolar
//! output). Both see the state divided by its input scale, `x̃ = x ⊙ s_x⁻¹`; `λ̂` and `u` are in
//! the plant's units.
//!
//! Every function here is allocation-free: a [`Pass`] holds one forward evaluation's
//! activations, sized once, and the gradients are written into an [`IdhpWeights`] of the same
//! shape as the weights.

use crate::algorithm::learner::layers::{dot, fill_uniform};
use crate::algorithm::networks::check_arrays;
use crate::algorithm::sigmoid::bipolar_sigmoid;
use crate::error::Error;
use serde::{Deserialize, Serialize};

/// The sizes of IDHP's networks on a plant with `m` states and `n` controls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IdhpDims {
    /// `m`, the state dimension (the critic's inputs and outputs, the actor's inputs).
    pub m: usize,
    /// `n`, the control dimension (the actor's outputs).
    pub n: usize,
    /// The critic's hidden units.
    pub critic_hidden: usize,
    /// The actor's hidden units.
    pub actor_hidden: usize,
}

/// Every weight of IDHP, each matrix row by row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IdhpWeights {
    /// `W_c^(1)`, `N_hc × m`: the critic's input weights (row `i` is hidden unit `i`).
    pub critic_input: Vec<f64>,
    /// `W_c^(2)`, `m × N_hc`: the critic's output weights (row `j` is `λ̂_j`).
    pub critic_output: Vec<f64>,
    /// `W_a^(1)`, `N_ha × m`: the actor's input weights.
    pub actor_input: Vec<f64>,
    /// `W_a^(2)`, `n × N_ha`: the actor's output weights.
    pub actor_output: Vec<f64>,
}

impl IdhpWeights {
    /// All zeros in the shape of `d` (the gradients' scratch).
    pub fn zeros(d: IdhpDims) -> Self {
        Self {
            critic_input: vec![0.0; d.critic_hidden * d.m],
            critic_output: vec![0.0; d.m * d.critic_hidden],
            actor_input: vec![0.0; d.actor_hidden * d.m],
            actor_output: vec![0.0; d.n * d.actor_hidden],
        }
    }

    /// Every weight uniform in `[-range, range]` (0 when `range` is 0) from `rng`, in the
    /// order of the fields (critic, then actor; input weights before output weights; row by
    /// row).
    pub fn random<R: rand::Rng + ?Sized>(rng: &mut R, d: IdhpDims, range: f64) -> Self {
        let mut w = Self::zeros(d);
        fill_uniform(&mut w.arrays_mut(), rng, range);
        w
    }

    /// The four arrays in the order of the fields.
    pub fn arrays(&self) -> [&[f64]; 4] {
        [
            &self.critic_input,
            &self.critic_output,
            &self.actor_input,
            &self.actor_output,
        ]
    }

    /// The four arrays in the order of the fields, mutable.
    pub fn arrays_mut(&mut self) -> [&mut Vec<f64>; 4] {
        [
            &mut self.critic_input,
            &mut self.critic_output,
            &mut self.actor_input,
            &mut self.actor_output,
        ]
    }

    /// The sizes these weights have on a plant with `m` states and `n` controls; the error
    /// names the array that does not fit.
    pub fn dims(&self, m: usize, n: usize) -> Result<IdhpDims, Error> {
        if m == 0 || n == 0 {
            return Err(Error::bad(
                "weights",
                "idhp needs at least one state and one control",
            ));
        }
        let d = IdhpDims {
            m,
            n,
            critic_hidden: self.critic_input.len() / m,
            actor_hidden: self.actor_input.len() / m,
        };
        if d.critic_hidden == 0 || d.actor_hidden == 0 {
            return Err(Error::bad(
                "weights",
                "idhp needs at least one hidden unit in each network",
            ));
        }
        let names = [
            "critic_input",
            "critic_output",
            "actor_input",
            "actor_output",
        ];
        check_arrays("idhp", &names, &self.arrays(), &Self::zeros(d).arrays())?;
        Ok(d)
    }
}

/// One forward evaluation of both networks at one state, and its activations.
#[derive(Clone, Debug)]
pub struct Pass {
    /// The sizes.
    pub dims: IdhpDims,
    /// `x̃ = x ⊙ s_x⁻¹`, the scaled state both networks see.
    pub input: Vec<f64>,
    /// The critic's hidden layer `h_i = φ(Σ_p W_c,ip^(1) x̃_p)`.
    pub critic_hidden: Vec<f64>,
    /// `λ̂ = W_c^(2) h`, the critic's output (length `m`).
    pub lambda: Vec<f64>,
    /// The actor's hidden layer `g_i = φ(Σ_p W_a,ip^(1) x̃_p)`.
    pub actor_hidden: Vec<f64>,
    /// `u = π(x)`: `φ(v)` with a bipolar output, else `v`, `v = W_a^(2) g` (length `n`).
    pub u: Vec<f64>,
}

impl Pass {
    /// Buffers for the networks of `dims`.
    pub fn new(dims: IdhpDims) -> Self {
        Self {
            dims,
            input: vec![0.0; dims.m],
            critic_hidden: vec![0.0; dims.critic_hidden],
            lambda: vec![0.0; dims.m],
            actor_hidden: vec![0.0; dims.actor_hidden],
            u: vec![0.0; dims.n],
        }
    }

    /// `input = x ⊙ inv_x`.
    #[inline]
    pub fn load(&mut self, x: &[f64], inv_x: &[f64]) {
        for ((d, s), i) in self.input.iter_mut().zip(x).zip(inv_x) {
            *d = s * i;
        }
    }

    /// The critic at `input`: `critic_hidden` and `lambda`.
    pub fn critic(&mut self, w: &IdhpWeights) {
        let (m, nhc) = (self.dims.m, self.dims.critic_hidden);
        for (h, row) in self
            .critic_hidden
            .iter_mut()
            .zip(w.critic_input.chunks_exact(m))
        {
            *h = bipolar_sigmoid(dot(row, &self.input));
        }
        for (l, row) in self
            .lambda
            .iter_mut()
            .zip(w.critic_output.chunks_exact(nhc))
        {
            *l = dot(row, &self.critic_hidden);
        }
    }

    /// The actor at `input`: `actor_hidden` and `u`.
    pub fn actor(&mut self, w: &IdhpWeights, bipolar: bool) {
        let (m, nha) = (self.dims.m, self.dims.actor_hidden);
        for (g, row) in self
            .actor_hidden
            .iter_mut()
            .zip(w.actor_input.chunks_exact(m))
        {
            *g = bipolar_sigmoid(dot(row, &self.input));
        }
        for (u, row) in self.u.iter_mut().zip(w.actor_output.chunks_exact(nha)) {
            let v = dot(row, &self.actor_hidden);
            *u = if bipolar { bipolar_sigmoid(v) } else { v };
        }
    }

    /// `∂E_c/∂W_c` of `E_c = ½ ‖λ̂ − target‖²` with the target held, `e = λ̂ − target`, into
    /// `grad`'s critic arrays: `∂/∂W_c,ji^(2) = e_j h_i` and
    /// `∂/∂W_c,ip^(1) = (Σ_j e_j W_c,ji^(2)) ½(1 − h_i²) x̃_p`.
    pub fn critic_gradient(&self, w: &IdhpWeights, e: &[f64], grad: &mut IdhpWeights) {
        let (m, nhc) = (self.dims.m, self.dims.critic_hidden);
        for (row, ej) in grad.critic_output.chunks_exact_mut(nhc).zip(e) {
            for (g, h) in row.iter_mut().zip(&self.critic_hidden) {
                *g = ej * h;
            }
        }
        for (i, (row, h)) in grad
            .critic_input
            .chunks_exact_mut(m)
            .zip(&self.critic_hidden)
            .enumerate()
        {
            let mut back = 0.0;
            for (j, ej) in e.iter().enumerate() {
                back += ej * w.critic_output[j * nhc + i];
            }
            let b = back * 0.5 * (1.0 - h * h);
            for (g, x) in row.iter_mut().zip(&self.input) {
                *g = b * x;
            }
        }
    }

    /// `d_l = ∂u_l/∂v_l`: `½(1 − u_l²)` with a bipolar output, else 1.
    #[inline]
    fn output_slope(&self, l: usize, bipolar: bool) -> f64 {
        if bipolar {
            0.5 * (1.0 - self.u[l] * self.u[l])
        } else {
            1.0
        }
    }

    /// `∂π/∂x` in the plant's units into `out` (`n × m`, row by row):
    /// `∂u_l/∂x_p = d_l Σ_i W_a,li^(2) ½(1 − g_i²) W_a,ip^(1) / s_x,p`.
    pub fn actor_jacobian(&self, w: &IdhpWeights, inv_x: &[f64], bipolar: bool, out: &mut [f64]) {
        let (m, nha) = (self.dims.m, self.dims.actor_hidden);
        for (l, row) in out.chunks_exact_mut(m).enumerate() {
            let d = self.output_slope(l, bipolar);
            for (p, o) in row.iter_mut().enumerate() {
                let mut s = 0.0;
                for (i, g) in self.actor_hidden.iter().enumerate() {
                    s += w.actor_output[l * nha + i]
                        * 0.5
                        * (1.0 - g * g)
                        * w.actor_input[i * m + p];
                }
                *o = d * s * inv_x[p];
            }
        }
    }

    /// `Σ_l a_l ∂u_l/∂W_a` into `grad`'s actor arrays, `a` a row vector over the controls
    /// (the actor's loss gradient `∂E_a/∂u`): `∂/∂W_a,li^(2) = a_l d_l g_i` and
    /// `∂/∂W_a,ip^(1) = (Σ_l a_l d_l W_a,li^(2)) ½(1 − g_i²) x̃_p`.
    pub fn actor_gradient(
        &self,
        w: &IdhpWeights,
        a: &[f64],
        bipolar: bool,
        grad: &mut IdhpWeights,
    ) {
        let (m, nha) = (self.dims.m, self.dims.actor_hidden);
        for (l, (row, al)) in grad.actor_output.chunks_exact_mut(nha).zip(a).enumerate() {
            let d = al * self.output_slope(l, bipolar);
            for (g, h) in row.iter_mut().zip(&self.actor_hidden) {
                *g = d * h;
            }
        }
        for (i, (row, h)) in grad
            .actor_input
            .chunks_exact_mut(m)
            .zip(&self.actor_hidden)
            .enumerate()
        {
            let mut back = 0.0;
            for (l, al) in a.iter().enumerate() {
                back += al * self.output_slope(l, bipolar) * w.actor_output[l * nha + i];
            }
            let b = back * 0.5 * (1.0 - h * h);
            for (g, x) in row.iter_mut().zip(&self.input) {
                *g = b * x;
            }
        }
    }
}
