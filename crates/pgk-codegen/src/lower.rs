//! Lowering: from a set of outputs in the DAG to a straight-line program.
//!
//! Every value that is used more than once becomes a temporary computed once; values used
//! once are written inline into their single user (up to a depth limit, so expressions
//! stay shallow); nodes that no output reaches are never visited. `sin(a)` and `cos(a)` of
//! one `a` come from one `sin_cos`, and powers are built from multiplications (`x²`, `x³`,
//! `(x^⌊n/2⌋)²·x`, `x^k·√x`) with every distinct power of a base computed once.

use rustc_hash::{FxHashMap, FxHashSet};

use pgk_symbolic::{Graph, Id, Node, OpCount, Rational, Symbol, power_cost};

/// Deepest expression tree written inline before a temporary is forced.
const MAX_INLINE_DEPTH: u32 = 12;

/// A value of the program: a DAG node, a positive power `≠ 1` of a node, or the
/// `(sin a, cos a)` pair of a node `a`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Val {
    Node(Id),
    Pow(Id, Rational),
    Trig(Id),
}

impl Val {
    /// Emission order: after its operands. A node's powers and its trig pair follow it
    /// directly; a parent node always has a larger id than its operands' bases.
    fn key(self) -> (Id, u8, Rational) {
        match self {
            Val::Node(id) => (id, 0, Rational::ONE),
            Val::Pow(b, a) => (b, 1, a),
            Val::Trig(a) => (a, 2, Rational::ONE),
        }
    }
}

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

/// An expression of the straight-line program.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A finite constant.
    Const(f64),
    /// A variable.
    Var(Var),
    /// `constant + Σ kᵢ·eᵢ`; emitted with the first positive term leading.
    Sum {
        /// The terms, with their coefficients.
        terms: Vec<(f64, Expr)>,
        /// The constant.
        constant: f64,
    },
    /// `coeff · Π num / Π den`.
    Product {
        /// The coefficient.
        coeff: f64,
        /// Numerator factors.
        num: Vec<Expr>,
        /// Denominator factors.
        den: Vec<Expr>,
    },
    /// A call of a math function (`Powf` takes its exponent from `exponent`).
    Call(MathFn, Box<Expr>, f64),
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
    pub used_symbols: FxHashSet<Symbol>,
    /// Math functions the program calls.
    pub math: Vec<MathFn>,
    /// Operations the program performs.
    pub ops: OpCount,
}

struct Lowering<'g> {
    g: &'g Graph,
    pairs: FxHashSet<Id>,
    temps: FxHashMap<Val, usize>,
    sin_of: FxHashMap<Id, usize>,
    cos_of: FxHashMap<Id, usize>,
}

impl Lowering<'_> {
    fn operands(&self, v: Val) -> Vec<Val> {
        let g = self.g;
        match v {
            Val::Node(id) => match g.node(id) {
                Node::Const(_) | Node::Sym(_) => vec![],
                Node::Add(_, ts) => ts.iter().map(|&(t, _)| Val::Node(t)).collect(),
                Node::Mul(_, fs) => fs.iter().map(|&(b, e)| power_val(b, e)).collect(),
                Node::Sin(a) | Node::Cos(a) => {
                    vec![if self.pairs.contains(a) {
                        Val::Trig(*a)
                    } else {
                        Val::Node(*a)
                    }]
                }
            },
            Val::Pow(b, a) => {
                if a.is_integer() && a.num() <= 3 {
                    vec![Val::Node(b); a.num() as usize]
                } else {
                    let (_, sub) = power_cost(a);
                    let mut ops: Vec<Val> = Vec::new();
                    if a.is_integer() {
                        let half = power_val(b, sub[0]);
                        ops.extend([half, half]);
                        if a.num() % 2 == 1 {
                            ops.push(Val::Node(b));
                        }
                    } else if a == Rational::HALF || a.den() != 2 {
                        ops.push(Val::Node(b));
                    } else {
                        if sub.len() == 1 {
                            ops.push(Val::Node(b));
                        }
                        ops.extend(sub.iter().map(|&r| power_val(b, r)));
                    }
                    ops
                }
            }
            Val::Trig(a) => vec![Val::Node(a)],
        }
    }

    fn is_leaf(&self, v: Val) -> bool {
        matches!(v, Val::Node(id) if matches!(self.g.node(id), Node::Const(_) | Node::Sym(_)))
    }

    /// The expression of `v` where it is used.
    fn use_expr(&self, v: Val) -> Expr {
        match v {
            Val::Node(id) => match self.g.node(id) {
                Node::Sin(a) if self.pairs.contains(a) => Expr::Var(Var::Temp(self.sin_of[a])),
                Node::Cos(a) if self.pairs.contains(a) => Expr::Var(Var::Temp(self.cos_of[a])),
                _ => match self.temps.get(&v) {
                    Some(&t) => Expr::Var(Var::Temp(t)),
                    None => self.def_expr(v),
                },
            },
            _ => match self.temps.get(&v) {
                Some(&t) => Expr::Var(Var::Temp(t)),
                None => self.def_expr(v),
            },
        }
    }

    /// The expression that computes `v` from its operands.
    fn def_expr(&self, v: Val) -> Expr {
        match v {
            Val::Node(id) => match self.g.node(id) {
                Node::Const(c) => Expr::Const(c.get()),
                Node::Sym(s) => Expr::Var(Var::Sym(*s)),
                Node::Add(c, ts) => Expr::Sum {
                    terms: ts
                        .iter()
                        .map(|&(t, k)| (k.get(), self.use_expr(Val::Node(t))))
                        .collect(),
                    constant: c.get(),
                },
                Node::Mul(c, fs) => {
                    let (mut num, mut den) = (Vec::new(), Vec::new());
                    for &(b, e) in fs.iter() {
                        let x = self.use_expr(power_val(b, e));
                        if e.num() > 0 {
                            num.push(x)
                        } else {
                            den.push(x)
                        }
                    }
                    Expr::Product {
                        coeff: c.get(),
                        num,
                        den,
                    }
                }
                Node::Sin(a) => {
                    Expr::Call(MathFn::Sin, Box::new(self.use_expr(Val::Node(*a))), 0.0)
                }
                Node::Cos(a) => {
                    Expr::Call(MathFn::Cos, Box::new(self.use_expr(Val::Node(*a))), 0.0)
                }
            },
            Val::Pow(b, a) => {
                if a == Rational::HALF {
                    return Expr::Call(MathFn::Sqrt, Box::new(self.use_expr(Val::Node(b))), 0.0);
                }
                if !a.is_integer() && a.den() != 2 {
                    return Expr::Call(
                        MathFn::Powf,
                        Box::new(self.use_expr(Val::Node(b))),
                        a.to_f64(),
                    );
                }
                let num = self
                    .operands(v)
                    .into_iter()
                    .map(|o| self.use_expr(o))
                    .collect();
                Expr::Product {
                    coeff: 1.0,
                    num,
                    den: vec![],
                }
            }
            Val::Trig(a) => self.use_expr(Val::Node(a)),
        }
    }
}

/// The value a factor `b^e` of a product refers to.
fn power_val(b: Id, e: Rational) -> Val {
    let a = Rational::new(e.num().abs(), e.den()).unwrap_or(e);
    if a == Rational::ONE {
        Val::Node(b)
    } else {
        Val::Pow(b, a)
    }
}

/// The bindings of `lets` that `outputs` need, directly or through later bindings.
pub fn needed_lets(g: &Graph, lets: &[(Symbol, Id)], outputs: &[Vec<Id>]) -> Vec<(Symbol, Id)> {
    let roots: Vec<Id> = outputs.iter().flatten().copied().collect();
    let mut needed: FxHashSet<Symbol> = g.free_symbols(&roots).into_iter().collect();
    let mut keep = Vec::new();
    for &(s, e) in lets.iter().rev() {
        if needed.contains(&s) {
            keep.push((s, e));
            needed.extend(g.free_symbols(&[e]));
        }
    }
    keep.reverse();
    keep
}

/// Lowers `outputs` (one list of elements per output) to a straight-line program, with
/// the bindings `lets` (only those the outputs need) computed first, in order.
pub fn lower(g: &Graph, lets: &[(Symbol, Id)], outputs: &[Vec<Id>]) -> Program {
    let lets = needed_lets(g, lets, outputs);
    let mut roots: Vec<Id> = lets.iter().map(|&(_, e)| e).collect();
    roots.extend(outputs.iter().flatten().copied());
    let reach = g.reachable(&roots);
    let mut has_sin = FxHashSet::default();
    let mut has_cos = FxHashSet::default();
    for &id in &reach {
        match g.node(id) {
            Node::Sin(a) => {
                has_sin.insert(*a);
            }
            Node::Cos(a) => {
                has_cos.insert(*a);
            }
            _ => {}
        }
    }
    let pairs: FxHashSet<Id> = has_sin.intersection(&has_cos).copied().collect();
    let mut lw = Lowering {
        g,
        pairs,
        temps: FxHashMap::default(),
        sin_of: FxHashMap::default(),
        cos_of: FxHashMap::default(),
    };

    // Use counts of every value reachable from the outputs.
    let mut uses: FxHashMap<Val, u32> = FxHashMap::default();
    let mut stack: Vec<Val> = Vec::new();
    let mut seen: FxHashSet<Val> = FxHashSet::default();
    for &r in &roots {
        *uses.entry(Val::Node(r)).or_default() += 1;
        stack.push(Val::Node(r));
    }
    while let Some(v) = stack.pop() {
        if !seen.insert(v) {
            continue;
        }
        for o in lw.operands(v) {
            *uses.entry(o).or_default() += 1;
            stack.push(o);
        }
    }
    let mut vals: Vec<Val> = seen.into_iter().collect();
    vals.sort_unstable_by_key(|v| v.key());

    // Temporaries: shared values, trig pairs, and values whose inline tree is too deep.
    let mut depth: FxHashMap<Val, u32> = FxHashMap::default();
    let mut is_temp: FxHashSet<Val> = FxHashSet::default();
    for &v in &vals {
        if lw.is_leaf(v) {
            depth.insert(v, 0);
            continue;
        }
        let pair_member = matches!(v, Val::Node(id) if matches!(g.node(id),
            Node::Sin(a) | Node::Cos(a) if lw.pairs.contains(a)));
        if pair_member {
            depth.insert(v, 0);
            continue;
        }
        let d = 1 + lw
            .operands(v)
            .iter()
            .map(|o| if is_temp.contains(o) { 0 } else { depth[o] })
            .max()
            .unwrap_or(0);
        let temp = matches!(v, Val::Trig(_)) || uses[&v] >= 2 || d > MAX_INLINE_DEPTH;
        if temp {
            is_temp.insert(v);
            depth.insert(v, 0);
        } else {
            depth.insert(v, d);
        }
    }

    // Emission, stage by stage: each binding after the temporaries it needs, then the
    // outputs after theirs. Within a stage temporaries go in key order, which puts every
    // value after its operands.
    let mut stmts = Vec::new();
    let mut next = 0usize;
    let mut emitted: FxHashSet<Val> = FxHashSet::default();
    let stages: Vec<(Option<Symbol>, Vec<Id>)> = lets
        .iter()
        .map(|&(s, e)| (Some(s), vec![e]))
        .chain(std::iter::once((
            None,
            outputs.iter().flatten().copied().collect(),
        )))
        .collect();
    for (bind, stage_roots) in stages {
        let mut need: Vec<Val> = Vec::new();
        let mut stack: Vec<Val> = stage_roots.iter().map(|&r| Val::Node(r)).collect();
        let mut visited: FxHashSet<Val> = FxHashSet::default();
        while let Some(v) = stack.pop() {
            if emitted.contains(&v) || !visited.insert(v) {
                continue;
            }
            if is_temp.contains(&v) {
                need.push(v);
            }
            stack.extend(lw.operands(v));
        }
        need.sort_unstable_by_key(|v| v.key());
        for v in need {
            emitted.insert(v);
            if let Val::Trig(a) = v {
                let expr = lw.def_expr(v);
                lw.sin_of.insert(a, next);
                lw.cos_of.insert(a, next + 1);
                stmts.push(Stmt {
                    def: Def::SinCos(next, next + 1),
                    expr,
                });
                next += 2;
            } else {
                let expr = lw.def_expr(v);
                lw.temps.insert(v, next);
                stmts.push(Stmt {
                    def: Def::One(next),
                    expr,
                });
                next += 1;
            }
        }
        if let Some(s) = bind {
            stmts.push(Stmt {
                def: Def::Bind(s),
                expr: lw.use_expr(Val::Node(stage_roots[0])),
            });
        }
    }
    let outs: Vec<Vec<Expr>> = outputs
        .iter()
        .map(|o| o.iter().map(|&id| lw.use_expr(Val::Node(id))).collect())
        .collect();

    let mut p = Program {
        stmts,
        outputs: outs,
        used_symbols: FxHashSet::default(),
        math: Vec::new(),
        ops: OpCount::default(),
    };
    let mut math = FxHashSet::default();
    let mut ops = OpCount::default();
    for s in &p.stmts {
        if let Def::SinCos(..) = s.def {
            ops.call += 1;
            math.insert(MathFn::SinCos);
        }
        walk(&s.expr, &mut ops, &mut p.used_symbols, &mut math);
    }
    for e in p.outputs.iter().flatten() {
        walk(e, &mut ops, &mut p.used_symbols, &mut math);
    }
    p.ops = ops;
    p.math = math.into_iter().collect();
    p.math.sort_unstable();
    p
}

/// Counts operations, and collects symbols and math functions, in `e`.
fn walk(e: &Expr, ops: &mut OpCount, syms: &mut FxHashSet<Symbol>, math: &mut FxHashSet<MathFn>) {
    match e {
        Expr::Const(_) => {}
        Expr::Var(Var::Sym(s)) => {
            syms.insert(*s);
        }
        Expr::Var(Var::Temp(_)) => {}
        Expr::Sum { terms, constant } => {
            ops.add += terms.len() + usize::from(*constant != 0.0) - 1;
            ops.mul += terms.iter().filter(|(k, _)| k.abs() != 1.0).count();
            if let Some(lead) = sum_lead(terms, *constant) {
                if terms[lead].0 == -1.0 {
                    ops.add += 1;
                }
            }
            for (_, t) in terms {
                walk(t, ops, syms, math);
            }
        }
        Expr::Product { coeff, num, den } => {
            let n = num.len() + usize::from(coeff.abs() != 1.0);
            ops.mul += n.saturating_sub(1) + den.len().saturating_sub(1);
            ops.div += usize::from(!den.is_empty());
            if *coeff == -1.0 && !num.is_empty() {
                ops.add += 1;
            }
            for x in num.iter().chain(den) {
                walk(x, ops, syms, math);
            }
        }
        Expr::Call(f, a, _) => {
            ops.call += 1;
            math.insert(*f);
            walk(a, ops, syms, math);
        }
    }
}

/// Index of the term a sum is written with first: the first positive term; if there is
/// none, the constant when it is positive (`None`), else `terms[0]`.
pub(crate) fn sum_lead(terms: &[(f64, Expr)], constant: f64) -> Option<usize> {
    match terms.iter().position(|(k, _)| *k > 0.0) {
        Some(i) => Some(i),
        None if constant > 0.0 || terms.is_empty() => None,
        None => Some(0),
    }
}
