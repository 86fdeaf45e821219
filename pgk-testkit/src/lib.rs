//! pgk-testkit: what the tests and benches share, so that each exists once: the seeded
//! pseudo-random generator every randomised test draws its robots and states from, the
//! random robot near the default one that the backends' tests compare on, and how the C
//! tests optimise the generated C ([`COpt`]).
//!
//! **Key design decision:** a fixed seed per test, so a failure names a case that
//! reproduces on every machine; the generator is `fastrand`'s (wyrand), wrapped to give
//! the few draws the tests need, in SI units chosen by the caller.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

/// How hard the C tests' compiler optimises a generated source.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum COpt {
    /// `-O2`, as a controller builds it: the optimiser's warnings (`-Wmaybe-uninitialized`
    /// and the like) count as errors too.
    Release,
    /// `-O0`: the same IEEE operations in the same order (C99 without `-ffast-math`: no
    /// contraction to FMA, no reassociation; x86-64 SSE2 arithmetic), for a fraction of the
    /// time: `cc -std=c99 -c` of the default robot's 377 kB source took 18.5 s of CPU at
    /// `-O2`, 9.7 s at `-O1` and 0.5 s at `-O0` (gcc 12.2, the 2-core Intel Xeon VM,
    /// 2026-12-21).
    Quick,
}

impl COpt {
    /// The compiler flag.
    pub fn flag(self) -> &'static str {
        match self {
            COpt::Release => "-O2",
            COpt::Quick => "-O0",
        }
    }
}

/// A seeded pseudo-random generator (not for cryptography).
#[derive(Clone, Debug)]
pub struct Rng(fastrand::Rng);

impl Rng {
    /// The generator with `seed`: the same seed gives the same draws.
    pub fn new(seed: u64) -> Rng {
        Rng(fastrand::Rng::with_seed(seed))
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        self.0.f64()
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// `+1` or `−1`, equally likely.
    pub fn sign(&mut self) -> f64 {
        if self.0.bool() { 1.0 } else { -1.0 }
    }

    /// A magnitude uniform in `[lo, hi)` with a random sign.
    pub fn signed(&mut self, lo: f64, hi: f64) -> f64 {
        self.sign() * self.range(lo, hi)
    }
}

/// A random robot near the default one (docs/model.md section 7): base radii ×0.9–1.1,
/// platform angles ±0.05 rad, guide tilts ±0.3 rad, slider masses 0.5–2.5 kg, reflected
/// rotor masses 0–10 kg, rod masses 0–3 kg; the rest as the default.
pub fn robot_near_default(rng: &mut Rng) -> pgk_params::Design {
    let mut d = pgk_params::Design::default_robot();
    for i in 0..6 {
        d.base_radius[i] *= rng.range(0.9, 1.1);
        d.platform_angle[i] += rng.range(-0.05, 0.05);
        d.tilt[i] = rng.range(-0.3, 0.3);
        d.slider_mass[i] = rng.range(0.5, 2.5);
        d.rotor_mass[i] = rng.range(0.0, 10.0);
        d.rod_mass[i] = rng.range(0.0, 3.0);
    }
    d
}

/// A random state near the home pose of the default robot, `rpy` convention: the pose
/// `x` (X, Y ±0.05 m, Z 0.25–0.45 m, angles ±0.1 rad), `ẋ` (±0.3), `ẍ` (±2) and the wrench
/// (±50 N, N·m), in that order.
pub fn state_near_home(rng: &mut Rng) -> [[f64; 6]; 4] {
    let x = [
        rng.range(-0.05, 0.05),
        rng.range(-0.05, 0.05),
        rng.range(0.25, 0.45),
        rng.range(-0.1, 0.1),
        rng.range(-0.1, 0.1),
        rng.range(-0.1, 0.1),
    ];
    let v = |rng: &mut Rng, a: f64| core::array::from_fn(|_| rng.range(-a, a));
    [x, v(rng, 0.3), v(rng, 2.0), v(rng, 50.0)]
}
