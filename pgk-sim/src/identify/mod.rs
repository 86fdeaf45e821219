//! Identification of a built robot's dynamic parameters from measurements (docs/model.md
//! section 15, docs/identification.md): the regressor of pgk-generated reduced to the
//! base parameters ([`base`]), measured samples read and differentiated ([`data`],
//! [`differentiate`]), and ordinary and weighted least squares in one pass ([`lsq`]).

pub mod base;
pub mod data;
pub mod differentiate;
pub mod lsq;

use nalgebra::{DMatrix, Vector6};
use pgk_generated::{Regressor, Robot};
use rayon::prelude::*;

pub use base::{BaseParameters, base_parameters};
pub use data::Data;

use crate::{Error, Result};

/// Samples per block of the one pass (each block's rows reduced to the six factors).
const BLOCK: usize = 256;

/// An identification's result.
#[derive(Clone, Debug)]
pub struct Identification {
    /// The base parameters estimated.
    pub base: BaseParameters,
    /// Ordinary least squares.
    pub ols: lsq::Solution,
    /// Weighted least squares (each actuator's rows by the inverse of its OLS residual
    /// standard deviation): the estimate `pgk identify` reports.
    pub wls: lsq::Solution,
    /// `cond₂(W)` of the stacked base regressor, unweighted and unscaled.
    pub condition: f64,
    /// Number of samples.
    pub samples: usize,
}

/// The base regressor `W` (6×n_b) of one state: the base columns of `Y` (row `i`
/// actuator `i`, N per unit of each base parameter). Allocates its matrix; over many
/// samples, [`base_regressor_into`] reuses one.
pub fn base_regressor(
    robot: &Robot,
    base: &BaseParameters,
    x: &[f64; 6],
    xd: &[f64; 6],
    xdd: &[f64; 6],
) -> core::result::Result<DMatrix<f64>, pgk_generated::Error> {
    let mut w = DMatrix::zeros(6, base.len());
    base_regressor_into(robot, base, x, xd, xdd, &mut w)?;
    Ok(w)
}

/// [`base_regressor`] written into `w`, which is reshaped to 6×n_b only when its shape
/// differs: a buffer reused over the samples is allocated once. On an error `w` is left
/// as it was.
pub fn base_regressor_into(
    robot: &Robot,
    base: &BaseParameters,
    x: &[f64; 6],
    xd: &[f64; 6],
    xdd: &[f64; 6],
    w: &mut DMatrix<f64>,
) -> core::result::Result<(), pgk_generated::Error> {
    let mut y = Regressor::zeros();
    regressor_into(robot, x, xd, xdd, &mut y)?;
    if w.shape() != (6, base.len()) {
        *w = DMatrix::zeros(6, base.len());
    }
    // Both column-major: each base column is six contiguous values of `Y`, copied as a
    // slice (nalgebra's `copy_from` walks a generic strided iterator).
    let (from, to) = (y.as_slice(), w.as_mut_slice());
    for (c, &k) in base.columns.iter().enumerate() {
        to[6 * c..6 * c + 6].copy_from_slice(&from[6 * k..6 * k + 6]);
    }
    Ok(())
}

/// The full regressor `Y` of one state from plain arrays, into `y`.
fn regressor_into(
    robot: &Robot,
    x: &[f64; 6],
    xd: &[f64; 6],
    xdd: &[f64; 6],
    y: &mut Regressor,
) -> core::result::Result<(), pgk_generated::Error> {
    robot.regressor_into(
        &Vector6::from(*x),
        &Vector6::from(*xd),
        &Vector6::from(*xdd),
        y,
    )
}

fn refused(data: &Data, k: usize, e: pgk_generated::Error) -> Error {
    Error::Identify(format!(
        "{}: line {} (t = {} s): {e}",
        data.file,
        data.line(k),
        data.t[k]
    ))
}

/// The six actuators' factors of the samples `range`.
fn factors_of(
    robot: &Robot,
    base: &BaseParameters,
    data: &Data,
    range: core::ops::Range<usize>,
) -> Result<[lsq::Factor; 6]> {
    let n = base.len();
    let mut rows: [DMatrix<f64>; 6] = core::array::from_fn(|_| DMatrix::zeros(range.len(), n + 1));
    let mut y = Regressor::zeros();
    for (j, k) in range.clone().enumerate() {
        // W's base columns straight from Y into each actuator's rows: one Y for the block,
        // no matrix per sample.
        regressor_into(robot, &data.x[k], &data.xd[k], &data.xdd[k], &mut y)
            .map_err(|e| refused(data, k, e))?;
        for (i, r) in rows.iter_mut().enumerate() {
            for (c, &col) in base.columns.iter().enumerate() {
                r[(j, c)] = y[(i, col)];
            }
            r[(j, n)] = data.tau[k][i];
        }
    }
    Ok(core::array::from_fn(|i| {
        let mut f = lsq::Factor::new(n);
        f.add(&rows[i]);
        f
    }))
}

/// Identifies `base`'s parameters from `data`: one pass over the samples in parallel
/// blocks (merged in order, so the result does not depend on the threads), then OLS and
/// WLS. Refuses a sample the model refuses (naming its line), too few samples, and data
/// that leave base parameters unexcited (naming them).
pub fn identify(robot: &Robot, base: &BaseParameters, data: &Data) -> Result<Identification> {
    let n = base.len();
    let samples = data.len();
    if 6 * samples < 2 * n {
        return Err(Error::Identify(format!(
            "{}: {samples} samples give {} equations for {n} base parameters; identification needs at least {}",
            data.file,
            6 * samples,
            2 * n
        )));
    }
    let blocks: Vec<core::ops::Range<usize>> = (0..samples)
        .step_by(BLOCK)
        .map(|s| s..(s + BLOCK).min(samples))
        .collect();
    let parts: Vec<[lsq::Factor; 6]> = blocks
        .into_par_iter()
        .map(|r| factors_of(robot, base, data, r))
        .collect::<Result<_>>()?;
    let mut total: [lsq::Factor; 6] = core::array::from_fn(|_| lsq::Factor::new(n));
    for p in &parts {
        for i in 0..6 {
            total[i].merge(&p[i]);
        }
    }
    let names: Vec<String> = (0..n).map(|b| base.expression(b)).collect();
    let (ols, wls, condition) =
        lsq::solve(&total, samples).map_err(|u| lsq::unexcited_error(&u, &names, samples))?;
    Ok(Identification {
        base: base.clone(),
        ols,
        wls,
        condition,
        samples,
    })
}

/// The forces `W·values` the identified model predicts at every sample of `data` (N).
pub fn predict(
    robot: &Robot,
    base: &BaseParameters,
    values: &[f64],
    data: &Data,
) -> Result<Vec<[f64; 6]>> {
    (0..data.len())
        .into_par_iter()
        .map_init(
            || DMatrix::zeros(6, base.len()),
            |w, k| {
                base_regressor_into(robot, base, &data.x[k], &data.xd[k], &data.xdd[k], w)
                    .map_err(|e| refused(data, k, e))?;
                // τ_i = Σ_c W_ic·v_c, column by column as a matrix-vector product adds them.
                Ok(core::array::from_fn(|i| {
                    values
                        .iter()
                        .enumerate()
                        .fold(0.0, |t, (c, v)| t + w[(i, c)] * v)
                }))
            },
        )
        .collect()
}

/// Each actuator's RMS of `measured − predicted` (N).
pub fn rms_error(measured: &[[f64; 6]], predicted: &[[f64; 6]]) -> [f64; 6] {
    core::array::from_fn(|i| {
        let s: f64 = measured
            .iter()
            .zip(predicted)
            .map(|(m, p)| (m[i] - p[i]).powi(2))
            .sum();
        (s / measured.len().max(1) as f64).sqrt()
    })
}
