//! The one error type of pgk-generated.

use core::fmt;

/// Why a computation was refused. Legs are numbered 1–6.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Error {
    /// An input is NaN or infinite.
    NonFinite {
        /// Which argument (`"x"`, `"xd"`, `"xdd"`, `"wrench"`, `"params"`).
        argument: &'static str,
        /// Index of the offending element.
        index: usize,
    },
    /// Leg `leg` cannot reach the pose: `b² − c < 0` (docs/model.md section 2).
    Unreachable {
        /// Leg number, 1–6.
        leg: usize,
        /// `b² − c` (m²).
        discriminant: f64,
    },
    /// Actuator `leg` would leave its stroke.
    Stroke {
        /// Leg number, 1–6.
        leg: usize,
        /// The actuator position (m).
        q: f64,
        /// Stroke minimum (m).
        min: f64,
        /// Stroke maximum (m).
        max: f64,
    },
    /// The matrix solved for the actuator forces (`Jᵀ`, the transposed twist Jacobian;
    /// `L = J·blockdiag(I, H)`) is singular or too ill-conditioned for the forces to mean
    /// anything (1-norm condition estimate above [`crate::MAX_CONDITION`]).
    Singular {
        /// The condition estimate (`f64::INFINITY` when exactly singular).
        condition: f64,
    },
    /// The orientation angles sit on their convention's singularity (`rpy`: cos β = 0;
    /// `zxz`: sin θ = 0), where angle rates do not determine the motion.
    OrientationSingular {
        /// `"rpy"` or `"zxz"`.
        convention: &'static str,
    },
    /// A robot parameter is invalid (non-finite, a non-positive rod length, …).
    InvalidParams {
        /// The field of [`crate::Params`].
        field: &'static str,
        /// Leg number, 1–6, for per-leg fields.
        leg: Option<usize>,
    },
    /// The computation overflowed to a non-finite result.
    NonFiniteResult,
    /// Forward kinematics did not converge.
    NoConvergence {
        /// Iterations made.
        iterations: usize,
        /// The smallest residual `max_i |q_i(x) − q_i|` reached (m); infinite when no
        /// iterate was a pose every leg can reach.
        residual: f64,
    },
    /// Forward kinematics was given a guess that actuator `leg` cannot reach, so there is
    /// no assembly mode to follow from it.
    GuessUnreachable {
        /// Leg number, 1–6.
        leg: usize,
    },
    /// Forward kinematics converged to a pose on another assembly mode of the platform
    /// (turned upside down, or away from the guess by more than the allowed distance).
    AssemblyMode {
        /// Distance of the solution from the guess (m and rad, max norm).
        distance: f64,
    },
    /// The mass matrix is not positive definite (a convention singularity or bad
    /// parameters), so forward dynamics cannot solve for ẍ.
    MassNotPositiveDefinite,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NonFinite { argument, index } => {
                write!(f, "input `{argument}` element {index} is not finite")
            }
            Error::Unreachable { leg, discriminant } => {
                write!(
                    f,
                    "leg {leg} cannot reach the pose (b² − c = {discriminant:.3e} m² < 0)"
                )
            }
            Error::Stroke { leg, q, min, max } => write!(
                f,
                "actuator {leg} leaves its stroke: q = {q:.6} m outside [{min}, {max}] m"
            ),
            Error::Singular { condition } => write!(
                f,
                "the pose is at or near a singularity: the rods' Jacobian is singular or ill-conditioned (condition estimate {condition:.3e})"
            ),
            Error::OrientationSingular { convention } => {
                write!(
                    f,
                    "the orientation is on the `{convention}` convention's singularity"
                )
            }
            Error::InvalidParams { field, leg: None } => {
                write!(f, "invalid robot parameter `{field}`")
            }
            Error::InvalidParams {
                field,
                leg: Some(leg),
            } => {
                write!(f, "invalid robot parameter `{field}` for leg {leg}")
            }
            Error::NonFiniteResult => write!(f, "the result is not finite (overflow)"),
            Error::NoConvergence {
                iterations,
                residual,
            } => write!(
                f,
                "forward kinematics found no pose with these actuator positions in the guess's assembly mode ({iterations} iterations; closest residual {residual:.3e} m)"
            ),
            Error::GuessUnreachable { leg } => write!(
                f,
                "actuator {leg} cannot reach the initial guess of forward kinematics, so it gives no assembly mode to start from; give a reachable guess"
            ),
            Error::AssemblyMode { distance } => write!(
                f,
                "forward kinematics found these actuator positions only in another assembly mode of the platform ({distance:.3} from the guess, also after following the guess's mode step by step)"
            ),
            Error::MassNotPositiveDefinite => write!(f, "the mass matrix is not positive definite"),
        }
    }
}

impl core::error::Error for Error {}
