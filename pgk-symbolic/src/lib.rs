//! pgk-symbolic: a small, fast symbolic engine for deriving equations of motion.
//!
//! **Key design decision:** expressions live in one [`Graph`], an arena of hash-consed
//! nodes addressed by [`Id`] (children always before parents, so ascending ids are a
//! topological order). Every constructor returns a canonical form (flattened, ordered
//! sums and products, constants folded, like terms and factors collected), so equal
//! structures are one node and common subexpressions are shared for free. Every pass
//! (derivatives, substitution, evaluation, counting, printing) is a function over the
//! arena with side tables keyed by `Id`; none recurses on the Rust stack, so deep
//! expressions cannot overflow it.
//!
//! No rewrite changes a value: `sqrt(x^2)` stays as it is, and `x/x` becomes `1` only in
//! the sense that real analysis does (it is undefined at `x = 0` either way).
//!
//! ```
//! use pgk_symbolic::Graph;
//! let mut g = Graph::new();
//! let e = g.parse("x*x + 2*x*y + x*x").unwrap();
//! assert_eq!(g.to_string(e), "2*x^2 + 2*x*y");
//! let x = g.lookup("x").unwrap();
//! let d = g.diff(e, x).unwrap();
//! assert_eq!(g.to_string(d), "4*x + 2*y");
//! ```
#![deny(missing_docs)]
#![forbid(unsafe_code)]

mod count;
mod diff;
mod error;
mod eval;
mod expand;
mod graph;
mod linalg;
mod node;
mod parse;
mod print;
mod rational;
mod subst;

pub use count::{OpCount, power_cost};
pub use diff::{Derivation, TimeDerivative};
pub use error::{Error, Result};
pub use eval::Env;
pub use graph::Graph;
pub use linalg::{Mat3, Vec3};
pub use node::{F, Id, Node, Symbol};
pub use print::Display;
pub use rational::Rational;
