//! The base parameters of a robot (docs/model.md section 15): which standard parameters
//! the actuator forces do not depend on, and which combinations of them they do.
//!
//! **Method.** The regressor `Y` of many random states of the robot, stacked, its columns
//! scaled to unit norm, is orthogonalised column by column in a fixed order of preference
//! (modified Gram–Schmidt, twice): a column within `1e-8` of the span of those before it
//! is dependent, and its coefficients `β` in those columns come from a least-squares
//! solve on those columns scaled to unit norm (unscaled, their norms differ by orders of
//! magnitude and the coefficients would lose digits). A base parameter is then `π_b + Σ_d β_bd·π_d`. Each coefficient is rounded to
//! the nearest fraction with a denominator up to 1000 when it lies within `1e-9` of one
//! (the exact rational reconstruction), else kept as computed: such a coefficient depends
//! on the robot's geometry, and the two kinds the 6-PGK has are derived symbolically in
//! docs/model.md section 15 (the payload joins the platform's mass with coefficient 1;
//! a slider's mass splits into its rotor's column and `g·u_i,z` times its offset's).
//!
//! Why a fixed order and not the column pivoting of a rank-revealing QR: pivoting picks
//! the column of largest norm, which depends on units and on the states drawn, so the
//! same robot could print different base parameters; the fixed order (platform, rotors,
//! rods, friction, offsets, then payload and sliders) always keeps the physically
//! separate quantities and folds the payload into the platform and each slider's weight
//! into its offset, and the rank it finds is the same.

use nalgebra::{DMatrix, DVector, Vector6};
use pgk_generated::Robot;
use pgk_generated::standard::{self, STANDARD, index};

use crate::{Error, Result};

/// States drawn for the rank decision (each gives six rows).
const STATES: usize = 120;

/// A column whose part outside the span of the columns before it is below this fraction
/// of its norm is dependent on them (the columns are exact to about `1e-15`; a genuinely
/// new column of this robot has far more than `1e-8` of its own).
const DEPENDENT: f64 = 1e-8;

/// The standard parameters in the order of preference for keeping them.
pub fn preference() -> Vec<usize> {
    let mut order: Vec<usize> = (0..10).collect();
    order.extend(index::ROTOR..STANDARD);
    order.push(index::PAYLOAD);
    order.extend(index::SLIDER..index::ROTOR);
    order
}

/// The base parameters of a robot.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseParameters {
    /// The standard parameter whose column each base parameter keeps, in base order (the
    /// base regressor `W` is these columns of `Y`).
    pub columns: Vec<usize>,
    /// Per base parameter, its expression `Σ coefficient·π_k` (the kept one first, with
    /// coefficient 1).
    pub terms: Vec<Vec<(usize, f64)>>,
    /// The standard parameters the forces do not depend on at all.
    pub unidentifiable: Vec<usize>,
}

impl BaseParameters {
    /// Number of base parameters `n_b`.
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }

    /// The base parameters' values for standard parameters `pi`.
    pub fn values(&self, pi: &[f64; STANDARD]) -> Vec<f64> {
        self.terms
            .iter()
            .map(|t| t.iter().map(|&(k, c)| c * pi[k]).sum())
            .collect()
    }

    /// Base parameter `b` as a readable expression, e.g. `f_01 + 9.81·m_s1`.
    pub fn expression(&self, b: usize) -> String {
        let mut s = String::new();
        for (n, &(k, c)) in self.terms[b].iter().enumerate() {
            let (sign, mag) = if c < 0.0 { ("−", -c) } else { ("+", c) };
            if n > 0 {
                s.push_str(&format!(" {sign} "));
            } else if sign == "−" {
                s.push('−');
            }
            if mag != 1.0 {
                s.push_str(&format!("{mag}·"));
            }
            s.push_str(&parameter_name(k));
        }
        s
    }
}

/// Standard parameter `k`'s name with its leg (`m_s3`), as printed.
pub fn parameter_name(k: usize) -> String {
    let (name, _) = standard::name(k);
    match standard::leg(k) {
        Some(i) => format!("{name}{}", i + 1),
        None => name.to_owned(),
    }
}

/// The stacked regressor of `STATES` random states around `center` (`±0.05 m`,
/// `±0.1 rad`, rates `±0.3`, accelerations `±2`), those the model refuses skipped.
fn stacked(robot: &Robot, center: &[f64; 6], seed: u64) -> Result<DMatrix<f64>> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut signed = |a: f64| a * (2.0 * rng.f64() - 1.0);
    let mut rows: Vec<f64> = Vec::with_capacity(STATES * 6 * STANDARD);
    let (mut found, mut tries) = (0, 0);
    while found < STATES {
        tries += 1;
        if tries > 100 * STATES {
            return Err(Error::Identify(format!(
                "base parameters: only {found} of {STATES} random states around the centre \
                 pose {center:?} are inside the robot's reach and strokes"
            )));
        }
        let x = Vector6::from_fn(|k, _| center[k] + signed(if k < 3 { 0.05 } else { 0.1 }));
        let xd = Vector6::from_fn(|_, _| signed(0.3));
        let xdd = Vector6::from_fn(|_, _| signed(2.0));
        let Ok(y) = robot.regressor(&x, &xd, &xdd) else {
            continue;
        };
        for r in 0..6 {
            rows.extend((0..STANDARD).map(|c| y[(r, c)]));
        }
        found += 1;
    }
    Ok(DMatrix::from_row_slice(STATES * 6, STANDARD, &rows))
}

/// The base parameters of `robot`, from states around `center` (a reachable pose).
pub fn base_parameters(robot: &Robot, center: &[f64; 6]) -> Result<BaseParameters> {
    let y = stacked(robot, center, 0x6b67_6b28)?;
    let largest = y.column_iter().map(|c| c.norm()).fold(0.0, f64::max);
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut kept: Vec<usize> = Vec::new();
    let mut dependent: Vec<usize> = Vec::new();
    let mut unidentifiable = Vec::new();
    for k in preference() {
        let col = y.column(k).into_owned();
        let norm = col.norm();
        if norm <= 1e-12 * largest {
            unidentifiable.push(k);
            continue;
        }
        let mut v = col / norm;
        for _ in 0..2 {
            for b in &basis {
                let d = b.dot(&v);
                v -= b * d;
            }
        }
        let rest = v.norm();
        if rest < DEPENDENT {
            dependent.push(k);
        } else {
            basis.push(v / rest);
            kept.push(k);
        }
    }
    let yb = DMatrix::from_columns(&kept.iter().map(|&k| y.column(k)).collect::<Vec<_>>());
    // The least squares on the columns scaled to unit norm, then unscaled: the columns'
    // norms differ by orders of magnitude, and unscaled their condition would cost the
    // coefficients digits that the forces `W·values` then miss.
    let norms: Vec<f64> = yb.column_iter().map(|c| c.norm()).collect();
    let mut scaled = yb.clone();
    for (mut c, &n) in scaled.column_iter_mut().zip(&norms) {
        c /= n;
    }
    let svd = scaled.svd(true, true);
    let mut terms: Vec<Vec<(usize, f64)>> = kept.iter().map(|&k| vec![(k, 1.0)]).collect();
    for &d in &dependent {
        let yd = y.column(d).into_owned();
        let mut beta = svd
            .solve(&yd, 1e-14)
            .map_err(|e| Error::Identify(format!("base parameters: {e}")))?;
        for (b, &n) in beta.iter_mut().zip(&norms) {
            *b /= n;
        }
        let residual = (&yb * &beta - &yd).norm();
        if residual > 1e-7 * yd.norm() {
            return Err(Error::Identify(format!(
                "base parameters: `{}` is neither independent nor an exact combination \
                 (residual {residual:e}); the states drawn excite it too little",
                parameter_name(d)
            )));
        }
        let scale = beta.amax();
        for (b, &c) in beta.iter().enumerate() {
            if c.abs() > 1e-9 * scale {
                terms[b].push((d, rational(c)));
            }
        }
    }
    Ok(BaseParameters {
        columns: kept,
        terms,
        unidentifiable,
    })
}

/// `c` as the nearest fraction with a denominator up to 1000 when it lies within `1e-9`
/// (relative) of one, else `c` itself. Continued fractions give the best approximations.
pub fn rational(c: f64) -> f64 {
    let (mut h0, mut h1, mut k0, mut k1) = (0.0, 1.0, 1.0, 0.0);
    let mut x = c;
    for _ in 0..20 {
        let a = x.floor();
        let (h2, k2) = (a * h1 + h0, a * k1 + k0);
        if k2 > 1000.0 {
            break;
        }
        let f = h2 / k2;
        if (f - c).abs() <= 1e-9 * c.abs().max(1.0) {
            return f;
        }
        (h0, h1, k0, k1) = (h1, h2, k1, k2);
        let frac = x - a;
        if frac.abs() < 1e-15 {
            break;
        }
        x = 1.0 / frac;
    }
    c
}

#[cfg(test)]
mod tests {
    use super::rational;

    #[test]
    fn rational_reconstruction() {
        assert_eq!(rational(9.810000000001), 9.81);
        assert_eq!(rational(-0.5 + 1e-13), -0.5);
        assert_eq!(rational(1.0 / 3.0 + 1e-12), 1.0 / 3.0);
        let irrational = core::f64::consts::SQRT_2;
        assert_eq!(rational(irrational), irrational);
    }
}
