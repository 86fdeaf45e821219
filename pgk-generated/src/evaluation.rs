//! What a simulation evaluates at every state, from one generated call
//! (`simulation_terms`): the actuators' positions, velocities and accelerations and the
//! forces, with the checks of the four scalar calls it replaces, in their order.

use nalgebra::Vector6;

use crate::robot::{Forces, arr, generated};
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

impl Robot {
    /// What a simulation needs at one state: what [`Robot::actuator_positions`],
    /// [`Robot::actuator_velocities`], [`Robot::actuator_accelerations`] and
    /// [`Robot::forces`] give, in that order, value or first error, to the bit (the
    /// generated `simulation_terms` computes the same outputs as the four generated
    /// functions, sharing their inverse kinematics: 1,013 operations against 2,465 for
    /// `rpy`; `tests/evaluation.rs` compares the bits).
    pub fn evaluation(&self, s: &DynamicState) -> Result<Evaluation, Error> {
        let x = arr("x", &s.x)?;
        // The other inputs are checked where the scalar calls check them; until then a
        // non-finite one only makes the outputs that depend on it non-finite.
        let (xd, xdd, w) = (s.xd.into(), s.xdd.into(), s.wrench.into());
        let (mut q, mut qd, mut qdd, mut j, mut pw, mut fs, mut reach) = (
            [0.0; 6], [0.0; 6], [0.0; 6], [0.0; 36], [0.0; 6], [0.0; 6], [0.0; 6],
        );
        generated!(
            self,
            simulation_terms(
                self.params(),
                &x,
                &xd,
                &xdd,
                &w,
                &mut q,
                &mut qd,
                &mut qdd,
                &mut j,
                &mut pw,
                &mut fs,
                &mut reach
            )
        );
        let q_checked = self.positions_from(q, reach)?;
        arr("xd", &s.xd)?;
        let qd = self.vector_from(qd, reach)?;
        arr("xdd", &s.xdd)?;
        let qdd = self.vector_from(qdd, reach)?;
        arr("wrench", &s.wrench)?;
        self.check_orientation(&x)?;
        let twist = self.twist_forces_from(&(q, j, pw, fs), reach)?;
        Ok(Evaluation {
            q: q_checked,
            qd,
            qdd,
            forces: self.forces_from(&twist)?,
        })
    }
}
