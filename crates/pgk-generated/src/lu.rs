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

impl Lu {
    /// Factorises `a`; `None` when a pivot is exactly zero (singular).
    pub(crate) fn new(a: &[[f64; 6]; 6]) -> Option<Lu> {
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

/// `‖A‖₁`, the largest column sum.
pub(crate) fn norm1(a: &[[f64; 6]; 6]) -> f64 {
    (0..6)
        .map(|j| (0..6).map(|i| a[i][j].abs()).sum::<f64>())
        .fold(0.0, f64::max)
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
        let (mut exact_hits, trials) = (0, 200);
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
            let lu = Lu::new(&a).unwrap();
            let est = lu.inverse_norm1_estimate();
            assert!(
                est <= exact * (1.0 + 1e-9),
                "estimate {est} above the norm {exact}"
            );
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
        }
        // Hager's estimate is usually exact.
        assert!(
            exact_hits * 10 >= trials * 8,
            "exact in only {exact_hits} of {trials}"
        );
    }
}
