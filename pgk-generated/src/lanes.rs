//! The lane type of the batched functions ([`crate::rpy_lanes`], [`crate::zxz_lanes`]):
//! [`LANES`] `f64` values side by side, one state per lane, with element-wise arithmetic
//! written out lane by lane ([`lanewise!`]), which LLVM turns into vector instructions
//! (SSE2's two lanes on the default x86-64 target, AVX2's four or AVX-512's eight with
//! `-C target-cpu=native`; BENCHMARKS.md, "Batched evaluation").
//!
//! Every operation is the scalar operation lane by lane, and the math is the scalar
//! generated code's: `sqrt` the vector square root (correctly rounded, as `f64::sqrt`),
//! `sin_cos` the algorithm of the `libm::sincos` the scalar code calls, transcribed lane by
//! lane without branches (`trig.rs`), the rest (`sin`, `cos`, `powf`, which the batched
//! functions do not call) one scalar call per lane (`std`'s methods with the `std`
//! feature, `libm` without). So each lane of a batched function is bit-identical to the
//! scalar function on that lane's state (`tests/batch.rs`, `tests/trig.rs`).

use core::ops::{Add, Div, Mul, Neg, Sub};

/// Lanes per [`Lane`]: states per batched call. Four: on the default x86-64 target and
/// with AVX-512 four beat eight (BENCHMARKS.md, "Batched evaluation", the lane count).
pub const LANES: usize = 4;

/// `[e(0), e(1), …, e(LANES − 1)]`: the expression `e` of `k` once per lane, written out
/// without a loop. LLVM vectorises the straight-line lanes into the same instructions as
/// it did loops over them, but without thousands of small loops to unroll first this crate
/// with its batched kernels compiles in about a ninth of the time (BENCHMARKS.md, "Build
/// times").
macro_rules! lanewise {
    (|$k:ident| $e:expr) => {
        [
            {
                let $k = 0;
                $e
            },
            {
                let $k = 1;
                $e
            },
            {
                let $k = 2;
                $e
            },
            {
                let $k = 3;
                $e
            },
        ]
    };
}
pub(crate) use lanewise;

// `lanewise!` writes four lanes.
const _: () = assert!(LANES == 4);

/// [`LANES`] values, one per state (structure of arrays: element `k` of every `Lane` of a
/// batched call belongs to state `k`). Aligned to 32 bytes, one AVX register.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Lane(pub [f64; LANES]);

impl Lane {
    /// `v` in every lane.
    #[inline(always)]
    pub const fn splat(v: f64) -> Lane {
        Lane([v; LANES])
    }

    /// `f` of every lane.
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Lane {
        Lane(lanewise!(|k| f(self.0[k])))
    }

    /// The square root of every lane (correctly rounded, as `f64::sqrt`).
    #[inline(always)]
    pub fn sqrt(self) -> Lane {
        self.map(math::sqrt)
    }

    /// The sine of every lane (rad).
    #[inline(always)]
    pub fn sin(self) -> Lane {
        self.map(math::sin)
    }

    /// The cosine of every lane (rad).
    #[inline(always)]
    pub fn cos(self) -> Lane {
        self.map(math::cos)
    }

    /// Every lane to the power `y`.
    #[inline(always)]
    pub fn powf(self, y: f64) -> Lane {
        self.map(|x| math::powf(x, y))
    }
}

impl From<f64> for Lane {
    #[inline(always)]
    fn from(v: f64) -> Lane {
        Lane::splat(v)
    }
}

/// `Lane ∘ Lane`, `Lane ∘ f64` and `f64 ∘ Lane`, lane by lane.
macro_rules! binary {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for Lane {
            type Output = Lane;
            #[inline(always)]
            fn $method(self, r: Lane) -> Lane {
                Lane(lanewise!(|k| self.0[k] $op r.0[k]))
            }
        }
        impl $trait<f64> for Lane {
            type Output = Lane;
            #[inline(always)]
            fn $method(self, r: f64) -> Lane {
                Lane(lanewise!(|k| self.0[k] $op r))
            }
        }
        impl $trait<Lane> for f64 {
            type Output = Lane;
            #[inline(always)]
            fn $method(self, r: Lane) -> Lane {
                Lane(lanewise!(|k| self $op r.0[k]))
            }
        }
    };
}

binary!(Add, add, +);
binary!(Sub, sub, -);
binary!(Mul, mul, *);
binary!(Div, div, /);

impl Neg for Lane {
    type Output = Lane;
    #[inline(always)]
    fn neg(self) -> Lane {
        self.map(|x| -x)
    }
}

/// Lane `k` of each of `v`: one state's values.
#[inline(always)]
pub(crate) fn lane_of<const D: usize>(v: &[Lane; D], k: usize) -> [f64; D] {
    core::array::from_fn(|i| v[i].0[k])
}

/// Writes one state's values `s` into lane `k` of each of `v`.
#[inline(always)]
pub(crate) fn set_lane<const D: usize>(v: &mut [Lane; D], k: usize, s: &[f64; D]) {
    for (v, s) in v.iter_mut().zip(s) {
        v.0[k] = *s;
    }
}

/// The fallback of a batched generated function: `$f` (the scalar function of the same
/// name) once per lane, on lane `k` of each input, into lane `k` of each output; each
/// lane's results are the scalar function's by construction.
#[cfg(all(feature = "std", target_arch = "x86_64"))]
macro_rules! per_lane {
    ($f:path; $p:ident; $($input:ident),*; $($output:ident => $one:ident),*) => {{
        for k in 0..$crate::lanes::LANES {
            $(let $input = $crate::lanes::lane_of($input, k);)*
            $(let mut $one = core::array::from_fn(|_| 0.0);)*
            $f($p, $(&$input,)* $(&mut $one),*);
            $($crate::lanes::set_lane($output, k, &$one);)*
        }
    }};
    // A function without parameters.
    ($f:path; ; $($input:ident),*; $($output:ident => $one:ident),*) => {{
        for k in 0..$crate::lanes::LANES {
            $(let $input = $crate::lanes::lane_of($input, k);)*
            $(let mut $one = core::array::from_fn(|_| 0.0);)*
            $f($(&$input,)* $(&mut $one),*);
            $($crate::lanes::set_lane($output, k, &$one);)*
        }
    }};
}
#[cfg(all(feature = "std", target_arch = "x86_64"))]
pub(crate) use per_lane;

/// The scalar math of the generated code's prelude (`Math::StdFeature`): `std`'s methods
/// with the `std` feature, libm's functions without.
mod math {
    #[cfg(feature = "std")]
    mod imp {
        #[inline(always)]
        pub fn sqrt(x: f64) -> f64 {
            x.sqrt()
        }
        #[inline(always)]
        pub fn sin(x: f64) -> f64 {
            x.sin()
        }
        #[inline(always)]
        pub fn cos(x: f64) -> f64 {
            x.cos()
        }
        #[inline(always)]
        pub fn powf(x: f64, y: f64) -> f64 {
            x.powf(y)
        }
    }
    #[cfg(not(feature = "std"))]
    mod imp {
        pub use libm::{cos, sin, sqrt};
        #[inline(always)]
        pub fn powf(x: f64, y: f64) -> f64 {
            libm::pow(x, y)
        }
    }
    pub use imp::*;
}
