//! The scratch buffers an agent reuses at every step, sized once by [`Workspace::new`], so that
//! a step never allocates (`tests/alloc.rs` counts allocations to prove it).
//!
//! Nothing here outlives a step: every buffer is written before it is read within the step (or
//! the failure update) that uses it, so none of them is part of the agent's state. The
//! networks see the plant's `x` and `u` divided by the input scale; "scaled" below means that.

/// The agent's scratch buffers. `m`, `n` are the state and control dimensions, `N_hc`, `N_ha`
/// the critic's and the actor's hidden units.
#[derive(Clone, Debug)]
pub(super) struct Workspace {
    /// `φ_a = φ(τ_a x(k))`, the actor's hidden layer at the event's scaled state (eq. 11),
    /// recomputed by the actor's cycles while `τ_a` learns. Length `N_ha`.
    pub(super) phi_a: Vec<f64>,
    /// `φ_c = φ(τ_c [x(k); u(k)])`, the critic's hidden layer at the event's scaled state and
    /// control (eq. 10): the `φ_c` of eq. 14 and of `∂V̂/∂u` (eq. 18), recomputed by the
    /// critic's cycles while `τ_c` learns. Length `N_hc`.
    pub(super) phi_c: Vec<f64>,
    /// A second critic hidden layer, for values at other inputs than the event's: `V(k-1)`
    /// when it is not cached, the actor's cycles at their new control, the value trigger's two
    /// values, the failure update's `V(k)`. Length `N_hc`.
    pub(super) phi_scratch: Vec<f64>,
    /// `∂V̂/∂u` in the plant's units (eq. 18, chain rule through the input scale), times the
    /// output's slope with a bipolar output: the general actor's gradient. Length `n`.
    pub(super) grad: Vec<f64>,
    /// A scaled control: the general actor's control in its cycles, `u(k-1)` for `V(k-1)`,
    /// the held `u(δ)` for the value trigger. Length `n`.
    pub(super) u_scratch: Vec<f64>,
    /// `ω_c` as it was before the update, for the update's share of eq. 39's numerator.
    /// Length `N_hc`.
    pub(super) critic_before: Vec<f64>,
    /// `ω_a` as it was before the update (row-major, row = hidden unit), for eq. 39's
    /// numerator. Length `N_ha · n`.
    pub(super) actor_before: Vec<f64>,
    /// `τ_c[:, ..m] x(k)`, the state's share of every critic hidden unit's input: the actor's
    /// cycles change `u` at a fixed `x`, so they add only `u`'s share. Length `N_hc`.
    pub(super) critic_base: Vec<f64>,
    /// The event's scaled `x(k)`, which both networks and both updates see (the failure
    /// update's scaled `x(k)` too). Length `m`.
    pub(super) xn: Vec<f64>,
    /// The event's scaled `u(k)`, the critic's control input (the failure update's too).
    /// Length `n`.
    pub(super) un: Vec<f64>,
    /// A scaled state: `x(k-1)` for `V(k-1)`, `x(k)` and `x(δ)` for the value trigger.
    /// Length `m`.
    pub(super) x_scratch: Vec<f64>,
    /// The actor's hidden units' sensitivities `l_a V ((ω_a ∂V̂/∂u) ⊙ ½(1 - φ_a²))`, the rows
    /// by which `τ_a` descends while it learns (its first `N_ha` entries are used). Length
    /// `max(N_hc, N_ha)`.
    pub(super) back: Vec<f64>,
    /// `(τ_a S⁻¹)ᵀ (τ_a S⁻¹)`, the Gram matrix whose largest eigenvalue gives eq. 25's `L_a`
    /// while `τ_a` learns. Length `m · m`.
    pub(super) gram: Vec<f64>,
    /// `∂u/∂(ω_aᵀ φ_a)` per control: all 1 with the paper's linear output, `½(1 - u²)` with a
    /// bipolar one (the general actor's). Length `n`.
    pub(super) slope: Vec<f64>,
}

impl Workspace {
    /// Buffers for `m` states, `n` controls, `N_hc = nhc` and `N_ha = nha`.
    pub(super) fn new(m: usize, n: usize, nhc: usize, nha: usize) -> Self {
        Self {
            phi_a: vec![0.0; nha],
            phi_c: vec![0.0; nhc],
            phi_scratch: vec![0.0; nhc],
            grad: vec![0.0; n],
            u_scratch: vec![0.0; n],
            critic_before: vec![0.0; nhc],
            actor_before: vec![0.0; nha * n],
            critic_base: vec![0.0; nhc],
            xn: vec![0.0; m],
            un: vec![0.0; n],
            x_scratch: vec![0.0; m],
            back: vec![0.0; nhc.max(nha)],
            gram: vec![0.0; m * m],
            slope: vec![1.0; n],
        }
    }
}
