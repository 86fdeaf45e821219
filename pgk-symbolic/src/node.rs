//! Handles and nodes of the expression arena.

use crate::Rational;

/// Handle of a node in a [`Graph`](crate::Graph). Children always have smaller ids than
/// their parents, so ascending id order is a topological order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub(crate) u32);

impl Id {
    /// The position of the node in its graph's arena.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Handle of a named symbol of a [`Graph`](crate::Graph).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Symbol(pub(crate) u32);

impl Symbol {
    /// The position of the symbol in its graph's symbol table.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// An `f64` compared and hashed by its bits, with `-0.0` stored as `0.0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct F(u64);

impl F {
    /// Wraps a value.
    pub fn new(v: f64) -> F {
        F(if v == 0.0 { 0 } else { v.to_bits() })
    }
    /// The value.
    pub fn get(self) -> f64 {
        f64::from_bits(self.0)
    }
}

/// One node of the DAG, in canonical form.
///
/// Invariants (established by the constructors of [`Graph`](crate::Graph)):
/// - `Add(c, terms)` is `c + Σ kᵢ·tᵢ`: terms sorted by id, no two equal, every `kᵢ ≠ 0`,
///   no `tᵢ` a constant, a sum, or a product with a coefficient other than 1; and either
///   two or more terms, or one term with `c ≠ 0`.
/// - `Mul(c, factors)` is `c · Π bᵢ^eᵢ`: bases sorted by id, no two equal, every `eᵢ ≠ 0`,
///   no `bᵢ` a constant, and no `bᵢ` a product raised to an integer power (those are
///   flattened); `c ≠ 0`, and it is neither a bare `1·b¹` nor `c·s¹` for a sum `s`
///   (that is distributed into the sum).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A finite constant.
    Const(F),
    /// A named symbol.
    Sym(Symbol),
    /// `c + Σ kᵢ·tᵢ`.
    Add(F, Box<[(Id, F)]>),
    /// `c · Π bᵢ^eᵢ` (covers negation, division, integer and rational powers, `sqrt`).
    Mul(F, Box<[(Id, Rational)]>),
    /// `sin(x)`, x in radians.
    Sin(Id),
    /// `cos(x)`, x in radians.
    Cos(Id),
}

impl Node {
    /// Calls `f` on every child id, in order.
    pub fn for_each_child(&self, mut f: impl FnMut(Id)) {
        match self {
            Node::Const(_) | Node::Sym(_) => {}
            Node::Add(_, ts) => ts.iter().for_each(|&(t, _)| f(t)),
            Node::Mul(_, fs) => fs.iter().for_each(|&(b, _)| f(b)),
            Node::Sin(a) | Node::Cos(a) => f(*a),
        }
    }
}
