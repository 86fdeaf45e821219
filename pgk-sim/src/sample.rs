//! One sample of a run: the state and what the model gives at it.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::motion::State;

/// One sample of a run. Vectors over actuators are legs 1–6 at indices 0–5.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// 0-based sample index.
    pub index: usize,
    /// The motion's state (time, pose, rates, wrench).
    pub state: State,
    /// Actuator positions `q` (m).
    pub q: Vector6<f64>,
    /// Actuator velocities `q̇` (m/s).
    pub qd: Vector6<f64>,
    /// Actuator accelerations `q̈` (m/s²).
    pub qdd: Vector6<f64>,
    /// Actuator forces `τ` along the guides (N), the drives' friction included
    /// (docs/model.md section 9).
    pub tau: Vector6<f64>,
    /// The rods' axial forces (N, tension positive; `Robot::rod_forces`).
    pub rod_force: Vector6<f64>,
    /// The capacity each force is measured against at this sample's speed (N).
    pub capacity: Vector6<f64>,
    /// Actuator force index (eq. 19) against that capacity (%).
    pub afi: Vector6<f64>,
    /// The rods' twist Jacobian `J` (`Robot::twist_jacobian`), whose `1/cond₂` the run's
    /// sizing minimises ([`crate::conditioning::min_inverse_condition`]).
    pub twist_jacobian: Matrix6<f64>,
    /// The platform's rotation `R` at the pose, as the evaluation computed it
    /// (`Evaluation::rotation`).
    pub rotation: Matrix3<f64>,
    /// The platform joints relative to P, `C_i − P = R(c_i − p)` (m, OXYZ), as the
    /// evaluation computed them (`Evaluation::joints`): with `q` and the pose, what the
    /// geometry checks take (`GeometryTracker::add_joints`).
    pub joints: [Vector3<f64>; 6],
    /// The translational deflection `|δp|` of P under the sample's wrench (m;
    /// docs/model.md section 12), NaN where the run's stiffness was not computed.
    pub deflection: f64,
    /// The smallest translational stiffness of P at the sample's pose (N/m; docs/model.md
    /// section 12), NaN where the run's stiffness was not computed.
    pub stiffness: f64,
}

impl Sample {
    /// The placeholder of a sample the model refused: every result NaN.
    pub(crate) fn failed(index: usize, state: State) -> Sample {
        let nan = Vector6::repeat(f64::NAN);
        Sample {
            index,
            state,
            q: nan,
            qd: nan,
            qdd: nan,
            tau: nan,
            rod_force: nan,
            capacity: nan,
            afi: nan,
            twist_jacobian: Matrix6::repeat(f64::NAN),
            rotation: Matrix3::repeat(f64::NAN),
            joints: [Vector3::repeat(f64::NAN); 6],
            deflection: f64::NAN,
            stiffness: f64::NAN,
        }
    }
}
