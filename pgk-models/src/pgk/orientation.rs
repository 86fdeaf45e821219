//! The orientation conventions (docs/model.md section 1): the rotation matrix, and the angular
//! velocity and acceleration derived from it by the engine.

use pgk_symbolic::{Graph, Id, Mat3, Result, Symbol, TimeDerivative, Vec3};

pub use pgk_params::Convention;

/// The orientation quantities of one convention, as explicit expressions of the angles
/// `a`, their rates `ȧ` and accelerations `ä`.
#[derive(Clone, Debug)]
pub struct Orientation {
    /// `R(a)`, oxyz → OXYZ.
    pub r: Mat3,
    /// `ω` in OXYZ, from `[ω]× = Ṙ·Rᵀ` (eq. 10 for `zxz`).
    pub omega: Vec3,
    /// `H(a)` with `ω = H·ȧ`.
    pub h: Mat3,
    /// The body angular velocity `Rᵀω`, from `[ω_b]× = Rᵀ·Ṙ`.
    pub omega_body: Vec3,
    /// `H_b(a)` with `Rᵀω = H_b·ȧ`.
    pub h_body: Mat3,
    /// `ε = dω/dt` in OXYZ (eq. 11 for `zxz`, with its misprint corrected).
    pub epsilon: Vec3,
}

/// The rotation matrix of `conv` at angles `a` (docs/model.md section 1).
pub fn rotation(g: &mut Graph, conv: Convention, a: [Id; 3]) -> Mat3 {
    match conv {
        Convention::Rpy => {
            let rz = g.rot_z(a[2]);
            let ry = g.rot_y(a[1]);
            let rx = g.rot_x(a[0]);
            let zy = g.mat_mul(&rz, &ry);
            g.mat_mul(&zy, &rx)
        }
        Convention::Zxz => {
            let r1 = g.rot_z(a[0]);
            let r2 = g.rot_x(a[2]);
            let r3 = g.rot_z(a[1]);
            let zx = g.mat_mul(&r1, &r2);
            g.mat_mul(&zx, &r3)
        }
    }
}

fn expand_mat(g: &mut Graph, m: &Mat3) -> Result<Mat3> {
    let flat: Vec<Id> = m.iter().flatten().copied().collect();
    let e = g.expand(&flat)?;
    Ok([[e[0], e[1], e[2]], [e[3], e[4], e[5]], [e[6], e[7], e[8]]])
}

/// Derives the orientation quantities. `a`, `ad`, `add`: the symbols of the angles, their
/// rates and accelerations. The products `Ṙ·Rᵀ` and `Rᵀ·Ṙ` are multiplied out so that the
/// engine's `sin² + cos² = 1` rule reduces them to the familiar short forms.
pub fn derive(
    g: &mut Graph,
    conv: Convention,
    a: [Symbol; 3],
    ad: [Symbol; 3],
    add: [Symbol; 3],
) -> Result<Orientation> {
    let ae = a.map(|s| g.sym(s));
    let r = rotation(g, conv, ae);
    let mut td = TimeDerivative::new(g, &a, &ad, &add);
    let mut rdot = r;
    for i in 0..3 {
        for j in 0..3 {
            rdot[i][j] = td.apply(g, r[i][j])?;
        }
    }
    let rt = g.transpose(&r);
    let w = g.mat_mul(&rdot, &rt);
    let w = expand_mat(g, &w)?;
    let omega = g.unskew(&w);
    let wb = g.mat_mul(&rt, &rdot);
    let wb = expand_mat(g, &wb)?;
    let omega_body = g.unskew(&wb);
    let mut h = r;
    let mut h_body = r;
    for i in 0..3 {
        for k in 0..3 {
            h[i][k] = g.diff(omega[i], ad[k])?;
            h_body[i][k] = g.diff(omega_body[i], ad[k])?;
        }
    }
    let mut epsilon = omega;
    for i in 0..3 {
        epsilon[i] = td.apply(g, omega[i])?;
    }
    Ok(Orientation {
        r,
        omega,
        h,
        omega_body,
        h_body,
        epsilon,
    })
}
