//! A tiny model whose products repeat factors after the lowering's sharing of reciprocals
//! (`1/b²` becomes `(1/b)·(1/b)`) and then share pairs of them: the case that once made
//! common-pair extraction drop factors. Used by `snapshots.rs` and `generated_code.rs`.

use pgk_codegen::{Function, Input};
use pgk_models::Model;
use pgk_symbolic::Graph;

/// Inputs `v = (m, x, y, n, a, b)`; outputs with `1/(a + b)` and `1/(a + b)²` mixed.
pub fn model() -> Model {
    let mut g = Graph::new();
    let syms: Vec<_> = ["m", "x", "y", "n", "a", "b"]
        .iter()
        .map(|n| g.symbol(n))
        .collect();
    let outs: Vec<_> = [
        "m*(x + y)/(a + b)^2*n + m*(x + y)/(a + b)^2*x",
        "n/(a + b) + y/(a + b)",
        "m*(x*y + 1)/(a + b)^2",
        "m*m*x*x/(a + b)^3 + m*x*n/(a + b)^2",
    ]
    .iter()
    .map(|t| g.parse(t).unwrap_or_else(|e| panic!("{t}: {e}")))
    .collect();
    let f = Function::new("sharing", "Repeated reciprocals and pairs.")
        .input(Input::array("v", &syms))
        .output("o", outs, "");
    Model {
        graph: g,
        functions: vec![f],
    }
}
