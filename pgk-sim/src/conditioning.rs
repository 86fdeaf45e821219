//! The smallest `1/cond₂(J)` of the rods' twist Jacobian over a run's samples
//! (docs/model.md section 9), by one-sided Jacobi rotations warm-started from the previous
//! sample, with bounds that spare the exact value where it cannot be the smallest.
//!
//! [`min_inverse_condition`]: one warm sweep per sample makes the columns of `U = J·V`
//! nearly orthogonal, and Temple's inequality on `UᵀU` then bounds `σ_min²` and `σ_max²`
//! quadratically in what is left of its off-diagonal (rigorously, with a margin for
//! rounding); only the samples whose lower bound is below the smallest exact value found
//! so far get the exact value, computed from a cold start so that it depends on nothing
//! but the sample. The sweep visits its pairs in round-robin order, three independent
//! rotations at a time, and computes the small rotations of a warm start without square
//! roots.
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

/// Column `c` of `U = J·V` (elements 0–5) and of `V` (elements 6–11) side by side: the
/// rotations of a sweep update both with one loop over twelve contiguous values.
type Columns = [[f64; 12]; 6];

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

    /// `U = J·V` and `V`, column by column ([`Columns`]).
    fn rotated(&self, j: &Matrix6<f64>) -> Columns {
        let mut u = [[0.0; 12]; 6];
        for (uc, vc) in u.iter_mut().zip(self.v.iter()) {
            for (k, &w) in vc.iter().enumerate() {
                for r in 0..6 {
                    uc[r] += j[(r, k)] * w;
                }
            }
            uc[6..].copy_from_slice(vc);
        }
        u
    }

    /// Keeps the singular vectors of `u`'s second half.
    fn keep(&mut self, u: &Columns) {
        for (vc, uc) in self.v.iter_mut().zip(u) {
            vc.copy_from_slice(&uc[6..]);
        }
    }

    /// Bounds `[lo, hi]` on `σ_min/σ_max` of `j` after one sweep from the warm start
    /// (which the sweep updates): `lo` a lower bound, `hi` the estimate
    /// `sqrt(min_i G_ii / max_i G_ii)`, which is at least the exact value (Rayleigh).
    ///
    /// With `G = UᵀU` for `U = J·V` after the sweep, nearly diagonal when `V` nearly
    /// diagonalises `JᵀJ`:
    /// `m` the index of the smallest diagonal entry, `ρ = G_mm`, `ε² = Σ_{k≠m} G_mk²` (the
    /// residual of the unit vector `e_m`), and `β ≤ λ₂(G)` (Gershgorin's lower bound of
    /// `G` without row and column `m`, which by Cauchy's interlacing is below `λ₂`),
    /// Temple's inequality gives `σ_min² = λ₁ ≥ ρ − ε²/(β − ρ)` when `ρ < β`; likewise
    /// `σ_max² ≤ ρ' + ε'²/(ρ' − α)` at the largest diagonal entry, `α ≥ λ₅`. The bounds are
    /// quadratic in the off-diagonal entries (Parlett, *The Symmetric Eigenvalue
    /// Problem*, §10.5), where Gershgorin's discs are linear; without a gap the discs are
    /// used. Every quantity is widened by a margin for the rounding of `G`.
    pub fn bounds(&mut self, j: &Matrix6<f64>) -> [f64; 2] {
        if !j.iter().all(|x| x.is_finite()) {
            return [0.0, 0.0];
        }
        let mut u = self.rotated(j);
        sweep(&mut u);
        self.keep(&u);
        temple(&u)
    }

    /// `(σ_min, σ_max)` of `j`, or `None` if the sweeps did not converge.
    fn singular_range(&mut self, j: &Matrix6<f64>) -> Option<(f64, f64)> {
        let mut u = self.rotated(j);
        let converged = (0..MAX_SWEEPS).any(|_| !sweep(&mut u));
        self.keep(&u);
        if !converged {
            return None;
        }
        let norms = u.map(|c| dot(&c, &c).sqrt());
        Some((
            norms.iter().copied().fold(f64::INFINITY, f64::min),
            norms.iter().copied().fold(0.0, f64::max),
        ))
    }
}

/// The bounds of [`Conditioning::bounds`] from `U = J·V`: Temple's inequality where
/// the gaps allow it, Gershgorin's discs where they do not.
fn temple(u: &Columns) -> [f64; 2] {
    let mut g = [[0.0; 6]; 6];
    for p in 0..6 {
        for q in p..6 {
            let d = dot(&u[p], &u[q]);
            g[p][q] = d;
            g[q][p] = d;
        }
    }
    let trace: f64 = (0..6).map(|i| g[i][i]).sum();
    // |fl(G_ik) − G_ik| ≤ 6·ε·‖u_i‖‖u_k‖ ≤ 6·ε·trace per entry; and V, a product of
    // rotations along the run, is orthogonal only to rounding, which moves G's
    // eigenvalues from JᵀJ's by about ‖VᵀV − I‖·trace. Both are well below 1e-13·trace.
    let entry = 1e-13 * trace;
    let row = 6.0 * entry;
    // Per row: the sum of the off-diagonal magnitudes and of their squares.
    let mut abs = [0.0; 6];
    let mut squares = [0.0; 6];
    for (i, row) in g.iter().enumerate() {
        for (k, &x) in row.iter().enumerate() {
            if k != i {
                abs[i] += x.abs();
                squares[i] += x * x;
            }
        }
    }
    // m the first smallest diagonal entry, big the last largest: distinct unless G is 1×1.
    let (mut m, mut big) = (0, 0);
    for i in 1..6 {
        if g[i][i] < g[m][m] {
            m = i;
        }
        if g[i][i] >= g[big][big] {
            big = i;
        }
    }
    let residual = |i: usize| squares[i].sqrt() * (1.0 + 1e-12) + 3.0 * entry;
    // σ_min² from below: Gershgorin's discs, and Temple's bound where the gap allows.
    let (mut disc_lo, mut beta) = (f64::INFINITY, f64::INFINITY);
    let (mut disc_hi, mut alpha) = (0.0f64, f64::NEG_INFINITY);
    for i in 0..6 {
        disc_lo = disc_lo.min(g[i][i] - abs[i]);
        disc_hi = disc_hi.max(g[i][i] + abs[i]);
        if i != m {
            // G without row and column m: λ₂ ≥ its smallest eigenvalue (interlacing).
            beta = beta.min(g[i][i] - (abs[i] - g[i][m].abs()));
        }
        if i != big {
            alpha = alpha.max(g[i][i] + (abs[i] - g[i][big].abs()));
        }
    }
    let (rho, eps) = (g[m][m], residual(m));
    let mut lam_lo = disc_lo - row;
    beta -= row;
    if beta > rho + entry {
        lam_lo = lam_lo.max(rho - entry - eps * eps / (beta - rho - entry));
    }
    // σ_max² from above, likewise.
    let (rho_max, eps_max) = (g[big][big], residual(big));
    let mut lam_hi = disc_hi + row;
    alpha += row;
    if rho_max - entry > alpha {
        lam_hi = lam_hi.min(rho_max + entry + eps_max * eps_max / (rho_max - entry - alpha));
    }
    let bound = if lam_hi > 0.0 {
        (lam_lo.max(0.0) / lam_hi).sqrt()
    } else {
        0.0
    };
    let estimate = if rho_max > 0.0 {
        (rho.max(0.0) / rho_max).sqrt()
    } else {
        0.0
    };
    [bound.min(estimate), estimate]
}

/// The pairs of columns of one sweep in round-robin order (Golub and Van Loan, §8.5.5):
/// five rounds of three disjoint pairs, so the three rotations of a round are
/// independent and the processor overlaps them.
const ROUNDS: [[(usize, usize); 3]; 5] = [
    [(0, 1), (2, 3), (4, 5)],
    [(0, 3), (1, 5), (2, 4)],
    [(0, 5), (3, 4), (1, 2)],
    [(0, 4), (2, 5), (1, 3)],
    [(0, 2), (1, 4), (3, 5)],
];

/// Below this `|t|`, `t = γ/(β − α)`, the rotation is computed without square roots or a
/// second division. The exact tangent is `2t/(1 + sqrt(1 + 4t²)) = t − t³ + O(t⁵)`, so `t`
/// leaves a residual of relative size `O(t²)` in `cₚ·c_q` for a later rotation to remove;
/// and `c = (1 + t²)^(−1/2)` by its series to `t⁸`, whose error `O(t¹⁰) < 1e-20` keeps the
/// rotation orthogonal to rounding.
const SMALL_ANGLE: f64 = 1e-2;

/// One sweep of rotations over every pair of columns of `U` (and of `V` alike); whether
/// some pair it met was not orthogonal to [`ORTHOGONAL`] (`|cₚ·c_q| > ORTHOGONAL·‖cₚ‖‖c_q‖`).
fn sweep(u: &mut Columns) -> bool {
    let mut open = false;
    for round in ROUNDS {
        for (p, q) in round {
            let (x, y) = (&u[p], &u[q]);
            let (alpha, beta, gamma) = (dot(x, x), dot(y, y), dot(x, y));
            let g2 = gamma * gamma;
            let ab = alpha * beta;
            open |= g2 > ORTHOGONAL * ORTHOGONAL * ab;
            // Orthogonal already (|cₚ·c_q| ≤ 1e-15·‖cₚ‖‖c_q‖), or a zero column.
            if g2 <= 1e-30 * ab {
                continue;
            }
            let diff = beta - alpha;
            let (c, s) = if gamma.abs() < SMALL_ANGLE * diff.abs() {
                let t = gamma / diff;
                let t2 = t * t;
                let c =
                    1.0 + t2 * (-0.5 + t2 * (3.0 / 8.0 + t2 * (-5.0 / 16.0 + t2 * (35.0 / 128.0))));
                (c, c * t)
            } else {
                // The rotation that zeroes cₚ·c_q (Golub and Van Loan, §8.6.3).
                let zeta = diff / (2.0 * gamma);
                let t = if zeta == 0.0 {
                    1.0
                } else {
                    zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt())
                };
                let c = 1.0 / (1.0 + t * t).sqrt();
                (c, c * t)
            };
            let (up, uq) = two_columns(u, p, q);
            rotate(up, uq, c, s);
        }
    }
    open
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

/// `Σ_{k<6} x_k·y_k` of two columns of `U` (the first six elements of each), summed as a
/// tree of depth three rather than a chain of six (the sweep's critical path).
#[inline(always)]
fn dot(x: &[f64; 12], y: &[f64; 12]) -> f64 {
    ((x[0] * y[0] + x[1] * y[1]) + (x[2] * y[2] + x[3] * y[3])) + (x[4] * y[4] + x[5] * y[5])
}

/// Columns `p < q` of `m`, both mutable.
fn two_columns(m: &mut Columns, p: usize, q: usize) -> (&mut [f64; 12], &mut [f64; 12]) {
    let (a, b) = m.split_at_mut(q);
    (&mut a[p], &mut b[0])
}

/// `(x, y) ← (c·x − s·y, s·x + c·y)` element by element.
fn rotate(x: &mut [f64; 12], y: &mut [f64; 12], c: f64, s: f64) {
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
