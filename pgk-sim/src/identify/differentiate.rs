//! The smoothing differentiator for measurements without rates: a **Savitzky–Golay
//! filter** of order 3, evaluated as what it is, the least-squares cubic through the
//! `2M + 1` samples around each sample (`M` = [`HALF_WIDTH`] by default), whose first and
//! second derivatives at that sample are `ẋ` and `ẍ`. Written as a local fit, it needs
//! no uniform spacing; near the ends the window keeps its size and shifts inwards.
//!
//! Its cutoff (the −3 dB frequency of the smoothing) is, for uniform spacing `Δt`,
//! approximately `f_c = (N + 1)/(3.2·M − 4.6)·f_s/2` with `f_s = 1/Δt` (R. W. Schafer,
//! "What is a Savitzky–Golay filter?", IEEE Signal Processing Magazine, 2011) and `N = 2`:
//! on a symmetric window the cubic's value at the centre is the quadratic's. [`cutoff`]
//! gives it; the tests measure 50.9 Hz against its 54.7 Hz at 1 kHz sampling. A cubic is reproduced exactly, so
//! the derivatives of a motion well below `f_c` are its own.

use nalgebra::{Matrix4, Vector4};

/// The default half-width `M` (a window of 21 samples).
pub const HALF_WIDTH: usize = 10;

/// The approximate −3 dB cutoff (Hz) of the smoothing for half-width `m` at the mean
/// sampling rate of `t`.
pub fn cutoff(t: &[f64], m: usize) -> f64 {
    let n = t.len();
    if n < 2 {
        return f64::NAN;
    }
    let fs = (n - 1) as f64 / (t[n - 1] - t[0]);
    3.0 / (3.2 * m as f64 - 4.6) * fs / 2.0
}

/// `(ẋ, ẍ)` at every sample of `x` (sampled at `t`, strictly increasing; with fewer than
/// `2m + 1` samples the window is the whole file).
pub fn rates(t: &[f64], x: &[[f64; 6]], m: usize) -> (Vec<[f64; 6]>, Vec<[f64; 6]>) {
    let mut xd = Vec::with_capacity(t.len());
    let mut xdd = Vec::with_capacity(t.len());
    fit(t, x, m, |_, d1, d2| {
        xd.push(d1);
        xdd.push(d2);
    });
    (xd, xdd)
}

/// The local cubic at each sample in order: `each(value, ẋ, ẍ)`.
fn fit(t: &[f64], x: &[[f64; 6]], m: usize, mut each: impl FnMut([f64; 6], [f64; 6], [f64; 6])) {
    let n = t.len();
    let width = (2 * m + 1).min(n);
    for k in 0..n {
        let lo = k.saturating_sub(m).min(n - width);
        let hi = lo + width;
        let h = (t[hi - 1] - t[lo]).max(f64::MIN_POSITIVE) / 2.0;
        // Normal equations of the cubic in s = (t − t_k)/h, |s| ≤ 2.
        let mut a = Matrix4::zeros();
        let mut b = [Vector4::zeros(); 6];
        for j in lo..hi {
            let s = (t[j] - t[k]) / h;
            let p = Vector4::new(1.0, s, s * s, s * s * s);
            a += p * p.transpose();
            for (c, bc) in b.iter_mut().enumerate() {
                *bc += p * x[j][c];
            }
        }
        let (mut d0, mut d1, mut d2) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        if let Some(chol) = a.cholesky() {
            for c in 0..6 {
                let coef = chol.solve(&b[c]);
                d0[c] = coef[0];
                d1[c] = coef[1] / h;
                d2[c] = 2.0 * coef[2] / (h * h);
            }
        }
        each(d0, d1, d2);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sampled(n: usize, dt: f64, f: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<[f64; 6]>) {
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let x = t.iter().map(|&t| [f(t); 6]).collect();
        (t, x)
    }

    #[test]
    fn a_cubic_is_differentiated_exactly_even_unevenly_sampled() {
        let t: Vec<f64> = (0..60)
            .map(|k| 0.01 * k as f64 + 0.002 * (k as f64).sin())
            .collect();
        let x: Vec<[f64; 6]> = t
            .iter()
            .map(|&t| [1.0 + 2.0 * t - 3.0 * t * t + 0.5 * t * t * t; 6])
            .collect();
        let (xd, xdd) = rates(&t, &x, HALF_WIDTH);
        for (k, &t) in t.iter().enumerate() {
            assert!((xd[k][0] - (2.0 - 6.0 * t + 1.5 * t * t)).abs() < 1e-9);
            assert!((xdd[k][0] - (-6.0 + 3.0 * t)).abs() < 1e-7);
        }
    }

    /// The measured −3 dB frequency of the smoothing (the fit's value) lies within 15 % of
    /// [`cutoff`]'s, and a sine at a twentieth of it keeps its second derivative to 1 %.
    #[test]
    fn cutoff_is_as_stated() {
        let (dt, n) = (1e-3, 4001);
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let fc = cutoff(&t, HALF_WIDTH);
        let w = |f: f64| 2.0 * std::f64::consts::PI * f;
        // (gain of the value, gain of ẍ) at frequency f, over the middle samples.
        let gains = |f: f64| {
            let (_, x) = sampled(n, dt, |t| (w(f) * t).sin());
            let (mut g0, mut g2, mut k) = (0.0_f64, 0.0_f64, 0);
            fit(&t, &x, HALF_WIDTH, |v, _, a| {
                if (1000..3000).contains(&k) {
                    g0 = g0.max(v[0].abs());
                    g2 = g2.max(a[0].abs() / (w(f) * w(f)));
                }
                k += 1;
            });
            (g0, g2)
        };
        let (_, g2) = gains(fc / 20.0);
        assert!((g2 - 1.0).abs() < 0.01, "ẍ's gain at f_c/20: {g2}");
        let (mut lo, mut hi) = (fc / 4.0, fc * 4.0);
        for _ in 0..30 {
            let mid = (lo * hi).sqrt();
            if gains(mid).0 > std::f64::consts::FRAC_1_SQRT_2 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        println!("stated cutoff {fc:.2} Hz, measured {lo:.2} Hz");
        assert!(
            (lo / fc - 1.0).abs() < 0.15,
            "measured −3 dB at {lo} Hz, stated {fc} Hz"
        );
    }
}
