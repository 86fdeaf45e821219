//! The hand-written API over the generated functions: nalgebra types at the boundary,
//! checks that turn every failure into an [`Error`], and the actuator forces by a
//! fixed-size solve.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use pgk_params::{Convention, LEGS, Params, rules};

use crate::Error;
use crate::lu::{Lu, norm1};

/// Largest 1-norm condition estimate of the matrix [`Robot::actuator_forces`] solves
/// (`Jᵀ`, the transposed twist Jacobian) for which it answers. The relative error of `τ` grows like
/// `cond(L)·ε` (ε = 2.2e-16), so at this bound the forces still carry about seven
/// correct digits; above it they are refused as [`Error::Singular`].
pub const MAX_CONDITION: f64 = 1e8;

/// Calls the generated function `$f` of the robot's convention.
macro_rules! generated_impl {
    ($self:ident, $f:ident($($arg:expr),* $(,)?)) => {
        match $self.convention() {
            crate::Convention::Rpy => crate::rpy::$f($($arg),*),
            crate::Convention::Zxz => crate::zxz::$f($($arg),*),
        }
    };
}
pub(crate) use generated_impl as generated;

/// Calls `$heavy` through the macro `$via` (`generated` or `lanes`), or `$light`, its
/// variant with the rods' masses at zero, when every rod of the robot is massless
/// (docs/model.md section 10): the same outputs without the rods' operations.
macro_rules! by_rods_impl {
    ($via:ident, $self:ident, $heavy:ident | $light:ident($($arg:expr),* $(,)?)) => {
        if $self.massless_rods() {
            $via!($self, $light($($arg),*))
        } else {
            $via!($self, $heavy($($arg),*))
        }
    };
}
pub(crate) use by_rods_impl as by_rods;

/// A 6-PGK robot: its parameters and the convention of its pose angles.
///
/// Poses `x = (X_p, Y_p, Z_p, a1, a2, a3)` give P's position in OXYZ (m) and the three
/// angles (rad); `ẋ`, `ẍ` are their rates (angle rates, not angular velocity). Wrenches are
/// `(F, N)` at P in OXYZ (N, N·m). Leg `i` of every output is actuator `i` (1–6 in
/// messages, index `i − 1` in vectors).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Robot {
    params: Params,
    convention: Convention,
    /// Every rod's mass is zero: the hot functions run without the rods' terms.
    massless_rods: bool,
    /// Whether leg `i`'s drive has friction (`c_v,i` or `F_c,i` nonzero).
    friction: [bool; 6],
}

fn finite(argument: &'static str, v: &[f64]) -> Result<(), Error> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(Error::NonFinite { argument, index }),
        None => Ok(()),
    }
}

pub(crate) fn arr(argument: &'static str, v: &Vector6<f64>) -> Result<[f64; 6], Error> {
    let a: [f64; 6] = (*v).into();
    finite(argument, &a)?;
    Ok(a)
}

pub(crate) fn out<const N: usize>(v: [f64; N]) -> Result<[f64; N], Error> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(Error::NonFiniteResult)
    }
}

pub(crate) fn mat6(m: &[f64; 36]) -> Matrix6<f64> {
    Matrix6::from_fn(|i, j| m[6 * i + j])
}

fn bad(field: &'static str, leg: Option<usize>) -> Error {
    Error::InvalidParams { field, leg }
}

/// Checks the physical validity of `p`: the rules of docs/model.md section 8
/// ([`pgk_params::rules`], the same the robot-file reader applies), and what a robot file
/// cannot get wrong but a hand-made [`Params`] can (finite geometry, unit guides).
fn validate(p: &Params) -> Result<(), Error> {
    for i in 0..LEGS {
        let leg = Some(i + 1);
        let vecs: [(&'static str, &[f64]); 3] = [
            ("base", &p.base[i]),
            ("guide", &p.guide[i]),
            ("joint", &p.joint[i]),
        ];
        for (field, v) in vecs {
            if v.iter().any(|x| !x.is_finite()) {
                return Err(bad(field, leg));
            }
        }
        let u = p.guide[i];
        if ((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) - 1.0).abs() > 1e-9 {
            return Err(bad("guide", leg));
        }
        let per_leg: [(&'static str, f64, rules::Rule); 8] = [
            ("rod", p.rod[i], rules::ROD_LENGTH),
            ("branch", p.branch[i], rules::BRANCH),
            ("slider_mass", p.slider_mass[i], rules::MASS),
            ("max_force", p.max_force[i], rules::MAX_FORCE),
            ("rotor_mass", p.rotor_mass[i], rules::MASS),
            ("rod_mass", p.rod_mass[i], rules::MASS),
            ("viscous", p.viscous[i], rules::VISCOUS),
            ("coulomb", p.coulomb[i], rules::COULOMB),
        ];
        for (field, x, rule) in per_leg {
            if !(rule.holds)(x) {
                return Err(bad(field, leg));
            }
        }
        if !rules::stroke(p.stroke[i]) {
            return Err(bad("stroke", leg));
        }
    }
    if p.tool.iter().any(|x| !x.is_finite()) {
        return Err(bad("tool", None));
    }
    if !rules::masses(p.platform_mass, p.payload_mass) {
        return Err(bad("platform_mass", None));
    }
    if rules::inertia(p.inertia).is_some() {
        return Err(bad("inertia", None));
    }
    if !(rules::GRAVITY.holds)(p.gravity) {
        return Err(bad("gravity", None));
    }
    Ok(())
}

impl Robot {
    /// A robot with validated parameters.
    pub fn new(params: Params, convention: Convention) -> Result<Robot, Error> {
        validate(&params)?;
        Ok(Robot {
            params,
            convention,
            massless_rods: params.rod_mass.iter().all(|&m| m == 0.0),
            friction: core::array::from_fn(|i| {
                params.viscous[i] != 0.0 || params.coulomb[i] != 0.0
            }),
        })
    }

    /// Whether some leg's drive has friction (`c_v,i` or `F_c,i` nonzero, docs/model.md
    /// section 9): then [`Robot::actuator_forces`] adds it to the rigid-body forces.
    pub fn has_friction(&self) -> bool {
        self.friction.iter().any(|&f| f)
    }

    /// The drives' friction forces (N, along each guide) at actuator velocities `qd`
    /// (m/s): [`Params::friction`], `c_v,i·q̇_i + F_c,i·sign(q̇_i)`, and exactly zero for a
    /// leg without friction.
    pub fn friction(&self, qd: &Vector6<f64>) -> Vector6<f64> {
        Vector6::from_fn(|i, _| {
            if self.friction[i] {
                self.params.friction(i, qd[i])
            } else {
                0.0
            }
        })
    }

    /// `rigid` (N) plus the drives' friction at actuator velocities `qd` (m/s), leg by
    /// leg: the one place the friction is added to the actuator forces (the checked
    /// API's and every simulation's). A leg without friction keeps its force exactly
    /// (no `+ 0.0`, which would turn `−0` into `+0`).
    #[inline(always)]
    pub fn with_friction(&self, rigid: &[f64; 6], qd: &[f64; 6]) -> [f64; 6] {
        core::array::from_fn(|i| {
            let with = rigid[i] + self.params.friction(i, qd[i]);
            if self.friction[i] { with } else { rigid[i] }
        })
    }

    /// Whether every rod is massless (docs/model.md section 10).
    pub(crate) fn massless_rods(&self) -> bool {
        self.massless_rods
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The orientation convention.
    pub fn convention(&self) -> Convention {
        self.convention
    }

    pub(crate) fn check_reach(&self, reach: &[f64; 6]) -> Result<(), Error> {
        match reach.iter().position(|d| d.is_nan() || *d < 0.0) {
            Some(i) => Err(Error::Unreachable {
                leg: i + 1,
                discriminant: reach[i],
            }),
            None => Ok(()),
        }
    }

    pub(crate) fn check_stroke(&self, q: &[f64; 6]) -> Result<(), Error> {
        for (i, &qi) in q.iter().enumerate() {
            let [min, max] = self.params.stroke[i];
            if !(min..=max).contains(&qi) {
                return Err(Error::Stroke {
                    leg: i + 1,
                    q: qi,
                    min,
                    max,
                });
            }
        }
        Ok(())
    }

    pub(crate) fn check_orientation(&self, x: &[f64; 6]) -> Result<(), Error> {
        if self.orientation_singular(x) {
            Err(Error::OrientationSingular {
                convention: self.convention.name(),
            })
        } else {
            Ok(())
        }
    }

    /// Whether pose `x`'s orientation is the convention's singularity: `|cos a2| < 1e-12`
    /// (`rpy`) or `|sin a3| < 1e-12` (`zxz`). Exactly singular orientations only: near
    /// them τ is computed in twist coordinates and stays accurate (tests/errors.rs of
    /// this crate). The angle is tested first against a range where the function is at
    /// least 0.07 (`|a2| ≤ 1.5`, `0.1 ≤ |a3| ≤ 3`), which decides almost every pose
    /// without the call and never differs from it.
    #[inline(always)]
    pub(crate) fn orientation_singular(&self, x: &[f64; 6]) -> bool {
        match self.convention {
            Convention::Rpy => x[4].abs() > 1.5 && libm::cos(x[4]).abs() < 1e-12,
            Convention::Zxz => !(0.1..=3.0).contains(&x[5].abs()) && libm::sin(x[5]).abs() < 1e-12,
        }
    }

    /// Actuator positions `q` (m) by the inverse kinematics (docs/model.md section 2), checking
    /// reachability and the strokes.
    pub fn actuator_positions(&self, x: &Vector6<f64>) -> Result<Vector6<f64>, Error> {
        let x = arr("x", x)?;
        let (mut q, mut reach) = ([0.0; 6], [0.0; 6]);
        generated!(
            self,
            actuator_positions(&self.params, &x, &mut q, &mut reach)
        );
        self.positions_from(q, reach)
    }

    /// The checks of [`Robot::actuator_positions`] after the generated call, on its
    /// outputs: reachability, the strokes, finiteness.
    pub(crate) fn positions_from(
        &self,
        q: [f64; 6],
        reach: [f64; 6],
    ) -> Result<Vector6<f64>, Error> {
        self.check_reach(&reach)?;
        self.check_stroke(&q)?;
        Ok(out(q)?.into())
    }

    /// The checks after the generated call of the functions whose result is a vector of
    /// six and that check reachability only (velocities, accelerations, `Q`).
    pub(crate) fn vector_from(&self, v: [f64; 6], reach: [f64; 6]) -> Result<Vector6<f64>, Error> {
        self.check_reach(&reach)?;
        Ok(out(v)?.into())
    }

    /// [`Robot::vector_from`] for a 6×6 matrix written row-major (`M`).
    pub(crate) fn matrix_from(&self, m: [f64; 36], reach: [f64; 6]) -> Result<Matrix6<f64>, Error> {
        self.check_reach(&reach)?;
        Ok(mat6(&out(m)?))
    }

    /// Actuator velocities `q̇ = L·ẋ` (m/s).
    pub fn actuator_velocities(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
    ) -> Result<Vector6<f64>, Error> {
        let (x, xd) = (arr("x", x)?, arr("xd", xd)?);
        let (mut qd, mut reach) = ([0.0; 6], [0.0; 6]);
        generated!(
            self,
            actuator_velocities(&self.params, &x, &xd, &mut qd, &mut reach)
        );
        self.vector_from(qd, reach)
    }

    /// Actuator accelerations `q̈ = L·ẍ + L̇·ẋ` (m/s²).
    pub fn actuator_accelerations(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
    ) -> Result<Vector6<f64>, Error> {
        let (x, xd, xdd) = (arr("x", x)?, arr("xd", xd)?, arr("xdd", xdd)?);
        let (mut qdd, mut reach) = ([0.0; 6], [0.0; 6]);
        generated!(
            self,
            actuator_accelerations(&self.params, &x, &xd, &xdd, &mut qdd, &mut reach)
        );
        self.vector_from(qdd, reach)
    }

    /// The inverse Jacobian `L = ∂q/∂x` (row i is leg i; m/m in the first three columns,
    /// m/rad in the last three).
    pub fn inverse_jacobian(&self, x: &Vector6<f64>) -> Result<Matrix6<f64>, Error> {
        let x = arr("x", x)?;
        let (mut l, mut reach) = ([0.0; 36], [0.0; 6]);
        generated!(self, inverse_jacobian(&self.params, &x, &mut l, &mut reach));
        self.check_reach(&reach)?;
        Ok(mat6(&out(l)?))
    }

    /// The rods' twist Jacobian `J` (row i is leg i): `q̇ = J·(v_P, ω)` with `v_P` the
    /// velocity of P and `ω` the angular velocity, both in OXYZ (m/m in the first three
    /// columns, m/rad in the last three). Unlike `L`, it does not depend on the angle
    /// convention, so its conditioning measures how close the pose is to a parallel
    /// singularity (docs/model.md section 9).
    pub fn twist_jacobian(&self, x: &Vector6<f64>) -> Result<Matrix6<f64>, Error> {
        let zero = [0.0; 6];
        let terms = self.inverse_dynamics_terms(&arr("x", x)?, &zero, &zero, &zero)?;
        Ok(mat6(&out(terms.1)?))
    }

    /// The generated `inverse_dynamics` terms `(q, J, W − W_ext, f_s)` of one state, its
    /// reachability checked.
    fn inverse_dynamics_terms(
        &self,
        x: &[f64; 6],
        xd: &[f64; 6],
        xdd: &[f64; 6],
        w: &[f64; 6],
    ) -> Result<Terms, Error> {
        let (terms, reach) = self.inverse_dynamics_raw(x, xd, xdd, w);
        self.check_reach(&reach)?;
        Ok(terms)
    }

    /// The generated `inverse_dynamics` of one state: its terms and the reach margins,
    /// unchecked.
    fn inverse_dynamics_raw(
        &self,
        x: &[f64; 6],
        xd: &[f64; 6],
        xdd: &[f64; 6],
        w: &[f64; 6],
    ) -> (Terms, [f64; 6]) {
        let (mut q, mut j, mut pw, mut fs, mut reach) =
            ([0.0; 6], [0.0; 36], [0.0; 6], [0.0; 6], [0.0; 6]);
        by_rods!(
            generated,
            self,
            inverse_dynamics
                | inverse_dynamics_massless_rods(
                    &self.params,
                    x,
                    xd,
                    xdd,
                    w,
                    &mut q,
                    &mut j,
                    &mut pw,
                    &mut fs,
                    &mut reach
                )
        );
        ((q, j, pw, fs), reach)
    }

    /// Angular velocity `ω` of the platform in OXYZ (rad/s).
    pub fn angular_velocity(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
    ) -> Result<Vector3<f64>, Error> {
        let (x, xd) = (arr("x", x)?, arr("xd", xd)?);
        let mut w = [0.0; 3];
        generated!(self, angular_velocity(&x, &xd, &mut w));
        Ok(out(w)?.into())
    }

    /// Angular acceleration `ε = dω/dt` in OXYZ (rad/s²).
    pub fn angular_acceleration(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
    ) -> Result<Vector3<f64>, Error> {
        let (x, xd, xdd) = (arr("x", x)?, arr("xd", xd)?, arr("xdd", xdd)?);
        let mut e = [0.0; 3];
        generated!(self, angular_acceleration(&x, &xd, &xdd, &mut e));
        Ok(out(e)?.into())
    }

    /// `H(a)` with `ω = H·ȧ`.
    pub fn angular_velocity_matrix(&self, x: &Vector6<f64>) -> Result<Matrix3<f64>, Error> {
        let x = arr("x", x)?;
        let mut h = [0.0; 9];
        generated!(self, angular_velocity_matrix(&x, &mut h));
        let h = out(h)?;
        Ok(Matrix3::from_fn(|i, j| h[3 * i + j]))
    }

    /// Mass matrix `M(x)` (docs/model.md section 4), symmetric.
    pub fn mass_matrix(&self, x: &Vector6<f64>) -> Result<Matrix6<f64>, Error> {
        let x = arr("x", x)?;
        let (mut m, mut reach) = ([0.0; 36], [0.0; 6]);
        by_rods!(
            generated,
            self,
            mass_matrix | mass_matrix_massless_rods(&self.params, &x, &mut m, &mut reach)
        );
        self.matrix_from(m, reach)
    }

    /// Christoffel-form Coriolis matrix `C(x, ẋ)`; `Ṁ − 2C` is skew-symmetric.
    pub fn coriolis_matrix(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
    ) -> Result<Matrix6<f64>, Error> {
        let (x, xd) = (arr("x", x)?, arr("xd", xd)?);
        let (mut c, mut reach) = ([0.0; 36], [0.0; 6]);
        generated!(
            self,
            coriolis_matrix(&self.params, &x, &xd, &mut c, &mut reach)
        );
        self.check_reach(&reach)?;
        Ok(mat6(&out(c)?))
    }

    /// Coriolis vector `C·ẋ`.
    pub fn coriolis_vector(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
    ) -> Result<Vector6<f64>, Error> {
        let (x, xd) = (arr("x", x)?, arr("xd", xd)?);
        let (mut c, mut reach) = ([0.0; 6], [0.0; 6]);
        by_rods!(
            generated,
            self,
            coriolis_vector
                | coriolis_vector_massless_rods(&self.params, &x, &xd, &mut c, &mut reach)
        );
        self.check_reach(&reach)?;
        Ok(out(c)?.into())
    }

    /// Gravity terms `G = ∂V/∂x`.
    pub fn gravity(&self, x: &Vector6<f64>) -> Result<Vector6<f64>, Error> {
        let x = arr("x", x)?;
        let (mut g, mut reach) = ([0.0; 6], [0.0; 6]);
        by_rods!(
            generated,
            self,
            gravity | gravity_massless_rods(&self.params, &x, &mut g, &mut reach)
        );
        self.check_reach(&reach)?;
        Ok(out(g)?.into())
    }

    /// Generalized forces `Q = M·ẍ + C·ẋ + G − Q_ext` with `Q_ext = (F, Hᵀ·N)`.
    pub fn generalized_forces(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<Vector6<f64>, Error> {
        let (x, xd, xdd, w) = (
            arr("x", x)?,
            arr("xd", xd)?,
            arr("xdd", xdd)?,
            arr("wrench", wrench)?,
        );
        let (mut gf, mut reach) = ([0.0; 6], [0.0; 6]);
        by_rods!(
            generated,
            self,
            generalized_forces
                | generalized_forces_massless_rods(
                    &self.params,
                    &x,
                    &xd,
                    &xdd,
                    &w,
                    &mut gf,
                    &mut reach
                )
        );
        self.vector_from(gf, reach)
    }

    /// Actuator forces (N, along each guide): the rigid-body `τ = L⁻ᵀ·Q` of
    /// [`Robot::actuator_forces_rigid`] plus, when the robot's drives have friction
    /// ([`Robot::has_friction`]), the friction at the actuators' velocities
    /// ([`Robot::with_friction`]): what a drive must deliver, the force `pgk simulate`
    /// writes and `pgk eval` reports. Without friction it is
    /// [`Robot::actuator_forces_rigid`] to the bit.
    ///
    /// Refuses what [`Robot::actuator_forces_rigid`] refuses, in the same order, and a
    /// non-finite velocity or sum ([`Error::NonFiniteResult`]).
    pub fn actuator_forces(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<Vector6<f64>, Error> {
        Ok(self.actuator_forces_split(x, xd, xdd, wrench)?.total)
    }

    /// [`Robot::actuator_forces`] and its two parts from one evaluation: the rigid-body
    /// forces, the friction, and their sum (`total = rigid + friction` leg by leg, to
    /// the bit; for a leg without friction `total = rigid` and `friction = 0`).
    pub fn actuator_forces_split(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<ActuatorForces, Error> {
        if !self.has_friction() {
            let rigid = actuator_from(&self.twist_forces(x, xd, xdd, wrench)?)?;
            return Ok(ActuatorForces {
                total: rigid,
                rigid,
                friction: Vector6::zeros(),
            });
        }
        let (t, qd) = self.twist_forces_and_rates(x, xd, xdd, wrench)?;
        let rigid = actuator_from(&t)?;
        let qd = out(qd)?;
        let total = self.with_friction(&rigid.into(), &qd);
        Ok(ActuatorForces {
            total: out(total)?.into(),
            rigid,
            friction: self.friction(&qd.into()),
        })
    }

    /// Rigid-body actuator forces `τ = L⁻ᵀ·Q` (N, along each guide; docs/model.md
    /// section 4, eq. 18), without the drives' friction.
    ///
    /// Computed as `τ = J⁻ᵀ·(W − W_ext) + f_s` from the generated twist-coordinate terms
    /// (`L = J·blockdiag(I, H)`, so the two are equal wherever `H` is regular), by a
    /// fixed-size LU solve of `Jᵀ`. Checks reachability, the strokes, the orientation
    /// convention's singularity (where docs/model.md section 1 leaves `τ = L⁻ᵀ·Q` undetermined)
    /// and the conditioning of `Jᵀ` ([`MAX_CONDITION`]). For a robot with friction the
    /// terms come from the generated `simulation_terms` (which also gives `q̇`), so that
    /// [`Robot::actuator_forces`] is this plus the friction to the bit; they equal
    /// `inverse_dynamics`'s to rounding.
    pub fn actuator_forces_rigid(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<Vector6<f64>, Error> {
        if self.has_friction() {
            actuator_from(&self.twist_forces_and_rates(x, xd, xdd, wrench)?.0)
        } else {
            actuator_from(&self.twist_forces(x, xd, xdd, wrench)?)
        }
    }

    /// [`Robot::twist_forces`] from the generated `simulation_terms`, with the actuator
    /// velocities `q̇` it computes on the way (unchecked): the same checks in the same
    /// order, the terms a simulation's sample gets.
    fn twist_forces_and_rates(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<(TwistForces, [f64; 6]), Error> {
        let (x, xd, xdd, w) = (
            arr("x", x)?,
            arr("xd", xd)?,
            arr("xdd", xdd)?,
            arr("wrench", wrench)?,
        );
        self.check_orientation(&x)?;
        let s = self.simulation_terms_at(&x, &xd, &xdd, &w);
        Ok((
            self.twist_forces_from(&(s.q, s.j, s.pw, s.fs), s.reach)?,
            s.qd,
        ))
    }

    /// The generated `simulation_terms` (or its massless-rod variant) at one state,
    /// unchecked: its outputs, in its order.
    pub(crate) fn simulation_terms_at(
        &self,
        x: &[f64; 6],
        xd: &[f64; 6],
        xdd: &[f64; 6],
        w: &[f64; 6],
    ) -> SimulationTerms {
        let mut s = SimulationTerms {
            q: [0.0; 6],
            qd: [0.0; 6],
            qdd: [0.0; 6],
            j: [0.0; 36],
            pw: [0.0; 6],
            fs: [0.0; 6],
            r: [0.0; 9],
            sj: [0.0; 18],
            reach: [0.0; 6],
        };
        by_rods!(
            generated,
            self,
            simulation_terms
                | simulation_terms_massless_rods(
                    &self.params,
                    x,
                    xd,
                    xdd,
                    w,
                    &mut s.q,
                    &mut s.qd,
                    &mut s.qdd,
                    &mut s.j,
                    &mut s.pw,
                    &mut s.fs,
                    &mut s.r,
                    &mut s.sj,
                    &mut s.reach
                )
        );
        s
    }

    /// The rods' axial forces (N, tension positive) in the same state: rod `i` applies
    /// `(τ_i − f_s,i)·J_v,i` to the platform (`J_v,i` the first three entries of row `i`
    /// of the twist Jacobian, `J_v,i = e_i/(e_i·u_i)` for the rod's unit direction `e_i`
    /// from joint to slider), and `e_i·u_i` has the sign of the branch `σ_i`
    /// (docs/model.md section 2), so the tension is `σ_i·(τ_i − f_s,i)·|J_v,i|`. The
    /// force bearings and joints are sized by; the drive's friction acts on the guide and
    /// not on the rod. Refuses what [`Robot::actuator_forces`] refuses.
    pub fn rod_forces(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<Vector6<f64>, Error> {
        let t = self.twist_forces(x, xd, xdd, wrench)?;
        self.tension(&t)
    }

    /// The actuator forces, the rods' axial forces and the twist Jacobian of one state
    /// from one evaluation of the generated terms and one solve: what
    /// [`Robot::actuator_forces`], [`Robot::rod_forces`] and [`Robot::twist_jacobian`]
    /// give separately, for callers that need all three; the actuator forces without the
    /// drives' friction (for a robot without friction, [`Robot::actuator_forces_rigid`]
    /// to the bit).
    pub fn forces(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<Forces, Error> {
        let t = self.twist_forces(x, xd, xdd, wrench)?;
        self.forces_from(&t)
    }

    /// [`Robot::forces`] from the twist terms.
    #[inline(always)]
    pub(crate) fn forces_from(&self, t: &TwistForces) -> Result<Forces, Error> {
        Ok(Forces {
            actuator: actuator_from(t)?,
            rod: self.tension(t)?,
            twist_jacobian: mat6(&t.jacobian),
        })
    }

    /// The rods' tensions from the twist terms (see [`Robot::rod_forces`]).
    #[inline(always)]
    fn tension(&self, t: &TwistForces) -> Result<Vector6<f64>, Error> {
        Ok(out(self.tension_of(&t.jacobian, &t.rods))?.into())
    }

    /// The rods' tensions `σ_i·(τ_i − f_s,i)·|J_v,i|` from the twist Jacobian `j`
    /// (row-major) and `rods = τ − f_s` ([`Robot::rod_forces`]), unchecked.
    #[inline(always)]
    pub(crate) fn tension_of(&self, j: &[f64; 36], rods: &[f64; 6]) -> [f64; 6] {
        core::array::from_fn(|i| {
            let jv = &j[6 * i..6 * i + 3];
            let norm = libm::sqrt(jv[0] * jv[0] + jv[1] * jv[1] + jv[2] * jv[2]);
            self.params.branch[i] * rods[i] * norm
        })
    }

    /// `τ − f_s = J⁻ᵀ·(W − W_ext)` and `f_s` from the generated twist terms, with every
    /// check of [`Robot::actuator_forces`].
    pub(crate) fn twist_forces(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<TwistForces, Error> {
        let (x, xd, xdd, w) = (
            arr("x", x)?,
            arr("xd", xd)?,
            arr("xdd", xdd)?,
            arr("wrench", wrench)?,
        );
        self.check_orientation(&x)?;
        let (terms, reach) = self.inverse_dynamics_raw(&x, &xd, &xdd, &w);
        self.twist_forces_from(&terms, reach)
    }

    /// The checks of [`Robot::twist_forces`] on the generated terms of a pose whose
    /// orientation is checked, and the solve: reachability, the strokes, finiteness,
    /// the conditioning of `Jᵀ`.
    pub(crate) fn twist_forces_from(
        &self,
        terms: &Terms,
        reach: [f64; 6],
    ) -> Result<TwistForces, Error> {
        self.twist_forces_solved(terms, reach, solve_rows)
    }

    /// [`Robot::twist_forces_from`] with `solve` for `Jᵀ·y = W − W_ext` (the batched
    /// callers pass the lane solve's result where it equals [`solve_rows`]'s).
    #[inline(always)]
    pub(crate) fn twist_forces_solved(
        &self,
        terms: &Terms,
        reach: [f64; 6],
        solve: impl FnOnce(&[[f64; 6]; 6], &[f64; 6]) -> Result<[f64; 6], Error>,
    ) -> Result<TwistForces, Error> {
        self.check_reach(&reach)?;
        let (q, j, pw, fs) = terms;
        self.check_stroke(q)?;
        let (j, pw, fs) = (out(*j)?, out(*pw)?, out(*fs)?);
        // Jᵀ·(τ − f_s) = W − W_ext.
        let jt: [[f64; 6]; 6] = core::array::from_fn(|i| core::array::from_fn(|k| j[6 * k + i]));
        let rods = solve(&jt, &pw)?;
        Ok(TwistForces {
            jacobian: j,
            rods,
            sliders: fs,
        })
    }

    /// Actuator force index (eq. 19): `100·(Q_max,i − |τ_i|)/Q_max,i` per actuator (%),
    /// computed as `100·(1 − |τ_i|/Q_max,i)` so that it stays finite for every finite τ:
    /// forces so far beyond capacity that the index would overflow give `f64::MIN`.
    pub fn afi(&self, tau: &Vector6<f64>) -> Vector6<f64> {
        // Q_max,i > 0 (validated), so this is the plain eq. 19 with the overflow saturated.
        Vector6::from_fn(|i, _| pgk_params::force_index(tau[i], self.params.max_force[i]))
    }
}

/// The actuator forces of one state and their parts ([`Robot::actuator_forces_split`]),
/// each along its guide (N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorForces {
    /// `τ`, the rigid-body forces plus the drives' friction ([`Robot::actuator_forces`]).
    pub total: Vector6<f64>,
    /// The rigid-body forces `L⁻ᵀ·Q` ([`Robot::actuator_forces_rigid`]).
    pub rigid: Vector6<f64>,
    /// The drives' friction at the actuators' velocities ([`Robot::friction`]).
    pub friction: Vector6<f64>,
}

/// The rigid-body actuator forces (N), the rods' axial forces (N, tension positive) and
/// the rods' twist Jacobian of one state ([`Robot::forces`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Forces {
    /// The rigid-body `τ` along each guide (N), without the drives' friction
    /// ([`Robot::actuator_forces_rigid`]; [`Robot::with_friction`] adds it).
    pub actuator: Vector6<f64>,
    /// Each rod's axial force (N, tension positive).
    pub rod: Vector6<f64>,
    /// `J`, `q̇ = J·(v_P, ω)`.
    pub twist_jacobian: Matrix6<f64>,
}

/// The generated `inverse_dynamics` outputs `(q, J, W − W_ext, f_s)`.
pub(crate) type Terms = ([f64; 6], [f64; 36], [f64; 6], [f64; 6]);

/// `τ = (τ − f_s) + f_s` from the twist terms, finite.
pub(crate) fn actuator_from(t: &TwistForces) -> Result<Vector6<f64>, Error> {
    Ok(out(core::array::from_fn(|i| t.rods[i] + t.sliders[i]))?.into())
}

/// What the actuator and rod forces are made of.
pub(crate) struct TwistForces {
    /// The twist Jacobian `J`, row-major.
    jacobian: [f64; 36],
    /// `τ − f_s = J⁻ᵀ·(W − W_ext)`: the rods' share of each actuator force (N).
    rods: [f64; 6],
    /// The sliders' own forces `f_s` (N).
    sliders: [f64; 6],
}

impl TwistForces {
    /// The twist forces of a state whose checks passed: `J` (row-major), `τ − f_s`, `f_s`
    /// (built by the batched API only).
    #[cfg(feature = "batch")]
    #[inline(always)]
    pub(crate) fn new(jacobian: [f64; 36], rods: [f64; 6], sliders: [f64; 6]) -> TwistForces {
        TwistForces {
            jacobian,
            rods,
            sliders,
        }
    }
}

/// Solves `a·y = b`, refusing singular or ill-conditioned `a` (1-norm condition estimate
/// above [`MAX_CONDITION`]).
pub(crate) fn solve_checked(a: &Matrix6<f64>, b: &Vector6<f64>) -> Result<Vector6<f64>, Error> {
    let rows: [[f64; 6]; 6] = core::array::from_fn(|i| core::array::from_fn(|j| a[(i, j)]));
    Ok(solve_rows(&rows, &(*b).into())?.into())
}

/// [`solve_checked`] on row arrays.
pub(crate) fn solve_rows(rows: &[[f64; 6]; 6], b: &[f64; 6]) -> Result<[f64; 6], Error> {
    finite_solution(checked_lu(rows)?.solve(b))
}

/// The LU factors of `rows`, refusing a singular or ill-conditioned matrix (1-norm
/// condition estimate above [`MAX_CONDITION`]), as [`solve_rows`] does.
pub(crate) fn checked_lu(rows: &[[f64; 6]; 6]) -> Result<Lu, Error> {
    let lu = Lu::new(rows).ok_or(Error::Singular {
        condition: f64::INFINITY,
    })?;
    let norm = norm1(rows);
    // A cheap upper bound first; Hager's estimate only where the bound is inconclusive,
    // so the decision is the estimate's either way.
    let bound = norm * lu.inverse_norm1_bound();
    let conclusive = bound <= MAX_CONDITION; // false for NaN
    if !conclusive {
        let condition = norm * lu.inverse_norm1_estimate();
        if condition.is_nan() || condition > MAX_CONDITION {
            return Err(Error::Singular { condition });
        }
    }
    Ok(lu)
}

/// `y`, if every element is finite.
pub(crate) fn finite_solution(y: [f64; 6]) -> Result<[f64; 6], Error> {
    if y.iter().all(|v| v.is_finite()) {
        Ok(y)
    } else {
        Err(Error::NonFiniteResult)
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    /// The range test in front of the call never changes the decision: on angles
    /// across the ranges' ends, the singularities and beyond, both conventions decide as
    /// the call alone does, and both outcomes occur.
    #[test]
    fn orientation_singular_is_the_call_alone() {
        let half_pi = core::f64::consts::FRAC_PI_2;
        let pi = core::f64::consts::PI;
        let mut angles = std::vec![0.0, -0.0, f64::NAN, f64::INFINITY, 1e-300];
        for base in [
            0.1,
            1.5,
            3.0,
            half_pi,
            pi,
            3.0 * half_pi,
            2.0 * pi,
            10.0 * pi,
        ] {
            for ulps in -3_i64..=3 {
                let a = f64::from_bits(base.to_bits().wrapping_add_signed(ulps));
                angles.extend([a, -a, a + 1e-13, a - 1e-13]);
            }
        }
        angles.extend((0..2000).map(|i| -7.0 + 14.0 * f64::from(i) / 1999.0));
        let mut singular = [0; 2];
        for (c, conv) in [Convention::Rpy, Convention::Zxz].into_iter().enumerate() {
            let robot = Robot::new(Params::default(), conv).unwrap();
            for &a in &angles {
                let mut x = [0.0; 6];
                x[4] = a;
                x[5] = a;
                let call = match conv {
                    Convention::Rpy => libm::cos(a).abs() < 1e-12,
                    Convention::Zxz => libm::sin(a).abs() < 1e-12,
                };
                assert_eq!(robot.orientation_singular(&x), call, "{conv:?} at {a:e}");
                singular[c] += usize::from(call);
            }
        }
        assert!(singular.iter().all(|&n| n >= 4), "{singular:?}");
    }
}

/// The outputs of the generated `simulation_terms` at one state (docs/model.md sections 2,
/// 3 and 11): `q` (m), `q̇` (m/s), `q̈` (m/s²), the twist Jacobian `J` (row-major), the
/// platform's wrench `W` and the sliders' forces `f_s` (N, N·m; OXYZ), the rotation `R`
/// (row-major), the platform joints `R(c_i − p)` (m) and the reach margins (m²).
pub(crate) struct SimulationTerms {
    pub(crate) q: [f64; 6],
    pub(crate) qd: [f64; 6],
    pub(crate) qdd: [f64; 6],
    pub(crate) j: [f64; 36],
    pub(crate) pw: [f64; 6],
    pub(crate) fs: [f64; 6],
    pub(crate) r: [f64; 9],
    pub(crate) sj: [f64; 18],
    pub(crate) reach: [f64; 6],
}
