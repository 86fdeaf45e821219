//! Certified bounds on `σ_min/σ_max` of the twist Jacobians along a run, from the Gram
//! matrix `G = JᵀJ`, whose extreme eigenvalues are `σ_min²` and `σ_max²`.
//!
//! Two facts do the work, and neither needs the singular vectors to be accurate:
//!
//! - **A Cholesky factorisation that succeeds is a certificate.** If it runs to the end
//!   on `G − c·I`, then `λ_min(G) > c`; on `c·I − G`, then `λ_max(G) < c` (Sylvester's
//!   law of inertia). In floating point (Higham, *Accuracy and Stability of Numerical
//!   Algorithms*, 2nd ed., Theorem 10.3; Demmel, LAPACK Working Note 14), a completed
//!   factorisation `R̂` of `A` is the exact one of `A + E` with
//!   `|E| ≤ γ_{n+2}·|R̂ᵀ|·|R̂|` (`n + 2` as the pivot's reciprocal is rounded once more),
//!   and `(|R̂ᵀ|·|R̂|)_ij ≤ ‖r̂_i‖·‖r̂_j‖` with `‖r̂_i‖² = a_ii + e_ii`, so
//!   `‖E‖₂ ≤ n·γ_{n+2}·trace(A) < 5.4e-15·trace(A)` (generously), and
//!   `trace(A) ≤ trace(G) + 6·|c|`. The rounding of `G` itself
//!   (`‖fl(G) − G‖₂ ≤ γ₆·trace(G)`) and of the shifted diagonal (`u·(trace(G) + |c|)`)
//!   add less than 1e-15·trace(G) + 1.2e-16·|c|. Every certificate's shift is moved
//!   inwards by [`margin`], three times what this asks.
//! - **The same factorisation is a step of shifted inverse iteration.** Along a motion
//!   the extreme singular values change by less than 1e-4 per sample (relative), so a
//!   shift just below the last `σ_min²` is within about 1e-4 of the new one, while the
//!   next eigenvalue is much farther: one solve `(G − c·I)·y = x` from the last singular
//!   vector `x` shrinks the vector's error by `(λ_min − c)/(λ₂ − c)`, and the Rayleigh
//!   quotient of `y`, `c + yᵀx/yᵀy`, is the new `σ_min²` to about the square of that.
//!   Likewise `σ_max²` from `c·I − G` with `c` just above the last one.
//!
//! So each sample costs `G` (21 dot products), two 6×6 Cholesky factorisations and two
//! solves, and gives a certified lower bound whose looseness is the shift's distance
//! (about twice the last change, some 5e-4 relative along the paper's runs) and an
//! estimate to about 1e-12 (the median along the paper's runs). The samples are dealt
//! to [`CHAINS`] chains, one per SIMD lane of pgk-generated's `gram_lanes` and
//! `shifted_cholesky_solve` (compiled for AVX2 and chosen at run time there; the retries
//! at a wider shift go through them too). A run's smallest value is then found by
//! [`crate::conditioning::min_inverse_condition`], which tightens the bound to the
//! estimate ([`spared`]) only where the looser one cannot decide.

#![allow(
    clippy::needless_range_loop,
    reason = "the factorisations' triangular index loops read as their formulas"
)]

use nalgebra::Matrix6;
use pgk_generated::Lane;

use super::jacobi::Conditioning;

/// The margin of every certificate, relative to `trace(G) + |c|` ([`margin`]).
const MARGIN: f64 = 1e-13;

/// How far a certificate's shift is moved inwards from the bound `c` it certifies, for
/// the rounding of `G` and of the factorisation: the module's analysis asks for
/// `6.4e-15·trace(G) + 3.3e-14·|c|`, a third of this.
fn margin(trace: f64, c: f64) -> f64 {
    MARGIN * (trace + c.abs())
}

/// The shift below (above) the last `σ_min²` (`σ_max²`): twice the last change, plus
/// this much of the value.
const SLACK: f64 = 1e-6;

/// The shift of the second attempt, relative to the value, when the first one's
/// factorisation fails (the extreme singular value moved more than twice its last change).
const RETRY: f64 = 0.05;

/// The change assumed for the sample after a cold start, relative to the value.
const START: f64 = 1e-3;

/// What a sample's bound is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// The exact `σ_min/σ_max` from a cold start (the run's first sample, a non-finite
    /// matrix, or one where the tracking was lost and restarted).
    Exact(f64),
    /// A certified bracket.
    Bracket {
        /// A lower bound on `σ_min/σ_max`, certified.
        lo: f64,
        /// The estimate `sqrt(ρ_min/ρ_max)` from the Rayleigh quotients (not certified;
        /// along the paper's runs its median relative error is 1.3e-12, and the largest,
        /// at a chain's first step, 4e-2).
        hi: f64,
        /// The Rayleigh quotients `ρ_min ≈ σ_min²` and `ρ_max ≈ σ_max²`.
        rho: [f64; 2],
    },
}

/// The number of chains a run's samples are dealt to, sample `k` to chain `k mod CHAINS`:
/// each chain tracks its own samples, so the chains' factorisations are independent and
/// run side by side (in SIMD lanes, both ends of the spectrum in one call so that their
/// chains of square roots and divisions overlap), where one chain would wait for each
/// sample's result before it could start the next.
pub const CHAINS: usize = pgk_generated::LANES;

/// One value per chain.
type Lanes = [f64; CHAINS];

/// One extreme of the spectrum of a chain (re)started from an exact sample: what
/// [`Tracks`] then holds for it, lane by lane.
#[derive(Clone, Copy, Debug)]
struct Extreme {
    /// The last unit eigenvector estimate of `G`.
    x: [f64; 6],
    /// The last Rayleigh quotient (`σ²`).
    rho: f64,
    /// `|ρ_k − ρ_{k−1}|`, the last change.
    change: f64,
}

/// Which end of the spectrum.
#[derive(Clone, Copy, Debug, PartialEq)]
enum End {
    /// `λ_min`: factor `G − c·I`.
    Low,
    /// `λ_max`: factor `c·I − G`.
    High,
}

impl End {
    /// `−1` below, `+1` above: the factorised matrix is `sign·(c·I − G)`.
    fn sign(self) -> f64 {
        match self {
            End::Low => -1.0,
            End::High => 1.0,
        }
    }
}

/// Every chain's tracked extremes, chain `l` in lane `l`: the layout the kernels read
/// and write, so that a step gathers and scatters nothing.
struct Tracks {
    /// Per end, the last unit eigenvector estimates of `G` (`x[e][i].0[l]`).
    x: [[Lane; 6]; 2],
    /// Per end, the last Rayleigh quotients (`σ²`).
    rho: [Lanes; 2],
    /// Per end, `|ρ_k − ρ_{k−1}|`, the last changes.
    change: [Lanes; 2],
    /// Whether chain `l` tracks anything.
    tracked: [bool; CHAINS],
}

impl Tracks {
    /// Nothing tracked.
    fn new() -> Tracks {
        Tracks {
            x: [[Lane::splat(0.0); 6]; 2],
            rho: [[0.0; CHAINS]; 2],
            change: [[0.0; CHAINS]; 2],
            tracked: [false; CHAINS],
        }
    }

    /// Chain `l` tracks `ends` (nothing for `None`).
    fn set(&mut self, l: usize, ends: Option<[Extreme; 2]>) {
        self.tracked[l] = ends.is_some();
        if let Some(ends) = ends {
            for (e, end) in ends.iter().enumerate() {
                for i in 0..6 {
                    self.x[e][i].0[l] = end.x[i];
                }
                self.rho[e][l] = end.rho;
                self.change[e][l] = end.change;
            }
        }
    }
}

/// The bound of every sample of a run (its twist Jacobians `js`, in order), each chain
/// ([`CHAINS`]) tracked from its previous sample; see the module doc. A chain with
/// nothing tracked starts from the exact value of an earlier sample of its group, if one
/// was just computed, and otherwise from its own.
pub fn bounds(js: &[&Matrix6<f64>]) -> Vec<Bound> {
    let mut tracks = Tracks::new();
    let mut out = Vec::with_capacity(js.len());
    // Reused group after group.
    let mut columns = [[Lane::splat(0.0); 6]; 6];
    let mut g = [[Lane::splat(0.0); 6]; 6];
    let mut y = [[Lane::splat(0.0); 6]; 2];
    for group in js.chunks(CHAINS) {
        let mut exact: [Option<f64>; CHAINS] = [None; CHAINS];
        let mut fresh = None;
        for (l, j) in group.iter().enumerate() {
            if !tracks.tracked[l] {
                tracks.set(l, fresh);
            }
            if !tracks.tracked[l] {
                let (value, ends) = restart(j);
                tracks.set(l, ends);
                (fresh, exact[l]) = (ends, Some(value));
            }
        }
        set_columns(
            &mut columns,
            group.iter().copied(),
            exact.map(|e| e.is_some()),
        );
        pgk_generated::gram_lanes(&columns, &mut g);
        let traces = trace(&g);
        for (l, j) in group.iter().enumerate() {
            // A non-finite entry of `j` makes its column's square, and the trace, non-finite.
            if exact[l].is_none() && !traces[l].is_finite() {
                let (value, ends) = restart(j);
                tracks.set(l, ends);
                exact[l] = Some(value);
            }
        }
        // The lanes that step: a sample of the group, not computed exactly, tracked. (A
        // lane just restarted keeps its exact sample's state for its next sample.)
        let active: [bool; CHAINS] =
            core::array::from_fn(|l| l < group.len() && exact[l].is_none() && tracks.tracked[l]);
        let mut steps = [[None; CHAINS]; 2];
        if active.contains(&true) {
            steps = step_lanes(&g, &traces, &mut tracks, &mut y, active);
        }
        for (l, j) in group.iter().enumerate() {
            out.push(
                match (exact[l], steps[0][l], steps[1][l], tracks.tracked[l]) {
                    (Some(value), ..) => Bound::Exact(value),
                    (None, Some(lo), Some(hi), true) if hi > 0.0 => {
                        let rho = [tracks.rho[0][l], tracks.rho[1][l]];
                        Bound::Bracket {
                            lo: (lo.max(0.0) / hi).sqrt(),
                            hi: (rho[0].max(0.0) / rho[1]).sqrt(),
                            rho,
                        }
                    }
                    _ => {
                        let (value, ends) = restart(j);
                        tracks.set(l, ends);
                        Bound::Exact(value)
                    }
                },
            );
        }
    }
    out
}

/// The exact value of `j` from a cold start, and the chain's restart from its singular
/// vectors (nothing tracked if the sweeps did not converge or the matrix is singular).
fn restart(j: &Matrix6<f64>) -> (f64, Option<[Extreme; 2]>) {
    let (value, extremes) = Conditioning::cold(j);
    let ends = extremes.filter(|(_, rho)| rho[0] > 0.0).map(|(x, rho)| {
        core::array::from_fn(|e| Extreme {
            x: x[e],
            rho: rho[e],
            change: START * rho[e],
        })
    });
    (value, ends)
}

/// One step of every `active` chain at both ends: each lane's certificates at the shifts
/// just past its last values, factorised side by side; the lanes and ends whose
/// factorisation fails are tried once more, side by side again, at the wider shift
/// ([`RETRY`]). Returns each end's certified bound per lane (`None` if neither shift could
/// be certified, or the lane is idle).
fn step_lanes(
    g: &GramLanes,
    traces: &Lanes,
    tracks: &mut Tracks,
    y: &mut [[Lane; 6]; 2],
    active: [bool; CHAINS],
) -> [[Option<f64>; CHAINS]; 2] {
    let first: [[Option<f64>; CHAINS]; 2] = core::array::from_fn(|e| {
        core::array::from_fn(|l| {
            let (change, rho) = (tracks.change[e][l], tracks.rho[e][l]);
            active[l].then(|| (2.0 * change + SLACK * rho).min(RETRY * rho))
        })
    });
    let mut steps = attempt_lanes(g, traces, tracks, y, first);
    let retry: [[Option<f64>; CHAINS]; 2] = core::array::from_fn(|e| {
        core::array::from_fn(|l| {
            (active[l] && steps[e][l].is_none()).then(|| RETRY * tracks.rho[e][l])
        })
    });
    if retry.iter().flatten().any(Option::is_some) {
        let again = attempt_lanes(g, traces, tracks, y, retry);
        for (step, again) in steps.iter_mut().flatten().zip(again.iter().flatten()) {
            *step = step.or(*again);
        }
    }
    steps
}

/// One attempt of the lanes and ends with a `width`: certifies `λ_min(G) ≥ c`
/// ([`End::Low`]) or `λ_max(G) ≤ c` ([`End::High`]) at `c` the last value moved outwards
/// by the width, and returns that `c`; the vector and the value move by one step of
/// inverse iteration from `y = (sign·(c·I − G))⁻¹·x`: the new unit vector `y/|y|` and the
/// Rayleigh quotient `c − sign·yᵀx/yᵀy` (`G·y = c·y − sign·x`), computed in every lane at
/// once and kept where the factorisation succeeded and `y` is finite and not zero. `None`
/// where the certificate fails or there is no width (the extreme is then unchanged).
fn attempt_lanes(
    g: &GramLanes,
    traces: &Lanes,
    tracks: &mut Tracks,
    y: &mut [[Lane; 6]; 2],
    widths: [[Option<f64>; CHAINS]; 2],
) -> [[Option<f64>; CHAINS]; 2] {
    const END: [End; 2] = [End::Low, End::High];
    let mut bound = [[0.0; CHAINS]; 2];
    let mut c = [[0.0; CHAINS]; 2];
    for e in 0..2 {
        let sign = END[e].sign();
        for l in 0..CHAINS {
            let b = tracks.rho[e][l] + sign * widths[e][l].unwrap_or(0.0);
            bound[e][l] = b;
            c[e][l] = b - sign * margin(traces[l], b);
        }
    }
    let ok = pgk_generated::shifted_cholesky_solve(g, [Lane(c[0]), Lane(c[1])], &tracks.x, y);
    let mut steps = [[None; CHAINS]; 2];
    for e in 0..2 {
        let sign = END[e].sign();
        let (yy, yx) = (dot(&y[e], &y[e]), dot(&y[e], &tracks.x[e]));
        let rho = Lane(c[e]) - Lane::splat(sign) * yx / yy;
        let scale = 1.0 / yy.sqrt();
        for l in 0..CHAINS {
            let (yy, fine) = (yy.0[l], widths[e][l].is_some() && ok[e][l]);
            if !fine || !yy.is_finite() || yy <= 0.0 {
                continue;
            }
            for i in 0..6 {
                tracks.x[e][i].0[l] = y[e][i].0[l] * scale.0[l];
            }
            tracks.change[e][l] = (rho.0[l] - tracks.rho[e][l]).abs();
            tracks.rho[e][l] = rho.0[l];
            steps[e][l] = Some(bound[e][l]);
        }
    }
    steps
}

/// A sample for [`spared`]: its matrix and its bracket's Rayleigh quotients and estimate.
#[derive(Clone, Copy, Debug)]
pub struct Candidate<'a> {
    /// The twist Jacobian.
    pub j: &'a Matrix6<f64>,
    /// [`Bound::Bracket`]'s `rho`.
    pub rho: [f64; 2],
    /// [`Bound::Bracket`]'s `hi`.
    pub hi: f64,
}

/// Whether each candidate's `σ_min/σ_max` (at most [`CHAINS`] of them, side by side) is
/// certainly above `best`: the certificates are tried at `ρ_min·q` and `ρ_max/q`,
/// `q = t/hi` for `t` just above `best`, so that their bounds' ratio is `t`. They succeed
/// unless the exact value is within about the estimate's error of `best`.
pub fn spared(candidates: &[Candidate], best: f64) -> [bool; CHAINS] {
    let target = best * (1.0 + 2e-14);
    let mut columns = [[Lane::splat(0.0); 6]; 6];
    set_columns(
        &mut columns,
        candidates.iter().map(|c| c.j),
        [false; CHAINS],
    );
    let mut g = [[Lane::splat(0.0); 6]; 6];
    pgk_generated::gram_lanes(&columns, &mut g);
    let traces = trace(&g);
    let mut low = [0.5; CHAINS];
    let mut high = [2.0; CHAINS];
    let mut fit = [false; CHAINS];
    for (l, c) in candidates.iter().enumerate().take(CHAINS) {
        let q = target / c.hi;
        if q.is_nan() || q <= 0.0 || q >= 1.0 {
            continue;
        }
        let (lo_bound, hi_bound) = (c.rho[0] * q, c.rho[1] / q);
        low[l] = lo_bound + margin(traces[l], lo_bound);
        high[l] = hi_bound - margin(traces[l], hi_bound);
        fit[l] = (lo_bound / hi_bound).sqrt() >= best * (1.0 + 1e-14);
    }
    let zero = [[Lane::splat(0.0); 6]; 2];
    let mut y = zero;
    let [ok_low, ok_high] =
        pgk_generated::shifted_cholesky_solve(&g, [Lane(low), Lane(high)], &zero, &mut y);
    core::array::from_fn(|l| fit[l] && ok_low[l] && ok_high[l])
}

/// `Σ x_k·y_k` of each lane, as a tree of depth three.
#[inline(always)]
fn dot(x: &[Lane; 6], y: &[Lane; 6]) -> Lane {
    ((x[0] * y[0] + x[1] * y[1]) + (x[2] * y[2] + x[3] * y[3])) + (x[4] * y[4] + x[5] * y[5])
}

/// Every chain's Gram matrix, entry by entry: `g[p][q].0[l]` is lane `l`'s `G_pq`.
type GramLanes = [[Lane; 6]; 6];

/// Each lane's trace, `((G₀₀ + G₁₁) + (G₂₂ + G₃₃)) + (G₄₄ + G₅₅)`.
fn trace(g: &GramLanes) -> Lanes {
    (((g[0][0] + g[1][1]) + (g[2][2] + g[3][3])) + (g[4][4] + g[5][5])).0
}

/// The 6×6 identity, by columns (the matrix of an idle lane).
const IDENTITY: [f64; 36] = {
    let mut m = [0.0; 36];
    let mut k = 0;
    while k < 6 {
        m[7 * k] = 1.0;
        k += 1;
    }
    m
};

/// The columns of the matrices `js` side by side into `columns` (`columns[c][r].0[l]` is
/// `J_rc` of `js[l]`), the identity in lanes beyond `js` and where `skip` is set.
fn set_columns<'a>(
    columns: &mut [[Lane; 6]; 6],
    js: impl Iterator<Item = &'a Matrix6<f64>>,
    skip: [bool; CHAINS],
) {
    let mut sources = [&IDENTITY[..]; CHAINS];
    for (l, j) in js.enumerate().take(CHAINS) {
        if !skip[l] {
            sources[l] = j.as_slice();
        }
    }
    // A lane at a time from the four sources, so that no lane is stored element by
    // element and then read whole.
    for (c, column) in columns.iter_mut().enumerate() {
        for (r, entry) in column.iter_mut().enumerate() {
            *entry = Lane(core::array::from_fn(|l| sources[l][6 * c + r]));
        }
    }
}
