//! The constant-orientation workspace (docs/model.md section 13): the positions of P, on a
//! grid of cell centres, where the robot can hold its platform at one orientation with
//! every leg in reach and stroke, every joint within its limit, no parts overlapping and,
//! optionally, the rods' Jacobian conditioned at least as well as a threshold.
//!
//! **Key design decision:** the grid is scanned in fixed chunks of [`CHUNK`] points in
//! grid order, a group of chunks at a time in parallel (rayon), and each chunk's points
//! are handed on in order before the next group starts. A point's result depends on
//! nothing but the point and its chunk (its inverse kinematics batched over the lanes,
//! the conditioning's Jacobi sweeps warm-started from the chunk's previous point and
//! started cold at each chunk), so the output is the same bytes for any number of
//! threads, and memory is bounded by one group whatever the grid.
//!
//! - [`WorkspaceGrid`]: the box, the step, the orientation; checked before any work, and
//!   the default box from the robot's reach ([`WorkspaceGrid::default_bounds`]).
//! - [`Workspace`]: a robot and a grid ready to scan; [`Workspace::scan`] streams the
//!   [`Point`]s and returns the [`Summary`].
//! - [`Reason`]: the first failing check of a point outside.

mod check;
mod grid;
mod summary;
mod task;

use pgk_generated::Robot;
use pgk_params::Convention;

use crate::clearance::{Envelopes, Home, PoseGeometry, guide_guide};
use crate::error::{Error, Result};
use crate::stiffness::Stiffness;

pub use check::{Point, Reason};
pub use grid::{DEFAULT_STEP, Field, MAX_POINTS, WHOLE_STEPS, WorkspaceGrid};
pub use summary::{Ball, ReasonCounts, Summary};
pub use task::WorkspaceTask;

use check::Checker;
use summary::Tally;

/// Points per chunk: what one thread evaluates at a time.
pub const CHUNK: usize = 4096;

/// Chunks evaluated side by side before their points are handed on: the bound on the
/// points held in memory is `CHUNK × GROUP`.
pub const GROUP: usize = 32;

/// A robot and a checked grid, ready to scan.
#[derive(Clone, Debug)]
pub struct Workspace {
    grid: WorkspaceGrid,
    counts: [usize; 3],
    /// The cells' centres along X, Y and Z ([`WorkspaceGrid::centre`]), computed once.
    centres: [Vec<f64>; 3],
    checker: Checker,
    guide_guide_m: f64,
}

impl Workspace {
    /// The workspace of the robot `params` (angles of the grid in `convention`; the
    /// joints mounted at `envelopes.home`, whose angles are `rpy` as in a robot file) on
    /// `grid`, a point conditioned at least `min_inverse_condition` (0: no conditioning
    /// check). Every input is checked before any work, each refusal naming its field as
    /// `name` gives it (a flag, a study key); a home pose out of reach is the robot's
    /// error (`joints.home`).
    pub fn new(
        params: &pgk_params::Params,
        convention: Convention,
        envelopes: &Envelopes,
        stiffness: &Stiffness,
        grid: &WorkspaceGrid,
        min_inverse_condition: f64,
        name: &dyn Fn(Field) -> String,
    ) -> Result<Workspace> {
        let counts = grid.check(name)?;
        grid::check_threshold(min_inverse_condition, name)?;
        envelopes.validate()?;
        let robot = Robot::new(*params, convention).map_err(|e| Error::model("the robot", e))?;
        // The home pose's angles are the robot file's, roll, pitch and yaw.
        let rpy = Robot::new(*params, Convention::Rpy).map_err(|e| Error::model("the robot", e))?;
        let home = Home::new(&rpy, envelopes)?;
        let checker = Checker::new(
            &robot,
            envelopes,
            home,
            stiffness,
            grid.orientation,
            min_inverse_condition,
        );
        let centres = core::array::from_fn(|c| (0..counts[c]).map(|i| grid.centre(c, i)).collect());
        Ok(Workspace {
            grid: *grid,
            counts,
            centres,
            checker,
            guide_guide_m: guide_guide(params, envelopes).value_m,
        })
    }

    /// The grid.
    pub fn grid(&self) -> &WorkspaceGrid {
        &self.grid
    }

    /// Cells along X, Y and Z.
    pub fn counts(&self) -> [usize; 3] {
        self.counts
    }

    /// How many points the grid has.
    pub fn len(&self) -> u64 {
        self.counts.iter().map(|&n| n as u64).product()
    }

    /// Whether the grid has no point (never, for a checked grid).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The position of point `k` in grid order (X fastest, then Y, then Z; m).
    pub fn position(&self, k: u64) -> [f64; 3] {
        let [nx, ny, _] = self.counts.map(|n| n as u64);
        let (i, j, l) = (k % nx, (k / nx) % ny, k / (nx * ny));
        [
            self.centres[0][i as usize],
            self.centres[1][j as usize],
            self.centres[2][l as usize],
        ]
    }

    /// The points `range` of the grid, in order, checked: each the same as in
    /// [`Workspace::scan`] (evaluated from the start of its chunk).
    pub fn points(&self, range: std::ops::Range<u64>) -> Vec<Point> {
        let chunk = CHUNK as u64;
        let mut out = Vec::with_capacity((range.end - range.start) as usize);
        let mut start = range.start - range.start % chunk;
        while start < range.end {
            let end = (start + chunk).min(range.end);
            let points = self.chunk(start..end);
            let skip = range.start.saturating_sub(start) as usize;
            out.extend_from_slice(&points[skip..]);
            start = end;
        }
        out
    }

    /// The points `range`, within one chunk and starting at its beginning.
    fn chunk(&self, range: std::ops::Range<u64>) -> Vec<Point> {
        let positions: Vec<[f64; 3]> = range.map(|k| self.position(k)).collect();
        let o = self.grid.orientation;
        let poses: Vec<nalgebra::Vector6<f64>> =
            positions.iter().map(|&p| self.checker.pose(p, o)).collect();
        let mut ik = vec![Err(pgk_generated::Error::NonFiniteResult); poses.len()];
        self.checker.robot.actuator_positions_batch(&poses, &mut ik);
        let mut jacobi = crate::conditioning::Conditioning::new();
        positions
            .iter()
            .zip(&ik)
            .map(|(&p, q)| self.checker.point(p, q, &mut jacobi))
            .collect()
    }

    /// Layer `k` of Z (`k < n_z`), every point of it in grid order.
    pub fn layer(&self, k: usize) -> Vec<Point> {
        let per = (self.counts[0] * self.counts[1]) as u64;
        let k = k as u64;
        self.points(k * per..(k + 1) * per)
    }

    /// The geometry of the legs at `position` (m), where the legs reach it and stay in
    /// their strokes.
    pub fn geometry(&self, position: [f64; 3]) -> Option<PoseGeometry> {
        let x = self.checker.pose(position, self.grid.orientation);
        PoseGeometry::at(&self.checker.robot, &x.into()).ok()
    }

    /// Scans every point in grid order, handing each chunk's points to `each` in order
    /// (stopping at its first error), and `progress` the number of points done after each
    /// group; returns the totals.
    pub fn scan<E>(
        &self,
        mut each: impl FnMut(u64, &[Point]) -> std::result::Result<(), E>,
        mut progress: impl FnMut(u64),
    ) -> std::result::Result<Summary, E> {
        use rayon::prelude::*;
        let n = self.len();
        let chunk = CHUNK as u64;
        let chunks = n.div_ceil(chunk);
        let mut tally = Tally::new(&self.grid, self.counts);
        let mut start = 0;
        while start < chunks {
            let end = (start + GROUP as u64).min(chunks);
            let group: Vec<Vec<Point>> = (start..end)
                .into_par_iter()
                .map(|c| self.chunk(c * chunk..((c + 1) * chunk).min(n)))
                .collect();
            for (c, points) in (start..end).zip(&group) {
                let first = c * chunk;
                for (k, p) in (first..).zip(points) {
                    tally.add(k, p);
                }
                each(first, points)?;
            }
            progress((end * chunk).min(n));
            start = end;
        }
        Ok(tally.finish(self.guide_guide_m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector6;

    fn default_workspace(step: f64, orientation: [f64; 3]) -> Workspace {
        let d = crate::robot_file::RobotDescription::default_robot();
        let p = d.design.params();
        let bounds = WorkspaceGrid::default_bounds(&p, Convention::Rpy, orientation, step)
            .expect("reachable");
        let grid = WorkspaceGrid {
            orientation,
            bounds,
            step,
        };
        let flag = |f: Field| f.flag().to_owned();
        Workspace::new(
            &p,
            Convention::Rpy,
            &d.envelopes,
            &d.stiffness,
            &grid,
            0.0,
            &flag,
        )
        .expect("valid")
    }

    #[test]
    fn twist_jacobian_is_the_robots() {
        let w = default_workspace(0.05, [0.1, -0.05, 0.2]);
        let mut checked = 0;
        for k in (0..w.len()).step_by(37) {
            let p = w.position(k);
            let Some(g) = w.geometry(p) else { continue };
            let x = w.checker.pose(p, w.grid.orientation);
            let want = w.checker.robot.twist_jacobian(&x).expect("reachable");
            let got = w.checker.twist_jacobian(&g);
            let scale = want.abs().max().max(1.0);
            assert!(
                (got - want).abs().max() <= 1e-9 * scale,
                "{k}: {got} {want}"
            );
            checked += 1;
        }
        assert!(checked > 10, "{checked}");
    }

    #[test]
    fn min_translational_stiffness_is_the_stiffness_modules() {
        let w = default_workspace(0.04, [0.05, 0.1, -0.2]);
        let d = crate::robot_file::RobotDescription::default_robot();
        let mut checked = 0;
        for k in (0..w.len()).step_by(11) {
            let p = w.position(k);
            let Some(g) = w.geometry(p) else { continue };
            let p = nalgebra::Vector3::from(p);
            let want = crate::stiffness::PoseStiffness::new(
                w.checker.robot.params(),
                &d.envelopes.rod_diameter,
                &d.stiffness,
                &g,
                &p,
            )
            .min_translational();
            let got = w.checker.min_translational(&g, &p);
            assert!((got - want).abs() <= 1e-9 * want, "{k}: {got} {want}");
            checked += 1;
        }
        assert!(checked > 100, "{checked}");
    }

    #[test]
    fn the_default_box_holds_every_reachable_point() {
        // Points just outside the default box, on a grid around it: none reachable.
        let w = default_workspace(0.02, [0.0; 3]);
        let b = w.grid().bounds;
        let robot = w.checker.robot;
        let mut rng = pgk_testkit::Rng::new(3);
        for _ in 0..2000 {
            let mut p = [0.0; 3];
            let side = (rng.range(0.0, 6.0) as usize).min(5);
            for (c, v) in p.iter_mut().enumerate() {
                let [lo, hi] = b[c];
                *v = rng.range(lo - 0.3, hi + 0.3);
            }
            let (c, up) = (side / 2, side % 2 == 1);
            p[c] = if up {
                b[c][1] + rng.range(0.0, 0.3)
            } else {
                b[c][0] - rng.range(0.0, 0.3)
            };
            let x = Vector6::new(p[0], p[1], p[2], 0.0, 0.0, 0.0);
            assert!(robot.actuator_positions(&x).is_err(), "{p:?}");
        }
        let s = w.scan(|_, _| Ok::<(), ()>(()), |_| {}).expect("scan");
        assert!(s.inside > 0 && s.inside < s.points, "{s:?}");
    }
}
