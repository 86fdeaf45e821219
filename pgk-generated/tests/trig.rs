//! `Lane::sin_cos` (feature `batch`, `src/trig.rs`) against `libm::sincos`, the scalar
//! generated code's `sin_cos`, bit for bit on every lane: dense in `[−4π, 4π]`, random over
//! the range the lane code covers (`|x| < 2²⁰·π/2`) and beyond it, every distance from the
//! multiples of π/2 (each round of the reduction deciding some lanes), the neighbours of the
//! multiples of π/4 and of every high-word threshold of the reduction, ±0, tiny and
//! subnormal values, the boundary of the scalar fallback, NaN and the infinities; with the
//! path the CPU gets and with the baseline path. It also prints how far
//! `libm::sincos` is from `std`'s `sin_cos` (glibc's on Linux) in ULP over the same
//! arguments (docs/codegen.md, BENCHMARKS.md).
#![cfg(feature = "batch")]
#![allow(clippy::unwrap_used, missing_docs)]

use pgk_generated::{LANES, Lane, lanes_sin_cos, with_baseline_lanes};
use pgk_testkit::Rng;

/// `2²⁰·π/2`: from here on (high word `0x413921fb`) the lanes call `libm::sincos`.
const MEDIUM_END: f64 = 1_647_099.3291652855;

/// `x` and its `n` neighbours on each side (`next_up`/`next_down`).
fn neighbours(x: f64, n: usize, out: &mut Vec<f64>) {
    out.push(x);
    let (mut up, mut down) = (x, x);
    for _ in 0..n {
        up = up.next_up();
        down = down.next_down();
        out.push(up);
        out.push(down);
    }
}

/// The arguments of the test, about 4.7 million.
fn arguments() -> Vec<f64> {
    let mut rng = Rng::new(2718);
    let mut x = Vec::new();
    let pi = std::f64::consts::PI;
    // Dense in [−4π, 4π].
    let dense = 2_000_000;
    for i in 0..=dense {
        x.push(-4.0 * pi + 8.0 * pi * i as f64 / dense as f64);
    }
    // Random over the covered range, uniform and by magnitude, and beyond it.
    for _ in 0..1_000_000 {
        x.push(rng.signed(0.0, MEDIUM_END));
        x.push(rng.signed(0.0, 1.0) * 2f64.powf(rng.range(-30.0, 20.65)));
        if x.len() % 10 == 0 {
            x.push(rng.signed(0.0, 1.0) * 2f64.powf(rng.range(20.6, 1023.0)));
        }
    }
    // The multiples of π/4 (the reduction's cancellations at the multiples of π/2, the
    // octant boundaries at the odd ones): the first 4,096 and random ones further out.
    for k in -4096i64..=4096 {
        neighbours(k as f64 * std::f64::consts::FRAC_PI_4, 24, &mut x);
    }
    for _ in 0..20_000 {
        let k = (rng.signed(0.0, 2.1e6)).round();
        neighbours(k * std::f64::consts::FRAC_PI_4, 4, &mut x);
    }
    // At every distance from the multiples of π/2 (the reduction cancels as many bits as
    // x is close to one: 0 to 60 bits here, so that each of its rounds decides some
    // lanes), below 9π/4 and beyond, where n comes from rint(x·2/π).
    let mut ks: Vec<f64> = (1..=64).map(f64::from).collect();
    ks.extend((0..200).map(|_| (rng.range(5.0, 1.04e6)).round()));
    for k in ks {
        let m = k * std::f64::consts::FRAC_PI_2;
        for j in 0..=60 {
            for _ in 0..2 {
                let d = m * 2f64.powi(-j) * rng.range(0.5, 1.0);
                x.extend([m + d, m - d, -(m + d), d - m]);
            }
        }
    }
    // Every high-word threshold of the reduction, and the high words next to it, with
    // the smallest, the largest and random low words.
    for h in [
        0x3e46a09e_u32,
        0x3fe921fb,
        0x3ff921fb,
        0x4002d97c,
        0x400921fb,
        0x400f6a7a,
        0x4012d97c,
        0x4015fdbc,
        0x401921fb,
        0x401c463b,
        0x413921fb,
    ] {
        for dh in -2i64..=2 {
            let high = (h as i64 + dh) as u64;
            for low in [0, 1, u32::MAX as u64 - 1, u32::MAX as u64] {
                let v = f64::from_bits(high << 32 | low);
                x.push(v);
                x.push(-v);
            }
            for _ in 0..200 {
                let low = (rng.unit() * u32::MAX as f64) as u64;
                let v = f64::from_bits(high << 32 | low);
                x.push(v);
                x.push(-v);
            }
        }
    }
    // The fallback boundary itself.
    neighbours(MEDIUM_END, 1000, &mut x);
    neighbours(-MEDIUM_END, 1000, &mut x);
    // Zeros, tiny and subnormal values, the extremes, NaN and the infinities.
    for v in [
        0.0,
        f64::MIN_POSITIVE,
        f64::MIN_POSITIVE / 3.0,
        5e-324,
        1e-300,
        1e-20,
        2f64.powi(-27),
        2f64.powi(-27) * std::f64::consts::SQRT_2,
        1e-8,
        f64::MAX,
        f64::INFINITY,
        f64::NAN,
    ] {
        neighbours(v, 8, &mut x);
        neighbours(-v, 8, &mut x);
    }
    x
}

/// The distance in ULP between two finite values of the same sign convention (the
/// number of doubles between them).
fn ulps(a: f64, b: f64) -> u64 {
    let ordered = |v: f64| {
        let b = v.to_bits() as i64;
        if b < 0 { i64::MIN - b } else { b }
    };
    ordered(a).abs_diff(ordered(b))
}

/// Every argument's lane results against `libm::sincos`, bit for bit.
fn same_bits(xs: &[f64]) {
    for (g, chunk) in xs.chunks(LANES).enumerate() {
        let lane = Lane(core::array::from_fn(|k| chunk[k % chunk.len()]));
        let (s, c) = lanes_sin_cos(lane);
        for k in 0..LANES {
            let x = lane.0[k];
            let (ls, lc) = libm::sincos(x);
            assert!(
                s.0[k].to_bits() == ls.to_bits() && c.0[k].to_bits() == lc.to_bits(),
                "group {g}, lane {k}: x = {x:e} ({:#018x}): lanes ({:e}, {:e}), libm ({ls:e}, {lc:e})",
                x.to_bits(),
                s.0[k],
                c.0[k]
            );
        }
    }
}

#[test]
fn lane_sin_cos_is_libm_sincos_to_the_bit() {
    let xs = arguments();
    assert!(xs.len() > 4_500_000, "{} arguments", xs.len());
    same_bits(&xs);
    with_baseline_lanes(|| same_bits(&xs));
    // Each lane computes its own value: a group mixing every case, in every order.
    let mixed = [
        0.1,
        2.0,
        1e7,
        f64::NAN,
        -3.0 * std::f64::consts::FRAC_PI_2,
        1e-30,
        -5.0,
    ];
    let rotated: Vec<f64> = (0..mixed.len())
        .flat_map(|r| (0..mixed.len()).map(move |i| mixed[(i + r) % mixed.len()]))
        .collect();
    same_bits(&rotated);

    // How far libm's sincos is from std's (glibc's on Linux), for the record.
    let (mut worst, mut differ, mut finite) = ((0u64, 0.0f64), 0usize, 0usize);
    for &x in &xs {
        let (ls, lc) = libm::sincos(x);
        let (ss, sc) = x.sin_cos();
        if !ls.is_finite() {
            assert!(
                !ss.is_finite() && !lc.is_finite() && !sc.is_finite(),
                "x = {x:e}"
            );
            continue;
        }
        finite += 1;
        let d = ulps(ls, ss).max(ulps(lc, sc));
        differ += usize::from(d > 0);
        if d > worst.0 {
            worst = (d, x);
        }
    }
    println!(
        "libm::sincos against std's sin_cos over {finite} finite arguments: {differ} differ, \
         at most {} ULP (at x = {:e})",
        worst.0, worst.1
    );
}
