//! pgk-generated: the 6-PGK robot's inverse kinematics and dynamics, generated at build
//! time from the Lagrangian by pgk-codegen (see ARCHITECTURE.md), with a small
//! hand-written API on top.
//!
//! **Key design decision:** the generated functions ([`rpy`], [`zxz`]) are flat,
//! straight-line code over fixed-size arrays: no allocation, no indexing that can panic,
//! no branches. They take all robot parameters at run time (one build serves every
//! geometry), in the [`Params`] layout that the generator and this crate share through
//! pgk-params. Everything that can fail (an unreachable pose, a stroke violation, a
//! singular Jacobian, a non-finite input) is checked by the hand-written [`Robot`] API,
//! which returns a typed [`Error`].
//!
//! `no_std`: turn off the default `std` feature and the math functions come from `libm`.
//!
//! Batched evaluation: the `batch` feature adds `rpy_lanes` and `zxz_lanes` (the functions
//! that simulations and studies call, over `Lane`, one state per SIMD lane) and the
//! checked API over slices of states (`Robot::mass_matrix_batch`, …,
//! `Robot::evaluation_batch`), each state's result bit-identical to the scalar API's. On
//! `x86_64` with `std` they run code compiled for AVX2 and FMA when the CPU has them
//! (detected at run time; `lane_code`).
//!
//! Single precision: the `f32` feature adds `rpy_f32`, `zxz_f32` and `rpy_default_f32`,
//! the same functions over `f32` (behind a feature because they double this crate's
//! compile time).
#![no_std]
#![deny(missing_docs)]
// The one `unsafe` is the call of the AVX2 copy of the batched kernels (dispatch.rs).
#![deny(unsafe_code)]

#[cfg(feature = "std")]
extern crate std;

#[cfg(feature = "batch")]
mod batch;
mod derivatives;
#[cfg(feature = "batch")]
mod derivatives_batch;
#[cfg(feature = "batch")]
mod dispatch;
mod error;
mod evaluation;
mod forward;
#[cfg(feature = "batch")]
mod lanes;
mod lu;
#[cfg(feature = "batch")]
mod lu_lanes;
mod regressor;
#[cfg(feature = "batch")]
mod regressor_batch;
mod robot;
#[cfg(feature = "batch")]
mod spd_lanes;
#[cfg(feature = "batch")]
mod trig;

pub use derivatives::{
    ForwardDynamicsDerivatives, InverseDynamicsDerivatives, ResidualDerivatives,
};
#[cfg(all(feature = "batch", feature = "std"))]
pub use dispatch::with_baseline_lanes;
#[cfg(feature = "batch")]
pub use dispatch::{LaneCode, lane_code};
pub use error::Error;
pub use evaluation::{DynamicState, Evaluation};
pub use forward::{FkOptions, FkSolution, State};
#[cfg(feature = "batch")]
pub use lanes::{LANES, Lane};
pub use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
pub use pgk_params::{Convention, Design, LEGS, Params, standard};
pub use regressor::Regressor;
pub use robot::{ActuatorForces, Forces, MAX_CONDITION, Robot};
#[cfg(feature = "batch")]
pub use spd_lanes::{gram_lanes, shifted_cholesky_solve};
#[cfg(feature = "batch")]
pub use trig::lanes_sin_cos;

/// Generated functions for the `rpy` convention (roll α, pitch β, yaw γ;
/// `R = Rz(γ)·Ry(β)·Rx(α)`; docs/model.md section 1). Inputs: `p` robot parameters, `x` pose
/// `(X, Y, Z, α, β, γ)` (m, rad), `xd` its rates, `xdd` its accelerations, `wrench`
/// `(F, N)` at P in OXYZ (N, N·m). Matrices are written row-major. Every leg function also
/// writes `reach`, `b_i² − c_i` per leg, negative where leg i cannot reach the pose.
#[allow(clippy::all, clippy::pedantic, reason = "generated code")]
pub mod rpy {
    use pgk_params::Params;
    include!(concat!(env!("OUT_DIR"), "/rpy.rs"));
}

/// Generated functions for the `zxz` convention of the paper's eq. 3 (`(ψ, φ, θ)`,
/// `R = Rz(ψ)·Rx(θ)·Rz(φ)`); same signatures as [`rpy`].
#[allow(clippy::all, clippy::pedantic, reason = "generated code")]
pub mod zxz {
    use pgk_params::Params;
    include!(concat!(env!("OUT_DIR"), "/zxz.rs"));
}

/// A specialised build: the `rpy` functions with the default robot's numbers (docs/model.md
/// section 7, `Params::default()`) folded in as constants, so they take no `p`. For
/// controllers of one robot, and to measure what folding gains (BENCHMARKS.md).
///
/// With the feature `specialised` only (the command does not use it).
#[cfg(feature = "specialised")]
#[allow(clippy::all, clippy::pedantic, reason = "generated code")]
pub mod rpy_default {
    include!(concat!(env!("OUT_DIR"), "/rpy_default.rs"));
}

/// Single precision: the functions of [`rpy`], printed from the same lowered program with
/// `f32` inputs, outputs, constants (each the `f32` nearest to the `f64` constant) and math
/// (`f32` methods with `std`, libm's `sqrtf`/`sinf`/`cosf` without). Same signatures,
/// units and frames as [`rpy`], over `[f32; N]` and [`Params<f32>`](Params)
/// ([`Params::to_f32`]). For single-precision FPUs (Cortex-M4F/M7-class). Accuracy
/// against `f64`, measured in docs/codegen.md ("Single precision"): along the paper's motions q
/// and M to 1e-7 relative (norm-wise), τ (after an f32 solve of Jᵀ) to 2e-6; the error
/// grows with the twist Jacobian's condition number (τ about cond₂(J)·2e-7).
#[cfg(feature = "f32")]
#[allow(clippy::all, clippy::pedantic, reason = "generated code")]
pub mod rpy_f32 {
    /// The `f32` parameter layout the functions read.
    type Params = pgk_params::Params<f32>;
    include!(concat!(env!("OUT_DIR"), "/rpy_f32.rs"));
}

/// Single precision: the functions of [`zxz`] over `f32`, as [`rpy_f32`] is to [`rpy`].
#[cfg(feature = "f32")]
#[allow(clippy::all, clippy::pedantic, reason = "generated code")]
pub mod zxz_f32 {
    /// The `f32` parameter layout the functions read.
    type Params = pgk_params::Params<f32>;
    include!(concat!(env!("OUT_DIR"), "/zxz_f32.rs"));
}

/// Single precision: the functions of [`rpy_default`] (the default robot's numbers folded
/// in, each rounded to the nearest `f32`) over `f32`, as [`rpy_f32`] is to [`rpy`].
/// With the features `f32` and `specialised`.
#[cfg(all(feature = "f32", feature = "specialised"))]
#[allow(clippy::all, clippy::pedantic, reason = "generated code")]
pub mod rpy_default_f32 {
    include!(concat!(env!("OUT_DIR"), "/rpy_default_f32.rs"));
}

/// The public batched functions of a `*_lanes` module over its `kernels`, one
/// [`dispatch::dispatched!`] wrapper each (the signatures are the generated ones; a
/// mismatch does not compile).
#[cfg(feature = "batch")]
macro_rules! lane_kernels {
    ($scalar:ident) => {
        crate::dispatch::dispatched! {
            #[doc = concat!("[`crate::", stringify!($scalar), "::actuator_positions`] over lanes: [`kernels::actuator_positions`] compiled for the CPU ([`crate::lane_code`]).")]
            fn actuator_positions(p: &Params, x: &[Lane; 6], q: &mut [Lane; 6], reach: &mut [Lane; 6])
                = kernels::actuator_positions, {
                crate::lanes::per_lane!(
                    crate::$scalar::actuator_positions; p; x; q => q1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::actuator_velocities`] over lanes: [`kernels::actuator_velocities`] compiled for the CPU ([`crate::lane_code`]).")]
            fn actuator_velocities(
                p: &Params, x: &[Lane; 6], xd: &[Lane; 6], qd: &mut [Lane; 6], reach: &mut [Lane; 6]
            ) = kernels::actuator_velocities, {
                crate::lanes::per_lane!(
                    crate::$scalar::actuator_velocities; p; x, xd; qd => qd1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::actuator_accelerations`] over lanes: [`kernels::actuator_accelerations`] compiled for the CPU ([`crate::lane_code`]).")]
            fn actuator_accelerations(
                p: &Params, x: &[Lane; 6], xd: &[Lane; 6], xdd: &[Lane; 6],
                qdd: &mut [Lane; 6], reach: &mut [Lane; 6]
            ) = kernels::actuator_accelerations, {
                crate::lanes::per_lane!(
                    crate::$scalar::actuator_accelerations; p; x, xd, xdd;
                    qdd => qdd1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::mass_matrix`] over lanes: [`kernels::mass_matrix`] compiled for the CPU ([`crate::lane_code`]).")]
            fn mass_matrix(p: &Params, x: &[Lane; 6], m: &mut [Lane; 36], reach: &mut [Lane; 6])
                = kernels::mass_matrix, {
                crate::lanes::per_lane!(
                    crate::$scalar::mass_matrix; p; x; m => m1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::generalized_forces`] over lanes: [`kernels::generalized_forces`] compiled for the CPU ([`crate::lane_code`]).")]
            fn generalized_forces(
                p: &Params, x: &[Lane; 6], xd: &[Lane; 6], xdd: &[Lane; 6], wrench: &[Lane; 6],
                q: &mut [Lane; 6], reach: &mut [Lane; 6]
            ) = kernels::generalized_forces, {
                crate::lanes::per_lane!(
                    crate::$scalar::generalized_forces; p; x, xd, xdd, wrench;
                    q => q1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::inverse_dynamics`] over lanes: [`kernels::inverse_dynamics`] compiled for the CPU ([`crate::lane_code`]).")]
            fn inverse_dynamics(
                p: &Params, x: &[Lane; 6], xd: &[Lane; 6], xdd: &[Lane; 6], wrench: &[Lane; 6],
                q: &mut [Lane; 6], j: &mut [Lane; 36], pw: &mut [Lane; 6], fs: &mut [Lane; 6],
                reach: &mut [Lane; 6]
            ) = kernels::inverse_dynamics, {
                crate::lanes::per_lane!(
                    crate::$scalar::inverse_dynamics; p; x, xd, xdd, wrench;
                    q => q1, j => j1, pw => pw1, fs => fs1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::mass_matrix_massless_rods`] over lanes: [`kernels::mass_matrix_massless_rods`] compiled for the CPU ([`crate::lane_code`]).")]
            fn mass_matrix_massless_rods(p: &Params, x: &[Lane; 6], m: &mut [Lane; 36], reach: &mut [Lane; 6])
                = kernels::mass_matrix_massless_rods, {
                crate::lanes::per_lane!(
                    crate::$scalar::mass_matrix_massless_rods; p; x; m => m1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::generalized_forces_massless_rods`] over lanes: [`kernels::generalized_forces_massless_rods`] compiled for the CPU ([`crate::lane_code`]).")]
            fn generalized_forces_massless_rods(
                p: &Params, x: &[Lane; 6], xd: &[Lane; 6], xdd: &[Lane; 6], wrench: &[Lane; 6],
                q: &mut [Lane; 6], reach: &mut [Lane; 6]
            ) = kernels::generalized_forces_massless_rods, {
                crate::lanes::per_lane!(
                    crate::$scalar::generalized_forces_massless_rods; p; x, xd, xdd, wrench;
                    q => q1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::inverse_dynamics_massless_rods`] over lanes: [`kernels::inverse_dynamics_massless_rods`] compiled for the CPU ([`crate::lane_code`]).")]
            fn inverse_dynamics_massless_rods(
                p: &Params, x: &[Lane; 6], xd: &[Lane; 6], xdd: &[Lane; 6], wrench: &[Lane; 6],
                q: &mut [Lane; 6], j: &mut [Lane; 36], pw: &mut [Lane; 6], fs: &mut [Lane; 6],
                reach: &mut [Lane; 6]
            ) = kernels::inverse_dynamics_massless_rods, {
                crate::lanes::per_lane!(
                    crate::$scalar::inverse_dynamics_massless_rods; p; x, xd, xdd, wrench;
                    q => q1, j => j1, pw => pw1, fs => fs1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::simulation_terms_massless_rods`] over lanes: [`kernels::simulation_terms_massless_rods`] compiled for the CPU ([`crate::lane_code`]).")]
            fn simulation_terms_massless_rods(
                p: &Params, x: &[Lane; 6], xd: &[Lane; 6], xdd: &[Lane; 6], wrench: &[Lane; 6],
                q: &mut [Lane; 6], qd: &mut [Lane; 6], qdd: &mut [Lane; 6], j: &mut [Lane; 36],
                pw: &mut [Lane; 6], fs: &mut [Lane; 6], r: &mut [Lane; 9], s: &mut [Lane; 18],
                reach: &mut [Lane; 6]
            ) = kernels::simulation_terms_massless_rods, {
                crate::lanes::per_lane!(
                    crate::$scalar::simulation_terms_massless_rods; p; x, xd, xdd, wrench;
                    q => q1, qd => qd1, qdd => qdd1, j => j1, pw => pw1, fs => fs1,
                    r => r1, s => s1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::simulation_terms`] over lanes: [`kernels::simulation_terms`] compiled for the CPU ([`crate::lane_code`]).")]
            fn simulation_terms(
                p: &Params, x: &[Lane; 6], xd: &[Lane; 6], xdd: &[Lane; 6], wrench: &[Lane; 6],
                q: &mut [Lane; 6], qd: &mut [Lane; 6], qdd: &mut [Lane; 6], j: &mut [Lane; 36],
                pw: &mut [Lane; 6], fs: &mut [Lane; 6], r: &mut [Lane; 9], s: &mut [Lane; 18],
                reach: &mut [Lane; 6]
            ) = kernels::simulation_terms, {
                crate::lanes::per_lane!(
                    crate::$scalar::simulation_terms; p; x, xd, xdd, wrench;
                    q => q1, qd => qd1, qdd => qdd1, j => j1, pw => pw1, fs => fs1,
                    r => r1, s => s1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::regressor_terms`] over lanes: [`kernels::regressor_terms`] compiled for the CPU ([`crate::lane_code`]).")]
            fn regressor_terms(
                p: &Params, x: &[Lane; 6], xd: &[Lane; 6], xdd: &[Lane; 6],
                q: &mut [Lane; 6], qd: &mut [Lane; 6], j: &mut [Lane; 36],
                yw: &mut [Lane; 96], ys: &mut [Lane; 18], reach: &mut [Lane; 6]
            ) = kernels::regressor_terms, {
                crate::lanes::per_lane!(
                    crate::$scalar::regressor_terms; p; x, xd, xdd;
                    q => q1, qd => qd1, j => j1, yw => yw1, ys => ys1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::platform_twist_partials`] over lanes: [`kernels::platform_twist_partials`] compiled for the CPU ([`crate::lane_code`]).")]
            fn platform_twist_partials(
                p: &Params, x: &[Lane; 6], xd: &[Lane; 6], xdd: &[Lane; 6], wrench: &[Lane; 6],
                motion: &mut [Lane; 15], rho: &mut [Lane; 6], d: &mut [Lane; 108]
            ) = kernels::platform_twist_partials, {
                crate::lanes::per_lane!(
                    crate::$scalar::platform_twist_partials; p; x, xd, xdd, wrench;
                    motion => motion1, rho => rho1, d => d1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::leg_twist_partials`] over lanes: [`kernels::leg_twist_partials`] compiled for the CPU ([`crate::lane_code`]).")]
            fn leg_twist_partials(
                p: &Params, x: &[Lane; 6], xd: &[Lane; 6], xdd: &[Lane; 6], motion: &[Lane; 15],
                tau: &[Lane; 1], rho: &mut [Lane; 6], d: &mut [Lane; 108], dqd: &mut [Lane; 18],
                reach: &mut [Lane; 1]
            ) = kernels::leg_twist_partials, {
                crate::lanes::per_lane!(
                    crate::$scalar::leg_twist_partials; p; x, xd, xdd, motion, tau;
                    rho => rho1, d => d1, dqd => dqd1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::leg_twist_partials_massless_rods`] over lanes: [`kernels::leg_twist_partials_massless_rods`] compiled for the CPU ([`crate::lane_code`]).")]
            fn leg_twist_partials_massless_rods(
                p: &Params, x: &[Lane; 6], xd: &[Lane; 6], xdd: &[Lane; 6], motion: &[Lane; 15],
                tau: &[Lane; 1], rho: &mut [Lane; 6], d: &mut [Lane; 108], dqd: &mut [Lane; 18],
                reach: &mut [Lane; 1]
            ) = kernels::leg_twist_partials_massless_rods, {
                crate::lanes::per_lane!(
                    crate::$scalar::leg_twist_partials_massless_rods; p; x, xd, xdd, motion, tau;
                    rho => rho1, d => d1, dqd => dqd1, reach => reach1
                )
            }
            #[doc = concat!("[`crate::", stringify!($scalar), "::pose_partials`] over lanes: [`kernels::pose_partials`] compiled for the CPU ([`crate::lane_code`]).")]
            fn pose_partials(
                x: &[Lane; 6], xd: &[Lane; 6], xdd: &[Lane; 6], rho: &[Lane; 6],
                tw: &[Lane; 108], twq: &[Lane; 108], r: &mut [Lane; 6], dr_dx: &mut [Lane; 36],
                dr_dxd: &mut [Lane; 36], m: &mut [Lane; 36], l: &mut [Lane; 36],
                dqd_dx: &mut [Lane; 36]
            ) = kernels::pose_partials, {
                crate::lanes::per_lane!(
                    crate::$scalar::pose_partials; ; x, xd, xdd, rho, tw, twq;
                    r => r1, dr_dx => dr_dx1, dr_dxd => dr_dxd1, m => m1, l => l1,
                    dqd_dx => dqd_dx1
                )
            }
        }
    };
}

/// Batched functions of [`rpy`]: `actuator_positions`, `actuator_velocities`,
/// `actuator_accelerations`, `mass_matrix`, `generalized_forces`, `inverse_dynamics`,
/// `simulation_terms`, `regressor_terms` and the residual derivatives' pieces
/// (`platform_twist_partials`, `leg_twist_partials`, `pose_partials`), printed from the same lowered program over [`Lane`], one state per lane (structure of
/// arrays: `x[i].0[k]` is element `i` of state `k`'s pose). Same arguments, units and
/// frames as [`rpy`]'s; the parameters stay one [`Params`]. Each lane's results are
/// bit-identical to [`rpy`]'s function on that lane's state. Each call runs the copy
/// compiled for the CPU ([`lane_code`]: AVX2 and FMA when `x86_64` with `std` has them).
/// The checked API over slices of states is `Robot::…_batch`.
#[cfg(feature = "batch")]
#[allow(clippy::all, clippy::pedantic, reason = "generated code")]
pub mod rpy_lanes {
    use crate::Lane;
    use pgk_params::Params;
    /// The generated functions themselves (`#[inline(always)]`, so a caller compiles them
    /// for its own target features): their documentation has each output and its units.
    /// The functions of the parent module run them compiled for the CPU.
    pub mod kernels {
        use crate::Lane;
        use pgk_params::Params;
        include!(concat!(env!("OUT_DIR"), "/rpy_lanes.rs"));
    }
    lane_kernels!(rpy);
}

/// Batched functions of [`zxz`], as [`rpy_lanes`] is to [`rpy`].
#[cfg(feature = "batch")]
#[allow(clippy::all, clippy::pedantic, reason = "generated code")]
pub mod zxz_lanes {
    use crate::Lane;
    use pgk_params::Params;
    /// The generated functions themselves (`#[inline(always)]`, so a caller compiles them
    /// for its own target features): their documentation has each output and its units.
    /// The functions of the parent module run them compiled for the CPU.
    pub mod kernels {
        use crate::Lane;
        use pgk_params::Params;
        include!(concat!(env!("OUT_DIR"), "/zxz_lanes.rs"));
    }
    lane_kernels!(zxz);
}
