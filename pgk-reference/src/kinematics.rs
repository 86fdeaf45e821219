//! Inverse kinematics (docs/model.md section 2, eq. 1–9): actuator positions leg by leg, the
//! twist Jacobian from the rod directions, and actuator velocities and accelerations from
//! differentiating each leg's loop closure `|C_i − A_i|² = ρ_i²`.

use nalgebra::{Matrix3, Matrix6, RowVector6, Vector3, Vector6};
use pgk_params::LEGS;

use super::{Error, Reference, angles, finite, position};

/// The platform's placement at one pose.
#[derive(Clone, Copy, Debug)]
pub(super) struct Frame {
    /// P in OXYZ (m).
    pub p: Vector3<f64>,
    /// Pose angles (rad).
    pub a: Vector3<f64>,
    /// `R`, oxyz → OXYZ.
    pub rot: Matrix3<f64>,
    /// `H(a)`, `ω = H·ȧ`.
    pub h: Matrix3<f64>,
}

/// Per-leg geometry at one pose.
#[derive(Clone, Copy, Debug)]
pub(super) struct Legs {
    /// Actuator positions `q_i` (m).
    pub q: Vector6<f64>,
    /// `r_i = C_i − P = R·(c_i − p)` in OXYZ (m).
    pub r: [Vector3<f64>; LEGS],
    /// Rod vectors `n_i = C_i − A_i` in OXYZ (m), `|n_i| = ρ_i`.
    pub n: [Vector3<f64>; LEGS],
    /// `n_i·u_i = b_i − q_i = −σ_i·√(b_i² − c_i)` (m); zero at a leg singularity.
    pub nu: [f64; LEGS],
}

impl Legs {
    /// Refuses a pose where some leg is singular (`n_i·u_i = 0`), where the velocity
    /// relations divide by zero.
    pub fn regular(&self) -> Result<(), Error> {
        match self.nu.iter().position(|&nu| nu == 0.0) {
            Some(i) => Err(Error::LegSingular { leg: i + 1 }),
            None => Ok(()),
        }
    }
}

/// Velocity state in twist form.
#[derive(Clone, Copy, Debug)]
pub(super) struct Twist {
    /// `v_P` in OXYZ (m/s).
    pub v: Vector3<f64>,
    /// `ω = H·ȧ` in OXYZ (rad/s).
    pub w: Vector3<f64>,
    /// Actuator velocities `q̇_i` (m/s).
    pub qd: Vector6<f64>,
}

impl Reference {
    /// The platform's placement at pose `x`.
    pub(super) fn frame(&self, x: &Vector6<f64>) -> Result<Frame, Error> {
        finite("x", x)?;
        let a = angles(x);
        Ok(Frame {
            p: position(x),
            a,
            rot: crate::orientation::rotation(self.convention, &a),
            h: crate::orientation::h(self.convention, &a),
        })
    }

    /// Inverse kinematics of every leg (docs/model.md section 2, eq. 5–6): `C = P + R(c − p)`,
    /// `d = C − B`, `b = d·u`, `c = |d|² − ρ²`, `q = b + σ√(b² − c)`.
    pub(super) fn legs(&self, f: &Frame) -> Result<Legs, Error> {
        let mut legs = Legs {
            q: Vector6::zeros(),
            r: [Vector3::zeros(); LEGS],
            n: [Vector3::zeros(); LEGS],
            nu: [0.0; LEGS],
        };
        for i in 0..LEGS {
            let r = f.rot * self.joint_from_tool[i];
            let d = f.p + r - self.base[i];
            let u = self.guide[i];
            let b = d.dot(&u);
            let c = d.norm_squared() - self.rod_sq[i];
            let disc = b * b - c;
            if disc.is_nan() || disc < 0.0 {
                return Err(Error::Unreachable {
                    leg: i + 1,
                    discriminant: disc,
                });
            }
            let root = disc.sqrt();
            let q = b + self.branch[i] * root;
            legs.q[i] = q;
            legs.r[i] = r;
            // n = C − A = d − q·u; n·u = b − q = −σ·√(b² − c), taken in closed form.
            legs.n[i] = d - q * u;
            legs.nu[i] = -self.branch[i] * root;
        }
        Ok(legs)
    }

    /// Row i of the twist Jacobian: `[n_iᵀ, (r_i × n_i)ᵀ] / (n_i·u_i)`, so that
    /// `q̇_i = n_i·(v_P + ω×r_i)/(n_i·u_i)`, from `n_i·(Ċ_i − q̇_i·u_i) = 0`.
    fn twist_row(legs: &Legs, i: usize) -> RowVector6<f64> {
        let n = legs.n[i] / legs.nu[i];
        let m = legs.r[i].cross(&n);
        RowVector6::new(n[0], n[1], n[2], m[0], m[1], m[2])
    }

    /// Actuator velocities from the twist, `q̇_i = n_i·(v + ω×r_i)/(n_i·u_i)`.
    pub(super) fn twist(&self, f: &Frame, legs: &Legs, xd: &Vector6<f64>) -> Twist {
        let v = position(xd);
        let w = f.h * angles(xd);
        let qd = Vector6::from_fn(|i, _| legs.n[i].dot(&(v + w.cross(&legs.r[i]))) / legs.nu[i]);
        Twist { v, w, qd }
    }

    /// Actuator accelerations from the loop closure differentiated twice:
    /// `ṅ_i = Ċ_i − q̇_i·u_i`, `C̈_i = a_P + ε×r_i + ω×(ω×r_i)`,
    /// `q̈_i = (n_i·C̈_i + |ṅ_i|²)/(n_i·u_i)`. `a_p` is P's acceleration, `eps` = ε (OXYZ).
    pub(super) fn slider_accelerations(
        &self,
        legs: &Legs,
        t: &Twist,
        a_p: &Vector3<f64>,
        eps: &Vector3<f64>,
    ) -> Vector6<f64> {
        Vector6::from_fn(|i, _| {
            let r = legs.r[i];
            let cd = t.v + t.w.cross(&r);
            let ndot = cd - t.qd[i] * self.guide[i];
            let cdd = a_p + eps.cross(&r) + t.w.cross(&t.w.cross(&r));
            (legs.n[i].dot(&cdd) + ndot.norm_squared()) / legs.nu[i]
        })
    }

    /// Actuator positions `q` (m) at pose `x` (docs/model.md section 2, eq. 5–6). The strokes
    /// are not checked.
    pub fn actuator_positions(&self, x: &Vector6<f64>) -> Result<Vector6<f64>, Error> {
        let f = self.frame(x)?;
        Ok(self.legs(&f)?.q)
    }

    /// Actuator velocities `q̇ = L·ẋ` (m/s), computed from the twist (eq. 8–9).
    pub fn actuator_velocities(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
    ) -> Result<Vector6<f64>, Error> {
        let f = self.frame(x)?;
        finite("xd", xd)?;
        let legs = self.legs(&f)?;
        legs.regular()?;
        Ok(self.twist(&f, &legs, xd).qd)
    }

    /// Actuator accelerations `q̈ = L·ẍ + L̇·ẋ` (m/s²), from the loop closure differentiated
    /// twice, with `a_P = (Ẍ, Ÿ, Z̈)` and `ε = H·ä + Ḣ·ȧ`.
    pub fn actuator_accelerations(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
    ) -> Result<Vector6<f64>, Error> {
        let f = self.frame(x)?;
        finite("xd", xd)?;
        finite("xdd", xdd)?;
        let legs = self.legs(&f)?;
        legs.regular()?;
        let t = self.twist(&f, &legs, xd);
        let eps = f.h * angles(xdd)
            + crate::orientation::h_dot(self.convention, &f.a, &angles(xd)) * angles(xd);
        Ok(self.slider_accelerations(&legs, &t, &position(xdd), &eps))
    }

    /// The twist Jacobian `J_twist` (6×6): `q̇ = J_twist·(v_P, ω)`, row i
    /// `[n_iᵀ, (r_i × n_i)ᵀ]/(n_i·u_i)` (m/m in the first three columns, m/rad in the last).
    pub fn twist_jacobian(&self, x: &Vector6<f64>) -> Result<Matrix6<f64>, Error> {
        let f = self.frame(x)?;
        let legs = self.legs(&f)?;
        legs.regular()?;
        Ok(Matrix6::from_rows(&core::array::from_fn::<_, LEGS, _>(
            |i| Self::twist_row(&legs, i),
        )))
    }

    /// The inverse Jacobian `L = ∂q/∂x = J_twist·blockdiag(I, H)` (eq. 8–9); row i is leg i.
    pub fn inverse_jacobian(&self, x: &Vector6<f64>) -> Result<Matrix6<f64>, Error> {
        let f = self.frame(x)?;
        let legs = self.legs(&f)?;
        legs.regular()?;
        Ok(Self::inverse_jacobian_of(&f, &legs))
    }

    /// `L` from the placement and leg geometry: row i is
    /// `[n_iᵀ, (r_i × n_i)ᵀ·H]/(n_i·u_i)`.
    pub(super) fn inverse_jacobian_of(f: &Frame, legs: &Legs) -> Matrix6<f64> {
        let mut l = Matrix6::zeros();
        for i in 0..LEGS {
            let n = legs.n[i] / legs.nu[i];
            let m = f.h.tr_mul(&legs.r[i].cross(&n));
            l.fixed_view_mut::<1, 3>(i, 0).copy_from(&n.transpose());
            l.fixed_view_mut::<1, 3>(i, 3).copy_from(&m.transpose());
        }
        l
    }
}
