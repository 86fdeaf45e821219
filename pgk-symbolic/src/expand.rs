//! Expansion: products of sums multiplied out, so that the canonical sum can collect
//! and cancel terms (and apply `sin² + cos² = 1`).

use rustc_hash::FxHashMap;

use crate::{Graph, Id, Node, Rational, Result};

impl Graph {
    /// Multiplies out every product of sums (and positive integer power of a sum) in
    /// `roots`, bottom-up. Values are unchanged; the result can be much larger than the
    /// input, so use it on small expressions (rotation matrices, angular velocities), not
    /// on whole models.
    pub fn expand(&mut self, roots: &[Id]) -> Result<Vec<Id>> {
        let mut new: FxHashMap<Id, Id> = FxHashMap::default();
        for id in self.reachable(roots) {
            let node = self.node(id).clone();
            let v = match &node {
                Node::Mul(c, fs) => {
                    // Split into a product of non-sums and a list of sums to distribute.
                    let mut rest = Vec::new();
                    let mut sums: Vec<Id> = Vec::new();
                    for &(b, e) in fs.iter() {
                        let b = new[&b];
                        let is_sum = matches!(self.node(b), Node::Add(..));
                        if is_sum && e.is_integer() && e.num() > 0 {
                            sums.extend(std::iter::repeat_n(b, e.num() as usize));
                        } else {
                            rest.push((b, e));
                        }
                    }
                    let mut acc = self.power_product(c.get(), &rest)?;
                    for s in sums {
                        acc = self.distribute(acc, s)?;
                    }
                    acc
                }
                _ => self.rebuild(&node, |c| new[&c])?,
            };
            new.insert(id, v);
        }
        Ok(roots.iter().map(|r| new[r]).collect())
    }

    /// `a · s` multiplied out over the terms of `a` and of the sum `s`.
    fn distribute(&mut self, a: Id, s: Id) -> Result<Id> {
        let terms_of = |g: &Graph, e: Id| -> (f64, Vec<(Id, f64)>) {
            match g.node(e) {
                Node::Add(c, ts) => (c.get(), ts.iter().map(|&(t, k)| (t, k.get())).collect()),
                Node::Const(c) => (c.get(), vec![]),
                _ => (0.0, vec![(e, 1.0)]),
            }
        };
        let (ca, ta) = terms_of(self, a);
        let (cs, ts) = terms_of(self, s);
        let mut out: Vec<(Id, f64)> = Vec::with_capacity((ta.len() + 1) * (ts.len() + 1));
        for &(x, kx) in &ta {
            for &(y, ky) in &ts {
                let p = self.power_product(1.0, &[(x, Rational::ONE), (y, Rational::ONE)])?;
                out.push((p, kx * ky));
            }
            if cs != 0.0 {
                out.push((x, kx * cs));
            }
        }
        if ca != 0.0 {
            for &(y, ky) in &ts {
                out.push((y, ky * ca));
            }
        }
        Ok(self.linear(ca * cs, &out))
    }
}
