//! Static pose grids: a box of platform positions × ranges of orientations, held still,
//! with gravity and a given wrench at every pose. The paper's "conservative estimate" of
//! what the actuators must hold anywhere in a workspace, independent of a motion
//! (docs/studies.md, "Static pose grids").
//!
//! The grid's poses are in the `rpy` convention, `x = (X, Y, Z, α, β, γ)`, numbered in
//! grid order with the last coordinate (γ) varying fastest. At rest `ẋ = ẍ = 0`, so the
//! actuator forces are `τ = J⁻ᵀ(G − W)` (docs/model.md section 4) plus the drives'
//! friction at zero speed (none: the Coulomb term is zero at rest).

use nalgebra::Vector6;
use pgk_generated::Robot;

use crate::drive::Capacities;
use crate::error::{Error, Result};
use crate::motion::State;
use crate::simulate::evaluate;
use crate::sizing::{self, RunSizing};

/// The most poses one grid may have (the product of its steps).
pub const MAX_POSES: usize = 1_000_000;

/// A box of positions × ranges of orientations, and the wrench applied at every pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseGrid {
    /// Ranges `[lo, hi]` of X, Y, Z (m) and of α, β, γ (rad), each inclusive.
    pub ranges: [[f64; 2]; 6],
    /// Points per coordinate (≥ 1; a coordinate with one point sits at `lo`, and `lo`
    /// must then equal `hi`).
    pub steps: [usize; 6],
    /// The wrench `(F, N)` at P in OXYZ (N, N·m) the platform applies to its
    /// surroundings, as the cutting force of the motions (docs/model.md section 4).
    pub wrench: [f64; 6],
}

impl PoseGrid {
    /// How many poses the grid has.
    pub fn len(&self) -> usize {
        self.steps.iter().product()
    }

    /// Whether the grid has no pose (never, for a checked grid).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Pose `k` in grid order (the last coordinate fastest).
    pub fn pose(&self, mut k: usize) -> Vector6<f64> {
        let mut x = Vector6::zeros();
        for c in (0..6).rev() {
            let n = self.steps[c];
            let i = k % n;
            k /= n;
            let [lo, hi] = self.ranges[c];
            // Ends as given, round steps exact.
            x[c] = crate::points::linear(lo, hi, i as u64, n as u64);
        }
        x
    }

    /// What is wrong with the grid, if anything: `(key, message)`, the key a coordinate
    /// (`x`, …, `yaw_deg`) or `wrench`, `None` for the grid as a whole (too many poses).
    /// The number of poses is counted without overflow, before anything is made.
    pub fn check(&self) -> std::result::Result<(), (Option<&'static str>, String)> {
        const NAMES: [&str; 6] = ["x", "y", "z", "roll_deg", "pitch_deg", "yaw_deg"];
        for ((name, &[lo, hi]), &steps) in NAMES.iter().zip(&self.ranges).zip(&self.steps) {
            if !(lo.is_finite() && hi.is_finite()) || lo > hi {
                return Err((
                    Some(name),
                    "expected a finite range [lo, hi] with lo ≤ hi".into(),
                ));
            }
            if steps == 0 {
                return Err((Some(name), "needs at least 1 point".into()));
            }
            if steps == 1 && lo != hi {
                return Err((
                    Some(name),
                    "a range of two values needs at least 2 points in `steps`".into(),
                ));
            }
            if steps > 1 && lo == hi {
                return Err((
                    Some(name),
                    format!(
                        "a range with equal ends would give the same pose {steps} times; a fixed coordinate is the number itself"
                    ),
                ));
            }
        }
        if self.wrench.iter().any(|w| !w.is_finite()) {
            return Err((Some("wrench"), "must be six finite numbers".into()));
        }
        match self.steps.iter().try_fold(1usize, |a, &s| a.checked_mul(s)) {
            Some(n) if n <= MAX_POSES => Ok(()),
            Some(n) => Err((
                None,
                format!(
                    "{n} poses (the product of the steps), more than {MAX_POSES}; use fewer points"
                ),
            )),
            None => Err((
                None,
                format!(
                    "more than {MAX_POSES} poses (the product of the steps overflows); use fewer points"
                ),
            )),
        }
    }

    /// The sizing metrics of the grid on `robot` (`rpy`), or the first failing pose in
    /// grid order. The metrics' times are not times here: the peak's and the minimum
    /// index's times and the time over capacity are NaN, the RMS force is over the poses,
    /// the speeds, powers and work are zero (see [`sizing::of_static`]).
    ///
    /// The poses' clearances and joint angles are checked with `envelopes` (docs/model.md
    /// section 11): a grid where parts collide or a joint leaves its limit at some pose is
    /// an [`crate::Error::Geometry`] with the reason. The stiffness at each pose is that of
    /// `stiffness` under the grid's wrench (docs/model.md section 12): a grid whose
    /// deflection exceeds `max_deflection` (m) at some pose is an
    /// [`crate::Error::Deflection`].
    pub fn sizing(
        &self,
        robot: &Robot,
        capacities: &Capacities,
        envelopes: &crate::clearance::Envelopes,
        stiffness: &crate::stiffness::Stiffness,
        max_deflection: Option<f64>,
        label: &str,
    ) -> Result<RunSizing> {
        let mut samples = self.samples(robot, capacities, label)?;
        let (geometry, k) =
            crate::simulate::checks_of(robot, envelopes, stiffness, max_deflection, &mut samples)?;
        if let Some(reason) = geometry.reason() {
            return Err(crate::Error::Geometry(reason));
        }
        let sizing = sizing::of_static(&samples, robot.params()).with_geometry(&geometry);
        if let Some(reason) = k.reason() {
            return Err(crate::Error::Deflection(reason));
        }
        Ok(sizing.with_stiffness(&k))
    }

    /// The grid's poses evaluated on `robot` (`rpy`) in grid order (their times NaN), or
    /// the first failing pose: the samples [`PoseGrid::sizing`] measures.
    pub fn samples(
        &self,
        robot: &Robot,
        capacities: &Capacities,
        label: &str,
    ) -> Result<Vec<crate::simulate::Sample>> {
        let last = self.len() - 1;
        let wrench = Vector6::from(self.wrench);
        let mut samples = Vec::with_capacity(self.len());
        for k in 0..self.len() {
            let x = self.pose(k);
            let state = State {
                t: f64::NAN,
                s: [0.0; 3],
                x,
                xd: Vector6::zeros(),
                xdd: Vector6::zeros(),
                wrench,
            };
            let s = evaluate(robot, capacities, k, &state).map_err(|source| Error::Pose {
                label: label.to_owned(),
                index: k,
                last,
                x: Box::new(x.into()),
                source,
            })?;
            samples.push(s);
        }
        Ok(samples)
    }
}
