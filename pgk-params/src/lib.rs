//! pgk-params: the parameter layout of the 6-PGK model, shared by the generator
//! (pgk-codegen, which reads [`FIELDS`] to make one symbol per number) and the generated
//! code (pgk-generated, whose functions take `&Params`).
//!
//! **Key design decision:** the generated code reads the geometry in the form the model
//! uses it (guide base points `B_i`, guide directions `u_i`, platform joint points `c_i`;
//! MODEL.md section 2), not the radii and angles of the robot file, so no trigonometry of
//! constant angles is repeated on every call. [`Design`] holds the robot-file quantities
//! (MODEL.md section 7) and [`Design::params`] turns them into a [`Params`].
#![no_std]
#![deny(missing_docs)]
#![forbid(unsafe_code)]

/// Number of legs.
pub const LEGS: usize = 6;

/// The orientation convention of the pose angles `(a1, a2, a3)` (docs/model.md section 1).
/// The one definition: the generator, the generated code's API, the reference and the
/// command line all use this enum.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Convention {
    /// Roll α, pitch β, yaw γ: `R = Rz(γ)·Ry(β)·Rx(α)`; singular only at cos β = 0.
    /// The default.
    #[default]
    Rpy,
    /// The paper's eq. 3, `(a1, a2, a3) = (ψ, φ, θ)`: `R = Rz(ψ)·Rx(θ)·Rz(φ)`; singular
    /// wherever sin θ = 0, including the home orientation.
    Zxz,
}

impl Convention {
    /// Both conventions, `rpy` first.
    pub const ALL: [Convention; 2] = [Convention::Rpy, Convention::Zxz];

    /// The lower-case names, in the order of [`Convention::ALL`].
    pub const NAMES: [&'static str; 2] = ["rpy", "zxz"];

    /// The lower-case name (`"rpy"`, `"zxz"`): the generated module's name and the
    /// command line's spelling.
    pub const fn name(self) -> &'static str {
        match self {
            Convention::Rpy => "rpy",
            Convention::Zxz => "zxz",
        }
    }
}

impl core::fmt::Display for Convention {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is not one of [`Convention::NAMES`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UnknownConvention;

impl core::fmt::Display for UnknownConvention {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("unknown orientation convention (expected `rpy` or `zxz`)")
    }
}

impl core::error::Error for UnknownConvention {}

impl core::str::FromStr for Convention {
    type Err = UnknownConvention;

    fn from_str(s: &str) -> Result<Convention, UnknownConvention> {
        Convention::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or(UnknownConvention)
    }
}

/// Parameters of the 6-PGK model in the layout the generated functions read.
/// Units SI; vectors in the frame named on each field; legs in order 1…6 (index 0…5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Guide base points `B_i` in OXYZ (m).
    pub base: [[f64; 3]; LEGS],
    /// Unit guide directions `u_i` in OXYZ.
    pub guide: [[f64; 3]; LEGS],
    /// Platform joint centres `c_i` in oxyz (m).
    pub joint: [[f64; 3]; LEGS],
    /// Rod lengths `ρ_i` (m).
    pub rod: [f64; LEGS],
    /// Assembly branches `σ_i` (+1 or −1).
    pub branch: [f64; LEGS],
    /// Slider masses `m_i` (kg).
    pub slider_mass: [f64; LEGS],
    /// Tool point `p` in oxyz (m).
    pub tool: [f64; 3],
    /// Platform mass `m_o` (kg).
    pub platform_mass: f64,
    /// Platform principal inertia `(J_x, J_y, J_z)` about its mass centre (kg·m²).
    pub inertia: [f64; 3],
    /// Gripper and workpiece mass `m_p` at P (kg).
    pub payload_mass: f64,
    /// Gravity `g` (m/s²), along −Z.
    pub gravity: f64,
    /// Stroke limits `[q_min, q_max]` of each actuator (m); checked at run time, not read
    /// by the generated functions.
    pub stroke: [[f64; 2]; LEGS],
    /// Actuator capacities `Q_max,i` (N), for the actuator force index (eq. 19).
    pub max_force: [f64; LEGS],
}

/// How a field of [`Params`] is laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// One number.
    Scalar,
    /// `[f64; 3]`.
    Vec3,
    /// `[f64; LEGS]`, one number per leg.
    PerLeg,
    /// `[[f64; 3]; LEGS]`, one 3-vector per leg.
    PerLegVec3,
}

/// A field of [`Params`] that the generated code reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field {
    /// The field's name in [`Params`].
    pub name: &'static str,
    /// Its layout.
    pub shape: Shape,
}

/// Every field the generated code may read, in declaration order. (`stroke` and
/// `max_force` are checked by hand-written code and are not listed.)
pub const FIELDS: [Field; 11] = [
    Field {
        name: "base",
        shape: Shape::PerLegVec3,
    },
    Field {
        name: "guide",
        shape: Shape::PerLegVec3,
    },
    Field {
        name: "joint",
        shape: Shape::PerLegVec3,
    },
    Field {
        name: "rod",
        shape: Shape::PerLeg,
    },
    Field {
        name: "branch",
        shape: Shape::PerLeg,
    },
    Field {
        name: "slider_mass",
        shape: Shape::PerLeg,
    },
    Field {
        name: "tool",
        shape: Shape::Vec3,
    },
    Field {
        name: "platform_mass",
        shape: Shape::Scalar,
    },
    Field {
        name: "inertia",
        shape: Shape::Vec3,
    },
    Field {
        name: "payload_mass",
        shape: Shape::Scalar,
    },
    Field {
        name: "gravity",
        shape: Shape::Scalar,
    },
];

/// The robot as a designer describes it (MODEL.md sections 2 and 7): radii and angles.
/// Angles in radians here (the robot file has degrees).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Design {
    /// Guide base radii `L_i` (m).
    pub base_radius: [f64; LEGS],
    /// Guide base angles `Δ_i` (rad).
    pub base_angle: [f64; LEGS],
    /// Platform joint radii `l_i` (m).
    pub platform_radius: [f64; LEGS],
    /// Platform joint angles `δ_i` (rad).
    pub platform_angle: [f64; LEGS],
    /// Guide tilts `λ_i` from the vertical (rad).
    pub tilt: [f64; LEGS],
    /// Rod lengths `ρ_i` (m).
    pub rod_length: [f64; LEGS],
    /// Assembly branches `σ_i` (+1 or −1).
    pub branch: [f64; LEGS],
    /// Strokes `[q_min, q_max]` (m).
    pub stroke: [[f64; 2]; LEGS],
    /// Tool point `p` in oxyz (m).
    pub tool_point: [f64; 3],
    /// Platform mass `m_o` (kg).
    pub platform_mass: f64,
    /// Platform principal inertia (kg·m²).
    pub inertia: [f64; 3],
    /// Payload mass `m_p` (kg).
    pub payload_mass: f64,
    /// Slider masses `m_i` (kg).
    pub slider_mass: [f64; LEGS],
    /// Gravity (m/s²).
    pub gravity: f64,
    /// Actuator capacities `Q_max,i` (N).
    pub max_force: [f64; LEGS],
}

const fn deg(d: f64) -> f64 {
    d * (core::f64::consts::PI / 180.0)
}

impl Design {
    /// The default robot of MODEL.md section 7.
    pub const fn default_robot() -> Design {
        Design {
            base_radius: [0.5; LEGS],
            base_angle: [
                deg(-5.0),
                deg(5.0),
                deg(115.0),
                deg(125.0),
                deg(235.0),
                deg(245.0),
            ],
            platform_radius: [0.3; LEGS],
            platform_angle: [
                deg(-20.0),
                deg(20.0),
                deg(100.0),
                deg(140.0),
                deg(220.0),
                deg(260.0),
            ],
            tilt: [0.0; LEGS],
            rod_length: [0.75; LEGS],
            branch: [1.0; LEGS],
            stroke: [[0.1, 1.6]; LEGS],
            tool_point: [0.0, 0.0, 0.05],
            platform_mass: 8.0,
            inertia: [0.25, 0.25, 0.45],
            payload_mass: 2.0,
            slider_mass: [1.5; LEGS],
            gravity: 9.81,
            max_force: [400.0; LEGS],
        }
    }

    /// The model parameters: `B_i = (L_i cos Δ_i, L_i sin Δ_i, 0)`,
    /// `u_i = (sin λ_i sin Δ_i, −sin λ_i cos Δ_i, cos λ_i)`, `c_i = (l_i cos δ_i, l_i sin δ_i, 0)`
    /// (MODEL.md section 2, eq. 4).
    pub fn params(&self) -> Params {
        let mut base = [[0.0; 3]; LEGS];
        let mut guide = [[0.0; 3]; LEGS];
        let mut joint = [[0.0; 3]; LEGS];
        for i in 0..LEGS {
            let (sd, cd) = (libm::sin(self.base_angle[i]), libm::cos(self.base_angle[i]));
            let (sl, cl) = (libm::sin(self.tilt[i]), libm::cos(self.tilt[i]));
            let (sp, cp) = (
                libm::sin(self.platform_angle[i]),
                libm::cos(self.platform_angle[i]),
            );
            base[i] = [self.base_radius[i] * cd, self.base_radius[i] * sd, 0.0];
            guide[i] = [sl * sd, -sl * cd, cl];
            joint[i] = [
                self.platform_radius[i] * cp,
                self.platform_radius[i] * sp,
                0.0,
            ];
        }
        Params {
            base,
            guide,
            joint,
            rod: self.rod_length,
            branch: self.branch,
            slider_mass: self.slider_mass,
            tool: self.tool_point,
            platform_mass: self.platform_mass,
            inertia: self.inertia,
            payload_mass: self.payload_mass,
            gravity: self.gravity,
            stroke: self.stroke,
            max_force: self.max_force,
        }
    }
}

impl Default for Params {
    /// The default robot's parameters.
    fn default() -> Params {
        Design::default_robot().params()
    }
}
