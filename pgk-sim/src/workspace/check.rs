//! The checks of one point of a workspace grid, in docs/model.md section 13's order:
//! reach, stroke, joint angle, clearance, conditioning; and the quantities each reports.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use pgk_generated::Robot;
use pgk_params::LEGS;

use crate::clearance::{Envelopes, Home, PoseGeometry, joint_angles, min_rod_guide, rod_rod};
use crate::clearance::{guide, rotation, slider_slider};
use crate::conditioning::Conditioning;
use crate::segment::Prepared;
use crate::stiffness::{Legs, Stiffness, Translational};

/// Why a point is outside the workspace: the first check it fails, in the order of
/// docs/model.md section 13.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Reason {
    /// Some leg cannot reach the point: `b_i² − c_i ≤ 0` (a rod perpendicular to its
    /// guide, `= 0`, counts as out of reach: the leg is singular there).
    Reach,
    /// Some actuator would leave its stroke `[q_min,i, q_max,i]`.
    Stroke,
    /// Some slider or platform joint turns through more than `β_max` from its mounting
    /// pose (docs/model.md section 11).
    JointAngle,
    /// Two sliders, two rods, or a rod and another leg's guide overlap (a clearance < 0).
    Clearance,
    /// `1/cond₂(J)` is below the threshold.
    Conditioning,
}

impl Reason {
    /// Every reason, in the order of the checks.
    pub const ALL: [Reason; 5] = [
        Reason::Reach,
        Reason::Stroke,
        Reason::JointAngle,
        Reason::Clearance,
        Reason::Conditioning,
    ];

    /// Its name in the outputs: `reach`, `stroke`, `joint_angle`, `clearance`,
    /// `conditioning`.
    pub fn name(self) -> &'static str {
        match self {
            Reason::Reach => "reach",
            Reason::Stroke => "stroke",
            Reason::JointAngle => "joint_angle",
            Reason::Clearance => "clearance",
            Reason::Conditioning => "conditioning",
        }
    }
}

/// One point of the grid and what its checks found. A quantity is computed only where
/// its check is reached, and is NaN where an earlier check failed (nothing is computed
/// for a point past its first failure):
///
/// | fails at | `max_joint_angle_deg` | `min_clearance_m` | `inverse_condition`, `min_translational_stiffness` |
/// |---|---|---|---|
/// | reach, stroke | NaN | NaN | NaN |
/// | joint angle | value | NaN | NaN |
/// | clearance | value | value | NaN |
/// | conditioning, or inside | value | value | value |
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// P's position (m, OXYZ): the cell's centre.
    pub position: [f64; 3],
    /// `None` inside the workspace, else the first failing check.
    pub reason: Option<Reason>,
    /// `1/cond₂(J) = σ_min/σ_max` of the rods' twist Jacobian `J` (docs/model.md section
    /// 9), 0 at a parallel singularity.
    pub inverse_condition: f64,
    /// The largest joint angle over the legs, slider or platform (degrees).
    pub max_joint_angle_deg: f64,
    /// The smallest of the slider–slider, rod–rod and rod–guide clearances at the pose
    /// (m; the guide–guide clearance does not depend on the pose and is the summary's).
    pub min_clearance_m: f64,
    /// The smallest translational stiffness `1/λ_max(C_tt)` (N/m, docs/model.md section
    /// 12), 0 where the legs do not hold P.
    pub min_translational_stiffness: f64,
}

impl Point {
    /// A point that failed `reason` before any quantity was computed.
    fn failed(position: [f64; 3], reason: Reason) -> Point {
        Point {
            position,
            reason: Some(reason),
            inverse_condition: f64::NAN,
            max_joint_angle_deg: f64::NAN,
            min_clearance_m: f64::NAN,
            min_translational_stiffness: f64::NAN,
        }
    }

    /// Whether it is in the workspace.
    pub fn inside(&self) -> bool {
        self.reason.is_none()
    }
}

/// What every point's checks share: the robot, its parts, the joints' home directions,
/// and the platform's rotation and joints relative to P at the grid's orientation.
#[derive(Clone, Debug)]
pub(crate) struct Checker {
    pub(crate) robot: Robot,
    env: Envelopes,
    home: Home,
    /// The legs' constants of their stiffness.
    legs: Legs,
    /// `R` at the grid's orientation.
    rotation: Matrix3<f64>,
    /// `s_i = R·(c_i − p)`: `C_i = P + s_i` (m).
    joints: [Vector3<f64>; LEGS],
    guides: [Prepared; LEGS],
    min_inverse_condition: f64,
}

impl Checker {
    /// The checks of `robot` at `orientation` (rad, the robot's convention), the joint
    /// angles measured from `home`, the conditioning threshold `min_inverse_condition`.
    pub(crate) fn new(
        robot: &Robot,
        env: &Envelopes,
        home: Home,
        stiffness: &Stiffness,
        orientation: [f64; 3],
        min_inverse_condition: f64,
    ) -> Checker {
        let p = robot.params();
        let r = rotation(robot.convention(), orientation);
        let tool = Vector3::from(p.tool);
        Checker {
            robot: *robot,
            env: *env,
            home,
            legs: Legs::new(p, &env.rod_diameter, stiffness),
            rotation: r,
            joints: core::array::from_fn(|i| r * (Vector3::from(p.joint[i]) - tool)),
            guides: core::array::from_fn(|i| Prepared::new(&guide(p, i))),
            min_inverse_condition,
        }
    }

    /// The pose of P at `position` (m) at the grid's orientation.
    pub(crate) fn pose(&self, position: [f64; 3], orientation: [f64; 3]) -> Vector6<f64> {
        Vector6::new(
            position[0],
            position[1],
            position[2],
            orientation[0],
            orientation[1],
            orientation[2],
        )
    }

    /// The checks of the point at `position` (m) whose checked inverse kinematics gave
    /// `ik` (`Robot::actuator_positions`, reach then stroke).
    ///
    /// `jacobi` is warm-started from the last point whose conditioning it computed: one
    /// sweep or two instead of a cold start's five or six, the result the same to
    /// rounding (the sweeps run to the same orthogonality whatever the start).
    pub(crate) fn point(
        &self,
        position: [f64; 3],
        ik: &Result<Vector6<f64>, pgk_generated::Error>,
        jacobi: &mut Conditioning,
    ) -> Point {
        use pgk_generated::Error as E;
        let q: [f64; LEGS] = match ik {
            Ok(q) => (*q).into(),
            Err(E::Stroke { .. }) => return Point::failed(position, Reason::Stroke),
            // Unreachable, or nothing finite to check.
            Err(_) => return Point::failed(position, Reason::Reach),
        };
        let params = self.robot.params();
        let x = [position[0], position[1], position[2], 0.0, 0.0, 0.0];
        let g = PoseGeometry::from_joints(params, &q, &x, &self.rotation, &self.joints);
        // The generated inverse kinematics accepts b² − c = 0; section 13 does not.
        for i in 0..LEGS {
            let d = g.c[i] - Vector3::from(params.base[i]);
            let b = d.dot(&Vector3::from(params.guide[i]));
            let c = d.norm_squared() - params.rod[i] * params.rod[i];
            let disc = b * b - c;
            if disc.is_nan() || disc <= 0.0 {
                return Point::failed(position, Reason::Reach);
            }
        }
        let mut out = Point::failed(position, Reason::JointAngle);
        out.max_joint_angle_deg = joint_angles(&self.home, &g)
            .iter()
            .fold(f64::NEG_INFINITY, |m, &(s, p)| m.max(s).max(p));
        if out.max_joint_angle_deg > self.env.max_joint_angle_deg {
            return out;
        }
        let rods = g.rods();
        let rod_guide = min_rod_guide(&rods, &self.guides, &self.env).0;
        out.min_clearance_m = slider_slider(&self.env, &g)
            .value_m
            .min(rod_rod(&self.env, &g).value_m)
            .min(rod_guide);
        if out.min_clearance_m.is_nan() || out.min_clearance_m < 0.0 {
            out.reason = Some(Reason::Clearance);
            return out;
        }
        out.inverse_condition = jacobi.inverse_condition(&self.twist_jacobian(&g));
        out.min_translational_stiffness = self.min_translational(&g, &Vector3::from(position));
        out.reason = (out.inverse_condition.is_nan()
            || out.inverse_condition < self.min_inverse_condition)
            .then_some(Reason::Conditioning);
        out
    }

    /// The smallest translational stiffness at the geometry `g` with P at `p` (N/m,
    /// docs/model.md section 12), by the per-sample route of runs
    /// ([`Translational::of_legs`]); 0 where the legs do not hold P.
    pub(crate) fn min_translational(&self, g: &PoseGeometry, p: &Vector3<f64>) -> f64 {
        Translational::of_legs(&self.legs, g, p, &Vector6::zeros()).stiffness
    }

    /// The rods' twist Jacobian at the geometry `g` (docs/model.md section 9):
    /// `q̇_i = J_i·(v_P, ω)` with row `J_i = (n_iᵀ, (s_i × n_i)ᵀ)/(n_i·u_i)`, `n_i = (C_i −
    /// A_i)/ρ_i`, `s_i = C_i − P`: the time derivative of `|C_i − A_i|² = ρ_i²` with
    /// `Ċ_i = v_P + ω × s_i` and `Ȧ_i = q̇_i·u_i`.
    pub(crate) fn twist_jacobian(&self, g: &PoseGeometry) -> Matrix6<f64> {
        let params = self.robot.params();
        let mut j = Matrix6::zeros();
        for i in 0..LEGS {
            let n = (g.c[i] - g.a[i]) / params.rod[i];
            let m = self.joints[i].cross(&n);
            let k = 1.0 / n.dot(&Vector3::from(params.guide[i]));
            for c in 0..3 {
                j[(i, c)] = n[c] * k;
                j[(i, c + 3)] = m[c] * k;
            }
        }
        j
    }
}
