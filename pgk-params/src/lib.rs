//! pgk-params: the parameter layout of the 6-PGK model, shared by the derivation
//! (pgk-models, which makes one symbol per [`Element`]), the emitter (which reads each as
//! `p.<field>[leg][axis]`) and the generated
//! code (pgk-generated, whose functions take `&Params`).
//!
//! **Key design decision:** the generated code reads the geometry in the form the model
//! uses it (guide base points `B_i`, guide directions `u_i`, platform joint points `c_i`;
//! docs/model.md section 2), not the radii and angles of the robot file, so no trigonometry of
//! constant angles is repeated on every call. [`Design`] holds the robot-file quantities
//! (docs/model.md section 7) and [`Design::params`] turns them into a [`Params`].
#![no_std]
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod standard;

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
///
/// `S` is the scalar: `f64` (the default, what everything but the single-precision
/// generated functions reads) or `f32` ([`Params::to_f32`], for pgk-generated's `*_f32`
/// modules). One layout for both, so the generator reads the same fields either way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params<S = f64> {
    /// Guide base points `B_i` in OXYZ (m).
    pub base: [[S; 3]; LEGS],
    /// Unit guide directions `u_i` in OXYZ.
    pub guide: [[S; 3]; LEGS],
    /// Platform joint centres `c_i` in oxyz (m).
    pub joint: [[S; 3]; LEGS],
    /// Rod lengths `ρ_i` (m).
    pub rod: [S; LEGS],
    /// Assembly branches `σ_i` (+1 or −1).
    pub branch: [S; LEGS],
    /// Slider masses `m_i` (kg).
    pub slider_mass: [S; LEGS],
    /// Tool point `p` in oxyz (m).
    pub tool: [S; 3],
    /// Platform mass `m_o` (kg).
    pub platform_mass: S,
    /// Platform principal inertia `(J_x, J_y, J_z)` about its mass centre (kg·m²).
    pub inertia: [S; 3],
    /// Gripper and workpiece mass `m_p` at P (kg).
    pub payload_mass: S,
    /// Gravity `g` (m/s²), along −Z.
    pub gravity: S,
    /// Stroke limits `[q_min, q_max]` of each actuator (m); checked at run time, not read
    /// by the generated functions.
    pub stroke: [[S; 2]; LEGS],
    /// Actuator capacities `Q_max,i` (N), for the actuator force index (eq. 19).
    pub max_force: [S; LEGS],
    /// Reflected rotor masses `m_r,i = J_r,i·(2π/ℓ_i)²` of the drives (kg, docs/model.md
    /// section 9): kinetic only, `T` gains `½ Σ m_r,i q̇_i²`. Zero without a drive model.
    pub rotor_mass: [S; LEGS],
    /// Rod masses `m_rod,i` (kg, docs/model.md section 10): each rod a uniform slender bar
    /// from `A_i` to `C_i`. Zero for massless rods (the paper's model).
    pub rod_mass: [S; LEGS],
    /// Viscous friction coefficients `c_v,i` at the actuators (N·s/m); not read by the
    /// generated functions ([`Params::friction`]).
    pub viscous: [S; LEGS],
    /// Coulomb friction forces `F_c,i` at the actuators (N); not read by the generated
    /// functions ([`Params::friction`]).
    pub coulomb: [S; LEGS],
}

impl<S: Copy> Params<S> {
    /// Writes leg `leg`'s (0-based) numbers of `from`, every per-leg field, into leg 1's
    /// place (index 0) of `self`; the other fields stay. For the generated functions that
    /// compute one leg's share, leg 1's, for any leg (pgk-models' `leg_kernels`).
    #[inline]
    pub fn set_first_leg(&mut self, from: &Params<S>, leg: usize) {
        self.base[0] = from.base[leg];
        self.guide[0] = from.guide[leg];
        self.joint[0] = from.joint[leg];
        self.rod[0] = from.rod[leg];
        self.branch[0] = from.branch[leg];
        self.slider_mass[0] = from.slider_mass[leg];
        self.stroke[0] = from.stroke[leg];
        self.max_force[0] = from.max_force[leg];
        self.rotor_mass[0] = from.rotor_mass[leg];
        self.rod_mass[0] = from.rod_mass[leg];
        self.viscous[0] = from.viscous[leg];
        self.coulomb[0] = from.coulomb[leg];
    }
}

impl Params {
    /// Leg `i`'s (0-based) drive friction force at actuator velocity `v` (m/s):
    /// `c_v,i·v + F_c,i·sign(v)` with `sign(0) = 0` (N, docs/model.md section 9).
    #[inline]
    pub fn friction(&self, i: usize, v: f64) -> f64 {
        let sign = if v > 0.0 {
            1.0
        } else if v < 0.0 {
            -1.0
        } else {
            0.0
        };
        self.viscous[i] * v + self.coulomb[i] * sign
    }
}

/// The actuator force index of force `tau` (N) against capacity `c` (N), eq. 19:
/// `100·(1 − |τ|/c)` (%), computed so that it stays finite for every finite τ: the most
/// negative finite number where the capacity is zero or the index would overflow; a NaN
/// force stays NaN. The one formula of the checked API's AFI and the simulations'.
#[inline]
pub fn force_index(tau: f64, c: f64) -> f64 {
    let afi = 100.0 * (1.0 - tau.abs() / c);
    // Without branches (`&`, `|`), so that the legs' indices are computed side by side.
    if (c == 0.0) & !tau.is_nan() | (afi == f64::NEG_INFINITY) {
        f64::MIN
    } else {
        afi
    }
}

/// The reflected mass of a rotor of inertia `rotor_inertia` (kg·m²) driving a screw of
/// `lead` (m per revolution): `J_r·(2π/ℓ)²` (kg, docs/model.md section 9).
pub fn reflected_mass(rotor_inertia: f64, lead: f64) -> f64 {
    let k = 2.0 * core::f64::consts::PI / lead;
    rotor_inertia * k * k
}

/// How a field of [`Params`] is laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// One number.
    Scalar,
    /// `[f64; 3]`, one number per axis.
    Vec3,
    /// `[f64; LEGS]`, one number per leg.
    PerLeg,
    /// `[[f64; 3]; LEGS]`, one 3-vector per leg.
    PerLegVec3,
}

impl Shape {
    /// How many numbers a field of this shape holds.
    pub const fn count(self) -> usize {
        match self {
            Shape::Scalar => 1,
            Shape::Vec3 => 3,
            Shape::PerLeg => LEGS,
            Shape::PerLegVec3 => 3 * LEGS,
        }
    }

    /// Whether the field is indexed by leg.
    pub const fn per_leg(self) -> bool {
        matches!(self, Shape::PerLeg | Shape::PerLegVec3)
    }

    /// Whether the field is indexed by axis.
    pub const fn per_axis(self) -> bool {
        matches!(self, Shape::Vec3 | Shape::PerLegVec3)
    }
}

/// A field of [`Params`] that the generated code reads: the typed description the
/// derivation (one symbol per number) and the emitter (`p.<field>[leg][axis]`) both use.
/// (`stroke`, `max_force`, `viscous` and `coulomb` are used by hand-written code and are not
/// fields here.)
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Field {
    /// [`Params::base`].
    Base,
    /// [`Params::guide`].
    Guide,
    /// [`Params::joint`].
    Joint,
    /// [`Params::rod`].
    Rod,
    /// [`Params::branch`].
    Branch,
    /// [`Params::slider_mass`].
    SliderMass,
    /// [`Params::tool`].
    Tool,
    /// [`Params::platform_mass`].
    PlatformMass,
    /// [`Params::inertia`].
    Inertia,
    /// [`Params::payload_mass`].
    PayloadMass,
    /// [`Params::gravity`].
    Gravity,
    /// [`Params::rotor_mass`].
    RotorMass,
    /// [`Params::rod_mass`].
    RodMass,
}

/// Every field the generated code may read, in declaration order.
pub const FIELDS: [Field; 13] = [
    Field::Base,
    Field::Guide,
    Field::Joint,
    Field::Rod,
    Field::Branch,
    Field::SliderMass,
    Field::Tool,
    Field::PlatformMass,
    Field::Inertia,
    Field::PayloadMass,
    Field::Gravity,
    Field::RotorMass,
    Field::RodMass,
];

impl Field {
    /// The field's name in [`Params`] (a Rust identifier).
    pub const fn name(self) -> &'static str {
        match self {
            Field::Base => "base",
            Field::Guide => "guide",
            Field::Joint => "joint",
            Field::Rod => "rod",
            Field::Branch => "branch",
            Field::SliderMass => "slider_mass",
            Field::Tool => "tool",
            Field::PlatformMass => "platform_mass",
            Field::Inertia => "inertia",
            Field::PayloadMass => "payload_mass",
            Field::Gravity => "gravity",
            Field::RotorMass => "rotor_mass",
            Field::RodMass => "rod_mass",
        }
    }

    /// Its layout.
    pub const fn shape(self) -> Shape {
        match self {
            Field::Base | Field::Guide | Field::Joint => Shape::PerLegVec3,
            Field::Rod | Field::Branch | Field::SliderMass | Field::RotorMass | Field::RodMass => {
                Shape::PerLeg
            }
            Field::Tool | Field::Inertia => Shape::Vec3,
            Field::PlatformMass | Field::PayloadMass | Field::Gravity => Shape::Scalar,
        }
    }

    /// Position of the field's first number in [`Element::all`]'s order.
    const fn first(self) -> usize {
        let mut n = 0;
        let mut k = 0;
        while k < FIELDS.len() {
            if FIELDS[k] as u8 == self as u8 {
                return n;
            }
            n += FIELDS[k].shape().count();
            k += 1;
        }
        n
    }
}

/// How many numbers the generated code reads from [`Params`]: the length of
/// [`Element::all`].
pub const ELEMENTS: usize = {
    let mut n = 0;
    let mut k = 0;
    while k < FIELDS.len() {
        n += FIELDS[k].shape().count();
        k += 1;
    }
    n
};

/// One number of [`Params`] that the generated code reads: a field, and the leg and axis
/// where the field's shape has them (`base[leg][axis]`, `rod[leg]`, `tool[axis]`,
/// `gravity`). Legs and axes are 0-based here (leg 1 is `Some(0)`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Element {
    /// The field.
    pub field: Field,
    /// The leg, 0…5, for per-leg fields.
    pub leg: Option<usize>,
    /// The axis, 0…2 (x, y, z), for vector fields.
    pub axis: Option<usize>,
}

impl Element {
    /// Every number the generated code reads, in the order of [`FIELDS`], legs before
    /// axes: `base[0][0], base[0][1], …, gravity`.
    pub const fn all() -> [Element; ELEMENTS] {
        let mut out = [Element {
            field: Field::Base,
            leg: None,
            axis: None,
        }; ELEMENTS];
        let mut n = 0;
        let mut k = 0;
        while k < FIELDS.len() {
            let field = FIELDS[k];
            let shape = field.shape();
            let legs = if shape.per_leg() { LEGS } else { 1 };
            let axes = if shape.per_axis() { 3 } else { 1 };
            let mut i = 0;
            while i < legs {
                let mut a = 0;
                while a < axes {
                    out[n] = Element {
                        field,
                        leg: if shape.per_leg() { Some(i) } else { None },
                        axis: if shape.per_axis() { Some(a) } else { None },
                    };
                    n += 1;
                    a += 1;
                }
                i += 1;
            }
            k += 1;
        }
        out
    }

    /// The array indices after the field name: `[leg][axis]`, `[leg]`, `[axis]` or none.
    pub fn indices(self) -> impl Iterator<Item = usize> {
        self.leg.into_iter().chain(self.axis)
    }

    /// Position in [`Element::all`] (`< ELEMENTS`), for tables indexed by element.
    pub fn position(self) -> usize {
        let shape = self.field.shape();
        let leg = self.leg.unwrap_or(0);
        let axis = self.axis.unwrap_or(0);
        let within = if shape.per_axis() {
            3 * leg + axis
        } else {
            leg
        };
        self.field.first() + within
    }

    /// The number in `p`. A leg or axis beyond the field's shape reads `NaN`.
    pub fn get(self, p: &Params) -> f64 {
        let leg = self.leg.unwrap_or(0);
        let axis = self.axis.unwrap_or(0);
        let v3 = |a: &[[f64; 3]; LEGS]| a.get(leg).and_then(|v| v.get(axis)).copied();
        let v = match self.field {
            Field::Base => v3(&p.base),
            Field::Guide => v3(&p.guide),
            Field::Joint => v3(&p.joint),
            Field::Rod => p.rod.get(leg).copied(),
            Field::Branch => p.branch.get(leg).copied(),
            Field::SliderMass => p.slider_mass.get(leg).copied(),
            Field::Tool => p.tool.get(axis).copied(),
            Field::PlatformMass => Some(p.platform_mass),
            Field::Inertia => p.inertia.get(axis).copied(),
            Field::PayloadMass => Some(p.payload_mass),
            Field::Gravity => Some(p.gravity),
            Field::RotorMass => p.rotor_mass.get(leg).copied(),
            Field::RodMass => p.rod_mass.get(leg).copied(),
        };
        v.unwrap_or(f64::NAN)
    }
}

/// The physical rules a robot's numbers obey (docs/model.md section 8), each stated
/// once: the robot-file reader (pgk-sim) and the checked API (pgk-generated's `Robot`)
/// both test these, and the file reader's messages are the rules' own words.
pub mod rules {
    /// A rule on one number, with how an error message says it.
    #[derive(Clone, Copy, Debug)]
    pub struct Rule {
        /// Whether `x` obeys the rule (`false` for NaN and infinities).
        pub holds: fn(f64) -> bool,
        /// The rule in words, with its unit: `must be > 0 (m)`.
        pub says: &'static str,
    }

    /// Rod lengths `ρ_i`.
    pub const ROD_LENGTH: Rule = Rule {
        holds: |x| x.is_finite() && x > 0.0,
        says: "must be > 0 (m)",
    };
    /// Assembly branches `σ_i`.
    pub const BRANCH: Rule = Rule {
        holds: |x| x == 1.0 || x == -1.0,
        says: "must be 1 or -1",
    };
    /// Every mass: sliders, platform, payload.
    pub const MASS: Rule = Rule {
        holds: |x| x.is_finite() && x >= 0.0,
        says: "must be ≥ 0 (kg)",
    };
    /// Actuator capacities `Q_max,i`.
    pub const MAX_FORCE: Rule = Rule {
        holds: |x| x.is_finite() && x > 0.0,
        says: "must be > 0 (N)",
    };
    /// Gravity `g`.
    pub const GRAVITY: Rule = Rule {
        holds: |x| x.is_finite() && x >= 0.0,
        says: "must be ≥ 0 (m/s²)",
    };
    /// Rod material densities `ϱ_i` (docs/model.md section 10).
    pub const DENSITY: Rule = Rule {
        holds: |x| x.is_finite() && x >= 0.0,
        says: "must be ≥ 0 (kg/m³)",
    };
    /// Rods' Young's moduli `E_i` and actuators' axial stiffnesses `k_act,i`
    /// (docs/model.md section 12).
    pub const STIFFNESS: Rule = Rule {
        holds: |x| x.is_finite() && x > 0.0,
        says: "must be > 0",
    };
    /// The radii `L_i`, `l_i` of a robot file.
    pub const RADIUS: Rule = Rule {
        holds: |x| x.is_finite() && x >= 0.0,
        says: "must be ≥ 0 (m)",
    };
    /// The largest angle `β_max` a rod joint may turn through (degrees; docs/model.md
    /// section 11).
    pub const MAX_JOINT_ANGLE: Rule = Rule {
        holds: |x| x > 0.0 && x <= 180.0,
        says: "must be > 0 and ≤ 180 (degrees)",
    };
    /// Viscous friction coefficients `c_v,i`.
    pub const VISCOUS: Rule = Rule {
        holds: |x| x.is_finite() && x >= 0.0,
        says: "must be ≥ 0 (N·s/m)",
    };
    /// Coulomb friction forces `F_c,i`.
    pub const COULOMB: Rule = Rule {
        holds: |x| x.is_finite() && x >= 0.0,
        says: "must be ≥ 0 (N)",
    };
    /// Rotor inertias `J_r,i`.
    pub const ROTOR_INERTIA: Rule = Rule {
        holds: |x| x.is_finite() && x >= 0.0,
        says: "must be ≥ 0 (kg·m²)",
    };
    /// A screw lead (m per revolution).
    pub const LEAD: Rule = Rule {
        holds: |x| x.is_finite() && x > 0.0,
        says: "must be > 0 (m per revolution)",
    };
    /// Each principal moment of inertia.
    pub const INERTIA: Rule = Rule {
        holds: |x| x.is_finite() && x > 0.0,
        says: "must be > 0 (kg·m²)",
    };

    /// The platform and payload together must have mass, or `M` is singular.
    pub const TOTAL_MASS_SAYS: &str = "platform.mass + payload.mass must be > 0 (kg)";

    /// Whether the platform and payload masses (kg) obey [`MASS`] and together
    /// [`TOTAL_MASS_SAYS`].
    pub fn masses(platform: f64, payload: f64) -> bool {
        (MASS.holds)(platform) && (MASS.holds)(payload) && platform + payload > 0.0
    }

    /// Why principal moments of inertia are not those of a body.
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub enum InertiaFault {
        /// Moment `axis` (0-based) breaks [`INERTIA`].
        NotPositive {
            /// The axis, 0…2.
            axis: usize,
        },
        /// Moment `axis` exceeds the sum of the other two (the triangle inequality of
        /// principal moments).
        Impossible {
            /// The axis, 0…2.
            axis: usize,
            /// The sum of the other two (kg·m²).
            others: f64,
        },
    }

    /// The first fault of principal moments `j` (kg·m²), if any.
    pub fn inertia(j: [f64; 3]) -> Option<InertiaFault> {
        if let Some(axis) = j.iter().position(|&x| !(INERTIA.holds)(x)) {
            return Some(InertiaFault::NotPositive { axis });
        }
        (0..3).find_map(|axis| {
            let others = j[(axis + 1) % 3] + j[(axis + 2) % 3];
            (j[axis] > others).then_some(InertiaFault::Impossible { axis, others })
        })
    }

    /// A stroke `[q_min, q_max]` (m): finite, `q_min < q_max`.
    pub const STROKE_SAYS: &str = "q_min must be < q_max";

    /// Whether a stroke obeys [`STROKE_SAYS`].
    pub fn stroke([lo, hi]: [f64; 2]) -> bool {
        lo.is_finite() && hi.is_finite() && lo < hi
    }
}

/// The robot as a designer describes it (docs/model.md sections 2 and 7): radii and angles.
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
    /// Reflected rotor masses `m_r,i` (kg; [`reflected_mass`] of the robot file's
    /// `drive.rotor_inertia` and `drive.lead`), zero without a drive.
    pub rotor_mass: [f64; LEGS],
    /// Rod masses `m_rod,i` (kg, docs/model.md section 10), zero for massless rods.
    pub rod_mass: [f64; LEGS],
    /// Viscous friction `c_v,i` (N·s/m), zero without a drive.
    pub viscous: [f64; LEGS],
    /// Coulomb friction `F_c,i` (N), zero without a drive.
    pub coulomb: [f64; LEGS],
}

const fn deg(d: f64) -> f64 {
    d * (core::f64::consts::PI / 180.0)
}

impl Design {
    /// The default robot of docs/model.md section 7.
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
            rotor_mass: [0.0; LEGS],
            rod_mass: [0.0; LEGS],
            viscous: [0.0; LEGS],
            coulomb: [0.0; LEGS],
        }
    }

    /// The model parameters: `B_i = (L_i cos Δ_i, L_i sin Δ_i, 0)`,
    /// `u_i = (sin λ_i sin Δ_i, −sin λ_i cos Δ_i, cos λ_i)`, `c_i = (l_i cos δ_i, l_i sin δ_i, 0)`
    /// (docs/model.md section 2, eq. 4).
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
            rotor_mass: self.rotor_mass,
            rod_mass: self.rod_mass,
            viscous: self.viscous,
            coulomb: self.coulomb,
        }
    }
}

impl Params {
    /// Every number rounded to the nearest `f32` (relative change at most 2⁻²⁴ ≈ 6e-8 per
    /// number), for the single-precision generated functions.
    pub fn to_f32(&self) -> Params<f32> {
        #[expect(
            clippy::cast_possible_truncation,
            reason = "rounding to f32 is the point"
        )]
        let r = |x: f64| x as f32;
        let v = |a: [f64; 3]| a.map(r);
        let legs = |a: [f64; LEGS]| a.map(r);
        Params {
            base: self.base.map(v),
            guide: self.guide.map(v),
            joint: self.joint.map(v),
            rod: legs(self.rod),
            branch: legs(self.branch),
            slider_mass: legs(self.slider_mass),
            tool: v(self.tool),
            platform_mass: r(self.platform_mass),
            inertia: v(self.inertia),
            payload_mass: r(self.payload_mass),
            gravity: r(self.gravity),
            stroke: self.stroke.map(|s| s.map(r)),
            max_force: legs(self.max_force),
            rotor_mass: legs(self.rotor_mass),
            rod_mass: legs(self.rod_mass),
            viscous: legs(self.viscous),
            coulomb: legs(self.coulomb),
        }
    }
}

impl Default for Params {
    /// The default robot's parameters.
    fn default() -> Params {
        Design::default_robot().params()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every per-leg number of leg `leg` reaches leg 1's place, the fields the generated
    /// code reads (every per-leg [`Element`]) and the others.
    #[test]
    fn set_first_leg_moves_every_per_leg_field() {
        let mut p = Params::default();
        for i in 0..LEGS {
            let k = (i + 1) as f64;
            p.base[i] = [k, 10.0 + k, 20.0 + k];
            p.guide[i] = [30.0 + k, 40.0 + k, 50.0 + k];
            p.joint[i] = [60.0 + k, 70.0 + k, 80.0 + k];
            p.rod[i] = 90.0 + k;
            p.branch[i] = if i % 2 == 0 { 1.0 } else { -1.0 };
            p.slider_mass[i] = 100.0 + k;
            p.stroke[i] = [110.0 + k, 120.0 + k];
            p.max_force[i] = 130.0 + k;
            p.rotor_mass[i] = 140.0 + k;
            p.rod_mass[i] = 150.0 + k;
            p.viscous[i] = 160.0 + k;
            p.coulomb[i] = 170.0 + k;
        }
        for leg in 0..LEGS {
            let mut q = p;
            q.set_first_leg(&p, leg);
            for e in Element::all() {
                let Some(i) = e.leg else {
                    assert_eq!(e.get(&q).to_bits(), e.get(&p).to_bits(), "{e:?}");
                    continue;
                };
                let want = if i == 0 {
                    Element {
                        leg: Some(leg),
                        ..e
                    }
                    .get(&p)
                } else {
                    e.get(&p)
                };
                assert_eq!(e.get(&q).to_bits(), want.to_bits(), "{e:?} for leg {leg}");
            }
            assert_eq!(q.stroke[0], p.stroke[leg]);
            assert_eq!(q.max_force[0], p.max_force[leg]);
            assert_eq!(q.viscous[0], p.viscous[leg]);
            assert_eq!(q.coulomb[0], p.coulomb[leg]);
        }
    }
}
