//! Paired timing, shared by `benches/ratios.rs`, `benches/batched.rs` and pgk-cbench's
//! `c_vs_rust`: two functions run over the same states in alternating blocks, so that a change of clock
//! speed or a neighbour's load hits both sides of each block's ratio alike.

use std::hint::black_box;
use std::time::Instant;

use super::common::{Case, STATES};

/// Blocks per pair (each block runs every state once per side).
const BLOCKS: usize = 4_000;
/// Blocks of warm-up per pair, not timed.
const WARM_UP: usize = 200;

/// Nanoseconds per state of one run of `f` over the [`STATES`] states.
fn time_block(f: &mut dyn FnMut()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64() * 1e9 / STATES as f64
}

/// The quartiles of `v` (nearest rank).
fn quartiles(mut v: Vec<f64>) -> [f64; 3] {
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    [at(0.25), at(0.5), at(0.75)]
}

/// Median time per call of `a` and `b`, each called once per state of `cases`, and the
/// quartiles of the block ratios `b/a`.
pub fn paired(
    cases: &[Case],
    a: &mut dyn FnMut(&Case),
    b: &mut dyn FnMut(&Case),
) -> (f64, f64, [f64; 3]) {
    let mut a = || {
        for k in cases {
            a(black_box(k));
        }
    };
    let mut b = || {
        for k in cases {
            b(black_box(k));
        }
    };
    paired_blocks(&mut a, &mut b)
}

/// Median time per state of `a` and `b`, each a block that processes the [`STATES`]
/// states (one call per state, or batched calls), and the quartiles of the block
/// ratios `b/a`.
pub fn paired_blocks(a: &mut dyn FnMut(), b: &mut dyn FnMut()) -> (f64, f64, [f64; 3]) {
    for _ in 0..WARM_UP {
        time_block(a);
        time_block(b);
    }
    let (mut ta, mut tb, mut r) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..BLOCKS {
        // Alternate which side goes first.
        let (x, y) = if i % 2 == 0 {
            let x = time_block(a);
            (x, time_block(b))
        } else {
            let y = time_block(b);
            (time_block(a), y)
        };
        ta.push(x);
        tb.push(y);
        r.push(y / x);
    }
    (quartiles(ta)[1], quartiles(tb)[1], quartiles(r))
}
