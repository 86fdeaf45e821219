//! pgk-models: the mechanical systems pgk generates code for, derived on the engine.
//!
//! **Key design decision:** the physics lives here and nowhere else. A model is built
//! from its geometry and energies with [`pgk_symbolic`]'s constructors and handed to the
//! generator as a [`pgk_codegen::Model`] (a graph and the functions to emit); the
//! generator knows no robot and this crate knows no Rust syntax. To add a robot, add a
//! module here that returns a `Model`, and a build script that passes it to
//! [`pgk_codegen::Config`].
//!
//! - [`lagrange`]: generic Lagrangian mechanics (Hessian mass matrix, Christoffel Coriolis
//!   matrix, `Ṁq̇ − ∂T/∂q`).
//! - [`pendulum`], [`two_link`]: two tiny systems that exercise the whole pipeline and
//!   serve as snapshot tests.
//! - [`pgk`]: the 6-PGK parallel robot (docs/model.md), both orientation conventions.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod lagrange;
pub mod pendulum;
pub mod pgk;
pub mod two_link;

pub use pgk_codegen::Model;
