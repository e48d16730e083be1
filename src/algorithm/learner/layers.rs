//! What the perceptrons of the learners other than dHDP's agent (GrHDP's three networks,
//! IDHP's two) share: the dot product of a layer summed in order, plain gradient descent, the
//! uniform draw of initial weights, and the largest squared norm of their weight arrays (the
//! runner's divergence check). All allocation-free.

use crate::algorithm::math::norm_sq;
use rand::RngExt;

/// `Σ a_i b_i`, summed from 0 in order.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut s = 0.0;
    for (x, y) in a.iter().zip(b) {
        s += x * y;
    }
    s
}

/// `w ← w − step · g`, element by element.
#[inline]
pub fn descend(w: &mut [f64], g: &[f64], step: f64) {
    for (w, g) in w.iter_mut().zip(g) {
        *w -= step * g;
    }
}

/// Every entry of `arrays`, in their order and each in its own, uniform in `[-range, range]`
/// from `rng` (0 when `range` is 0).
pub fn fill_uniform<R: rand::Rng + ?Sized>(arrays: &mut [&mut Vec<f64>], rng: &mut R, range: f64) {
    for a in arrays.iter_mut() {
        for v in a.iter_mut() {
            *v = if range > 0.0 {
                rng.random_range(-range..=range)
            } else {
                0.0
            };
        }
    }
}

/// The largest `‖a‖²` over `arrays`; NaN as soon as one is NaN
/// ([`super::Learner::learned_norm_sq`]).
pub fn largest_norm_sq(arrays: &[&[f64]]) -> f64 {
    let mut largest = 0.0_f64;
    for a in arrays {
        let v = norm_sq(a);
        if v.is_nan() {
            return f64::NAN;
        }
        largest = largest.max(v);
    }
    largest
}
