//! The optimiser: BFGS on a penalised objective with forward-difference gradients,
//! Armijo backtracking, feasibility restored by scaling the motion down, and restarts
//! from seeded random starts.
//!
//! **Objective.** For free parameters `z` (the [`RestBasis`] coordinates of each pose
//! coordinate's coefficients, in units of [`SCALE`]),
//!
//! ```text
//! φ(z) = ln cond₂(W(z)) + ρ·Σ_j max(0, m − s_j(z))²
//! ```
//!
//! with `s_j` the smallest slack of limit `j` over the samples (`super::limits`), `m`
//! the margin and `ρ` = [`PENALTY`]; `φ = +∞` where the model refuses a sample (out of
//! reach, outside a stroke, singular), which the line search backs away from.
//!
//! **Why BFGS with finite differences.** The objective is smooth almost everywhere in
//! `6·(2L − 3)` parameters (42 for five harmonics): a simplex method (Nelder–Mead) is
//! known to stall in that many dimensions, while a gradient costs `n + 1` evaluations,
//! computed in parallel and in a fixed order (deterministic), and BFGS's curvature
//! estimate copes with the parameters' very different effects on `cond₂(W)`. Where the
//! penalty's kinks or the Coulomb columns' jumps spoil the curvature update, it is
//! skipped (`sᵀy ≤ 0`) or the estimate is reset to the identity (a direction that does
//! not descend).
//!
//! **Feasibility.** The centre at rest keeps every slack at least `m` (checked first), and
//! scaling a motion's coefficients by `α ∈ [0, 1]` moves it towards the centre; each start
//! and the optimum are scaled by the largest `α` (bisection) whose motion keeps every
//! slack at least `m` at every sample: every motion returned is feasible, and the result
//! is the better of the feasible start and the feasible optimum, so its `cond₂(W)` is
//! never above the start's.

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use super::fourier::{Fourier, RestBasis};
use super::limits::{Assessment, Limits};

/// The unit of the free parameters per pose coordinate: 0.05 m for positions, 0.1 rad
/// for angles (a start draws coefficients of about this size).
pub const SCALE: [f64; 6] = [0.05, 0.05, 0.05, 0.1, 0.1, 0.1];

/// The penalty's weight `ρ`: a limit overrun by 1 % of its range costs as much as
/// multiplying `cond₂(W)` by `e`.
pub const PENALTY: f64 = 1e4;

/// Forward-difference step of the gradient, relative to `max(1, |z_i|)`.
const STEP: f64 = 1e-6;

/// Longest step of one iteration (in the parameters' units).
const MAX_STEP: f64 = 0.5;

/// Bisection steps of the feasibility scaling (`α` to `2⁻²⁴`).
const BISECTIONS: usize = 24;

/// What is optimised: the limits, the basis, the centre, the frequency, the samples.
pub struct Problem<'a> {
    /// The limits and the base regressor.
    pub limits: &'a Limits,
    /// The coefficients that start at rest.
    pub basis: &'a RestBasis,
    /// The centre pose (m, rad).
    pub center: [f64; 6],
    /// The base frequency (Hz).
    pub frequency: f64,
    /// Intervals of the period sampled (`samples + 1` instants).
    pub samples: usize,
    /// The margin `m` every slack must keep.
    pub margin: f64,
    /// Evaluations of the objective so far.
    pub evaluations: AtomicUsize,
}

/// One start's outcome.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The feasible start's parameters.
    pub start: Vec<f64>,
    /// Its `cond₂(W)` (from the Gram matrix).
    pub start_condition: f64,
    /// The feasible result's parameters.
    pub best: Vec<f64>,
    /// Its `cond₂(W)` (from the Gram matrix).
    pub condition: f64,
    /// BFGS iterations taken.
    pub iterations: usize,
    /// The scale `α` the optimum needed to be feasible (1: none).
    pub restored_scale: f64,
}

impl Problem<'_> {
    /// Number of free parameters.
    pub fn dimension(&self) -> usize {
        6 * self.basis.free()
    }

    /// The motion of parameters `z`.
    pub fn fourier(&self, z: &[f64]) -> Fourier {
        let f = self.basis.free();
        let mut sin: [Vec<f64>; 6] = Default::default();
        let mut cos: [Vec<f64>; 6] = Default::default();
        for k in 0..6 {
            let (a, b) = self.basis.coefficients(&z[k * f..(k + 1) * f]);
            sin[k] = a.iter().map(|v| v * SCALE[k]).collect();
            cos[k] = b.iter().map(|v| v * SCALE[k]).collect();
        }
        Fourier {
            center: self.center,
            frequency: self.frequency,
            sin,
            cos,
        }
    }

    /// The parameters of coefficients `sin`, `cos` (their projection on the basis).
    pub fn parameters(&self, sin: &[Vec<f64>; 6], cos: &[Vec<f64>; 6]) -> Vec<f64> {
        let mut z = Vec::with_capacity(self.dimension());
        for k in 0..6 {
            let a: Vec<f64> = sin[k].iter().map(|v| v / SCALE[k]).collect();
            let b: Vec<f64> = cos[k].iter().map(|v| v / SCALE[k]).collect();
            z.extend(self.basis.parameters(&a, &b));
        }
        z
    }

    /// The assessment of parameters `z`, `None` where the model refuses a sample.
    pub fn assess(&self, z: &[f64]) -> Option<Assessment> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let samples = self.fourier(z).sampled(self.samples);
        self.limits.assess(&samples).ok().map(|(a, _)| a)
    }

    /// Whether every slack of `a` is at least the margin.
    fn keeps(&self, a: &Assessment) -> bool {
        a.slacks().iter().all(|&s| s >= self.margin)
    }

    /// `φ(z)` of the module doc.
    pub fn objective(&self, z: &[f64]) -> f64 {
        match self.assess(z) {
            Some(a) => self.penalised(&a),
            None => f64::INFINITY,
        }
    }

    fn penalised(&self, a: &Assessment) -> f64 {
        let over: f64 = a
            .slacks()
            .iter()
            .map(|&s| (self.margin - s).max(0.0).powi(2))
            .sum();
        a.condition.ln() + PENALTY * over
    }

    /// The forward-difference gradient of `φ` at `z` (where `φ(z) = f`), its components
    /// in parallel, in order.
    fn gradient(&self, z: &[f64], f: f64) -> Vec<f64> {
        (0..z.len())
            .into_par_iter()
            .map(|i| {
                let h = STEP * z[i].abs().max(1.0);
                let mut zh = z.to_vec();
                zh[i] += h;
                let fh = self.objective(&zh);
                if fh.is_finite() { (fh - f) / h } else { 0.0 }
            })
            .collect()
    }

    /// `z` scaled by the largest `α ∈ [0, 1]` (bisection, [`BISECTIONS`] steps) whose
    /// motion keeps every slack at least the margin, with its assessment; `α = 0` (the
    /// centre at rest) when no step is feasible, with `None`.
    pub fn feasible(&self, z: &[f64]) -> (f64, Option<Assessment>) {
        let scaled = |alpha: f64| -> Vec<f64> { z.iter().map(|v| v * alpha).collect() };
        if let Some(a) = self.assess(z).filter(|a| self.keeps(a)) {
            return (1.0, Some(a));
        }
        let (mut lo, mut hi, mut kept) = (0.0, 1.0, None);
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (lo + hi);
            match self.assess(&scaled(mid)).filter(|a| self.keeps(a)) {
                Some(a) => {
                    lo = mid;
                    kept = Some(a);
                }
                None => hi = mid,
            }
        }
        (lo, kept)
    }

    /// A start: coefficients drawn uniformly in `±1/l` (harmonic `l`) by `rng`,
    /// projected on the basis.
    pub fn draw(&self, rng: &mut fastrand::Rng) -> Vec<f64> {
        let l = self.basis.harmonics();
        let mut z = Vec::with_capacity(self.dimension());
        for _ in 0..6 {
            let mut draw = || -> Vec<f64> {
                (0..l)
                    .map(|h| (2.0 * rng.f64() - 1.0) / (h + 1) as f64)
                    .collect()
            };
            let (a, b) = (draw(), draw());
            z.extend(self.basis.parameters(&a, &b));
        }
        z
    }

    /// BFGS from the feasible start `start` (whose `φ` is `ln cond₂(W)`, every slack kept)
    /// for at most `iterations` iterations, the optimum made feasible; the better of it
    /// and the start.
    pub fn optimise(&self, start: Vec<f64>, start_condition: f64, iterations: usize) -> Outcome {
        let n = start.len();
        let mut z = DVector::from_vec(start.clone());
        let mut f = self.objective(z.as_slice());
        let mut g = DVector::from_vec(self.gradient(z.as_slice(), f));
        let mut h = DMatrix::<f64>::identity(n, n);
        let mut scaled = false;
        let mut taken = 0;
        for _ in 0..iterations {
            let mut d = -(&h * &g);
            if g.dot(&d) >= 0.0 {
                h = DMatrix::identity(n, n);
                d = -g.clone();
            }
            let norm = d.amax();
            if norm > MAX_STEP {
                d *= MAX_STEP / norm;
            }
            let slope = g.dot(&d);
            if slope.abs() < 1e-14 {
                break;
            }
            let mut alpha = 1.0;
            let mut next = None;
            for _ in 0..30 {
                let zn = &z + &d * alpha;
                let fnew = self.objective(zn.as_slice());
                if fnew <= f + 1e-4 * alpha * slope {
                    next = Some((zn, fnew));
                    break;
                }
                alpha *= 0.5;
            }
            let Some((zn, fnew)) = next else {
                break;
            };
            taken += 1;
            let gn = DVector::from_vec(self.gradient(zn.as_slice(), fnew));
            let s = &zn - &z;
            let y = &gn - &g;
            let sy = s.dot(&y);
            if sy > 1e-12 * s.norm() * y.norm() {
                if !scaled {
                    h *= sy / y.dot(&y);
                    scaled = true;
                }
                let rho = 1.0 / sy;
                let hy = &h * &y;
                let yhy = y.dot(&hy);
                // H ← (I − ρsyᵀ)H(I − ρysᵀ) + ρssᵀ, multiplied out.
                h += (&s * s.transpose()) * (rho * rho * yhy + rho)
                    - (&hy * s.transpose() + &s * hy.transpose()) * rho;
            }
            let moved = s.amax();
            (z, f, g) = (zn, fnew, gn);
            if moved < 1e-9 {
                break;
            }
        }
        let (alpha, kept) = self.feasible(z.as_slice());
        let restored: Vec<f64> = z.iter().map(|v| v * alpha).collect();
        match kept {
            Some(a) if a.condition < start_condition => Outcome {
                start,
                start_condition,
                best: restored,
                condition: a.condition,
                iterations: taken,
                restored_scale: alpha,
            },
            _ => Outcome {
                best: start.clone(),
                start,
                start_condition,
                condition: start_condition,
                iterations: taken,
                restored_scale: alpha,
            },
        }
    }
}
