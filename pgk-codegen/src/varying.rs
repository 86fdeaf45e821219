//! Which values of a batched program are lanes ([`crate::LaneOptions`]) and which stay
//! `f64`.

use rustc_hash::{FxHashMap, FxHashSet};

use pgk_symbolic::Symbol;

use crate::check::Name;
use crate::program::{Def, Expr, Program, Var};

/// Which values of a program are `Lane`s: the array inputs' elements, the results of math
/// calls (the prelude returns `Lane`s), and everything computed from one of them. The
/// rest (struct inputs, constants, what is computed from them alone) stays `f64`.
pub(crate) struct Varying {
    symbols: FxHashSet<Symbol>,
    temps: FxHashSet<usize>,
}

impl Varying {
    /// The lane values of `prog`, whose symbols are named by `names`.
    pub(crate) fn of(prog: &Program, names: &FxHashMap<Symbol, Name>) -> Varying {
        let mut v = Varying {
            symbols: names
                .iter()
                .filter(|(_, n)| matches!(n, Name::Element { .. }))
                .map(|(&s, _)| s)
                .collect(),
            temps: FxHashSet::default(),
        };
        for s in &prog.stmts {
            match s.def {
                Def::One(t) => {
                    if v.expr(&s.expr) {
                        v.temps.insert(t);
                    }
                }
                Def::Bind(sym) => {
                    if v.expr(&s.expr) {
                        v.symbols.insert(sym);
                    }
                }
                Def::SinCos(a, b) => {
                    v.temps.insert(a);
                    v.temps.insert(b);
                }
            }
        }
        v
    }

    /// Whether `e` is a `Lane`.
    pub(crate) fn expr(&self, e: &Expr) -> bool {
        match e {
            Expr::Const(_) => false,
            Expr::Var(Var::Sym(s)) => self.symbols.contains(s),
            Expr::Var(Var::Temp(t)) => self.temps.contains(t),
            Expr::Sum { terms, .. } => terms.iter().any(|(_, t)| self.expr(t)),
            Expr::Product { num, den, .. } => num.iter().chain(den).any(|x| self.expr(x)),
            Expr::Call(..) | Expr::Powf { .. } => true,
        }
    }
}
