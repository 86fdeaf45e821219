//! The periodic motion of an excitation: each pose coordinate a finite Fourier series
//! about the centre pose, and the coefficients that start and end it at rest there.
//!
//! Coordinate `k` (`X, Y, Z` in m, `α, β, γ` in rad, `rpy`, docs/model.md section 1) is
//!
//! ```text
//! x_k(t) = c_k + Σ_{l=1..L} a_kl·sin(l·ω·t) + b_kl·cos(l·ω·t),    ω = 2π·f (rad/s)
//! ```
//!
//! with `f` the base frequency (Hz) and `T = 1/f` the period: periodic, its mean over a
//! period `c_k` and its mean rate zero. **At rest in the centre pose at `t = 0` (and so
//! at `t = T`)** means `x_k(0) = c_k`, `ẋ_k(0) = 0` and `ẍ_k(0) = 0`, three linear
//! conditions on each coordinate's `2L` coefficients:
//!
//! ```text
//! Σ_l b_kl = 0,    Σ_l l·a_kl = 0,    Σ_l l²·b_kl = 0
//! ```
//!
//! [`RestBasis`] is an orthonormal basis of the coefficients that satisfy them, so every
//! vector of free parameters gives a motion that starts and ends at rest.

use nalgebra::{DMatrix, DVector};

/// The pose coordinates' names as a trajectory file writes them.
pub const COORDINATES: [&str; 6] = ["x1", "x2", "x3", "x4", "x5", "x6"];

/// The motion of one period: the centre, the base frequency and the coefficients.
#[derive(Clone, Debug, PartialEq)]
pub struct Fourier {
    /// The centre pose `c` (m, rad): the mean pose and the pose at `t = 0` and `t = T`.
    pub center: [f64; 6],
    /// The base frequency `f` (Hz).
    pub frequency: f64,
    /// `a_kl`, coordinate `k`, harmonic `l + 1` (m or rad).
    pub sin: [Vec<f64>; 6],
    /// `b_kl`, coordinate `k`, harmonic `l + 1` (m or rad).
    pub cos: [Vec<f64>; 6],
}

impl Fourier {
    /// Number of harmonics `L`.
    pub fn harmonics(&self) -> usize {
        self.sin[0].len()
    }

    /// The period `T = 1/f` (s).
    pub fn period(&self) -> f64 {
        1.0 / self.frequency
    }

    /// The pose, its rate and its second derivative at time `t` (s): `(x, ẋ, ẍ)` in m,
    /// rad; m/s, rad/s; m/s², rad/s², exact from the series.
    #[expect(
        clippy::needless_range_loop,
        reason = "pose, rate and acceleration indexed alike"
    )]
    pub fn state(&self, t: f64) -> [[f64; 6]; 3] {
        let w = core::f64::consts::TAU * self.frequency;
        let mut out = [self.center, [0.0; 6], [0.0; 6]];
        for k in 0..6 {
            for (l, (&a, &b)) in self.sin[k].iter().zip(&self.cos[k]).enumerate() {
                let wl = w * (l + 1) as f64;
                let (s, c) = (wl * t).sin_cos();
                out[0][k] += a * s + b * c;
                out[1][k] += wl * (a * c - b * s);
                out[2][k] -= wl * wl * (a * s + b * c);
            }
        }
        out
    }

    /// The states at `samples + 1` equally spaced instants `t_j = j·T/samples`,
    /// `j = 0…samples`, both ends included: `(t, [x, ẋ, ẍ])`. The two ends are the exact
    /// rest state in the centre the coefficients' conditions give, not the series'
    /// rounding residue there (about `1e-17`, whose sign would make the regressor's
    /// Coulomb column `sign(q̇_i)` ±1 instead of 0 and jump as the coefficients change).
    pub fn sampled(&self, samples: usize) -> Vec<(f64, [[f64; 6]; 3])> {
        let dt = self.period() / samples as f64;
        let rest = [self.center, [0.0; 6], [0.0; 6]];
        (0..=samples)
            .map(|j| match j {
                0 => (0.0, rest),
                j if j == samples => (self.period(), rest),
                j => {
                    let t = j as f64 * dt;
                    (t, self.state(t))
                }
            })
            .collect()
    }

    /// The largest `|x_k(t) − c_k|` over the instants of [`Fourier::sampled`] (m, rad).
    pub fn peak_deviation(&self, samples: usize) -> [f64; 6] {
        let mut peak = [0.0_f64; 6];
        for (_, s) in self.sampled(samples) {
            for k in 0..6 {
                peak[k] = peak[k].max((s[0][k] - self.center[k]).abs());
            }
        }
        peak
    }
}

/// An orthonormal basis `N` (`2L × (2L − 3)`) of each coordinate's coefficients
/// `(a_1 … a_L, b_1 … b_L)` that start the motion at rest in the centre (the module's
/// three conditions): the coefficients of free parameters `z` are `N·z`.
#[derive(Clone, Debug, PartialEq)]
pub struct RestBasis {
    basis: DMatrix<f64>,
    harmonics: usize,
}

impl RestBasis {
    /// Fewest harmonics with a motion at rest at both ends: with two, the sine
    /// coefficients have one free direction and the cosines none.
    pub const MIN_HARMONICS: usize = 2;

    /// The basis for `harmonics` (at least [`RestBasis::MIN_HARMONICS`]): the projector
    /// `I − Aᵀ(AAᵀ)⁻¹A` onto the conditions' null space (`A` is `3 × 2L`, `A·c = 0`),
    /// orthonormalised column by column (modified Gram–Schmidt, twice), keeping the
    /// columns with a part of their own.
    pub fn new(harmonics: usize) -> RestBasis {
        let n = 2 * harmonics;
        let mut a = DMatrix::zeros(3, n);
        for l in 0..harmonics {
            let h = (l + 1) as f64;
            a[(0, harmonics + l)] = 1.0;
            a[(1, l)] = h;
            a[(2, harmonics + l)] = h * h;
        }
        // With two harmonics the two cosine rows are independent and the sine row too:
        // A has full row rank 3 for every L ≥ 2, and a rank of 2 for L = 1 (no sine
        // direction is then left), which the rank test below keeps out as well.
        let aat = &a * a.transpose();
        let projector = match aat.clone().try_inverse() {
            Some(inv) => DMatrix::identity(n, n) - a.transpose() * inv * &a,
            None => DMatrix::zeros(n, n),
        };
        let mut columns: Vec<DVector<f64>> = Vec::new();
        for j in 0..n {
            let mut v = projector.column(j).into_owned();
            for _ in 0..2 {
                for b in &columns {
                    let d = b.dot(&v);
                    v -= b * d;
                }
            }
            let norm = v.norm();
            if norm > 1e-9 {
                columns.push(v / norm);
            }
        }
        let basis = if columns.is_empty() {
            DMatrix::zeros(n, 0)
        } else {
            DMatrix::from_columns(&columns)
        };
        RestBasis { basis, harmonics }
    }

    /// Number of free parameters per coordinate (`2L − 3`).
    pub fn free(&self) -> usize {
        self.basis.ncols()
    }

    /// Number of harmonics `L`.
    pub fn harmonics(&self) -> usize {
        self.harmonics
    }

    /// The coefficients `(a, b)` of free parameters `z` (length [`RestBasis::free`]).
    pub fn coefficients(&self, z: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let c = &self.basis * DVector::from_column_slice(z);
        let l = self.harmonics;
        (
            c.rows(0, l).iter().copied().collect(),
            c.rows(l, l).iter().copied().collect(),
        )
    }

    /// The free parameters closest to coefficients `(a, b)` (their projection onto the
    /// basis; exact when `(a, b)` satisfy the conditions).
    pub fn parameters(&self, a: &[f64], b: &[f64]) -> Vec<f64> {
        let c = DVector::from_iterator(2 * self.harmonics, a.iter().chain(b).copied());
        (self.basis.transpose() * c).iter().copied().collect()
    }
}

#[cfg(test)]
#[expect(
    clippy::needless_range_loop,
    reason = "pose, rate and acceleration indexed alike"
)]
mod tests {
    use super::*;

    fn motion(harmonics: usize, seed: u64) -> Fourier {
        let basis = RestBasis::new(harmonics);
        let mut rng = pgk_testkit::Rng::new(seed);
        let mut sin: [Vec<f64>; 6] = Default::default();
        let mut cos: [Vec<f64>; 6] = Default::default();
        for k in 0..6 {
            let z: Vec<f64> = (0..basis.free()).map(|_| rng.range(-0.1, 0.1)).collect();
            (sin[k], cos[k]) = basis.coefficients(&z);
        }
        Fourier {
            center: [0.01, -0.02, 0.5, 0.03, -0.01, 0.02],
            frequency: 0.3,
            sin,
            cos,
        }
    }

    /// ẋ and ẍ against central differences of x and ẋ, step `h`, within the bound of
    /// each: the truncation `h²/6·Σ_l |c_l|·(lω)³` (for ẋ; `(lω)⁴` for ẍ) plus the
    /// rounding `4ε·max|·|/h`, times 2 for the bound's own rounding.
    #[test]
    fn rates_match_finite_differences() {
        for harmonics in [2, 3, 5, 8] {
            let f = motion(harmonics, harmonics as u64);
            let h = 1e-5;
            let w = core::f64::consts::TAU * f.frequency;
            for k in 0..6 {
                let sum = |p: i32| -> f64 {
                    (0..harmonics)
                        .map(|l| {
                            (f.sin[k][l].abs() + f.cos[k][l].abs()) * (w * (l + 1) as f64).powi(p)
                        })
                        .sum()
                };
                let eps = f64::EPSILON;
                let tol_xd = 2.0 * (h * h / 6.0 * sum(3) + 4.0 * eps * (1.0 + sum(0)) / h);
                let tol_xdd = 2.0 * (h * h / 6.0 * sum(4) + 4.0 * eps * sum(1) / h);
                for j in 0..40 {
                    let t = 0.0831 * j as f64;
                    let (lo, mid, hi) = (f.state(t - h), f.state(t), f.state(t + h));
                    let xd = (hi[0][k] - lo[0][k]) / (2.0 * h);
                    let xdd = (hi[1][k] - lo[1][k]) / (2.0 * h);
                    assert!(
                        (xd - mid[1][k]).abs() <= tol_xd,
                        "L {harmonics} k {k} t {t}"
                    );
                    assert!(
                        (xdd - mid[2][k]).abs() <= tol_xdd,
                        "L {harmonics} k {k} t {t}"
                    );
                }
            }
        }
    }

    #[test]
    fn every_motion_of_the_basis_starts_and_ends_at_rest_and_is_periodic() {
        for harmonics in [2, 3, 5, 12] {
            let basis = RestBasis::new(harmonics);
            assert_eq!(basis.free(), 2 * harmonics - 3);
            let f = motion(harmonics, 7);
            for t in [0.0, f.period(), 2.0 * f.period()] {
                let s = f.state(t);
                for k in 0..6 {
                    assert!((s[0][k] - f.center[k]).abs() < 1e-14, "x, L {harmonics}");
                    assert!(s[1][k].abs() < 1e-13, "xd, L {harmonics}");
                    assert!(s[2][k].abs() < 1e-12, "xdd, L {harmonics}");
                }
            }
            let (a, b) = (f.state(0.77), f.state(0.77 + f.period()));
            for k in 0..6 {
                assert!((a[0][k] - b[0][k]).abs() < 1e-13);
            }
            let s = f.sampled(20);
            assert_eq!(s.len(), 21);
            assert_eq!(s[0].1, [f.center, [0.0; 6], [0.0; 6]]);
            assert_eq!(s[20], (f.period(), [f.center, [0.0; 6], [0.0; 6]]));
        }
    }

    #[test]
    fn the_basis_is_orthonormal_and_round_trips() {
        let basis = RestBasis::new(5);
        let n = &basis.basis;
        let gram = n.transpose() * n;
        assert!((gram - DMatrix::identity(7, 7)).amax() < 1e-14);
        let z: Vec<f64> = (0..7).map(|k| 0.1 * k as f64 - 0.3).collect();
        let (a, b) = basis.coefficients(&z);
        let back = basis.parameters(&a, &b);
        for (u, v) in z.iter().zip(&back) {
            assert!((u - v).abs() < 1e-14);
        }
        // One harmonic leaves no motion at rest at both ends.
        assert_eq!(RestBasis::new(1).free(), 0);
    }
}
