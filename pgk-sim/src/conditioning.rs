//! The smallest `1/cond₂(J)` of the rods' twist Jacobian over a run's samples
//! (docs/model.md section 9), by one-sided Jacobi rotations warm-started from the previous
//! sample, with bounds that spare the exact value where it cannot be the smallest.
//!
//! [`min_inverse_condition`]: one warm sweep per sample makes the columns of `U = J·V`
//! nearly orthogonal, and Gershgorin's discs of `UᵀU` then bound `σ_min²` and `σ_max²`
//! tightly (and rigorously, with a margin for rounding); only the samples whose lower
//! bound is below the smallest exact value found so far get the exact value, computed
//! from a cold start so that it depends on nothing but the sample.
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

    /// `U = J·V`, by columns.
    fn rotated(&self, j: &Matrix6<f64>) -> [[f64; 6]; 6] {
        let mut u = [[0.0; 6]; 6];
        for (uc, vc) in u.iter_mut().zip(self.v.iter()) {
            for (k, &w) in vc.iter().enumerate() {
                for (r, x) in uc.iter_mut().enumerate() {
                    *x += j[(r, k)] * w;
                }
            }
        }
        u
    }

    /// Bounds `[lo, hi]` on `σ_min/σ_max` of `j` after one sweep from the warm start
    /// (which the sweep updates): Gershgorin's discs of `G = UᵀU` give
    /// `σ_min² ≥ min_i (G_ii − Σ_{k≠i} |G_ik|)` and `σ_max² ≤ max_i (G_ii + Σ_{k≠i} |G_ik|)`,
    /// and the Rayleigh quotients `σ_min² ≤ min_i G_ii`, `σ_max² ≥ max_i G_ii`; each widened
    /// by a margin for the rounding of `G`.
    pub fn bounds(&mut self, j: &Matrix6<f64>) -> [f64; 2] {
        if !j.iter().all(|x| x.is_finite()) {
            return [0.0, 0.0];
        }
        let mut u = self.rotated(j);
        sweep(&mut u, &mut self.v);
        let mut g = [[0.0; 6]; 6];
        for p in 0..6 {
            for q in p..6 {
                let d: f64 = u[p].iter().zip(&u[q]).map(|(a, b)| a * b).sum();
                g[p][q] = d;
                g[q][p] = d;
            }
        }
        let trace: f64 = (0..6).map(|i| g[i][i]).sum();
        // |fl(G_ik) − G_ik| ≤ 6·ε·‖u_i‖‖u_k‖ ≤ 6·ε·trace; summed over a row, 36·ε·trace.
        let margin = 64.0 * f64::EPSILON * trace;
        let (mut lam_lo, mut lam_hi) = (f64::INFINITY, 0.0f64);
        let (mut diag_min, mut diag_max) = (f64::INFINITY, 0.0f64);
        for (i, row) in g.iter().enumerate() {
            let d = row[i];
            let r: f64 = row.iter().map(|x| x.abs()).sum::<f64>() - d.abs();
            lam_lo = lam_lo.min(d - r - margin);
            lam_hi = lam_hi.max(d + r + margin);
            diag_min = diag_min.min(d + margin);
            diag_max = diag_max.max(d - margin);
        }
        let lo = if lam_hi > 0.0 {
            (lam_lo.max(0.0) / lam_hi).sqrt()
        } else {
            0.0
        };
        let hi = if diag_max > 0.0 {
            (diag_min / diag_max).sqrt().min(1.0)
        } else {
            1.0
        };
        [lo, hi.max(lo)]
    }

    /// `(σ_min, σ_max)` of `j`, or `None` if the sweeps did not converge.
    fn singular_range(&mut self, j: &Matrix6<f64>) -> Option<(f64, f64)> {
        let mut u = self.rotated(j);
        let v = &mut self.v;
        let mut converged = false;
        for _ in 0..MAX_SWEEPS {
            let worst = sweep(&mut u, v);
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

/// One sweep of rotations over every pair of columns of `u` (and of `v` alike); returns
/// the largest `|cₚ·c_q|/(‖cₚ‖‖c_q‖)` it met.
fn sweep(u: &mut [[f64; 6]; 6], v: &mut [[f64; 6]; 6]) -> f64 {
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
            let (up, uq) = two_columns(u, p, q);
            rotate(up, uq, c, s);
            let (vp, vq) = two_columns(v, p, q);
            rotate(vp, vq, c, s);
        }
    }
    worst
}

/// `min_k σ_min/σ_max` of the matrices `js` (a run's twist Jacobians, in order; `+∞` for
/// none): bounds for every one, warm-started along the run, and the exact value, from a
/// cold start, only for those whose lower bound is below the smallest exact value so far.
pub fn min_inverse_condition<'a>(js: impl IntoIterator<Item = &'a Matrix6<f64>>) -> f64 {
    let js: Vec<&Matrix6<f64>> = js.into_iter().collect();
    let mut warm = Conditioning::new();
    let mut bounds: Vec<(f64, usize)> = js
        .iter()
        .enumerate()
        .map(|(k, j)| (warm.bounds(j)[0], k))
        .collect();
    bounds.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut best = f64::INFINITY;
    for (lo, k) in bounds {
        if lo >= best {
            break;
        }
        best = best.min(Conditioning::new().inverse_condition(js[k]));
    }
    best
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
