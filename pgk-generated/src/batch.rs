//! The checked API over slices of states (feature `batch`): every full group of [`LANES`]
//! states goes through one call of the batched generated functions ([`crate::rpy_lanes`],
//! [`crate::zxz_lanes`]), the remaining fewer than [`LANES`] through the scalar API.
//!
//! Each state gets the scalar API's checks, in its order, from the same functions of
//! `robot.rs` (finiteness of each input, reachability naming the leg, strokes, the
//! orientation singularity, the conditioning of `Jᵀ`, finiteness of each result), on its
//! own lane's outputs, and each lane's outputs are bit-identical to the scalar generated
//! function's on that state. So `out[k]` is exactly what the scalar call on `states[k]`
//! returns, value or error, and a failing state does not disturb the others (a NaN in one
//! lane stays in that lane). Nothing allocates.

use nalgebra::{Matrix6, Vector6};
use pgk_params::Convention;

use crate::lanes::{LANES, Lane};
use crate::robot::{Forces, arr};
use crate::{Error, Robot};

/// Calls the batched generated function `$f` of the robot's convention.
macro_rules! lanes {
    ($self:ident, $f:ident($($arg:expr),* $(,)?)) => {
        match $self.convention() {
            Convention::Rpy => crate::rpy_lanes::$f($($arg),*),
            Convention::Zxz => crate::zxz_lanes::$f($($arg),*),
        }
    };
}

/// A state for the dynamics: pose, its rates and accelerations, and the external wrench.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DynamicState {
    /// Pose `x = (X_p, Y_p, Z_p, a1, a2, a3)` (m, rad) in the robot's convention.
    pub x: Vector6<f64>,
    /// `ẋ` (m/s, rad/s; angle rates).
    pub xd: Vector6<f64>,
    /// `ẍ` (m/s², rad/s²).
    pub xdd: Vector6<f64>,
    /// Wrench `(F, N)` at P in OXYZ (N, N·m).
    pub wrench: Vector6<f64>,
}

/// What a simulation needs at one state ([`Robot::evaluation`]): the actuators'
/// positions, velocities and accelerations, and the forces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation {
    /// Actuator positions `q` (m).
    pub q: Vector6<f64>,
    /// Actuator velocities `q̇` (m/s).
    pub qd: Vector6<f64>,
    /// Actuator accelerations `q̈` (m/s²).
    pub qdd: Vector6<f64>,
    /// Actuator forces, rod forces and twist Jacobian ([`Robot::forces`]).
    pub forces: Forces,
}

/// `D` lane values, each zero.
fn zeros<const D: usize>() -> [Lane; D] {
    [Lane::splat(0.0); D]
}

/// Lane `k` of each of `v`: one state's output.
fn lane<const D: usize>(v: &[Lane; D], k: usize) -> [f64; D] {
    core::array::from_fn(|i| v[i].0[k])
}

/// The vectors `f(state)` of a group of [`LANES`] states, one state per lane.
fn gather<S>(group: &[S], f: impl Fn(&S) -> &Vector6<f64>) -> [Lane; 6] {
    let mut out = zeros();
    for (k, s) in group.iter().enumerate() {
        let v = f(s);
        for (i, o) in out.iter_mut().enumerate() {
            o.0[k] = v[i];
        }
    }
    out
}

/// Runs `group` on every full group of [`LANES`] states (with their [`LANES`] outputs)
/// and `one` on each remaining state.
///
/// # Panics
/// If `states` and `out` differ in length (as `copy_from_slice` does).
fn batched<S, T>(
    states: &[S],
    out: &mut [Result<T, Error>],
    mut group: impl FnMut(&[S], &mut [Result<T, Error>]),
    mut one: impl FnMut(&S) -> Result<T, Error>,
) {
    assert_eq!(
        states.len(),
        out.len(),
        "a batched call needs one output per state"
    );
    let mut s = states.chunks_exact(LANES);
    let mut o = out.chunks_exact_mut(LANES);
    for (s, o) in (&mut s).zip(&mut o) {
        group(s, o);
    }
    for (s, o) in s.remainder().iter().zip(o.into_remainder()) {
        *o = one(s);
    }
}

/// The inputs of a dynamic state, checked for finiteness in the scalar API's order.
fn inputs(s: &DynamicState) -> Result<[f64; 6], Error> {
    let x = arr("x", &s.x)?;
    arr("xd", &s.xd)?;
    arr("xdd", &s.xdd)?;
    arr("wrench", &s.wrench)?;
    Ok(x)
}

/// The outputs of the batched `inverse_dynamics` of one group.
struct DynamicsLanes {
    q: [Lane; 6],
    j: [Lane; 36],
    w: [Lane; 6],
    fs: [Lane; 6],
    reach: [Lane; 6],
}

impl DynamicsLanes {
    /// Lane `k`'s terms `(q, J, W − W_ext, f_s)` and reach margins.
    fn at(&self, k: usize) -> (crate::robot::Terms, [f64; 6]) {
        (
            (
                lane(&self.q, k),
                lane(&self.j, k),
                lane(&self.w, k),
                lane(&self.fs, k),
            ),
            lane(&self.reach, k),
        )
    }
}

/// The batched kinematics of a group: `(q, reach)`, `(q̇, reach)`, `(q̈, reach)`.
type KinematicsLanes = [([Lane; 6], [Lane; 6]); 3];

impl Robot {
    /// [`Robot::actuator_positions`] of every pose of `x`, into `out` (one result per
    /// pose, equal to the scalar call's).
    ///
    /// # Panics
    /// If `x` and `out` differ in length.
    pub fn actuator_positions_batch(
        &self,
        x: &[Vector6<f64>],
        out: &mut [Result<Vector6<f64>, Error>],
    ) {
        batched(
            x,
            out,
            |s, o| {
                let (mut q, mut reach) = (zeros(), zeros());
                lanes!(
                    self,
                    actuator_positions(self.params(), &gather(s, |v| v), &mut q, &mut reach)
                );
                for (k, (x, o)) in s.iter().zip(o).enumerate() {
                    *o =
                        arr("x", x).and_then(|_| self.positions_from(lane(&q, k), lane(&reach, k)));
                }
            },
            |x| self.actuator_positions(x),
        );
    }

    /// [`Robot::mass_matrix`] of every pose of `x`, into `out` (one result per pose, equal
    /// to the scalar call's).
    ///
    /// # Panics
    /// If `x` and `out` differ in length.
    pub fn mass_matrix_batch(&self, x: &[Vector6<f64>], out: &mut [Result<Matrix6<f64>, Error>]) {
        batched(
            x,
            out,
            |s, o| {
                let (mut m, mut reach) = (zeros(), zeros());
                lanes!(
                    self,
                    mass_matrix(self.params(), &gather(s, |v| v), &mut m, &mut reach)
                );
                for (k, (x, o)) in s.iter().zip(o).enumerate() {
                    *o = arr("x", x).and_then(|_| self.matrix_from(lane(&m, k), lane(&reach, k)));
                }
            },
            |x| self.mass_matrix(x),
        );
    }

    /// [`Robot::generalized_forces`] of every state of `states`, into `out` (one result
    /// per state, equal to the scalar call's).
    ///
    /// # Panics
    /// If `states` and `out` differ in length.
    pub fn generalized_forces_batch(
        &self,
        states: &[DynamicState],
        out: &mut [Result<Vector6<f64>, Error>],
    ) {
        batched(
            states,
            out,
            |s, o| {
                let (mut gf, mut reach) = (zeros(), zeros());
                lanes!(
                    self,
                    generalized_forces(
                        self.params(),
                        &gather(s, |s| &s.x),
                        &gather(s, |s| &s.xd),
                        &gather(s, |s| &s.xdd),
                        &gather(s, |s| &s.wrench),
                        &mut gf,
                        &mut reach
                    )
                );
                for (k, (st, o)) in s.iter().zip(o).enumerate() {
                    *o = inputs(st).and_then(|_| self.vector_from(lane(&gf, k), lane(&reach, k)));
                }
            },
            |s| self.generalized_forces(&s.x, &s.xd, &s.xdd, &s.wrench),
        );
    }

    /// [`Robot::actuator_forces`] of every state of `states`, into `out` (one result per
    /// state, equal to the scalar call's). The generated terms are batched; the solve of
    /// `Jᵀ` and its condition check run per state.
    ///
    /// # Panics
    /// If `states` and `out` differ in length.
    pub fn actuator_forces_batch(
        &self,
        states: &[DynamicState],
        out: &mut [Result<Vector6<f64>, Error>],
    ) {
        batched(
            states,
            out,
            |s, o| {
                let d = self.dynamics_lanes(s);
                for (k, (st, o)) in s.iter().zip(o).enumerate() {
                    *o = self.forces_at(st, &d, k).map(|f| f.actuator);
                }
            },
            |s| self.actuator_forces(&s.x, &s.xd, &s.xdd, &s.wrench),
        );
    }

    /// [`Robot::forces`] (actuator forces, rod forces, twist Jacobian) of every state of
    /// `states`, into `out` (one result per state, equal to the scalar call's).
    ///
    /// # Panics
    /// If `states` and `out` differ in length.
    pub fn forces_batch(&self, states: &[DynamicState], out: &mut [Result<Forces, Error>]) {
        batched(
            states,
            out,
            |s, o| {
                let d = self.dynamics_lanes(s);
                for (k, (st, o)) in s.iter().zip(o).enumerate() {
                    *o = self.forces_at(st, &d, k);
                }
            },
            |s| self.forces(&s.x, &s.xd, &s.xdd, &s.wrench),
        );
    }

    /// What a simulation needs at one state: [`Robot::actuator_positions`],
    /// [`Robot::actuator_velocities`], [`Robot::actuator_accelerations`] and
    /// [`Robot::forces`], in that order; the first error is returned.
    pub fn evaluation(&self, s: &DynamicState) -> Result<Evaluation, Error> {
        Ok(Evaluation {
            q: self.actuator_positions(&s.x)?,
            qd: self.actuator_velocities(&s.x, &s.xd)?,
            qdd: self.actuator_accelerations(&s.x, &s.xd, &s.xdd)?,
            forces: self.forces(&s.x, &s.xd, &s.xdd, &s.wrench)?,
        })
    }

    /// [`Robot::evaluation`] of every state of `states`, into `out` (one result per state,
    /// equal to the scalar call's): what `pgk_sim::simulate` computes at every sample,
    /// four batched generated calls per group of [`LANES`] states.
    ///
    /// # Panics
    /// If `states` and `out` differ in length.
    pub fn evaluation_batch(&self, states: &[DynamicState], out: &mut [Result<Evaluation, Error>]) {
        batched(
            states,
            out,
            |s, o| {
                let kin = self.kinematics_lanes(s);
                let d = self.dynamics_lanes(s);
                for (k, (st, o)) in s.iter().zip(o).enumerate() {
                    *o = self.evaluation_at(st, &kin, &d, k);
                }
            },
            |s| self.evaluation(s),
        );
    }

    /// The batched generated `inverse_dynamics` of a group of [`LANES`] states.
    fn dynamics_lanes(&self, s: &[DynamicState]) -> DynamicsLanes {
        let mut d = DynamicsLanes {
            q: zeros(),
            j: zeros(),
            w: zeros(),
            fs: zeros(),
            reach: zeros(),
        };
        lanes!(
            self,
            inverse_dynamics(
                self.params(),
                &gather(s, |s| &s.x),
                &gather(s, |s| &s.xd),
                &gather(s, |s| &s.xdd),
                &gather(s, |s| &s.wrench),
                &mut d.q,
                &mut d.j,
                &mut d.w,
                &mut d.fs,
                &mut d.reach
            )
        );
        d
    }

    /// The batched generated actuator positions, velocities and accelerations of a group
    /// of [`LANES`] states, each with its reach margins.
    fn kinematics_lanes(&self, s: &[DynamicState]) -> KinematicsLanes {
        let (x, xd, xdd) = (
            gather(s, |s| &s.x),
            gather(s, |s| &s.xd),
            gather(s, |s| &s.xdd),
        );
        let mut kin: KinematicsLanes = [(zeros(), zeros()); 3];
        let [(q, rq), (qd, rqd), (qdd, rqdd)] = &mut kin;
        lanes!(self, actuator_positions(self.params(), &x, q, rq));
        lanes!(self, actuator_velocities(self.params(), &x, &xd, qd, rqd));
        lanes!(
            self,
            actuator_accelerations(self.params(), &x, &xd, &xdd, qdd, rqdd)
        );
        kin
    }

    /// [`Robot::forces`] of lane `k`'s state `s` from the batched terms: the checks of
    /// the scalar call in its order.
    fn forces_at(&self, s: &DynamicState, d: &DynamicsLanes, k: usize) -> Result<Forces, Error> {
        let x = inputs(s)?;
        self.check_orientation(&x)?;
        let (terms, reach) = d.at(k);
        self.forces_from(&self.twist_forces_from(terms, reach)?)
    }

    /// [`Robot::evaluation`] of lane `k`'s state `s` from the batched outputs: the checks
    /// of the four scalar calls in their order (each call checks its own inputs first).
    fn evaluation_at(
        &self,
        s: &DynamicState,
        kin: &KinematicsLanes,
        d: &DynamicsLanes,
        k: usize,
    ) -> Result<Evaluation, Error> {
        let [(q, rq), (qd, rqd), (qdd, rqdd)] = kin;
        arr("x", &s.x)?;
        let q = self.positions_from(lane(q, k), lane(rq, k))?;
        arr("xd", &s.xd)?;
        let qd = self.vector_from(lane(qd, k), lane(rqd, k))?;
        arr("xdd", &s.xdd)?;
        let qdd = self.vector_from(lane(qdd, k), lane(rqdd, k))?;
        let forces = self.forces_at(s, d, k)?;
        Ok(Evaluation { q, qd, qdd, forces })
    }
}
