//! Substitution of expressions for symbols.

use rustc_hash::FxHashMap;

use crate::{Graph, Id, Node, Result, Symbol};

impl Graph {
    /// Replaces every symbol in `map` by its expression in each of `roots`, rebuilding
    /// through the canonicalising constructors, so the results are simplified again.
    /// Fails only where the substitution makes a constant division by zero or a domain
    /// error (for example `1/x` with `x ↦ 0`).
    pub fn substitute(&mut self, roots: &[Id], map: &[(Symbol, Id)]) -> Result<Vec<Id>> {
        let map: FxHashMap<Symbol, Id> = map.iter().copied().collect();
        let mut new: FxHashMap<Id, Id> = FxHashMap::default();
        for id in self.reachable(roots) {
            let v = match self.node(id).clone() {
                Node::Sym(s) => map.get(&s).copied().unwrap_or(id),
                node => self.rebuild(&node, |c| new[&c])?,
            };
            new.insert(id, v);
        }
        Ok(roots.iter().map(|r| new[r]).collect())
    }

    /// Builds `node` again with each child `c` replaced by `child(c)`.
    pub fn rebuild(&mut self, node: &Node, child: impl Fn(Id) -> Id) -> Result<Id> {
        Ok(match node {
            Node::Const(c) => self.num(c.get()),
            Node::Sym(s) => self.sym(*s),
            Node::Add(c, ts) => {
                let t: Vec<(Id, f64)> = ts.iter().map(|&(t, k)| (child(t), k.get())).collect();
                self.linear(c.get(), &t)
            }
            Node::Mul(c, fs) => {
                let f: Vec<_> = fs.iter().map(|&(b, e)| (child(b), e)).collect();
                self.power_product(c.get(), &f)?
            }
            Node::Sin(a) => self.sin(child(*a)),
            Node::Cos(a) => self.cos(child(*a)),
        })
    }
}
