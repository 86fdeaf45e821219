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
//!
//! Optionally (`PGK_CASADI_PARAMETRIC_C` set at build time) it also links CasADi's C of the
//! inverse dynamics with the robot's numbers an input (module `casadi`, cfg
//! `pgk_casadi_parametric`), which `benches/casadi_parametric.rs` checks and times against
//! `pgk_generated::Robot`.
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

/// CasADi's C of the inverse dynamics with the robot's numbers an input, as pgk's Rust
/// API reads them (`benches/casadi/generate.py --parametric`, BENCHMARKS.md, "CasADi
/// against pgk"): present only when the build script compiled it (`PGK_CASADI_PARAMETRIC_C`
/// set at build time, cfg `pgk_casadi_parametric`). Each function takes
/// `(x, ẋ, ẍ, w, p)` and writes dense outputs, the 6×6 Jacobians column-major.
#[cfg(pgk_casadi_parametric)]
pub mod casadi {
    use pgk_params::{LEGS, Params};

    /// The length of CasADi's parameter input `p`.
    pub const PARAMETERS: usize = 13 * LEGS + 9;

    /// CasADi's `p` from `params`, generate.py's layout: per leg `i` at `13 i` the base
    /// point `B_i` (3), guide `u_i` (3), joint `c_i` (3), `ρ_i`, `σ_i`, slider mass `m_i`,
    /// rotor mass `m_r,i`; then at 78 `m_o`, `J` (3), `m_p`, the tool point `p` (3), `g`.
    /// The rods' masses are not in it (CasADi's models have massless rods).
    pub fn parameters(params: &Params) -> [f64; PARAMETERS] {
        let mut v = [0.0; PARAMETERS];
        for i in 0..LEGS {
            let k = 13 * i;
            v[k..k + 3].copy_from_slice(&params.base[i]);
            v[k + 3..k + 6].copy_from_slice(&params.guide[i]);
            v[k + 6..k + 9].copy_from_slice(&params.joint[i]);
            v[k + 9] = params.rod[i];
            v[k + 10] = params.branch[i];
            v[k + 11] = params.slider_mass[i];
            v[k + 12] = params.rotor_mass[i];
        }
        let k = 13 * LEGS;
        v[k] = params.platform_mass;
        v[k + 1..k + 4].copy_from_slice(&params.inertia);
        v[k + 4] = params.payload_mass;
        v[k + 5..k + 8].copy_from_slice(&params.tool);
        v[k + 8] = params.gravity;
        v
    }

    /// τ and its three Jacobians as CasADi writes them (each 6×6 column-major: entry
    /// `(i, j)` at `6 j + i`).
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct Jacobians {
        /// τ (N).
        pub tau: [f64; 6],
        /// ∂τ/∂x.
        pub d_pose: [f64; 36],
        /// ∂τ/∂ẋ.
        pub d_vel: [f64; 36],
        /// ∂τ/∂ẍ.
        pub d_acc: [f64; 36],
    }

    impl Jacobians {
        /// All zero.
        pub const ZERO: Jacobians = Jacobians {
            tau: [0.0; 6],
            d_pose: [0.0; 36],
            d_vel: [0.0; 36],
            d_acc: [0.0; 36],
        };
    }

    /// Which of generate.py's two models.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Model {
        /// The compact Newton–Euler and virtual-power form (`casadi_par_id*`).
        NewtonEuler,
        /// The Lagrangian form (`casadi_par_lag_id*`).
        Lagrangian,
    }

    /// CasADi's `casadi_int` and `casadi_real` (the generated header's defaults).
    type Int = i64;
    /// A generated function: `(arg, res, iw, w, mem)`, 0 on success.
    type Function =
        unsafe extern "C" fn(*const *const f64, *const *mut f64, *mut Int, *mut f64, i32) -> i32;
    /// Its work sizes: `(sz_arg, sz_res, sz_iw, sz_w)`.
    type Work = unsafe extern "C" fn(*mut Int, *mut Int, *mut Int, *mut Int) -> i32;

    mod ffi {
        use super::Int;

        // casadi_par_id.h.
        unsafe extern "C" {
            pub fn casadi_par_id(
                arg: *const *const f64,
                res: *const *mut f64,
                iw: *mut Int,
                w: *mut f64,
                mem: i32,
            ) -> i32;
            pub fn casadi_par_id_jac3(
                arg: *const *const f64,
                res: *const *mut f64,
                iw: *mut Int,
                w: *mut f64,
                mem: i32,
            ) -> i32;
            pub fn casadi_par_lag_id(
                arg: *const *const f64,
                res: *const *mut f64,
                iw: *mut Int,
                w: *mut f64,
                mem: i32,
            ) -> i32;
            pub fn casadi_par_lag_id_jac3(
                arg: *const *const f64,
                res: *const *mut f64,
                iw: *mut Int,
                w: *mut f64,
                mem: i32,
            ) -> i32;
            pub fn casadi_par_id_work(a: *mut Int, r: *mut Int, i: *mut Int, w: *mut Int) -> i32;
            pub fn casadi_par_id_jac3_work(
                a: *mut Int,
                r: *mut Int,
                i: *mut Int,
                w: *mut Int,
            ) -> i32;
            pub fn casadi_par_lag_id_work(
                a: *mut Int,
                r: *mut Int,
                i: *mut Int,
                w: *mut Int,
            ) -> i32;
            pub fn casadi_par_lag_id_jac3_work(
                a: *mut Int,
                r: *mut Int,
                i: *mut Int,
                w: *mut Int,
            ) -> i32;
        }
    }

    /// The most argument and result pointers a function may use (5 inputs, 4 outputs, and
    /// room for scratch pointers if CasADi asks for them).
    const POINTERS: usize = 8;

    /// The four functions with work arrays large enough for each (sizes asked of CasADi
    /// once, in [`Casadi::new`]), so that the calls are safe.
    #[derive(Debug)]
    pub struct Casadi {
        iw: Vec<Int>,
        w: Vec<f64>,
    }

    impl Casadi {
        /// Asks every function its work sizes; an error if a function wants more argument
        /// or result pointers than `POINTERS`.
        pub fn new() -> Result<Casadi, String> {
            let works: [(&str, Work); 4] = [
                ("casadi_par_id", ffi::casadi_par_id_work),
                ("casadi_par_id_jac3", ffi::casadi_par_id_jac3_work),
                ("casadi_par_lag_id", ffi::casadi_par_lag_id_work),
                ("casadi_par_lag_id_jac3", ffi::casadi_par_lag_id_jac3_work),
            ];
            let (mut iw, mut w) = (0, 0);
            for (name, work) in works {
                let (mut a, mut r, mut i, mut v): (Int, Int, Int, Int) = (0, 0, 0, 0);
                // SAFETY: the function writes one integer through each pointer.
                unsafe { work(&mut a, &mut r, &mut i, &mut v) };
                let fits = |n: Int| usize::try_from(n).is_ok_and(|n| n <= POINTERS);
                if !fits(a) || !fits(r) {
                    return Err(format!("{name} wants {a} arguments and {r} results"));
                }
                iw = iw.max(usize::try_from(i).map_err(|_| format!("{name}: sz_iw {i}"))?);
                w = w.max(usize::try_from(v).map_err(|_| format!("{name}: sz_w {v}"))?);
            }
            Ok(Casadi {
                iw: vec![0; iw.max(1)],
                w: vec![0.0; w.max(1)],
            })
        }

        /// Calls `f` on the five inputs, writing `outputs`. The generated SX functions
        /// always return 0, so the status is not passed on.
        fn call(&mut self, f: Function, inputs: [*const f64; 5], outputs: &[*mut f64]) {
            let mut arg = [core::ptr::null::<f64>(); POINTERS];
            arg[..5].copy_from_slice(&inputs);
            let mut res = [core::ptr::null_mut::<f64>(); POINTERS];
            res[..outputs.len()].copy_from_slice(outputs);
            // SAFETY: `f` reads its inputs dense (6 doubles of x, ẋ, ẍ, w; PARAMETERS of p,
            // the callers' array sizes) and writes its outputs dense (6 for τ, 36 for each
            // Jacobian, the callers' sizes); it uses at most POINTERS argument and result
            // pointers and the work sizes it reported, checked in `new`.
            unsafe {
                f(
                    arg.as_ptr(),
                    res.as_ptr(),
                    self.iw.as_mut_ptr(),
                    self.w.as_mut_ptr(),
                    0,
                )
            };
        }

        /// `model`'s τ (`casadi_par_id` or `casadi_par_lag_id`).
        pub fn tau(
            &mut self,
            model: Model,
            [x, xd, xdd, wrench]: [&[f64; 6]; 4],
            p: &[f64; PARAMETERS],
            tau: &mut [f64; 6],
        ) {
            let f = match model {
                Model::NewtonEuler => ffi::casadi_par_id,
                Model::Lagrangian => ffi::casadi_par_lag_id,
            };
            let inputs = [
                x.as_ptr(),
                xd.as_ptr(),
                xdd.as_ptr(),
                wrench.as_ptr(),
                p.as_ptr(),
            ];
            self.call(f, inputs, &[tau.as_mut_ptr()]);
        }

        /// `model`'s τ and Jacobians (`casadi_par_id_jac3` or `casadi_par_lag_id_jac3`).
        pub fn jac3(
            &mut self,
            model: Model,
            [x, xd, xdd, wrench]: [&[f64; 6]; 4],
            p: &[f64; PARAMETERS],
            out: &mut Jacobians,
        ) {
            let f = match model {
                Model::NewtonEuler => ffi::casadi_par_id_jac3,
                Model::Lagrangian => ffi::casadi_par_lag_id_jac3,
            };
            let inputs = [
                x.as_ptr(),
                xd.as_ptr(),
                xdd.as_ptr(),
                wrench.as_ptr(),
                p.as_ptr(),
            ];
            let outputs = [
                out.tau.as_mut_ptr(),
                out.d_pose.as_mut_ptr(),
                out.d_vel.as_mut_ptr(),
                out.d_acc.as_mut_ptr(),
            ];
            self.call(f, inputs, &outputs);
        }
    }
}
