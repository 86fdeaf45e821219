//! pgk-cbench: the C that pgk generates, linked into Rust, to time it against the
//! generated Rust in one process (`benches/c_vs_rust.rs`) and to check the two agree
//! (`tests/ffi.rs`).
//!
//! **Key design decision:** the build script generates the C of the `rpy` functions
//! `actuator_positions`, `mass_matrix`, `generalized_forces` and `inverse_dynamics` twice
//! from the same derivation as pgk-generated's Rust (every parameter symbolic, prefix
//! `pgkp_`; the default robot folded in, prefix `pgkd_`) and compiles it with the `cc`
//! crate. This crate is the only place the calls are `unsafe`: each is wrapped here in a
//! safe function with the generated Rust function's signature, fixed-size arrays in and
//! out, so the benchmark and the test call C and Rust the same way.
#![allow(
    unsafe_code,
    reason = "calls of the generated C through FFI, each wrapped in a safe function over fixed-size arrays"
)]

use pgk_params::{ELEMENTS, Element, Params};

/// How the C was built: compiler, flags, and the Rust side's flags.
pub mod build_info {
    include!(concat!(env!("OUT_DIR"), "/build_info.rs"));
}

/// The robot parameters as the parametric C reads them: the C struct `pgkp_params`, which
/// is the `ELEMENTS` doubles of [`Element::all`] in order (the build script checks that
/// the generated struct is laid out so).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct CParams {
    values: [f64; ELEMENTS],
}

impl From<&Params> for CParams {
    fn from(p: &Params) -> CParams {
        CParams {
            values: Element::all().map(|e| e.get(p)),
        }
    }
}

mod ffi {
    use super::CParams;

    // The generated prototypes (`pgk_param.h`, `pgk_folded.h` in OUT_DIR): inputs
    // `const double *` (and `const pgkp_params *`), outputs `double *restrict`.
    unsafe extern "C" {
        pub fn pgkp_actuator_positions(
            p: *const CParams,
            x: *const f64,
            q: *mut f64,
            reach: *mut f64,
        );
        pub fn pgkp_mass_matrix(p: *const CParams, x: *const f64, m: *mut f64, reach: *mut f64);
        pub fn pgkp_generalized_forces(
            p: *const CParams,
            x: *const f64,
            xd: *const f64,
            xdd: *const f64,
            wrench: *const f64,
            gf: *mut f64,
            reach: *mut f64,
        );
        pub fn pgkp_inverse_dynamics(
            p: *const CParams,
            x: *const f64,
            xd: *const f64,
            xdd: *const f64,
            wrench: *const f64,
            q: *mut f64,
            j: *mut f64,
            w: *mut f64,
            fs: *mut f64,
            reach: *mut f64,
        );
        pub fn pgkd_actuator_positions(x: *const f64, q: *mut f64, reach: *mut f64);
        pub fn pgkd_mass_matrix(x: *const f64, m: *mut f64, reach: *mut f64);
        pub fn pgkd_generalized_forces(
            x: *const f64,
            xd: *const f64,
            xdd: *const f64,
            wrench: *const f64,
            gf: *mut f64,
            reach: *mut f64,
        );
        pub fn pgkd_inverse_dynamics(
            x: *const f64,
            xd: *const f64,
            xdd: *const f64,
            wrench: *const f64,
            q: *mut f64,
            j: *mut f64,
            w: *mut f64,
            fs: *mut f64,
            reach: *mut f64,
        );
    }
}

/// The parametric C (`pgkp_*`), with the signatures of `pgk_generated::rpy`.
pub mod parametric {
    use super::{CParams, ffi};

    /// Actuator positions q (m) and reach margins; `pgk_generated::rpy::actuator_positions`.
    pub fn actuator_positions(p: &CParams, x: &[f64; 6], q: &mut [f64; 6], reach: &mut [f64; 6]) {
        // SAFETY: the C reads 6 doubles of x and the parameter struct (which CParams is, by
        // the build script's layout check) and writes 6 doubles to each output; the
        // references are valid for those sizes, and the two `&mut` do not alias (restrict).
        unsafe { ffi::pgkp_actuator_positions(p, x.as_ptr(), q.as_mut_ptr(), reach.as_mut_ptr()) }
    }

    /// Mass matrix M (row-major) and reach margins; `pgk_generated::rpy::mass_matrix`.
    pub fn mass_matrix(p: &CParams, x: &[f64; 6], m: &mut [f64; 36], reach: &mut [f64; 6]) {
        // SAFETY: reads 6 doubles of x and the struct, writes 36 to m and 6 to reach; the
        // references hold those sizes and the outputs do not alias.
        unsafe { ffi::pgkp_mass_matrix(p, x.as_ptr(), m.as_mut_ptr(), reach.as_mut_ptr()) }
    }

    /// Generalized forces Q and reach margins; `pgk_generated::rpy::generalized_forces`.
    pub fn generalized_forces(
        p: &CParams,
        x: &[f64; 6],
        xd: &[f64; 6],
        xdd: &[f64; 6],
        wrench: &[f64; 6],
        gf: &mut [f64; 6],
        reach: &mut [f64; 6],
    ) {
        // SAFETY: reads 6 doubles of each array input and the struct, writes 6 to each
        // output; the references hold those sizes and the outputs do not alias.
        unsafe {
            ffi::pgkp_generalized_forces(
                p,
                x.as_ptr(),
                xd.as_ptr(),
                xdd.as_ptr(),
                wrench.as_ptr(),
                gf.as_mut_ptr(),
                reach.as_mut_ptr(),
            )
        }
    }

    /// q, the twist Jacobian J (row-major), W − W_ext, f_s and reach margins;
    /// `pgk_generated::rpy::inverse_dynamics`.
    #[expect(
        clippy::too_many_arguments,
        reason = "the generated function's signature"
    )]
    pub fn inverse_dynamics(
        p: &CParams,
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
        // SAFETY: reads 6 doubles of each array input and the struct, writes 6 to q, w, fs
        // and reach and 36 to j; the references hold those sizes and the five outputs are
        // distinct `&mut`, so they do not alias.
        unsafe {
            ffi::pgkp_inverse_dynamics(
                p,
                x.as_ptr(),
                xd.as_ptr(),
                xdd.as_ptr(),
                wrench.as_ptr(),
                q.as_mut_ptr(),
                j.as_mut_ptr(),
                w.as_mut_ptr(),
                fs.as_mut_ptr(),
                reach.as_mut_ptr(),
            )
        }
    }
}

/// The C with the default robot folded in (`pgkd_*`), with the signatures of
/// `pgk_generated::rpy_default`.
pub mod folded {
    use super::ffi;

    /// Actuator positions q (m) and reach margins.
    pub fn actuator_positions(x: &[f64; 6], q: &mut [f64; 6], reach: &mut [f64; 6]) {
        // SAFETY: reads 6 doubles of x, writes 6 to each output; sizes hold, no aliasing.
        unsafe { ffi::pgkd_actuator_positions(x.as_ptr(), q.as_mut_ptr(), reach.as_mut_ptr()) }
    }

    /// Mass matrix M (row-major) and reach margins.
    pub fn mass_matrix(x: &[f64; 6], m: &mut [f64; 36], reach: &mut [f64; 6]) {
        // SAFETY: reads 6 doubles of x, writes 36 to m and 6 to reach; sizes hold, no
        // aliasing.
        unsafe { ffi::pgkd_mass_matrix(x.as_ptr(), m.as_mut_ptr(), reach.as_mut_ptr()) }
    }

    /// Generalized forces Q and reach margins.
    pub fn generalized_forces(
        x: &[f64; 6],
        xd: &[f64; 6],
        xdd: &[f64; 6],
        wrench: &[f64; 6],
        gf: &mut [f64; 6],
        reach: &mut [f64; 6],
    ) {
        // SAFETY: reads 6 doubles of each input, writes 6 to each output; sizes hold, no
        // aliasing.
        unsafe {
            ffi::pgkd_generalized_forces(
                x.as_ptr(),
                xd.as_ptr(),
                xdd.as_ptr(),
                wrench.as_ptr(),
                gf.as_mut_ptr(),
                reach.as_mut_ptr(),
            )
        }
    }

    /// q, J (row-major), W − W_ext, f_s and reach margins.
    #[expect(
        clippy::too_many_arguments,
        reason = "the generated function's signature"
    )]
    pub fn inverse_dynamics(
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
        // SAFETY: reads 6 doubles of each input, writes 6 to q, w, fs, reach and 36 to j;
        // sizes hold and the five outputs are distinct `&mut`.
        unsafe {
            ffi::pgkd_inverse_dynamics(
                x.as_ptr(),
                xd.as_ptr(),
                xdd.as_ptr(),
                wrench.as_ptr(),
                q.as_mut_ptr(),
                j.as_mut_ptr(),
                w.as_mut_ptr(),
                fs.as_mut_ptr(),
                reach.as_mut_ptr(),
            )
        }
    }
}
