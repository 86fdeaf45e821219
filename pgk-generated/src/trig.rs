//! `sin_cos` over lanes (feature `batch`), bit-identical to the scalar generated code's
//! `libm::sincos` on every lane.
//!
//! The algorithm is FreeBSD msun's `sincos` (`s_sincos.c` with `e_rem_pio2.c`, `k_sin.c`,
//! `k_cos.c`, Sun Microsystems 1993, the argument reduction by Bruce D. Evans), which the
//! `libm` crate ports and the scalar generated code calls. Written here from its
//! description, lane by lane and without branches between lanes: every lane takes every
//! step, and masks select each lane's case, so each lane performs exactly the scalar
//! code's operations on its own value (Rust does not contract `a * b + c`, so the
//! rounding is the same). When every lane is within π/4 (a robot's orientation angles,
//! mostly) the reduction is skipped as a whole:
//!
//! 1. `|x| < 2⁻²⁷·√2` (high word below `0x3e46a09e`): `(x, 1)`.
//! 2. `|x| ≤ π/4` (high word at most `0x3fe921fb`): the kernels on `x` itself, the sine's
//!    in its form without a tail (`iy = 0`).
//! 3. `|x| ≤ 9π/4`, away from the multiples of π/2 where the reduction cancels: `x − n·π/2`
//!    with the fixed `n = ±1, …, ±4` that the high word's range gives, π/2 in two parts
//!    (`PIO2_1` of 33 bits, `PIO2_1T` the rest), one round.
//! 4. Otherwise, up to `|x| < 2²⁰·π/2` (high word below `0x413921fb`): Cody–Waite with
//!    `n = rint(x·2/π)` and π/2 in three pairs of parts, a second round when the first
//!    cancelled more than 16 bits of the exponent and a third when the second cancelled
//!    more than 49 (`e_rem_pio2.c`'s `medium`).
//! 5. Then `sin(y₀ + y₁)` and `cos(y₀ + y₁)` by the degree-13 and degree-14 polynomials of
//!    `k_sin.c` and `k_cos.c` (with the tail `y₁`), and the quadrant `n mod 4` selects
//!    `(s, c)`, `(c, −s)`, `(−s, −c)` or `(−c, s)`.
//!
//! A lane beyond case 4 (`|x| ≥ 2²⁰·π/2`, which needs the Payne–Hanek reduction, or not
//! finite) is computed by `libm::sincos` itself. The constants are msun's, each with its
//! bit pattern as published there. `tests/trig.rs` compares every lane with
//! `libm::sincos` bit for bit over millions of arguments.

#![allow(
    clippy::needless_range_loop,
    clippy::excessive_precision,
    clippy::unreadable_literal,
    reason = "one indexed loop over the lanes per step; msun's constants as published"
)]

use crate::lanes::{LANES, Lane, lanewise};

/// `2/π` to 53 bits (msun's `6.36619772367581382433e-01`, `0x3FE45F30_6DC9C883`; also
/// `core::f64::consts::FRAC_2_PI`).
const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);
/// `1.5·2⁵²`: adding and subtracting it rounds to an integer (round to nearest).
const TO_INT: f64 = 1.5 / f64::EPSILON;
/// The first 33 bits of π/2 (`0x3FF921FB_54400000`).
const PIO2_1: f64 = 1.57079632673412561417e+00;
/// `π/2 − PIO2_1` (`0x3DD0B461_1A626331`).
const PIO2_1T: f64 = 6.07710050650619224932e-11;
/// The second 33 bits of π/2 (`0x3DD0B461_1A600000`).
const PIO2_2: f64 = 6.07710050630396597660e-11;
/// `π/2 − (PIO2_1 + PIO2_2)` (`0x3BA3198A_2E037073`).
const PIO2_2T: f64 = 2.02226624879595063154e-21;
/// The third 33 bits of π/2 (`0x3BA3198A_2E000000`).
const PIO2_3: f64 = 2.02226624871116645580e-21;
/// `π/2 − (PIO2_1 + PIO2_2 + PIO2_3)` (`0x397B839A_252049C1`).
const PIO2_3T: f64 = 8.47842766036889956997e-32;

/// `k_sin.c`'s coefficients: `sin(x) ≈ x + S1·x³ + … + S6·x¹³` on `[−π/4, π/4]`.
const S1: f64 = -1.66666666666666324348e-01; // 0xBFC55555_55555549
const S2: f64 = 8.33333333332248946124e-03; // 0x3F811111_1110F8A6
const S3: f64 = -1.98412698298579493134e-04; // 0xBF2A01A0_19C161D5
const S4: f64 = 2.75573137070700676789e-06; // 0x3EC71DE3_57B1FE7D
const S5: f64 = -2.50507602534068634195e-08; // 0xBE5AE5E6_8A2B9CEB
const S6: f64 = 1.58969099521155010221e-10; // 0x3DE5D93A_5ACFD57C

/// `k_cos.c`'s coefficients: `cos(x) ≈ 1 − x²/2 + C1·x⁴ + … + C6·x¹⁴` on `[−π/4, π/4]`.
const C1: f64 = 4.16666666666666019037e-02; // 0x3FA55555_5555554C
const C2: f64 = -1.38888888888741095749e-03; // 0xBF56C16C_16C15177
const C3: f64 = 2.48015872894767294178e-05; // 0x3EFA01A0_19CB1590
const C4: f64 = -2.75573143513906633035e-07; // 0xBE927E4F_809C52AD
const C5: f64 = 2.08757232129817482790e-09; // 0x3E21EE9E_BDB4B1C4
const C6: f64 = -1.13596475577881948265e-11; // 0xBDA8FAE9_BE8838D4

/// High words of `|x|` (sign cleared) below which a case applies (`s_sincos.c`,
/// `e_rem_pio2.c`).
mod high {
    /// `|x| < 2⁻²⁷·√2`: `sin x = x`, `cos x = 1` to the last bit.
    pub const TINY: i64 = 0x3e46a09e;
    /// `|x| ≤ π/4` (at most this): no reduction.
    pub const PIO4: i64 = 0x3fe921fb;
    /// `|x| ≤ 3π/4` (at most): `n = ±1`.
    pub const PIO2_3: i64 = 0x4002d97c;
    /// `|x| ≤ 5π/4` (at most): `n = ±2`.
    pub const PIO2_5: i64 = 0x400f6a7a;
    /// `|x| ≤ 7π/4` (at most): `n = ±3`.
    pub const PIO2_7: i64 = 0x4015fdbc;
    /// `|x| ≤ 9π/4` (at most): `n = ±4`.
    pub const PIO2_9: i64 = 0x401c463b;
    /// The low 20 bits of the high word of π/2 and π: there the fixed `n` would cancel.
    pub const PIO2_LOW20: i64 = 0x921fb;
    /// `3π/2`'s high word: cancels.
    pub const PIO2_X3: i64 = 0x4012d97c;
    /// `2π`'s high word: cancels.
    pub const PIO2_X4: i64 = 0x401921fb;
    /// `|x| < 2²⁰·π/2` (below): Cody–Waite; beyond, the scalar call.
    pub const MEDIUM: i64 = 0x413921fb;
}

/// A lane mask: all ones where a condition holds, zero elsewhere.
type Mask = [u64; LANES];

/// The mask of `f(k)` for every lane `k`.
#[inline(always)]
fn mask(f: impl Fn(usize) -> bool) -> Mask {
    lanewise!(|k| if f(k) { u64::MAX } else { 0 })
}

/// `a` where `m` holds, `b` elsewhere, bit for bit.
#[inline(always)]
fn select(m: Mask, a: Lane, b: Lane) -> Lane {
    Lane(lanewise!(|k| f64::from_bits(
        (a.0[k].to_bits() & m[k]) | (b.0[k].to_bits() & !m[k])
    )))
}

/// `a` with its sign flipped where bit 0 of `flip` is set (exactly `-a` there).
#[inline(always)]
fn negate_where(flip: [u64; LANES], a: Lane) -> Lane {
    Lane(lanewise!(|k| f64::from_bits(
        a.0[k].to_bits() ^ (flip[k] & 1) << 63
    )))
}

/// The high word of every lane's `|x|`, as `e_rem_pio2.c` compares it.
#[inline(always)]
fn high_words(x: Lane) -> [i64; LANES] {
    lanewise!(|k| ((x.0[k].to_bits() >> 32) & 0x7fff_ffff) as i64)
}

/// The biased exponent of every lane (its 11 exponent bits).
#[inline(always)]
fn exponent(x: Lane) -> [i64; LANES] {
    lanewise!(|k| ((x.0[k].to_bits() >> 52) & 0x7ff) as i64)
}

/// One Cody–Waite step of `e_rem_pio2.c`'s `medium`, from `r` with `n·π/2`'s next part
/// `part` and its tail `tail`: the new `(r, w, y₀)`.
#[inline(always)]
fn round(n: Lane, r: Lane, part: f64, tail: f64) -> (Lane, Lane, Lane) {
    let t = r;
    let w = n * part;
    let r = t - w;
    let w = n * tail - ((t - r) - w);
    (r, w, r - w)
}

/// `k_sin.c`'s polynomial part `r` of `z = x²`.
#[inline(always)]
fn sin_poly(z: Lane) -> Lane {
    let w = z * z;
    S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6)
}

/// `k_sin.c` without a tail (`iy = 0`): `sin x` for `|x| ≤ π/4`.
#[inline(always)]
fn k_sin_alone(x: Lane) -> Lane {
    let z = x * x;
    let v = z * x;
    x + v * (S1 + z * sin_poly(z))
}

/// `k_sin.c` with the tail `y` (`iy = 1`): `sin(x + y)` for `|x + y| ≤ π/4`.
#[inline(always)]
fn k_sin_tail(x: Lane, y: Lane) -> Lane {
    let z = x * x;
    let v = z * x;
    x - ((z * (0.5 * y - v * sin_poly(z)) - y) - v * S1)
}

/// `k_cos.c`: `cos(x + y)` for `|x + y| ≤ π/4`.
#[inline(always)]
fn k_cos(x: Lane, y: Lane) -> Lane {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// Case 1 where it applies: `(x, 1)` on the tiny lanes of `hi`, `(s, c)` elsewhere.
#[inline(always)]
fn tiny(x: Lane, hi: &[i64; LANES], s: Lane, c: Lane) -> (Lane, Lane) {
    let t = mask(|k| hi[k] < high::TINY);
    (select(t, x, s), select(t, Lane::splat(1.0), c))
}

impl Lane {
    /// `(sin, cos)` of every lane (rad), each lane bit-identical to `libm::sincos`, the
    /// scalar generated code's `sin_cos` (this module: msun's algorithm over lanes; lanes
    /// with `|x| ≥ 2²⁰·π/2` or not finite by `libm::sincos` itself).
    #[inline(always)]
    pub fn sin_cos(self) -> (Lane, Lane) {
        sin_cos(self)
    }
}

/// `(sin x, cos x)` of every lane (rad), each lane bit-identical to `libm::sincos`.
#[inline(always)]
fn sin_cos(x: Lane) -> (Lane, Lane) {
    let hi = high_words(x);
    // All lanes within π/4 (a robot's angles, mostly): cases 1 and 2 only.
    if hi.iter().all(|&h| h <= high::PIO4) {
        let y = Lane::splat(0.0);
        return tiny(x, &hi, k_sin_alone(x), k_cos(x, y));
    }
    reduced(x, hi)
}

/// [`sin_cos`] of lanes some of which need the reduction: called, not inlined, so that
/// the batched functions, which inline [`sin_cos`] three times each, carry only its
/// short first case (about 4.8 kB of AVX2 code less each time).
#[inline(never)]
fn reduced(x: Lane, hi: [i64; LANES]) -> (Lane, Lane) {
    let small = mask(|k| hi[k] <= high::PIO4);
    // Case 3: the fixed n of the high word's range, where it does not cancel.
    let near = mask(|k| hi[k] <= high::PIO2_5);
    let fixed = mask(|k| {
        let h = hi[k];
        h > high::PIO4
            && h <= high::PIO2_9
            && (near[k] == 0 || h & 0xfffff != high::PIO2_LOW20)
            && (near[k] != 0 || (h != high::PIO2_X3 && h != high::PIO2_X4))
    });
    let mut magnitude = [0.0; LANES];
    for k in 0..LANES {
        let h = hi[k];
        let above = |t: i64| if h > t { 1.0 } else { 0.0 };
        magnitude[k] = 1.0 + above(high::PIO2_3) + above(high::PIO2_5) + above(high::PIO2_7);
    }
    let negative = mask(|k| x.0[k].is_sign_negative());
    let magnitude = Lane(magnitude);
    let fixed_n = select(negative, -magnitude, magnitude);
    // Case 4: rint(x·2/π) (round to nearest by adding and subtracting 1.5·2⁵²).
    let rint_n = (x * INV_PIO2 + TO_INT) - TO_INT;
    let medium = mask(|k| small[k] == 0 && fixed[k] == 0);
    let n = select(small, Lane::splat(0.0), select(fixed, fixed_n, rint_n));

    // The first round for every lane (for a small lane, n = 0: r = x, w = 0, y₀ = x,
    // y₁ = 0, as the scalar code's kernels get them).
    let r = x - n * PIO2_1;
    let w = n * PIO2_1T;
    let y0 = r - w;
    let ex = hi.map(|h| h >> 20);
    let ey = exponent(y0);
    let second = mask(|k| medium[k] != 0 && ex[k] - ey[k] > 16);
    let (r2, w2, y02) = round(n, r, PIO2_2, PIO2_2T);
    let ey2 = exponent(y02);
    let third = mask(|k| second[k] != 0 && ex[k] - ey2[k] > 49);
    let (r3, w3, y03) = round(n, r2, PIO2_3, PIO2_3T);
    let r = select(third, r3, select(second, r2, r));
    let w = select(third, w3, select(second, w2, w));
    let y0 = select(third, y03, select(second, y02, y0));
    let y1 = (r - y0) - w;

    let s = select(small, k_sin_alone(y0), k_sin_tail(y0, y1));
    let c = k_cos(y0, y1);
    // The quadrant n mod 4 (two's complement): n + 1.5·2⁵² is exact and holds n in its
    // low mantissa bits. Quadrants 1 and 3 swap sine and cosine; the sine is negative in
    // 2 and 3, the cosine in 1 and 2.
    let q: [u64; LANES] = core::array::from_fn(|k| (n.0[k] + TO_INT).to_bits() & 3);
    let swap = mask(|k| q[k] & 1 == 1);
    let sin = negate_where(q.map(|q| q >> 1), select(swap, c, s));
    let cos = negate_where(q.map(|q| (q ^ (q >> 1)) & 1), select(swap, s, c));

    let (mut sin, mut cos) = tiny(x, &hi, sin, cos);
    // Beyond case 4, and not finite: the scalar call.
    for k in 0..LANES {
        if hi[k] >= high::MEDIUM {
            (sin.0[k], cos.0[k]) = libm::sincos(x.0[k]);
        }
    }
    (sin, cos)
}

crate::dispatch::dispatched! {
    /// [`Lane::sin_cos`] run by the copy of the batched kernels the CPU gets
    /// ([`crate::lane_code`]), for the tests that compare both copies with `libm::sincos`.
    #[doc(hidden)]
    fn lanes_sin_cos(x: Lane) -> (Lane, Lane) = sin_cos, {
        let (mut s, mut c) = ([0.0; LANES], [0.0; LANES]);
        for k in 0..LANES {
            (s[k], c[k]) = libm::sincos(x.0[k]);
        }
        (Lane(s), Lane(c))
    }
}
