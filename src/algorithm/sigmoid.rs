//! The bipolar sigmoid `φ` (paper eqs. 10-11) of one number and of a whole hidden layer at once,
//! the second lane by lane without branches and with the first's bits.
//!
//! `φ(s) = (1 - e^-s) / (1 + e^-s) = tanh(s/2)` is computed on `|s|` through `m = e^-|s| - 1`
//! (`expm1`) as `φ(|s|) = -m / (2 + m)`, then signed. The scalar form calls the `libm` crate's
//! `expm1` (fdlibm's algorithm, the same bits on every platform: `docs/reliability.md`). Its
//! branches on the size of the argument keep a hidden layer's units in one at a time, so
//! [`bipolar_sigmoid_in_place`] runs fdlibm's `expm1` for arguments `≤ 0` with every branch
//! computed and the right one selected per lane: the same floating-point operations in the same
//! order, so the same bits (test `the_lanes_give_the_scalar_bits`), in a loop that the compiler
//! vectorises (two lanes with SSE2, four with AVX2 where the processor has it).

/// `φ(s)`, the bipolar sigmoid of one number (`docs/algorithm.md`).
///
/// Computed on `|s|` through `m = e^-|s| - 1` (`expm1`, so that `e^-|s|` never overflows and
/// small arguments keep their digits) as `φ(|s|) = -m / (2 + m)`, then signed. The paper's
/// form `(1 - e) / (1 + e)` loses every digit of `1 - e` for `|s| < 1.1e-16` and returns 0;
/// this one stays within a few ulp of `tanh(s/2)` down to the smallest `s`. One `expm1` costs
/// about what one `exp` does, less than half libm's `tanh`, and this is the loop's hot spot
/// (`docs/performance.md`).
#[inline]
pub fn bipolar_sigmoid(s: f64) -> f64 {
    from_expm1(libm::expm1(-s.abs()), s)
}

/// `φ(s)` from `m = expm1(-|s|)`: `-m / (2 + m)`, signed as `s`.
#[inline(always)]
fn from_expm1(m: f64, s: f64) -> f64 {
    (-m / (2.0 + m)).copysign(s)
}

/// `v[i] ← φ(v[i])` for every element: the bits of [`bipolar_sigmoid`], several lanes at a time
/// from one block of `LANES` (4) elements on (one call per element below).
#[inline]
pub fn bipolar_sigmoid_in_place(v: &mut [f64]) {
    if v.len() < LANES {
        for x in v.iter_mut() {
            *x = bipolar_sigmoid(*x);
        }
        return;
    }
    #[cfg(target_arch = "x86_64")]
    {
        if avx2_available() {
            // SAFETY: the processor has AVX2, checked just above.
            unsafe { sigmoid_avx(v) };
            return;
        }
    }
    sigmoid_lanes(v);
}

/// Whether this x86-64 processor has AVX2 (cached by the standard library after the first ask).
#[cfg(target_arch = "x86_64")]
#[inline]
fn avx2_available() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

/// [`sigmoid_lanes`] compiled for AVX2: four lanes in a register instead of SSE2's two. The
/// operations are IEEE-754's, rounded the same at any width; no multiply-add is fused (Rust never
/// contracts), so the bits are those of the scalar form.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn sigmoid_avx(v: &mut [f64]) {
    sigmoid_lanes(v);
}

/// Lanes per block, and the shortest layer taken in lanes. Every lane computes all three
/// branches, which loses to the calls only where the calls' branches are all predicted:
/// `agent_step/event/linear` (`N_h = 6`, the same input at every iteration) took 212-222 ns with
/// lanes against 163-172 ns with the calls, while a 100-seed pendulum sweep (`N_h = 6`) took
/// 14.8-17.8 s against 18.7-18.9 s (`docs/performance.md`).
const LANES: usize = 4;

/// φ over `v` (at least [`LANES`] long) in blocks of [`LANES`]; a length that is not a multiple
/// ends with a block over the last `LANES` elements (read before any is written, so the ones it
/// shares with the block before get the same values again).
#[inline(always)]
fn sigmoid_lanes(v: &mut [f64]) {
    debug_assert!(v.len() >= LANES, "shorter layers take the calls");
    // A layer whose every input is below 2^-54 in size (a state that has converged to 0 gives
    // exactly 0) takes fdlibm's first branch only, expm1(x) = x, as the scalar calls would.
    // There φ = −m/(2 + m) with m = −|s| is |s|/(2 − |s|), signed as s; below 2^-54, 2 − |s|
    // rounds to 2 exactly, and a division by 2 is the multiplication by ½: the same real
    // number, rounded the same (subnormals and ±0 included), without a division on the path of
    // a converged run. Both loops go unit by unit on purpose (the early exits keep them from
    // being vectorised; a NaN is not below): the caller has just written the layer unit by unit,
    // and a vector load of it would wait for those stores to reach the cache (a load wider than
    // the stores it reads cannot be forwarded from them), which cost a converged run's step
    // about 9 ns.
    if v.iter().all(|s| s.abs() < TINY) {
        for s in v.iter_mut() {
            if s.abs() >= TINY {
                break; // never: every unit is below (and none is NaN), as just checked
            }
            *s *= 0.5;
        }
        return;
    }
    let n = v.len();
    let last = gather(&v[n - LANES..]);
    let mut blocks = v.chunks_exact_mut(LANES);
    for block in &mut blocks {
        block.copy_from_slice(&sigmoid_block(gather(block)));
    }
    if !blocks.into_remainder().is_empty() {
        v[n - LANES..].copy_from_slice(&sigmoid_block(last));
    }
}

/// A block's inputs, read one unit at a time. The layer was written unit by unit a moment
/// before (each unit's dot product), and a vector load of it would wait for those stores to
/// reach the cache: a load wider than the stores it reads cannot take their data from the store
/// buffer. Separate reads can, and the block is then put together in a register. Volatile reads
/// only so that the compiler does not merge them back into one vector load: the values are the
/// same. `edhdp bench --plant linear --beta 0 --seed 2` (never at the origin): 176 → 166 ns a
/// step.
#[inline(always)]
fn gather(block: &[f64]) -> [f64; LANES] {
    let mut s = [0.0; LANES];
    for (d, x) in s.iter_mut().zip(&block[..LANES]) {
        // SAFETY: `x` is a reference to an initialised, aligned f64.
        *d = unsafe { std::ptr::read_volatile(x) };
    }
    s
}

#[inline(always)]
fn sigmoid_block(s: [f64; LANES]) -> [f64; LANES] {
    let mut out = [0.0; LANES];
    for (o, s) in out.iter_mut().zip(s) {
        *o = sigmoid_lane(s);
    }
    out
}

// fdlibm's constants, by their bits (the `libm` crate's `src/math/expm1.rs` gives them in
// decimal with these bits in its comments).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
const INVLN2: f64 = f64::from_bits(0x3ff7_1547_652b_82fe);
const Q1: f64 = f64::from_bits(0xbfa1_1111_1111_10f4);
const Q2: f64 = f64::from_bits(0x3f5a_01a0_19fe_5585);
const Q3: f64 = f64::from_bits(0xbf14_ce19_9eaa_dbb7);
const Q4: f64 = f64::from_bits(0x3ed0_cfca_86e6_5239);
const Q5: f64 = f64::from_bits(0xbe8a_fdb7_6e09_c32d);

// fdlibm compares the high word `hx` of `|x|`; for `|x| ≥ 0` that is a comparison of `|x|`
// with the number whose high word is the bound and whose low word is 0.
/// `hx < 0x3c900000`: `|x| < 2^-54`, where `expm1(x) = x`.
const TINY: f64 = f64::from_bits(0x3c90_0000_0000_0000);
/// `hx ≤ 0x3fd62e42`: `|x| ≤ ½ ln 2` (about), no reduction (`k = 0`).
const HALF_LN2: f64 = f64::from_bits(0x3fd6_2e43_0000_0000);
/// `hx < 0x3ff0a2b2`: `|x| < 1.5 ln 2` (about), `k = -1` without multiplying.
const THREE_HALVES_LN2: f64 = f64::from_bits(0x3ff0_a2b2_0000_0000);
/// `hx ≥ 0x4043687a`: `|x| ≥ 56 ln 2` (about), where `expm1(x) = -1` for `x < 0`.
const SATURATE: f64 = f64::from_bits(0x4043_687a_0000_0000);
/// `2^52 + 1023`: adding an integer `k` in [-1022, 1023] puts `1023 + k` in the low mantissa bits.
const EXPONENT_BIAS_MAGIC: f64 = 4_503_599_627_371_519.0;
/// `1.5 · 2^52`: `(v + R) - R` rounds `v` to an integer (ties to even) for `|v| < 2^51`.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// `φ(s)` through [`expm1_of_minus`].
#[inline(always)]
fn sigmoid_lane(s: f64) -> f64 {
    from_expm1(expm1_of_minus(s.abs()), s)
}

/// `expm1(-a)` for `a = |s|` (or NaN) with every branch of fdlibm's `expm1` computed and the
/// right one selected: the bits of `libm::expm1(-a)`.
#[inline(always)]
fn expm1_of_minus(a: f64) -> f64 {
    let x = -a;
    // Argument reduction x = k ln 2 + r, r = hi - lo. For ½ ln 2 < |x| < 1.5 ln 2, k = -1; beyond,
    // k = (int)(x/ln 2 - 0.5), C's truncation towards zero, which for the negative v here is
    // ceil(v): round v to an integer, add 1 where that fell below v.
    let v = INVLN2 * x + -0.5;
    let r = (v + ROUND_MAGIC) - ROUND_MAGIC;
    let t_general = if r < v { r + 1.0 } else { r };
    let near = a < THREE_HALVES_LN2;
    let t = if near { -1.0 } else { t_general };
    let hi = if near { x + LN2_HI } else { x - t * LN2_HI };
    let lo = if near { -LN2_LO } else { t * LN2_LO };
    let xr = hi - lo;
    let c = (hi - xr) - lo;
    // Below ½ ln 2 the polynomial takes x itself (k = 0, c = 0).
    let small = a < HALF_LN2;
    let x = if small { x } else { xr };
    let hfx = 0.5 * x;
    let hxs = x * hfx;
    let r1 = 1.0 + hxs * (Q1 + hxs * (Q2 + hxs * (Q3 + hxs * (Q4 + hxs * Q5))));
    let t3 = 3.0 - r1 * hfx;
    let e = hxs * ((r1 - t3) / (6.0 - x * t3));
    let m_k0 = x - (x * e - hxs);
    let e = x * (e - c) - c;
    let e = e - hxs;
    let m_km1 = 0.5 * (x - e) - 0.5;
    // 2^k from the bits of k + 2^52 + 1023 (exact for these k).
    let twopk = f64::from_bits((t + EXPONENT_BIAS_MAGIC).to_bits() << 52);
    let m_k = (x - e + 1.0) * twopk - 1.0;
    let mut m = if t == -1.0 { m_km1 } else { m_k };
    if small {
        m = m_k0;
    }
    if a < TINY {
        m = -a;
    }
    // Past 56 ln 2 e^x - 1 is -1 (a NaN fails the comparison and stays NaN).
    if a >= SATURATE {
        m = -1.0;
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::Xoshiro256PlusPlus;
    use rand::{RngExt, SeedableRng};

    /// The lanes against the scalar form, both through the public batch entry and through the
    /// plain (SSE2) lanes: every bit, signed zeros and NaN included.
    fn check(values: &[f64]) {
        let mut batch = values.to_vec();
        bipolar_sigmoid_in_place(&mut batch);
        let mut plain = values.to_vec();
        if plain.len() >= LANES {
            sigmoid_lanes(&mut plain);
        } else {
            bipolar_sigmoid_in_place(&mut plain);
        }
        for ((s, b), p) in values.iter().zip(&batch).zip(&plain) {
            let want = bipolar_sigmoid(*s);
            assert!(
                b.to_bits() == want.to_bits() || (b.is_nan() && want.is_nan()),
                "φ({s:e}) = {b:e} in lanes, {want:e} scalar"
            );
            assert!(
                p.to_bits() == want.to_bits() || (p.is_nan() && want.is_nan()),
                "φ({s:e}) = {p:e} in plain lanes, {want:e} scalar"
            );
        }
    }

    #[test]
    fn the_lanes_give_the_scalar_bits() {
        const { assert!(LANES <= 13, "the lengths below must reach the lanes") };
        // fdlibm's expm1 has five regimes (|x| < 2^-54, ≤ ½ ln 2, < 1.5 ln 2, reduced, ≥ 56 ln 2)
        // chosen on the high word of |x|; the lanes must pick the same regime and, in each, do
        // the same operations. Random arguments over every scale, both signs, and every bound
        // with its neighbours, where a wrong comparison would show.
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(13);
        let mut values = Vec::new();
        for _ in 0..200_000 {
            let e: f64 = rng.random_range(-330.0..3.0);
            let s = 10f64.powf(e) * if rng.random::<bool>() { 1.0 } else { -1.0 };
            values.push(s);
        }
        for _ in 0..200_000 {
            values.push(rng.random_range(-60.0..60.0));
        }
        for bound in [
            TINY,
            HALF_LN2,
            THREE_HALVES_LN2,
            SATURATE,
            0.5 * std::f64::consts::LN_2,
            1.5 * std::f64::consts::LN_2,
            56.0 * std::f64::consts::LN_2,
            1.0,
            0.0,
            f64::MIN_POSITIVE,
        ] {
            let bits = bound.to_bits();
            for d in 0..64u64 {
                for b in [bits.wrapping_add(d), bits.wrapping_sub(d)] {
                    let f = f64::from_bits(b);
                    values.push(f);
                    values.push(-f);
                }
            }
        }
        // Every k of the reduced regime, at the bounds between consecutive k.
        for k in 1..=82 {
            let edge = (k as f64 + 0.5) * std::f64::consts::LN_2;
            let bits = edge.to_bits();
            for d in 0..16u64 {
                values.push(f64::from_bits(bits + d));
                values.push(f64::from_bits(bits - d));
            }
        }
        values.extend([
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -0.0,
            f64::MAX,
            -f64::MAX,
            5e-324,
            -5e-324,
        ]);
        for s in &values {
            let (got, want) = (expm1_of_minus(s.abs()), libm::expm1(-s.abs()));
            assert!(
                got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                "expm1({:e}) = {got:e} in lanes, {want:e} in libm",
                -s.abs()
            );
        }
        // Odd lengths, so that the padded tail is exercised too.
        for len in [1, 2, 3, 4, 5, 6, 7, 9, 12, 13] {
            check(&values[..len]);
        }
        check(&values);
        // A layer of a state at the origin: every input 0 or below 2^-54 (the shortcut), and
        // the same with one input just past it.
        let mut layer = vec![
            0.0, -0.0, 1e-300, -5e-324, 1e-17, -1e-17, 0.0, 3e-20, -2e-30,
        ];
        check(&layer);
        layer[4] = TINY;
        check(&layer);
        // Layers all below 2^-54 at every scale down to the subnormals, and the 64 numbers
        // just below 2^-54, with both signs.
        let below: Vec<f64> = (1..=64u64)
            .map(|d| f64::from_bits(TINY.to_bits() - d))
            .chain((0..4000).map(|_| {
                let e: f64 = rng.random_range(-324.0..-16.26);
                10f64.powf(e)
            }))
            .flat_map(|s| [s, -s])
            .filter(|s| s.abs() < TINY)
            .collect();
        for len in [4, 5, 6, 7, 12, 13] {
            for layer in below.chunks_exact(len) {
                check(layer);
            }
        }
    }
}
