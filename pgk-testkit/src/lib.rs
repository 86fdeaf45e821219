//! pgk-testkit: what the tests and benches share, so that each exists once: the seeded
//! pseudo-random generator every randomised test draws its robots and states from.
//!
//! **Key design decision:** a fixed seed per test, so a failure names a case that
//! reproduces on every machine; the generator is `fastrand`'s (wyrand), wrapped to give
//! the few draws the tests need, in SI units chosen by the caller.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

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
