#![allow(
    clippy::needless_range_loop,
    reason = "index loops mirror the textbook LU and triangular solves"
)]
//! A fixed-size 6×6 LU factorisation with partial pivoting and a 1-norm condition
//! estimate (Hager's method, as LAPACK's `dlacon`), written by hand because nalgebra's LU
//! offers no condition estimate and inverting the matrix to get one costs more than the
//! rest of the actuator-force computation.

/// `P·A = L·U`: `lu` holds `L` (unit diagonal, below) and `U` (on and above), `perm[i]`
/// the row of `A` that became row `i`.
pub(crate) struct Lu {
    lu: [[f64; 6]; 6],
    perm: [usize; 6],
    /// `1 / U_ii`, so that solves multiply instead of divide.
    inv_diag: [f64; 6],
}

/// Largest multiplier `|L_ij|` accepted from the factorisation without row exchanges
/// (threshold pivoting with threshold 1/8, as sparse direct solvers use 1/10).
pub(crate) const MAX_MULTIPLIER: f64 = 8.0;
/// Largest growth `max|U_ij| / max|A_ij|` accepted from the factorisation without row
/// exchanges: the worst case of partial pivoting itself, `2ⁿ⁻¹`.
pub(crate) const MAX_GROWTH: f64 = 32.0;

impl Lu {
    /// Factorises `a`; `None` when a pivot is exactly zero (singular).
    ///
    /// First without row exchanges, which has no pivot search on the critical path and
    /// is about three times faster on this machine; that factorisation is kept only if
    /// its multipliers and growth are within [`MAX_MULTIPLIER`] and [`MAX_GROWTH`], so
    /// its backward error stays within partial pivoting's worst case. Otherwise, and
    /// for the rows it cannot handle, partial pivoting.
    pub(crate) fn new(a: &[[f64; 6]; 6]) -> Option<Lu> {
        Lu::unpivoted(a).or_else(|| Lu::pivoted(a))
    }

    fn unpivoted(a: &[[f64; 6]; 6]) -> Option<Lu> {
        let mut lu = *a;
        let mut inv_diag = [0.0; 6];
        let mut max_l = [0.0_f64; 6];
        for k in 0..6 {
            let pivot = lu[k];
            let inv = 1.0 / pivot[k];
            inv_diag[k] = inv;
            for i in k + 1..6 {
                let f = lu[i][k] * inv;
                max_l[i] = larger(max_l[i], f.abs());
                lu[i][k] = f;
                for j in k + 1..6 {
                    lu[i][j] -= f * pivot[j];
                }
            }
        }
        // Column-wise maxima: six independent chains instead of one long one. NaN
        // compares false and is skipped here; it cannot hide, since a NaN in U reaches
        // a later pivot and fails `finite`.
        let (mut max_u, mut max_a) = ([0.0_f64; 6], [0.0_f64; 6]);
        for i in 0..6 {
            for j in 0..6 {
                max_a[j] = larger(max_a[j], a[i][j].abs());
                if j >= i {
                    max_u[j] = larger(max_u[j], lu[i][j].abs());
                }
            }
        }
        let growth_ok =
            max_u.into_iter().fold(0.0, larger) <= MAX_GROWTH * max_a.into_iter().fold(0.0, larger);
        let finite = inv_diag.iter().all(|d| d.is_finite());
        let small_l = max_l.into_iter().fold(0.0, larger) <= MAX_MULTIPLIER;
        if finite && small_l && growth_ok {
            Some(Lu {
                lu,
                perm: [0, 1, 2, 3, 4, 5],
                inv_diag,
            })
        } else {
            None
        }
    }

    fn pivoted(a: &[[f64; 6]; 6]) -> Option<Lu> {
        let mut lu = *a;
        let mut perm = [0, 1, 2, 3, 4, 5];
        let mut inv_diag = [0.0; 6];
        for k in 0..6 {
            let mut p = k;
            for i in k + 1..6 {
                if lu[i][k].abs() > lu[p][k].abs() {
                    p = i;
                }
            }
            if lu[p][k] == 0.0 || !lu[p][k].is_finite() {
                return None;
            }
            lu.swap(k, p);
            perm.swap(k, p);
            let inv = 1.0 / lu[k][k];
            inv_diag[k] = inv;
            for i in k + 1..6 {
                let f = lu[i][k] * inv;
                lu[i][k] = f;
                for j in k + 1..6 {
                    lu[i][j] -= f * lu[k][j];
                }
            }
        }
        Some(Lu { lu, perm, inv_diag })
    }

    /// `A⁻¹·b`.
    pub(crate) fn solve(&self, b: &[f64; 6]) -> [f64; 6] {
        let mut y = [0.0; 6];
        for i in 0..6 {
            let mut s = b[self.perm[i]];
            for j in 0..i {
                s -= self.lu[i][j] * y[j];
            }
            y[i] = s;
        }
        for i in (0..6).rev() {
            let mut s = y[i];
            for j in i + 1..6 {
                s -= self.lu[i][j] * y[j];
            }
            y[i] = s * self.inv_diag[i];
        }
        y
    }

    /// `A⁻¹·B` for `N` right-hand sides side by side (`b[k][j]`: row `k` of column `j`),
    /// in one pass over the factors: each column by the operations of [`Lu::solve`] in its
    /// order, so each equals that column's [`Lu::solve`] to the bit.
    pub(crate) fn solve_columns<const N: usize>(&self, b: &[[f64; N]; 6]) -> [[f64; N]; 6] {
        let mut y = [[0.0; N]; 6];
        for i in 0..6 {
            let mut s = b[self.perm[i]];
            for j in 0..i {
                let f = self.lu[i][j];
                for (sc, yc) in s.iter_mut().zip(&y[j]) {
                    *sc -= f * yc;
                }
            }
            y[i] = s;
        }
        for i in (0..6).rev() {
            let mut s = y[i];
            for j in i + 1..6 {
                let f = self.lu[i][j];
                for (sc, yc) in s.iter_mut().zip(&y[j]) {
                    *sc -= f * yc;
                }
            }
            let d = self.inv_diag[i];
            for sc in &mut s {
                *sc *= d;
            }
            y[i] = s;
        }
        y
    }

    /// `A⁻ᵀ·b` (`Aᵀ = Uᵀ·Lᵀ·P`).
    fn solve_transposed(&self, b: &[f64; 6]) -> [f64; 6] {
        let mut w = [0.0; 6];
        for i in 0..6 {
            let mut s = b[i];
            for j in 0..i {
                s -= self.lu[j][i] * w[j];
            }
            w[i] = s * self.inv_diag[i];
        }
        for i in (0..6).rev() {
            let mut s = w[i];
            for j in i + 1..6 {
                s -= self.lu[j][i] * w[j];
            }
            w[i] = s;
        }
        let mut z = [0.0; 6];
        for i in 0..6 {
            z[self.perm[i]] = w[i];
        }
        z
    }

    /// An estimate of `‖A⁻¹‖₁` from below, usually exact (Hager 1984, Higham 1988):
    /// at most five pairs of solves.
    pub(crate) fn inverse_norm1_estimate(&self) -> f64 {
        // Start from x = (1/n, …, 1/n): y = A⁻¹x and ‖y‖₁ is the first estimate.
        let mut y = self.solve(&[1.0 / 6.0; 6]);
        let mut est = y.iter().map(|v| v.abs()).sum::<f64>();
        let mut last = usize::MAX;
        for _ in 0..4 {
            // z = A⁻ᵀ·sign(y): the gradient of ‖A⁻¹x‖₁ at x.
            let z = self.solve_transposed(&y.map(|v| if v >= 0.0 { 1.0 } else { -1.0 }));
            let j = (0..6).fold(0, |m, i| if z[i].abs() > z[m].abs() { i } else { m });
            // Stop when no unit vector e_j improves on the current x (zᵀx is z[last] for
            // x = e_last, and Σz/6 for the start).
            let ztx = if last == usize::MAX {
                z.iter().sum::<f64>() / 6.0
            } else {
                z[last]
            };
            if j == last || z[j].abs() <= ztx {
                break;
            }
            last = j;
            let mut e = [0.0; 6];
            e[j] = 1.0;
            y = self.solve(&e);
            let new = y.iter().map(|v| v.abs()).sum::<f64>();
            if new <= est {
                break;
            }
            est = new;
        }
        est
    }
}

impl Lu {
    /// An upper bound on `‖A⁻¹‖₁` from two triangular solves (Higham, "Accuracy and
    /// Stability of Numerical Algorithms", 2nd ed., section 8.3): `A⁻¹ = U⁻¹·L⁻¹·P`, and
    /// for a triangular `T`, `‖T⁻¹‖₁ ≤ ‖M(T)⁻ᵀ·e‖∞` with `M(T)` the comparison matrix
    /// (`|t_ii|` on the diagonal, `−|t_ij|` off it) and `e` all ones. Never below the true
    /// norm; can exceed it by up to `2ⁿ⁻¹` for `L`.
    pub(crate) fn inverse_norm1_bound(&self) -> f64 {
        // M(U)ᵀ·z = e: forward substitution over the columns of U.
        let mut zu = [0.0; 6];
        for i in 0..6 {
            let mut s = 1.0;
            for j in 0..i {
                s += self.lu[j][i].abs() * zu[j];
            }
            zu[i] = s * self.inv_diag[i].abs();
        }
        // M(L)ᵀ·z = e, L unit lower triangular: back substitution over the rows below.
        let mut zl = [0.0; 6];
        for i in (0..6).rev() {
            let mut s = 1.0;
            for j in i + 1..6 {
                s += self.lu[j][i].abs() * zl[j];
            }
            zl[i] = s;
        }
        let max = |z: &[f64; 6]| z.iter().fold(0.0_f64, |m, &v| larger(m, v));
        // A NaN or infinity anywhere makes the bound infinite (inconclusive).
        let all = zu.iter().chain(&zl).sum::<f64>();
        if all.is_finite() {
            max(&zu) * max(&zl)
        } else {
            f64::INFINITY
        }
    }
}

/// `max(a, b)` without `f64::max`'s NaN handling, which costs a dependent chain of
/// extra instructions; callers make sure NaN cannot matter.
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

/// `‖A‖₁`, the largest column sum.
pub(crate) fn norm1(a: &[[f64; 6]; 6]) -> f64 {
    (0..6)
        .map(|j| (0..6).map(|i| a[i][j].abs()).sum::<f64>())
        .fold(0.0, larger)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix6;

    #[test]
    fn solves_and_estimates_like_the_exact_inverse() {
        let mut s = 0x9E37_79B9_7F4A_7C15_u64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let (mut exact_hits, mut unpivoted, trials) = (0, 0, 200);
        for t in 0..trials {
            let mut a: [[f64; 6]; 6] = core::array::from_fn(|_| core::array::from_fn(|_| rnd()));
            // Some nearly singular ones: a row close to another.
            if t % 4 == 0 {
                for j in 0..6 {
                    a[5][j] = a[0][j] + 1e-7 * rnd();
                }
            }
            let m = Matrix6::from_fn(|i, j| a[i][j]);
            let inv = m.try_inverse().unwrap();
            let exact = (0..6)
                .map(|j| (0..6).map(|i| inv[(i, j)].abs()).sum::<f64>())
                .fold(0.0, f64::max);
            // Both `exact` (nalgebra's inverse) and the estimate (solves with the LU
            // factors) carry a relative rounding error of order cond(A)·ε.
            let cond = norm1(&a) * exact;
            let rel = 1e-12 + 64.0 * f64::EPSILON * cond;
            for lu in [Lu::new(&a).unwrap(), Lu::pivoted(&a).unwrap()] {
                let est = lu.inverse_norm1_estimate();
                assert!(
                    est <= exact * (1.0 + rel),
                    "estimate {est} above the norm {exact} (cond {cond:e})"
                );
                let bound = lu.inverse_norm1_bound();
                assert!(
                    bound >= exact * (1.0 - rel),
                    "bound {bound} below the norm {exact}"
                );
                let b: [f64; 6] = core::array::from_fn(|i| (i as f64 - 2.5) / 3.0);
                let y = lu.solve(&b);
                let r = m * nalgebra::Vector6::from(y) - nalgebra::Vector6::from(b);
                // Backward stable: residual of order ε·‖A‖·‖y‖.
                let ynorm = y.iter().fold(0.0_f64, |v, x| v.max(x.abs()));
                assert!(
                    r.amax() <= 1e-13 * ynorm.max(1.0),
                    "residual {} (‖y‖ {ynorm:e})",
                    r.amax()
                );
            }
            unpivoted += usize::from(Lu::unpivoted(&a).is_some());
            let lu = Lu::new(&a).unwrap();
            let est = lu.inverse_norm1_estimate();
            assert!(
                est >= exact / 6.0,
                "estimate {est} far below the norm {exact}"
            );
            if (est - exact).abs() <= 1e-9 * exact {
                exact_hits += 1;
            }
            let b: [f64; 6] = core::array::from_fn(|_| rnd());
            let y = lu.solve(&b);
            let r = m * nalgebra::Vector6::from(y) - nalgebra::Vector6::from(b);
            assert!(r.amax() <= 1e-9 * exact.max(1.0), "residual {}", r.amax());
            // Many right-hand sides at once: each column as its own solve, to the bit.
            // (Not from `rnd`, so that the other trials see the matrices they always saw.)
            let many: [[f64; 3]; 6] =
                core::array::from_fn(|k| core::array::from_fn(|c| a[k][c] - (c as f64) / 7.0));
            let ys = lu.solve_columns(&many);
            for c in 0..3 {
                let one = lu.solve(&core::array::from_fn(|k| many[k][c]));
                assert!((0..6).all(|k| ys[k][c].to_bits() == one[k].to_bits()));
            }
        }
        // Both factorisations were exercised.
        assert!(
            unpivoted > 0 && unpivoted < trials,
            "unpivoted {unpivoted} of {trials}"
        );
        // Hager's estimate is usually exact.
        assert!(
            exact_hits * 10 >= trials * 8,
            "exact in only {exact_hits} of {trials}"
        );
    }
}
