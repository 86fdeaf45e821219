//! Orientation conventions (docs/model.md section 1): the rotation matrix `R(a)` (oxyz → OXYZ),
//! the matrix `H(a)` with `ω = H·ȧ` (eq. 10 for `zxz`) and its time derivative `Ḣ(a, ȧ)`, so
//! that `ε = H·ä + Ḣ·ȧ` (eq. 11). Written out by hand from the elementary rotations.

use nalgebra::{Matrix3, Vector3};

use pgk_params::Convention;

/// Rotation matrix `R(a)` mapping oxyz coordinates to OXYZ (docs/model.md section 1, eq. 3).
/// `a` in rad.
pub fn rotation(convention: Convention, a: &Vector3<f64>) -> Matrix3<f64> {
    match convention {
        Convention::Rpy => {
            // R = Rz(γ)·Ry(β)·Rx(α), a = (α, β, γ).
            let (sa, ca) = a[0].sin_cos();
            let (sb, cb) = a[1].sin_cos();
            let (sg, cg) = a[2].sin_cos();
            Matrix3::new(
                cg * cb,
                cg * sb * sa - sg * ca,
                cg * sb * ca + sg * sa,
                sg * cb,
                sg * sb * sa + cg * ca,
                sg * sb * ca - cg * sa,
                -sb,
                cb * sa,
                cb * ca,
            )
        }
        Convention::Zxz => {
            // R = Rz(ψ)·Rx(θ)·Rz(φ), a = (ψ, φ, θ).
            let (sp, cp) = a[0].sin_cos();
            let (sf, cf) = a[1].sin_cos();
            let (st, ct) = a[2].sin_cos();
            Matrix3::new(
                cp * cf - sp * ct * sf,
                -cp * sf - sp * ct * cf,
                sp * st,
                sp * cf + cp * ct * sf,
                -sp * sf + cp * ct * cf,
                -cp * st,
                st * sf,
                st * cf,
                ct,
            )
        }
    }
}

/// `H(a)` with `ω = H·ȧ`, ω the platform's angular velocity in OXYZ (rad/s), ȧ the angle
/// rates (rad/s). Its columns are the rotation axes of the three elementary rotations, in
/// OXYZ: for `rpy` `ω = α̇·Rz(γ)Ry(β)e_x + β̇·Rz(γ)e_y + γ̇·e_z`; for `zxz` (eq. 10)
/// `ω = ψ̇·e_z + φ̇·Rz(ψ)Rx(θ)e_z + θ̇·Rz(ψ)e_x`.
pub fn h(convention: Convention, a: &Vector3<f64>) -> Matrix3<f64> {
    match convention {
        Convention::Rpy => {
            let (sb, cb) = a[1].sin_cos();
            let (sg, cg) = a[2].sin_cos();
            Matrix3::new(cb * cg, -sg, 0.0, cb * sg, cg, 0.0, -sb, 0.0, 1.0)
        }
        Convention::Zxz => {
            let (sp, cp) = a[0].sin_cos();
            let (st, ct) = a[2].sin_cos();
            Matrix3::new(0.0, sp * st, cp, 0.0, -cp * st, sp, 1.0, ct, 0.0)
        }
    }
}

/// `Ḣ = dH/dt` along the angle rates `ad` (rad/s), so that the angular acceleration is
/// `ε = H·ä + Ḣ·ȧ` (docs/model.md section 1; eq. 11 for `zxz`, with ε_y's last term
/// θ̇·ψ̇·cos ψ).
pub fn h_dot(convention: Convention, a: &Vector3<f64>, ad: &Vector3<f64>) -> Matrix3<f64> {
    match convention {
        Convention::Rpy => {
            let (sb, cb) = a[1].sin_cos();
            let (sg, cg) = a[2].sin_cos();
            let (bd, gd) = (ad[1], ad[2]);
            Matrix3::new(
                -sb * cg * bd - cb * sg * gd,
                -cg * gd,
                0.0,
                -sb * sg * bd + cb * cg * gd,
                -sg * gd,
                0.0,
                -cb * bd,
                0.0,
                0.0,
            )
        }
        Convention::Zxz => {
            let (sp, cp) = a[0].sin_cos();
            let (st, ct) = a[2].sin_cos();
            let (pd, td) = (ad[0], ad[2]);
            Matrix3::new(
                0.0,
                cp * st * pd + sp * ct * td,
                -sp * pd,
                0.0,
                sp * st * pd - cp * ct * td,
                cp * pd,
                0.0,
                -st * td,
                0.0,
            )
        }
    }
}
