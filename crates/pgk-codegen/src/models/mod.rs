//! Models defined on the engine: two tiny mechanical systems that exercise the whole
//! pipeline (and serve as snapshot tests), and the 6-PGK robot.

pub mod pendulum;
pub mod pgk;
pub mod two_link;

use pgk_symbolic::Graph;

use crate::Function;

/// A model ready for code generation: the graph and the functions to emit.
#[derive(Clone, Debug)]
pub struct Model {
    /// The expression graph.
    pub graph: Graph,
    /// The functions to generate.
    pub functions: Vec<Function>,
}
