//! Derivatives: partial derivatives, directional (forward-mode) derivatives and the total
//! time derivative, all memoised so that each node is differentiated once per direction.

use rustc_hash::FxHashMap;

use crate::{Graph, Id, Node, Rational, Result, Symbol};

/// A directional derivative: every symbol's derivative is given by a seed (symbols
/// without a seed are constants), and the chain rule does the rest.
///
/// With the seed `x ↦ 1` this is `∂/∂x`; with seeds `qᵢ ↦ q̇ᵢ`, `q̇ᵢ ↦ q̈ᵢ` it is the total
/// time derivative `d/dt`. A seed may be any expression, which is how an implicit function
/// `q(x)` gets its derivative from its defining equation (docs/model.md section 2, eq. 9).
/// Results are memoised in the `Derivation`, so one value differentiates every node
/// once, however many outputs share it.
#[derive(Clone, Debug, Default)]
pub struct Derivation {
    seeds: FxHashMap<Symbol, Id>,
    memo: FxHashMap<Id, Id>,
    /// Symbols whose derivative some memoised result has used.
    used: rustc_hash::FxHashSet<Symbol>,
}

impl Derivation {
    /// A derivation with no seeds (everything constant).
    pub fn new() -> Derivation {
        Derivation::default()
    }

    /// Sets the derivative of symbol `s` to `d`. If an earlier result used the old
    /// derivative of `s`, the memo is cleared; otherwise it is kept, so seeds can be added
    /// one by one between applications (as for bound symbols whose derivative is the
    /// derivative of their definition) at no cost.
    pub fn seed(&mut self, s: Symbol, d: Id) -> &mut Self {
        self.seeds.insert(s, d);
        if self.used.remove(&s) {
            self.memo.clear();
            self.used.clear();
        }
        self
    }

    /// The seed of `s`, if any.
    pub fn seed_of(&self, s: Symbol) -> Option<Id> {
        self.seeds.get(&s).copied()
    }

    /// The derivative of `e`.
    pub fn apply(&mut self, g: &mut Graph, e: Id) -> Result<Id> {
        if let Some(&d) = self.memo.get(&e) {
            return Ok(d);
        }
        // Children first: ascending id order over the nodes not yet differentiated.
        let todo: Vec<Id> = g
            .reachable(&[e])
            .into_iter()
            .filter(|id| !self.memo.contains_key(id))
            .collect();
        for id in todo {
            if let Node::Sym(s) = g.node(id) {
                self.used.insert(*s);
            }
            let d = self.rule(g, id)?;
            self.memo.insert(id, d);
        }
        Ok(self.memo[&e])
    }

    fn rule(&self, g: &mut Graph, id: Id) -> Result<Id> {
        let zero = g.num(0.0);
        Ok(match g.node(id).clone() {
            Node::Const(_) => zero,
            Node::Sym(s) => self.seeds.get(&s).copied().unwrap_or(zero),
            Node::Add(_, ts) => {
                let terms: Vec<(Id, f64)> =
                    ts.iter().map(|&(t, k)| (self.memo[&t], k.get())).collect();
                g.linear(0.0, &terms)
            }
            Node::Mul(_, fs) => {
                // d(c·Π bᵢ^eᵢ) = Σᵢ eᵢ · (node / bᵢ) · dbᵢ.
                let mut terms = Vec::new();
                for &(b, e) in fs.iter() {
                    let db = self.memo[&b];
                    if g.is_zero(db) {
                        continue;
                    }
                    let t = g.power_product(
                        e.to_f64(),
                        &[
                            (id, Rational::ONE),
                            (b, Rational::int(-1)),
                            (db, Rational::ONE),
                        ],
                    )?;
                    terms.push((t, 1.0));
                }
                g.linear(0.0, &terms)
            }
            Node::Sin(a) => {
                let da = self.memo[&a];
                if g.is_zero(da) {
                    zero
                } else {
                    let c = g.cos(a);
                    g.mul(c, da)
                }
            }
            Node::Cos(a) => {
                let da = self.memo[&a];
                if g.is_zero(da) {
                    zero
                } else {
                    let s = g.sin(a);
                    let p = g.mul(s, da);
                    g.neg(p)
                }
            }
        })
    }
}

/// The total time derivative `d/dt` for a system with coordinates, rates and accelerations.
///
/// Each coordinate symbol `q` is given its rate symbol `q̇` and each rate its acceleration
/// `q̈`; further symbols can be given any rate expression with [`TimeDerivative::rate`].
/// All other symbols (parameters) are constant in time.
#[derive(Clone, Debug, Default)]
pub struct TimeDerivative {
    d: Derivation,
}

impl TimeDerivative {
    /// `d/dt` with `coords[i]` ↦ `rates[i]` ↦ `accels[i]`.
    pub fn new(g: &Graph, coords: &[Symbol], rates: &[Symbol], accels: &[Symbol]) -> Self {
        let mut d = Derivation::new();
        for (&q, &qd) in coords.iter().zip(rates) {
            d.seed(q, g.sym(qd));
        }
        for (&qd, &qdd) in rates.iter().zip(accels) {
            d.seed(qd, g.sym(qdd));
        }
        TimeDerivative { d }
    }

    /// Declares `ds/dt = rate`.
    pub fn rate(&mut self, s: Symbol, rate: Id) -> &mut Self {
        self.d.seed(s, rate);
        self
    }

    /// `de/dt`.
    pub fn apply(&mut self, g: &mut Graph, e: Id) -> Result<Id> {
        self.d.apply(g, e)
    }
}

impl Graph {
    /// `∂e/∂s`, memoised in the graph per (node, symbol).
    pub fn diff(&mut self, e: Id, s: Symbol) -> Result<Id> {
        if let Some(&d) = self.partials.get(&(e, s)) {
            return Ok(d);
        }
        // A Derivation seeded with s ↦ 1, primed with what the graph already knows.
        let mut d = Derivation::new();
        let one = self.num(1.0);
        d.seeds.insert(s, one);
        let mut todo = Vec::new();
        for id in self.reachable(&[e]) {
            match self.partials.get(&(id, s)) {
                Some(&v) => {
                    d.memo.insert(id, v);
                }
                None => todo.push(id),
            }
        }
        for id in todo {
            let v = d.rule(self, id)?;
            d.memo.insert(id, v);
            self.partials.insert((id, s), v);
        }
        Ok(self.partials[&(e, s)])
    }
}
