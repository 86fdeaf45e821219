//! The grid of a constant-orientation workspace (docs/model.md section 13): a box of
//! tool-point positions in OXYZ cut into cubic cells, one point at each cell's centre.

use nalgebra::Vector3;
use pgk_params::{Convention, LEGS, Params};

use crate::clearance::rotation;
use crate::error::{Error, Result};

/// The most points one grid may have: at about 50 bytes a row in the CSV file this is
/// 2.5 GB of output, and minutes of work on two cores.
pub const MAX_POINTS: u64 = 50_000_000;

/// The default cell size (m).
pub const DEFAULT_STEP: f64 = 0.01;

/// How far a box's sides may be from a whole number of steps, as a fraction of a step:
/// room for the rounding of decimal inputs (`0.3 / 0.01` is `29.999999999999996`).
pub const WHOLE_STEPS: f64 = 1e-6;

/// An input of a workspace, for the error that names it as the caller does (a flag of
/// `pgk workspace`, a key of a study's `[task.workspace]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// The orientation `(a1, a2, a3)`.
    Orientation,
    /// The box `X0, X1, Y0, Y1, Z0, Z1`.
    Box,
    /// The cell size.
    Step,
    /// The conditioning threshold.
    MinInverseCondition,
}

impl Field {
    /// Its flag of `pgk workspace`: `--box`, ….
    pub fn flag(self) -> &'static str {
        match self {
            Field::Orientation => "--orientation",
            Field::Box => "--box",
            Field::Step => "--step",
            Field::MinInverseCondition => "--min-inverse-condition",
        }
    }

    /// Its key in a study's `[task.workspace]` table: `box`, ….
    pub fn key(self) -> &'static str {
        match self {
            Field::Orientation => "orientation_deg",
            Field::Box => "box",
            Field::Step => "step",
            Field::MinInverseCondition => "min_inverse_condition",
        }
    }
}

/// A box of P positions at one orientation, cut into cubic cells of side `step`.
///
/// Along each axis the box holds `n = round((hi − lo)/step)` cells, and its width must
/// be that whole number of steps to within [`WHOLE_STEPS`] of a step. The points are the
/// cells' centres, `lo + (i + ½)·step` for `i = 0 … n − 1`, numbered with X fastest, then
/// Y, then Z (row `k·n_x·n_y + j·n_x + i` of the outputs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorkspaceGrid {
    /// The orientation `(a1, a2, a3)` (rad) in the robot's convention, the same at every
    /// point.
    pub orientation: [f64; 3],
    /// `[[X0, X1], [Y0, Y1], [Z0, Z1]]` (m, OXYZ).
    pub bounds: [[f64; 2]; 3],
    /// The cells' side (m).
    pub step: f64,
}

/// The error of `field`, named by `name`.
pub(crate) fn refuse(name: &dyn Fn(Field) -> String, field: Field, message: String) -> Error {
    Error::Workspace {
        field: name(field),
        message,
    }
}

/// Checks a conditioning threshold: a number from 0 (no check) to 1.
pub(crate) fn check_threshold(v: f64, name: &dyn Fn(Field) -> String) -> Result<()> {
    if v.is_finite() && (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(refuse(
            name,
            Field::MinInverseCondition,
            format!("must be a number from 0 (no check) to 1, got {v}"),
        ))
    }
}

impl WorkspaceGrid {
    /// Checks the grid before any work, each refusal naming its field as `name` gives it:
    /// finite orientation; `step` finite and > 0; each side of the box finite, `lo < hi`
    /// and a whole number of steps; at most [`MAX_POINTS`] points. Returns the number of
    /// cells along X, Y and Z.
    pub fn check(&self, name: &dyn Fn(Field) -> String) -> Result<[usize; 3]> {
        if let Some(k) = self.orientation.iter().position(|a| !a.is_finite()) {
            return Err(refuse(
                name,
                Field::Orientation,
                format!("angle {} is not finite", k + 1),
            ));
        }
        let step = self.step;
        if !(step.is_finite() && step > 0.0) {
            return Err(refuse(
                name,
                Field::Step,
                format!("must be a finite length > 0 m, got {step}"),
            ));
        }
        let mut counts = [0usize; 3];
        let mut total = 1u64;
        for (c, &[lo, hi]) in self.bounds.iter().enumerate() {
            let axis = ["X", "Y", "Z"][c];
            if !(lo.is_finite() && hi.is_finite()) {
                return Err(refuse(
                    name,
                    Field::Box,
                    format!("{axis}0 and {axis}1 must be finite, got {lo}, {hi}"),
                ));
            }
            if lo >= hi {
                return Err(refuse(
                    name,
                    Field::Box,
                    format!("{axis}0 < {axis}1 needed, got {lo} ≥ {hi} (an empty box)"),
                ));
            }
            let cells = (hi - lo) / step;
            if cells.is_nan() || cells > MAX_POINTS as f64 {
                return Err(refuse(
                    name,
                    Field::Step,
                    format!(
                        "{} cells along {axis} ({} m / {step} m), more than the {MAX_POINTS} points a grid may have; use a larger step",
                        cells.round(),
                        hi - lo
                    ),
                ));
            }
            let n = cells.round();
            if n < 1.0 || (cells - n).abs() > WHOLE_STEPS {
                return Err(refuse(
                    name,
                    Field::Box,
                    format!(
                        "{axis}1 − {axis}0 = {} m is not a whole number of steps of {step} m ({cells} steps)",
                        hi - lo
                    ),
                ));
            }
            counts[c] = n as usize;
            total = total.saturating_mul(n as u64);
        }
        if total > MAX_POINTS {
            return Err(refuse(
                name,
                Field::Step,
                format!(
                    "the grid has {total} points ({} × {} × {}), more than {MAX_POINTS}; use a larger step or a smaller box",
                    counts[0], counts[1], counts[2]
                ),
            ));
        }
        Ok(counts)
    }

    /// The side of a cell cubed (m³), as the decimal it is (`1e-6` for 1 cm, not
    /// `1.0000000000000002e-6`; [`crate::points::snapped`]).
    pub fn cell_volume(&self) -> f64 {
        crate::points::snapped(self.step * self.step * self.step)
    }

    /// The centre of cell `i` along axis `c` (m): point `2i + 1` of the side's `2n + 1`
    /// evenly spaced points ([`crate::points::linear`]), so that a box and step written as
    /// decimals give the centres as decimals (`-0.495`, not `-0.49500000000000005`).
    #[inline]
    pub fn centre(&self, c: usize, i: usize) -> f64 {
        let [lo, hi] = self.bounds[c];
        // A checked grid's sides are whole numbers of steps.
        let n = ((hi - lo) / self.step).round() as u64;
        crate::points::linear(lo, hi, 2 * i as u64 + 1, 2 * n + 1)
    }

    /// The box that holds every position P can reach at `orientation` (rad, in
    /// `convention`) on the robot `params`, its sides moved out to the nearest multiples
    /// of `step` (m), or `None` when no position is reachable by every leg at once.
    ///
    /// The rule: with `s_i = R·(c_i − p)`, P reaches leg `i` only where `C_i = P + s_i`
    /// lies within `ρ_i` of the guide's line, at a distance `t` along `u_i` from `B_i` in
    /// `[q_min,i − ρ_i, q_max,i]` (branch +1: the slider above the joint, `(A_i − C_i)·u_i
    /// > 0`) or `[q_min,i, q_max,i + ρ_i]` (branch −1). Along axis `k` that set spans
    /// `B_i,k + t·u_i,k ± ρ_i·√(1 − u_i,k²)`; the box is the intersection over the legs of
    /// those spans moved by `−s_i`, so it is a bound, never a cut, of the workspace.
    pub fn default_bounds(
        params: &Params,
        convention: Convention,
        orientation: [f64; 3],
        step: f64,
    ) -> Option<[[f64; 2]; 3]> {
        let r = rotation(convention, orientation);
        let tool = Vector3::from(params.tool);
        let mut bounds = [[f64::NEG_INFINITY, f64::INFINITY]; 3];
        for i in 0..LEGS {
            let s = r * (Vector3::from(params.joint[i]) - tool);
            let rho = params.rod[i];
            let [q0, q1] = params.stroke[i];
            let (t0, t1) = if params.branch[i] > 0.0 {
                (q0 - rho, q1)
            } else {
                (q0, q1 + rho)
            };
            for (k, b) in bounds.iter_mut().enumerate() {
                let u = params.guide[i][k];
                let across = rho * (1.0 - u * u).max(0.0).sqrt();
                let (a, c) = (t0 * u, t1 * u);
                let base = params.base[i][k] - s[k];
                b[0] = b[0].max(base + a.min(c) - across);
                b[1] = b[1].min(base + a.max(c) + across);
            }
        }
        if bounds
            .iter()
            .any(|[lo, hi]| lo.partial_cmp(hi) != Some(core::cmp::Ordering::Less))
        {
            return None;
        }
        let out = |k: f64| crate::points::snapped(k * step);
        Some(bounds.map(|[lo, hi]| [out((lo / step).floor()), out((hi / step).ceil())]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flag(f: Field) -> String {
        f.flag().to_owned()
    }

    fn grid(bounds: [[f64; 2]; 3], step: f64) -> WorkspaceGrid {
        WorkspaceGrid {
            orientation: [0.0; 3],
            bounds,
            step,
        }
    }

    #[test]
    fn counts_and_centres() {
        let g = grid([[-0.1, 0.1], [0.0, 0.3], [0.2, 0.25]], 0.01);
        assert_eq!(g.check(&flag).unwrap(), [20, 30, 5]);
        assert!((g.centre(0, 0) + 0.095).abs() < 1e-15);
        assert!((g.centre(2, 4) - 0.245).abs() < 1e-15);
    }

    #[test]
    fn refusals_name_the_flag() {
        let cases = [
            (grid([[0.1, 0.1], [0.0, 1.0], [0.0, 1.0]], 0.1), "--box"),
            (grid([[0.2, 0.1], [0.0, 1.0], [0.0, 1.0]], 0.1), "--box"),
            (grid([[0.0, 0.15], [0.0, 1.0], [0.0, 1.0]], 0.1), "--box"),
            (
                grid([[0.0, f64::NAN], [0.0, 1.0], [0.0, 1.0]], 0.1),
                "--box",
            ),
            (grid([[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]], 0.0), "--step"),
            (grid([[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]], -1.0), "--step"),
            (
                grid([[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]], f64::INFINITY),
                "--step",
            ),
            (grid([[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]], 1e-3), "--step"),
            (grid([[0.0, 1e300], [0.0, 1.0], [0.0, 1.0]], 1e-3), "--step"),
        ];
        for (g, want) in cases {
            let e = g.check(&flag).unwrap_err().to_string();
            assert!(e.starts_with(want), "{e}");
        }
        let mut g = grid([[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]], 0.1);
        g.orientation[1] = f64::NAN;
        assert!(
            g.check(&flag)
                .unwrap_err()
                .to_string()
                .starts_with("--orientation")
        );
    }
}
