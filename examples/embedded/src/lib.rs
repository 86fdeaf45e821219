//! A firmware-style `no_std` static library over pgk-generated without `std`: the
//! generated dynamics with `libm` math, exported with C linkage for a controller's main
//! loop. Build: `cargo build --release --manifest-path examples/embedded/Cargo.toml`.
//!
//! Every function takes and fills fixed-size arrays; nothing allocates (there is no
//! allocator here at all), and nothing can panic except through a bug, which this
//! library turns into a halt.
#![no_std]
#![deny(missing_docs)]
#![allow(unsafe_code, reason = "#[no_mangle] exports the functions for the firmware's linker")]

use pgk_generated::{Convention, Params, Robot, Vector6, rpy, rpy_default, rpy_default_f32};

/// Inverse dynamics of the default robot (numbers folded in), in twist coordinates:
/// actuator positions `q` (m), the twist Jacobian `j` (row-major, `q̇ = J·(v_P, ω)`), the
/// platform's net wrench `w` about P and the sliders' forces `fs`, so that
/// `τ = J⁻ᵀ·w + fs`; and the reach margins.
#[unsafe(no_mangle)]
pub extern "C" fn pgk_default_inverse_dynamics(
    x: &[f64; 6],
    xd: &[f64; 6],
    xdd: &[f64; 6],
    wrench: &[f64; 6],
    q: &mut [f64; 6],
    j: &mut [f64; 36],
    w: &mut [f64; 6],
    fs: &mut [f64; 6],
    reach: &mut [f64; 6],
) {
    rpy_default::inverse_dynamics(x, xd, xdd, wrench, q, j, w, fs, reach);
}

/// [`pgk_default_inverse_dynamics`] in single precision (`f32` inputs, outputs and
/// arithmetic, math from libm's `sqrtf`/`sinf`/`cosf`), for single-precision FPUs.
#[unsafe(no_mangle)]
pub extern "C" fn pgk_default_inverse_dynamics_f32(
    x: &[f32; 6],
    xd: &[f32; 6],
    xdd: &[f32; 6],
    wrench: &[f32; 6],
    q: &mut [f32; 6],
    j: &mut [f32; 36],
    w: &mut [f32; 6],
    fs: &mut [f32; 6],
    reach: &mut [f32; 6],
) {
    rpy_default_f32::inverse_dynamics(x, xd, xdd, wrench, q, j, w, fs, reach);
}

/// Mass matrix of the default robot (row-major) and the reach margins.
#[unsafe(no_mangle)]
pub extern "C" fn pgk_default_mass_matrix(x: &[f64; 6], m: &mut [f64; 36], reach: &mut [f64; 6]) {
    rpy_default::mass_matrix(x, m, reach);
}

/// Mass matrix for any robot parameters (row-major) and the reach margins.
#[unsafe(no_mangle)]
pub extern "C" fn pgk_mass_matrix(p: &Params, x: &[f64; 6], m: &mut [f64; 36], reach: &mut [f64; 6]) {
    rpy::mass_matrix(p, x, m, reach);
}

/// Actuator forces τ (N) of the default robot through the checked API; returns 0 on
/// success and a non-zero code when the pose is unreachable, leaves a stroke, or is
/// singular (τ is then left untouched).
#[unsafe(no_mangle)]
pub extern "C" fn pgk_default_actuator_forces(
    x: &[f64; 6],
    xd: &[f64; 6],
    xdd: &[f64; 6],
    wrench: &[f64; 6],
    tau: &mut [f64; 6],
) -> i32 {
    let Ok(robot) = Robot::new(Params::default(), Convention::Rpy) else { return 1 };
    let v = |a: &[f64; 6]| Vector6::from(*a);
    match robot.actuator_forces(&v(x), &v(xd), &v(xdd), &v(wrench)) {
        Ok(t) => {
            *tau = t.into();
            0
        }
        Err(_) => 2,
    }
}

#[panic_handler]
fn halt(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
