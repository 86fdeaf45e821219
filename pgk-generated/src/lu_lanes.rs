#![allow(
    clippy::needless_range_loop,
    reason = "index loops mirror lu.rs's, operation for operation"
)]
//! The actuator forces' solve over lanes (feature `batch`): `lu.rs`'s factorisation
//! without row exchanges, its acceptance test, the 1-norm, the triangular bound on
//! `‖A⁻¹‖₁` and the solve ([`solve`]), and for the lanes whose factorisation it refuses,
//! the factorisation with partial pivoting and the same bound and solve
//! ([`solve_pivoted`]), each written here with the same operations in the same order as
//! there, lane by lane (the row exchanges lane by lane too). A lane for which the scalar
//! solve takes one of these paths (the factorisation accepted and the bound conclusive)
//! gets the scalar solve's result to the bit; every other lane is marked, and its state
//! goes through the scalar solve itself (Hager's estimate, the errors).

use crate::lanes::{LANES, Lane, lanewise};
use crate::lu::{MAX_GROWTH, MAX_MULTIPLIER};
use crate::robot::MAX_CONDITION;

/// `larger` of lu.rs, lane by lane: `b` where `b > a`, else `a`.
#[inline(always)]
fn larger(a: Lane, b: Lane) -> Lane {
    Lane(lanewise!(|k| if b.0[k] > a.0[k] { b.0[k] } else { a.0[k] }))
}

#[inline(always)]
fn abs(a: Lane) -> Lane {
    Lane(lanewise!(|k| a.0[k].abs()))
}

/// Which lanes a lane solve answered as the scalar solve does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Solved {
    /// Lane `k`'s `y` is the scalar solve's.
    pub solved: [bool; LANES],
    /// Lane `k`'s factorisation without row exchanges passed `lu.rs`'s acceptance test
    /// (where it did not, the scalar solve pivots: [`solve_pivoted`]).
    pub accepted: [bool; LANES],
}

crate::dispatch::dispatched! {
    /// `a·y = b` for each lane without row exchanges, and which lanes the scalar solve
    /// would have solved the same way (for the others `y` means nothing); run by the copy
    /// compiled for the CPU. Without AVX2 on `x86_64` no lane is marked solved (and every
    /// one accepted, so none is pivoted): every state goes through the scalar solve
    /// itself. `y` is written into `y` (no large value is returned, so none is copied).
    fn solve(a: &[[Lane; 6]; 6], b: &[Lane; 6], y: &mut [Lane; 6]) -> Solved = solve_lanes, {
        let _ = (a, b, y);
        Solved { solved: [false; LANES], accepted: [true; LANES] }
    }

    /// `a·y = b` for each lane with partial pivoting, as `lu.rs` factorises a matrix whose
    /// factorisation without row exchanges it refused; which lanes the scalar solve would
    /// have solved the same way (a pivot neither zero nor infinite, the bound conclusive).
    /// Without AVX2 on `x86_64`, none.
    fn solve_pivoted(a: &[[Lane; 6]; 6], b: &[Lane; 6], y: &mut [Lane; 6]) -> [bool; LANES] = pivoted_lanes, {
        let _ = (a, b, y);
        [false; LANES]
    }
}

/// [`solve`]'s kernel, inlined into each of its copies.
#[inline(always)]
fn solve_lanes(a: &[[Lane; 6]; 6], b: &[Lane; 6], y: &mut [Lane; 6]) -> Solved {
    let zero = Lane::splat(0.0);
    // Lu::unpivoted.
    let mut lu = *a;
    let mut inv_diag = [zero; 6];
    let mut max_l = [zero; 6];
    for k in 0..6 {
        let pivot = lu[k];
        let inv = 1.0 / pivot[k];
        inv_diag[k] = inv;
        for i in k + 1..6 {
            let f = lu[i][k] * inv;
            max_l[i] = larger(max_l[i], abs(f));
            lu[i][k] = f;
            for j in k + 1..6 {
                lu[i][j] = lu[i][j] - f * pivot[j];
            }
        }
    }
    let (mut max_u, mut max_a) = ([zero; 6], [zero; 6]);
    for i in 0..6 {
        for j in 0..6 {
            max_a[j] = larger(max_a[j], abs(a[i][j]));
            if j >= i {
                max_u[j] = larger(max_u[j], abs(lu[i][j]));
            }
        }
    }
    let (top_u, top_a, top_l) = (fold(&max_u), fold(&max_a), fold(&max_l));
    let conclusive = bound_and_solve(a, &lu, &inv_diag, b, y);
    let accepted: [bool; LANES] = core::array::from_fn(|k| {
        let finite = inv_diag.iter().all(|d| d.0[k].is_finite());
        let small_l = top_l.0[k] <= MAX_MULTIPLIER;
        let growth_ok = top_u.0[k] <= MAX_GROWTH * top_a.0[k];
        finite && small_l && growth_ok
    });
    Solved {
        solved: core::array::from_fn(|k| accepted[k] && conclusive[k]),
        accepted,
    }
}

/// [`solve_pivoted`]'s kernel, inlined into each of its copies: `Lu::pivoted`, the pivot
/// search and the exchange of whole rows lane by lane (`b` exchanged with its rows, which
/// is `Lu::solve`'s `b[perm[i]]`).
#[inline(always)]
fn pivoted_lanes(a: &[[Lane; 6]; 6], b: &[Lane; 6], y: &mut [Lane; 6]) -> [bool; LANES] {
    let zero = Lane::splat(0.0);
    let mut lu = *a;
    let mut pb = *b;
    let mut inv_diag = [zero; 6];
    let mut pivots_ok = [true; LANES];
    for k in 0..6 {
        for l in 0..LANES {
            let mut p = k;
            for i in k + 1..6 {
                if lu[i][k].0[l].abs() > lu[p][k].0[l].abs() {
                    p = i;
                }
            }
            let v = lu[p][k].0[l];
            pivots_ok[l] &= v != 0.0 && v.is_finite();
            if p != k {
                for j in 0..6 {
                    let t = lu[k][j].0[l];
                    lu[k][j].0[l] = lu[p][j].0[l];
                    lu[p][j].0[l] = t;
                }
                let t = pb[k].0[l];
                pb[k].0[l] = pb[p].0[l];
                pb[p].0[l] = t;
            }
        }
        let inv = 1.0 / lu[k][k];
        inv_diag[k] = inv;
        for i in k + 1..6 {
            let f = lu[i][k] * inv;
            lu[i][k] = f;
            for j in k + 1..6 {
                lu[i][j] = lu[i][j] - f * lu[k][j];
            }
        }
    }
    let conclusive = bound_and_solve(a, &lu, &inv_diag, &pb, y);
    core::array::from_fn(|k| pivots_ok[k] && conclusive[k])
}

/// The largest of each lane's six values, as lu.rs folds them.
#[inline(always)]
fn fold(v: &[Lane; 6]) -> Lane {
    v.iter().fold(Lane::splat(0.0), |m, &x| larger(m, x))
}

/// `solve_rows`'s steps after the factorisation `lu` (with `1/U_ii` in `inv_diag`) of
/// `a`, the rows of `b` in the factorisation's order: the 1-norm, `Lu::inverse_norm1_bound`
/// and `Lu::solve` into `y`. Returns the lanes whose bound is conclusive.
#[inline(always)]
fn bound_and_solve(
    a: &[[Lane; 6]; 6],
    lu: &[[Lane; 6]; 6],
    inv_diag: &[Lane; 6],
    b: &[Lane; 6],
    y: &mut [Lane; 6],
) -> [bool; LANES] {
    let zero = Lane::splat(0.0);
    // norm1: the largest column sum.
    let mut norm = zero;
    for j in 0..6 {
        let mut s = abs(a[0][j]);
        for i in 1..6 {
            s = s + abs(a[i][j]);
        }
        norm = larger(norm, s);
    }
    // Lu::inverse_norm1_bound.
    let one = Lane::splat(1.0);
    let mut zu = [zero; 6];
    for i in 0..6 {
        let mut s = one;
        for j in 0..i {
            s = s + abs(lu[j][i]) * zu[j];
        }
        zu[i] = s * abs(inv_diag[i]);
    }
    let mut zl = [zero; 6];
    for i in (0..6).rev() {
        let mut s = one;
        for j in i + 1..6 {
            s = s + abs(lu[j][i]) * zl[j];
        }
        zl[i] = s;
    }
    let mut all = zu[0];
    for z in zu[1..].iter().chain(&zl) {
        all = all + *z;
    }
    let bound = norm * (fold(&zu) * fold(&zl));
    // Lu::solve, the rows of `b` already in the factorisation's order.
    for i in 0..6 {
        let mut s = b[i];
        for j in 0..i {
            s = s - lu[i][j] * y[j];
        }
        y[i] = s;
    }
    for i in (0..6).rev() {
        let mut s = y[i];
        for j in i + 1..6 {
            s = s - lu[i][j] * y[j];
        }
        y[i] = s * inv_diag[i];
    }
    // solve_rows: the bound (infinite when a sum is not finite) is conclusive.
    core::array::from_fn(|k| all.0[k].is_finite() && bound.0[k] <= MAX_CONDITION)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::solve_rows;

    /// On random matrices, some of which need pivoting or are nearly singular: every lane
    /// marked solved, without row exchanges or with, has the scalar solve's result to the
    /// bit, and every kind occurs; with the copy the CPU gets and with the baseline copy.
    #[test]
    fn solved_lanes_are_the_scalar_solve() {
        let [direct, pivoted, not] = solved_lanes_are_the_scalar_solve_with(crate::lane_code());
        assert!(
            direct > 800 && pivoted > 200 && not > 150,
            "solved {direct} + {pivoted} pivoted, not {not}"
        );
        let counts = crate::with_baseline_lanes(|| {
            solved_lanes_are_the_scalar_solve_with(crate::lane_code())
        });
        if cfg!(target_arch = "x86_64") {
            // The fallback without AVX2: every state to the scalar solve.
            assert_eq!(counts, [0, 0, 1600]);
        } else {
            assert_eq!(counts, [direct, pivoted, not]);
        }
    }

    /// The number of lanes solved without row exchanges, solved with them, and not
    /// solved, over the cases.
    fn solved_lanes_are_the_scalar_solve_with(code: crate::LaneCode) -> [usize; 3] {
        let mut s = 0x2545_F491_4F6C_DD1D_u64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut counts = [0; 3];
        for t in 0..400 {
            let mats: [[[f64; 6]; 6]; LANES] = core::array::from_fn(|k| {
                let mut a: [[f64; 6]; 6] = core::array::from_fn(|i| {
                    core::array::from_fn(|j| rnd() + if i == j { 1.5 } else { 0.0 })
                });
                match (t + k) % 5 {
                    // A tiny leading pivot: the unpivoted factorisation is refused.
                    0 => a[0][0] = 1e-9,
                    // Nearly singular: the bound is inconclusive.
                    1 => a[5] = a[4].map(|v| v * (1.0 + 1e-12)),
                    // Exactly singular after pivoting: a zero column.
                    2 if t % 7 == 0 => {
                        for r in &mut a {
                            r[3] = 0.0;
                        }
                    }
                    _ => {}
                }
                a
            });
            let b: [[f64; 6]; LANES] = core::array::from_fn(|_| core::array::from_fn(|_| rnd()));
            let a: [[Lane; 6]; 6] = core::array::from_fn(|i| {
                core::array::from_fn(|j| Lane(core::array::from_fn(|k| mats[k][i][j])))
            });
            let bl: [Lane; 6] = core::array::from_fn(|i| Lane(core::array::from_fn(|k| b[k][i])));
            let (mut y, mut yp) = ([Lane::splat(f64::NAN); 6], [Lane::splat(f64::NAN); 6]);
            let direct = solve(&a, &bl, &mut y);
            let pivoted = solve_pivoted(&a, &bl, &mut yp);
            for k in 0..LANES {
                let (kind, y) = if direct.solved[k] {
                    (0, &y)
                } else if !direct.accepted[k] && pivoted[k] {
                    (1, &yp)
                } else {
                    counts[2] += 1;
                    continue;
                };
                counts[kind] += 1;
                let scalar = solve_rows(&mats[k], &b[k]).unwrap();
                let lane: [f64; 6] = core::array::from_fn(|i| y[i].0[k]);
                assert_eq!(
                    lane.map(f64::to_bits),
                    scalar.map(f64::to_bits),
                    "{code:?}: case {t}, lane {k}, kind {kind}"
                );
            }
        }
        counts
    }
}
