//! `1/cond₂(J)` of the rods' twist Jacobian at every sample of a run (docs/model.md
//! section 9), by one-sided Jacobi rotations warm-started from the previous sample.
//!
//! **Key design decision:** along a motion (or a pose grid) `J` changes little from one
//! sample to the next, so the right singular vectors of the previous sample nearly
//! diagonalise the next one's `JᵀJ`. One-sided Jacobi (Hestenes) orthogonalises the
//! columns of `U = J·V` by plane rotations, updating `V`; started from the previous `V`
//! it needs about three sweeps instead of six, and measured on this machine it takes
//! about half the time of nalgebra's bidiagonal SVD (`singular_values`), which was 60 % of
//! a study's time. No crate offers a warm-started SVD, hence this module. The singular
//! values are the column norms of `U` once every pair of columns is orthogonal to 1e-8
//! (relative): a column's norm is then exact to second order, O(1e-16). One-sided Jacobi
//! also computes small singular values to high *relative* accuracy, better than the
//! bidiagonal QR; `tests/sizing.rs` checks it against nalgebra's SVD.

use nalgebra::Matrix6;

/// Most sweeps before falling back to nalgebra's SVD (never reached in practice: the
/// method converges quadratically).
const MAX_SWEEPS: usize = 30;

/// Columns count as orthogonal below this `|cᵢ·cⱼ|/(‖cᵢ‖‖cⱼ‖)`.
const ORTHOGONAL: f64 = 1e-8;

/// The warm start: the right singular vectors of the last matrix, as columns.
#[derive(Clone, Debug)]
pub struct Conditioning {
    v: [[f64; 6]; 6],
}

impl Default for Conditioning {
    fn default() -> Conditioning {
        Conditioning::new()
    }
}

impl Conditioning {
    /// A cold start (`V = I`).
    pub fn new() -> Conditioning {
        Conditioning {
            v: core::array::from_fn(|j| core::array::from_fn(|i| f64::from(u8::from(i == j)))),
        }
    }

    /// `σ_min/σ_max` of `j` (0 for a singular or non-finite matrix), starting from the
    /// previous call's singular vectors.
    pub fn inverse_condition(&mut self, j: &Matrix6<f64>) -> f64 {
        if !j.iter().all(|x| x.is_finite()) {
            return 0.0;
        }
        match self.singular_range(j) {
            Some((lo, hi)) if hi > 0.0 => lo / hi,
            Some(_) => 0.0,
            None => {
                *self = Conditioning::new();
                inverse_condition(j)
            }
        }
    }

    /// `(σ_min, σ_max)` of `j`, or `None` if the sweeps did not converge.
    fn singular_range(&mut self, j: &Matrix6<f64>) -> Option<(f64, f64)> {
        let v = &mut self.v;
        // U = J·V, by columns.
        let mut u = [[0.0; 6]; 6];
        for (uc, vc) in u.iter_mut().zip(v.iter()) {
            for (k, &w) in vc.iter().enumerate() {
                for (r, x) in uc.iter_mut().enumerate() {
                    *x += j[(r, k)] * w;
                }
            }
        }
        let mut converged = false;
        for _ in 0..MAX_SWEEPS {
            let mut worst: f64 = 0.0;
            for p in 0..5 {
                for q in p + 1..6 {
                    let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                    for (&x, &y) in u[p].iter().zip(&u[q]) {
                        alpha += x * x;
                        beta += y * y;
                        gamma += x * y;
                    }
                    let off = gamma.abs() / (alpha * beta).sqrt();
                    // Orthogonal already, or a zero column (0/0 is NaN).
                    if off.is_nan() || off <= 1e-15 {
                        continue;
                    }
                    worst = worst.max(off);
                    // The rotation that zeroes cₚ·c_q (Golub and Van Loan, §8.6.3).
                    let zeta = (beta - alpha) / (2.0 * gamma);
                    let t = if zeta == 0.0 {
                        1.0
                    } else {
                        zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt())
                    };
                    let c = 1.0 / (1.0 + t * t).sqrt();
                    let s = c * t;
                    let (up, uq) = two_columns(&mut u, p, q);
                    rotate(up, uq, c, s);
                    let (vp, vq) = two_columns(v, p, q);
                    rotate(vp, vq, c, s);
                }
            }
            if worst < ORTHOGONAL {
                converged = true;
                break;
            }
        }
        if !converged {
            return None;
        }
        let norms = u.map(|c| c.iter().map(|x| x * x).sum::<f64>().sqrt());
        Some((
            norms.iter().copied().fold(f64::INFINITY, f64::min),
            norms.iter().copied().fold(0.0, f64::max),
        ))
    }
}

/// Columns `p < q` of `m`, both mutable.
fn two_columns(m: &mut [[f64; 6]; 6], p: usize, q: usize) -> (&mut [f64; 6], &mut [f64; 6]) {
    let (a, b) = m.split_at_mut(q);
    (&mut a[p], &mut b[0])
}

/// `(x, y) ← (c·x − s·y, s·x + c·y)` element by element.
fn rotate(x: &mut [f64; 6], y: &mut [f64; 6], c: f64, s: f64) {
    for (a, b) in x.iter_mut().zip(y.iter_mut()) {
        let (p, q) = (*a, *b);
        *a = c * p - s * q;
        *b = s * p + c * q;
    }
}

/// `1/cond₂(j) = σ_min/σ_max` from nalgebra's singular values (0 for a singular or
/// non-finite matrix): a single matrix's, the fallback and the check of [`Conditioning`].
pub fn inverse_condition(j: &Matrix6<f64>) -> f64 {
    let sv = j.singular_values();
    let (lo, hi) = (sv.min(), sv.max());
    if hi > 0.0 && lo.is_finite() {
        lo / hi
    } else {
        0.0
    }
}
