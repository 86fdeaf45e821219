//! Numeric evaluation: an interpreter over the DAG.

use crate::{Error, Graph, Id, Node, Rational, Result, Symbol};

/// Values of symbols for evaluation, indexed by [`Symbol`].
#[derive(Clone, Debug, Default)]
pub struct Env {
    values: Vec<Option<f64>>,
}

impl Env {
    /// No symbol bound.
    pub fn new() -> Env {
        Env::default()
    }

    /// Binds `s` to `v`.
    pub fn set(&mut self, s: Symbol, v: f64) -> &mut Self {
        if self.values.len() <= s.index() {
            self.values.resize(s.index() + 1, None);
        }
        self.values[s.index()] = Some(v);
        self
    }

    /// Binds each of `syms` to the matching value.
    pub fn set_all(&mut self, syms: &[Symbol], vals: &[f64]) -> &mut Self {
        for (&s, &v) in syms.iter().zip(vals) {
            self.set(s, v);
        }
        self
    }

    /// The value of `s`, if bound.
    pub fn get(&self, s: Symbol) -> Option<f64> {
        self.values.get(s.index()).copied().flatten()
    }
}

/// `x^e` as the generated code computes it.
pub(crate) fn pow_f64(x: f64, e: Rational) -> f64 {
    if e.is_integer() {
        match i32::try_from(e.num()) {
            Ok(n) => x.powi(n),
            Err(_) => x.powf(e.to_f64()),
        }
    } else if e.den() == 2 {
        let r = x.sqrt();
        r.powi(e.num() as i32)
    } else {
        x.powf(e.to_f64())
    }
}

impl Graph {
    /// Evaluates `roots` with the symbol values in `env`; every node is computed once.
    /// A symbol without a value is an error that names it.
    pub fn eval(&self, roots: &[Id], env: &Env) -> Result<Vec<f64>> {
        for &r in roots {
            self.get(r)?;
        }
        let order = self.reachable(roots);
        let mut val = vec![0.0_f64; order.last().map_or(0, |l| l.index() + 1)];
        for id in order {
            val[id.index()] = match self.node(id) {
                Node::Const(c) => c.get(),
                Node::Sym(s) => env
                    .get(*s)
                    .ok_or_else(|| Error::UnboundSymbol(self.name(*s).to_owned()))?,
                Node::Add(c, ts) => ts
                    .iter()
                    .fold(c.get(), |acc, &(t, k)| acc + k.get() * val[t.index()]),
                Node::Mul(c, fs) => fs
                    .iter()
                    .fold(c.get(), |acc, &(b, e)| acc * pow_f64(val[b.index()], e)),
                Node::Sin(a) => val[a.index()].sin(),
                Node::Cos(a) => val[a.index()].cos(),
            };
        }
        Ok(roots.iter().map(|r| val[r.index()]).collect())
    }

    /// Evaluates one expression.
    pub fn eval1(&self, root: Id, env: &Env) -> Result<f64> {
        Ok(self.eval(&[root], env)?[0])
    }
}
