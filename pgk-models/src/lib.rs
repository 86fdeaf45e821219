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
//!
//! A build script asks this crate for the functions and pgk-codegen for the text, as
//! pgk-generated's own does (there with `pgk::model(convention, None)`):
//!
//! ```
//! // build.rs: `Config::new()` writes into $OUT_DIR; here a directory of our own.
//! let dir = std::env::temp_dir().join(format!("pgk-models-doc-{}", std::process::id()));
//! let model = pgk_models::pendulum::model().unwrap();
//! let path = pgk_codegen::Config::new()
//!     .out_dir(&dir)
//!     .header_line("A pendulum, derived from its Lagrangian.")
//!     .compile(&model, "pendulum.rs")
//!     .unwrap();
//! assert!(std::fs::read_to_string(&path).unwrap().contains("pub fn mass_matrix"));
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod lagrange;
pub mod pendulum;
pub mod pgk;
pub mod two_link;

pub use pgk_codegen::Model;
