//! The straight-line program between the DAG and a backend, with the one statement of how
//! each expression is written and what it costs.
//!
//! **Why the printing rule lives here:** every backend writes a sum as its
//! [`SumForm`] (which term leads, which terms are added or subtracted, where the constant
//! goes) and a product as its [`ProductForm`], and the operation count is the count of
//! those forms. So the Rust emitter and any other backend print the same operations, and
//! the op counts in every generated header mean the same thing.

use std::collections::BTreeSet;

use pgk_symbolic::{OpCount, Symbol};

/// A variable of the straight-line program.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Var {
    /// An input symbol.
    Sym(Symbol),
    /// Temporary number `n` (`t{n}`).
    Temp(usize),
}

/// A math function the program calls.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum MathFn {
    /// `sqrt(x)`.
    Sqrt,
    /// `sin(x)`.
    Sin,
    /// `cos(x)`.
    Cos,
    /// `sin_cos(x)`, both at once.
    SinCos,
    /// `powf(x, y)`.
    Powf,
}

/// A call of a one-argument math function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Unary {
    /// `sqrt(x)`.
    Sqrt,
    /// `sin(x)`.
    Sin,
    /// `cos(x)`.
    Cos,
}

impl Unary {
    /// The math function called.
    pub fn math_fn(self) -> MathFn {
        match self {
            Unary::Sqrt => MathFn::Sqrt,
            Unary::Sin => MathFn::Sin,
            Unary::Cos => MathFn::Cos,
        }
    }
}

/// An expression of the straight-line program.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A finite constant.
    Const(f64),
    /// A variable.
    Var(Var),
    /// `constant + Σ kᵢ·eᵢ`, written as its [`SumForm`].
    Sum {
        /// The terms, with their coefficients.
        terms: Vec<(f64, Expr)>,
        /// The constant.
        constant: f64,
    },
    /// `coeff · Π num / Π den`, written as its [`ProductForm`].
    Product {
        /// The coefficient.
        coeff: f64,
        /// Numerator factors.
        num: Vec<Expr>,
        /// Denominator factors.
        den: Vec<Expr>,
    },
    /// `f(arg)`.
    Call(Unary, Box<Expr>),
    /// `base^exponent` for an exponent that is neither an integer nor a half-integer.
    Powf {
        /// The base.
        base: Box<Expr>,
        /// The exponent.
        exponent: f64,
    },
}

/// A term `k·e` after the first, with `k > 0` (the sign is the [`Sign`] beside it):
/// written `e` when `k = 1`, else `k * e`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Term<'a> {
    /// The coefficient, `> 0`.
    pub k: f64,
    /// The term.
    pub expr: &'a Expr,
}

/// Whether a term after the first is added or subtracted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sign {
    /// `+`.
    Plus,
    /// `−`.
    Minus,
}

impl Sign {
    fn of(x: f64) -> Sign {
        if x > 0.0 { Sign::Plus } else { Sign::Minus }
    }
}

/// How a sum starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Lead<'a> {
    /// A positive term `k·e` (`e` alone when `k = 1`).
    Positive(Term<'a>),
    /// `−e`: no term is positive, the constant is not, and the first term's coefficient
    /// is `−1` (one negation).
    Negated(&'a Expr),
    /// `k * e` with a negative literal `k ≠ −1`, under the same conditions.
    Negative(f64, &'a Expr),
    /// The constant: no term is positive and the constant is (or there are no terms).
    Constant(f64),
}

/// How a sum `constant + Σ kᵢ·eᵢ` is written: the first positive term leads (else the
/// constant when it is positive, else the first term), the other terms follow in order
/// with their signs, and the constant comes last unless it led or is zero.
#[derive(Clone, Debug, PartialEq)]
pub struct SumForm<'a> {
    /// The leading term.
    pub lead: Lead<'a>,
    /// The other terms, in order.
    pub rest: Vec<(Sign, Term<'a>)>,
    /// The trailing constant, `|c|` with its sign.
    pub constant: Option<(Sign, f64)>,
}

impl<'a> SumForm<'a> {
    /// The form of `constant + Σ kᵢ·eᵢ`.
    pub fn of(terms: &'a [(f64, Expr)], constant: f64) -> SumForm<'a> {
        let lead_index = match terms.iter().position(|(k, _)| *k > 0.0) {
            Some(i) => Some(i),
            None if constant > 0.0 || terms.is_empty() => None,
            None => Some(0),
        };
        let lead = match lead_index {
            None => Lead::Constant(constant),
            Some(i) => {
                let (k, e) = (terms[i].0, &terms[i].1);
                if k > 0.0 {
                    Lead::Positive(Term { k, expr: e })
                } else if k == -1.0 {
                    Lead::Negated(e)
                } else {
                    Lead::Negative(k, e)
                }
            }
        };
        let rest = terms
            .iter()
            .enumerate()
            .filter(|&(i, _)| Some(i) != lead_index)
            .map(|(_, (k, e))| {
                (
                    Sign::of(*k),
                    Term {
                        k: k.abs(),
                        expr: e,
                    },
                )
            })
            .collect();
        let constant =
            (lead_index.is_some() && constant != 0.0).then(|| (Sign::of(constant), constant.abs()));
        SumForm {
            lead,
            rest,
            constant,
        }
    }

    /// The operations of the form itself (not of its terms): one addition or
    /// subtraction per term after the first and for a trailing constant, a negation for
    /// [`Lead::Negated`], a multiplication per coefficient other than ±1.
    pub fn ops(&self) -> OpCount {
        let scaled = |k: f64| usize::from(k != 1.0);
        let (lead_add, lead_mul) = match self.lead {
            Lead::Positive(t) => (0, scaled(t.k)),
            Lead::Negated(_) => (1, 0),
            Lead::Negative(..) => (0, 1),
            Lead::Constant(_) => (0, 0),
        };
        OpCount {
            add: lead_add + self.rest.len() + usize::from(self.constant.is_some()),
            mul: lead_mul + self.rest.iter().map(|(_, t)| scaled(t.k)).sum::<usize>(),
            div: 0,
            call: 0,
        }
    }
}

/// How a product's numerator is written.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Numerator<'a> {
    /// No factors: the coefficient alone.
    Coefficient(f64),
    /// Coefficient 1: the factors multiplied in order.
    Factors(&'a [Expr]),
    /// Coefficient −1: the first factor negated, times the rest (`(−a)·b`: the same
    /// value, sign flips being exact).
    Negated(&'a [Expr]),
    /// Any other coefficient: `k * factors`.
    Scaled(f64, &'a [Expr]),
}

/// How a product `coeff · Π num / Π den` is written: the numerator, then one division
/// by the denominator's factors multiplied together (if any).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProductForm<'a> {
    /// The numerator.
    pub numerator: Numerator<'a>,
    /// The denominator's factors (empty: no division).
    pub denominator: &'a [Expr],
}

impl<'a> ProductForm<'a> {
    /// The form of `coeff · Π num / Π den`.
    pub fn of(coeff: f64, num: &'a [Expr], den: &'a [Expr]) -> ProductForm<'a> {
        let numerator = if num.is_empty() {
            Numerator::Coefficient(coeff)
        } else if coeff == 1.0 {
            Numerator::Factors(num)
        } else if coeff == -1.0 {
            Numerator::Negated(num)
        } else {
            Numerator::Scaled(coeff, num)
        };
        ProductForm {
            numerator,
            denominator: den,
        }
    }

    /// The operations of the form itself: the multiplications between factors (and by
    /// a coefficient other than ±1), a negation for coefficient −1, one division.
    pub fn ops(&self) -> OpCount {
        let (add, mul) = match self.numerator {
            Numerator::Coefficient(_) => (0, 0),
            Numerator::Factors(f) => (0, f.len() - 1),
            Numerator::Negated(f) => (1, f.len() - 1),
            Numerator::Scaled(_, f) => (0, f.len()),
        };
        let den = self.denominator.len();
        OpCount {
            add,
            mul: mul + den.saturating_sub(1),
            div: usize::from(den > 0),
            call: 0,
        }
    }
}

/// What a statement defines.
#[derive(Clone, Debug, PartialEq)]
pub enum Def {
    /// `let <symbol> = expr;` for a binding of the function.
    Bind(Symbol),
    /// `let t = expr;`
    One(usize),
    /// `let (ts, tc) = sin_cos(expr);`
    SinCos(usize, usize),
}

/// One statement.
#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    /// The temporaries defined.
    pub def: Def,
    /// The right-hand side (for `SinCos`, the argument).
    pub expr: Expr,
}

/// A straight-line program computing some outputs.
#[derive(Clone, Debug)]
pub struct Program {
    /// The statements, in order.
    pub stmts: Vec<Stmt>,
    /// For each output, the expression of each element.
    pub outputs: Vec<Vec<Expr>>,
    /// Input symbols the program reads.
    pub used_symbols: BTreeSet<Symbol>,
    /// Math functions the program calls, in [`MathFn`] order.
    pub math: Vec<MathFn>,
    /// Operations the program performs, counted on the forms every backend writes.
    pub ops: OpCount,
}

impl Program {
    /// The program of `stmts` and `outputs`, with its symbols, math functions and
    /// operation count.
    pub fn new(stmts: Vec<Stmt>, outputs: Vec<Vec<Expr>>) -> Program {
        let mut walk = Walk::default();
        for s in &stmts {
            if let Def::SinCos(..) = s.def {
                walk.ops.call += 1;
                walk.math.insert(MathFn::SinCos);
            }
            walk.expr(&s.expr);
        }
        for e in outputs.iter().flatten() {
            walk.expr(e);
        }
        Program {
            stmts,
            outputs,
            used_symbols: walk.symbols,
            math: walk.math.into_iter().collect(),
            ops: walk.ops,
        }
    }

    /// Every constant the program writes (sum constants, coefficients, product
    /// coefficients, powers' exponents, constant expressions), in program order with
    /// repeats: what a backend with a narrower scalar must be able to represent.
    pub fn constants(&self) -> Vec<f64> {
        fn walk(e: &Expr, out: &mut Vec<f64>) {
            match e {
                Expr::Const(c) => out.push(*c),
                Expr::Var(_) => {}
                Expr::Sum { terms, constant } => {
                    out.push(*constant);
                    for (k, t) in terms {
                        out.push(*k);
                        walk(t, out);
                    }
                }
                Expr::Product { coeff, num, den } => {
                    out.push(*coeff);
                    for x in num.iter().chain(den) {
                        walk(x, out);
                    }
                }
                Expr::Call(_, a) => walk(a, out),
                Expr::Powf { base, exponent } => {
                    out.push(*exponent);
                    walk(base, out);
                }
            }
        }
        let mut out = Vec::new();
        for e in self
            .stmts
            .iter()
            .map(|s| &s.expr)
            .chain(self.outputs.iter().flatten())
        {
            walk(e, &mut out);
        }
        out
    }
}

/// Counts operations, and collects symbols and math functions.
#[derive(Default)]
struct Walk {
    ops: OpCount,
    symbols: BTreeSet<Symbol>,
    math: BTreeSet<MathFn>,
}

impl Walk {
    fn expr(&mut self, e: &Expr) {
        match e {
            Expr::Const(_) | Expr::Var(Var::Temp(_)) => {}
            Expr::Var(Var::Sym(s)) => {
                self.symbols.insert(*s);
            }
            Expr::Sum { terms, constant } => {
                self.ops = self.ops + SumForm::of(terms, *constant).ops();
                for (_, t) in terms {
                    self.expr(t);
                }
            }
            Expr::Product { coeff, num, den } => {
                self.ops = self.ops + ProductForm::of(*coeff, num, den).ops();
                for x in num.iter().chain(den) {
                    self.expr(x);
                }
            }
            Expr::Call(f, a) => {
                self.ops.call += 1;
                self.math.insert(f.math_fn());
                self.expr(a);
            }
            Expr::Powf { base, .. } => {
                self.ops.call += 1;
                self.math.insert(MathFn::Powf);
                self.expr(base);
            }
        }
    }
}
