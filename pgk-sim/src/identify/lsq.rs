//! Least squares for identification, in one pass over the samples: each actuator's rows
//! `[W_i τ_i]` are reduced to an upper-triangular factor `R_i` ((n_b + 1)² numbers) block
//! by block (Householder QR of the factor stacked over the block), so memory does not grow
//! with the samples and no normal equations square the condition number. Everything
//! afterwards uses the six factors alone:
//!
//! - OLS: the QR of the six factors stacked; `x = R⁻¹z`, the residual sum of squares the
//!   last diagonal entry squared.
//! - each actuator's residual `‖W_i x − τ_i‖ = ‖R_i·(x, −1)‖`, so its variance
//!   `σ_i² = ‖·‖²/(N − n_b/6)`;
//! - WLS: the factors weighted by `1/σ_i`, stacked, solved again;
//! - the covariance `s²·(RᵀR)⁻¹` with `s²` the residual sum of squares over the degrees of
//!   freedom `6N − n_b` (for WLS, of the weighted residual).

use nalgebra::{DMatrix, DVector};

use crate::{Error, Result};

/// The triangular factor of one actuator's augmented rows `[W_i τ_i]`.
#[derive(Clone, Debug)]
pub struct Factor {
    /// `(n + 1)×(n + 1)` upper triangular: `RᵀR = [W τ]ᵀ[W τ]`.
    r: DMatrix<f64>,
}

impl Factor {
    /// The factor of no rows, for `n` unknowns.
    pub fn new(n: usize) -> Factor {
        Factor {
            r: DMatrix::zeros(n + 1, n + 1),
        }
    }

    /// Adds `rows` (each `n` regressor entries then the measured force).
    pub fn add(&mut self, rows: &DMatrix<f64>) {
        let n1 = self.r.ncols();
        let mut stacked = DMatrix::zeros(n1 + rows.nrows(), n1);
        stacked.rows_mut(0, n1).copy_from(&self.r);
        stacked.rows_mut(n1, rows.nrows()).copy_from(rows);
        self.r = triangle(stacked);
    }

    /// Adds the rows another factor stands for.
    pub fn merge(&mut self, other: &Factor) {
        self.add(&other.r);
    }

    /// `‖[W τ]·(x, −1)‖`: the residual norm of `x` on these rows.
    pub fn residual(&self, x: &DVector<f64>) -> f64 {
        let mut v = DVector::from_element(x.len() + 1, -1.0);
        v.rows_mut(0, x.len()).copy_from(x);
        (&self.r * v).norm()
    }

    /// The Euclidean norm of each regressor column over these rows.
    pub fn column_norms(&self) -> Vec<f64> {
        let n = self.r.ncols() - 1;
        (0..n).map(|k| self.r.column(k).norm()).collect()
    }
}

/// The `R` of the QR factorisation of `a` (at least as many rows as columns), padded to
/// square.
fn triangle(a: DMatrix<f64>) -> DMatrix<f64> {
    let n = a.ncols();
    let r = a.qr().r();
    let mut out = DMatrix::zeros(n, n);
    out.rows_mut(0, r.nrows()).copy_from(&r);
    out
}

/// A least-squares solution and its statistics.
#[derive(Clone, Debug)]
pub struct Solution {
    /// The estimates.
    pub values: Vec<f64>,
    /// Their standard deviations.
    pub std: Vec<f64>,
    /// Each actuator's residual RMS (N).
    pub residual_rms: [f64; 6],
}

/// What the solve refuses: the parameters a motion leaves (nearly) unexcited.
pub struct Unexcited {
    /// The columns involved in the smallest singular directions.
    pub columns: Vec<usize>,
    /// The scaled condition number found.
    pub condition: f64,
}

/// Above this condition number of the column-scaled `W` the estimates are meaningless
/// (each `1e-16` of rounding becomes `1e-8` of the estimate, far less than any noise), and
/// the solve refuses naming the parameters.
pub const MAX_SCALED_CONDITION: f64 = 1e8;

/// The OLS and WLS solutions from each actuator's factor, with `samples` samples, and
/// `cond(W)` of the unweighted, unscaled regressor.
pub fn solve(
    factors: &[Factor; 6],
    samples: usize,
) -> Result<(Solution, Solution, f64), Unexcited> {
    let n = factors[0].r.ncols() - 1;
    let all = stack(factors, &[1.0; 6]);
    let (r, _) = split(&all);
    let norms: Vec<f64> = (0..n).map(|k| r.column(k).norm()).collect();
    check_excited(&r, &norms)?;
    let condition = condition(&r);
    let ols = solution(&all, factors, samples);
    let sigma: Vec<f64> = ols
        .residual_rms
        .iter()
        .map(|r| r * dof(samples, n))
        .collect();
    let top = sigma.iter().fold(0.0_f64, |a, &b| a.max(b));
    let weights: [f64; 6] = core::array::from_fn(|i| {
        let s = sigma[i].max(1e-9 * top);
        if s > 0.0 { 1.0 / s } else { 1.0 }
    });
    let weighted = stack(factors, &weights);
    let wls = solution(&weighted, factors, samples);
    Ok((ols, wls, condition))
}

/// `sqrt(N/(N − n/6))`: an actuator's RMS residual to its standard deviation.
fn dof(samples: usize, n: usize) -> f64 {
    let n6 = n as f64 / 6.0;
    let s = samples as f64;
    if s > n6 { (s / (s - n6)).sqrt() } else { 1.0 }
}

fn stack(factors: &[Factor; 6], weights: &[f64; 6]) -> DMatrix<f64> {
    let n1 = factors[0].r.ncols();
    let mut a = DMatrix::zeros(6 * n1, n1);
    for (i, f) in factors.iter().enumerate() {
        a.rows_mut(i * n1, n1).copy_from(&(&f.r * weights[i]));
    }
    triangle(a)
}

/// `(R, z)` of an augmented factor.
fn split(aug: &DMatrix<f64>) -> (DMatrix<f64>, DVector<f64>) {
    let n = aug.ncols() - 1;
    (
        aug.view((0, 0), (n, n)).into_owned(),
        aug.view((0, n), (n, 1)).column(0).into_owned(),
    )
}

fn condition(r: &DMatrix<f64>) -> f64 {
    let s = r.singular_values();
    let (hi, lo) = (s.max(), s.min());
    if lo > 0.0 { hi / lo } else { f64::INFINITY }
}

fn check_excited(r: &DMatrix<f64>, norms: &[f64]) -> Result<(), Unexcited> {
    let n = norms.len();
    let zero: Vec<usize> = (0..n).filter(|&k| norms[k] == 0.0).collect();
    if !zero.is_empty() {
        return Err(Unexcited {
            columns: zero,
            condition: f64::INFINITY,
        });
    }
    let mut scaled = r.clone();
    for (k, &norm) in norms.iter().enumerate() {
        scaled.column_mut(k).scale_mut(1.0 / norm);
    }
    let svd = scaled.svd(false, true);
    let s = &svd.singular_values;
    let hi = s.max();
    let cond = if s.min() > 0.0 {
        hi / s.min()
    } else {
        f64::INFINITY
    };
    if cond.is_finite() && cond <= MAX_SCALED_CONDITION {
        return Ok(());
    }
    let Some(vt) = svd.v_t else {
        return Err(Unexcited {
            columns: (0..n).collect(),
            condition: cond,
        });
    };
    let mut columns = Vec::new();
    for (j, &sj) in s.iter().enumerate() {
        // NaN counts as small.
        if sj.is_nan() || sj * MAX_SCALED_CONDITION <= hi {
            for k in 0..n {
                if vt[(j, k)].abs() > 0.2 && !columns.contains(&k) {
                    columns.push(k);
                }
            }
        }
    }
    columns.sort_unstable();
    Err(Unexcited {
        columns,
        condition: cond,
    })
}

fn solution(aug: &DMatrix<f64>, factors: &[Factor; 6], samples: usize) -> Solution {
    let n = aug.ncols() - 1;
    let (r, z) = split(aug);
    let x = r
        .solve_upper_triangular(&z)
        .unwrap_or_else(|| DVector::zeros(n));
    let rss = aug[(n, n)].powi(2);
    let dof = (6 * samples).saturating_sub(n).max(1) as f64;
    let s2 = rss / dof;
    // (RᵀR)⁻¹ = R⁻¹R⁻ᵀ: the squared row norms of R⁻¹.
    let rinv = r
        .solve_upper_triangular(&DMatrix::identity(n, n))
        .unwrap_or_else(|| DMatrix::from_element(n, n, f64::NAN));
    let std = (0..n)
        .map(|k| (s2 * rinv.row(k).norm_squared()).sqrt())
        .collect();
    let residual_rms = core::array::from_fn(|i| factors[i].residual(&x) / (samples as f64).sqrt());
    Solution {
        values: x.iter().copied().collect(),
        std,
        residual_rms,
    }
}

/// The error for an [`Unexcited`] solve, naming the parameters.
pub fn unexcited_error(u: &Unexcited, names: &[String], samples: usize) -> Error {
    let listed: Vec<&str> = u.columns.iter().map(|&k| names[k].as_str()).collect();
    Error::Identify(format!(
        "the data ({samples} samples) do not excite the base parameters {}: cond(W) with \
         unit columns is {:.3e} > {:.0e}; use a richer motion or more samples",
        listed.join(", "),
        u.condition,
        MAX_SCALED_CONDITION
    ))
}
