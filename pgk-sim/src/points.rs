//! The points of a range as a person means them: both ends exactly as written, round
//! steps exact (0.1 to 1.0 in 10 points gives 0.9, not 0.8999999999999999), so that a
//! value written with the shortest round-trip decimal reads as the intended number.
//!
//! **Key design decision:** a linear point `lo + i (hi − lo)/(n − 1)` is computed as one
//! division of two exact integers where the ends are short decimals (at most
//! [`MAX_DECIMALS`] decimals, integers below 2^53): an IEEE division is correctly rounded,
//! so the result is the `f64` nearest to the exact rational value. Elsewhere it falls back
//! to the floating-point formula, ends still exact. A logarithmic point is snapped to a
//! short decimal lying within a few units in the last place, where there is one (1 to 1000
//! in 4 points gives 10 and 100).

/// Most decimals of an end for the exact computation.
pub const MAX_DECIMALS: i32 = 15;

/// Largest integer an `f64` holds exactly, and every smaller one (2^53).
const EXACT: i128 = 1 << 53;

/// The decimals of `x`'s shortest round-trip decimal (`0.65` → 2, `3` → 0), `None` past
/// [`MAX_DECIMALS`] or for a non-finite `x`.
fn decimals(x: f64) -> Option<i32> {
    if !x.is_finite() {
        return None;
    }
    let s = format!("{x}");
    let d = s.split_once('.').map_or(0, |(_, f)| f.len() as i32);
    (d <= MAX_DECIMALS).then_some(d)
}

/// Point `i` of `n ≥ 2` evenly spaced from `lo` to `hi`, both included: `lo` for `i = 0`,
/// `hi` for `i = n − 1`, the `f64` nearest to `lo + i (hi − lo)/(n − 1)` between them
/// where the ends are short decimals.
pub fn linear(lo: f64, hi: f64, i: u64, n: u64) -> f64 {
    if n < 2 || i == 0 {
        return lo;
    }
    if i >= n - 1 {
        return hi;
    }
    let exact = || -> Option<f64> {
        let d = decimals(lo)?.max(decimals(hi)?);
        let scale = 10f64.powi(d);
        let (a, b) = ((lo * scale).round(), (hi * scale).round());
        if a.abs() >= EXACT as f64 || b.abs() >= EXACT as f64 {
            return None;
        }
        // lo and hi are a/10^d and b/10^d exactly when they read back so.
        if a / scale != lo || b / scale != hi {
            return None;
        }
        let (a, b) = (a as i128, b as i128);
        let (m, i) = (i128::from(n - 1), i128::from(i));
        let num = a * m + i * (b - a);
        let den = m * 10i128.pow(d as u32);
        (num.abs() < EXACT && den < EXACT).then(|| num as f64 / den as f64)
    };
    exact().unwrap_or_else(|| lo + i as f64 * (hi - lo) / (n - 1) as f64)
}

/// Point `i` of `n ≥ 2` spaced evenly in logarithm from `lo > 0` to `hi`, both included
/// exactly; between them snapped to a decimal of at most 12 significant digits where one
/// lies within 4 units in the last place (10 and 100 between 1 and 1000).
pub fn logarithmic(lo: f64, hi: f64, i: u64, n: u64) -> f64 {
    if n < 2 || i == 0 {
        return lo;
    }
    if i >= n - 1 {
        return hi;
    }
    let f = i as f64 / (n - 1) as f64;
    let v = (lo.ln() + f * (hi.ln() - lo.ln())).exp();
    snapped(v)
}

/// `v`, or the shortest decimal of at most 12 significant digits within 4 units in the
/// last place of it.
pub fn snapped(v: f64) -> f64 {
    if !v.is_finite() || v == 0.0 {
        return v;
    }
    let ulp = (v.abs() * f64::EPSILON).max(f64::MIN_POSITIVE);
    for digits in 1..=12 {
        let Ok(c) = format!("{v:.*e}", digits - 1).parse::<f64>() else {
            continue;
        };
        if (c - v).abs() <= 4.0 * ulp {
            return c;
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_points_are_the_intended_decimals() {
        let p: Vec<String> = (0..10)
            .map(|i| format!("{}", linear(0.1, 1.0, i, 10)))
            .collect();
        assert_eq!(
            p,
            [
                "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1"
            ]
        );
        let p: Vec<String> = (0..5)
            .map(|i| format!("{}", linear(0.65, 0.85, i, 5)))
            .collect();
        assert_eq!(p, ["0.65", "0.7", "0.75", "0.8", "0.85"]);
        let p: Vec<String> = (0..3)
            .map(|i| format!("{}", linear(-10.0, 10.0, i, 3)))
            .collect();
        assert_eq!(p, ["-10", "0", "10"]);
        // A third is the f64 nearest to a third.
        assert_eq!(linear(0.0, 1.0, 1, 4), 1.0 / 3.0);
        // Ends exact whatever they are; a long decimal falls back to the formula.
        let (lo, hi) = (std::f64::consts::PI, 10.0);
        assert_eq!(linear(lo, hi, 0, 7), lo);
        assert_eq!(linear(lo, hi, 6, 7), hi);
        assert_eq!(linear(lo, hi, 3, 7), lo + 3.0 * (hi - lo) / 6.0);
    }

    #[test]
    fn logarithmic_points_are_round_where_the_range_is() {
        let p: Vec<String> = (0..4)
            .map(|i| format!("{}", logarithmic(1.0, 1000.0, i, 4)))
            .collect();
        assert_eq!(p, ["1", "10", "100", "1000"]);
        let p: Vec<String> = (0..3)
            .map(|i| format!("{}", logarithmic(0.001, 0.1, i, 3)))
            .collect();
        assert_eq!(p, ["0.001", "0.01", "0.1"]);
        // No round value in between: the computed one.
        let v = logarithmic(1.0, 10.0, 1, 3);
        assert!((v - 10f64.sqrt()).abs() < 1e-15, "{v}");
    }
}
