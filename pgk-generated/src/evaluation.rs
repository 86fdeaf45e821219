//! What a simulation evaluates at every state, from one generated call
//! (`simulation_terms`): the actuators' positions, velocities and accelerations and the
//! forces, with the checks of the four scalar calls it replaces, in their order; and the
//! platform's rotation and joints that the same pass computes, for the geometry checks.

use nalgebra::{Matrix3, Vector3, Vector6};

use crate::robot::{Forces, TwistForces, arr};
use crate::{Error, Robot};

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
/// positions, velocities and accelerations, the forces, and the platform's rotation and
/// joints (what the clearances and joint angles of docs/model.md section 11 need).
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
    /// The platform's rotation `R` (oxyz → OXYZ) at the pose, as the generated code
    /// computes it.
    pub rotation: Matrix3<f64>,
    /// The platform joints relative to P, `s_i = C_i − P = R(c_i − p)` in OXYZ (m), leg
    /// `i` at index `i − 1`, as the generated code computes them.
    pub joints: [Vector3<f64>; 6],
}

/// The rotation and platform joints of [`Evaluation`] from the generated `r` (row-major)
/// and `s` (leg by leg).
#[inline(always)]
pub(crate) fn legs_from(r: &[f64; 9], s: &[f64; 18]) -> (Matrix3<f64>, [Vector3<f64>; 6]) {
    (
        Matrix3::new(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]),
        core::array::from_fn(|i| Vector3::new(s[3 * i], s[3 * i + 1], s[3 * i + 2])),
    )
}

impl Robot {
    /// What a simulation needs at one state: what [`Robot::actuator_positions`],
    /// [`Robot::actuator_velocities`], [`Robot::actuator_accelerations`] and
    /// [`Robot::forces`] give, in that order: the same first error, or the same values to
    /// rounding. The generated `simulation_terms` computes the outputs of the four
    /// generated functions in one pass, sharing their inverse kinematics (1,013 operations
    /// against 2,465 for `rpy`), and rounds some shared terms differently, so the values
    /// are not bit-identical to the four calls' (`tests/batch.rs` compares them to
    /// `1e-13`). It also gives the rotation `R` and the platform joints `R(c_i − p)` it
    /// computes on the way ([`Evaluation::rotation`], [`Evaluation::joints`]).
    pub fn evaluation(&self, s: &DynamicState) -> Result<Evaluation, Error> {
        let x = arr("x", &s.x)?;
        // The other inputs are checked where the scalar calls check them; until then a
        // non-finite one only makes the outputs that depend on it non-finite.
        let (xd, xdd, w) = (s.xd.into(), s.xdd.into(), s.wrench.into());
        let t = self.simulation_terms_at(&x, &xd, &xdd, &w);
        let legs = legs_from(&t.r, &t.sj);
        self.evaluation_checked(s, [t.q, t.qd, t.qdd], t.reach, legs, || {
            arr("wrench", &s.wrench)?;
            self.check_orientation(&x)?;
            self.twist_forces_from(&(t.q, t.j, t.pw, t.fs), t.reach)
        })
    }

    /// [`Robot::evaluation`] from the generated `q`, `q̇`, `q̈`, reach margins, rotation and
    /// platform joints of state `s` (per call or one lane of a batched call): the checks of
    /// the four scalar calls it stands for, in their order, `twist` checking the rest and
    /// solving for the forces when they come.
    #[inline(always)]
    pub(crate) fn evaluation_checked(
        &self,
        s: &DynamicState,
        [q, qd, qdd]: [[f64; 6]; 3],
        reach: [f64; 6],
        (rotation, joints): (Matrix3<f64>, [Vector3<f64>; 6]),
        twist: impl FnOnce() -> Result<TwistForces, Error>,
    ) -> Result<Evaluation, Error> {
        arr("x", &s.x)?;
        let q = self.positions_from(q, reach)?;
        arr("xd", &s.xd)?;
        let qd = self.vector_from(qd, reach)?;
        arr("xdd", &s.xdd)?;
        let qdd = self.vector_from(qdd, reach)?;
        let forces = self.forces_from(&twist()?)?;
        Ok(Evaluation {
            q,
            qd,
            qdd,
            forces,
            rotation,
            joints,
        })
    }
}
