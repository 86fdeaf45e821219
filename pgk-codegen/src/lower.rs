//! Lowering: from a set of outputs in the DAG to a straight-line program.
//!
//! Every value that is used more than once becomes a temporary computed once; values used
//! once are written inline into their single user (up to a depth limit, so expressions
//! stay shallow); nodes that no output reaches are never visited. `sin(a)` and `cos(a)` of
//! one `a` come from one `sin_cos`, and powers are built from multiplications (`x²`, `x³`,
//! `(x^⌊n/2⌋)²·x`, `x^k·√x`) with every distinct power of a base computed once.

use rustc_hash::{FxHashMap, FxHashSet};

use pgk_symbolic::{F, Graph, Id, Node, OpCount, Rational, Symbol, power_cost};

/// Deepest expression tree written inline before a temporary is forced.
const MAX_INLINE_DEPTH: u32 = 12;

/// Rounds of common-pair extraction (each round can pair the previous round's pairs).
const CSE_ROUNDS: usize = 6;

/// Sums or products with more operands than this are left out of pair extraction, which
/// looks at every pair of operands.
const CSE_MAX_OPERANDS: usize = 48;

/// A value of the program: a DAG node, a positive power `≠ 1` of a node, the
/// `(sin a, cos a)` pair of a node `a`, or a sum or product of two values that
/// common-subexpression extraction introduced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Val {
    Node(Id),
    Pow(Id, Rational),
    Trig(Id),
    Virt(u32),
}

/// Sums and products as editable operand lists.
#[derive(Clone, Debug)]
enum Op {
    Sum {
        constant: f64,
        terms: Vec<(f64, Val)>,
    },
    Prod {
        coeff: f64,
        num: Vec<Val>,
        den: Vec<Val>,
    },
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
    /// The operand lists of every sum and product node, and of the extracted values.
    ops: FxHashMap<Val, Op>,
    /// Emission key of each extracted value: the largest base id among its operands.
    virt_base: Vec<Id>,
    temps: FxHashMap<Val, usize>,
    sin_of: FxHashMap<Id, usize>,
    cos_of: FxHashMap<Id, usize>,
}

impl Lowering<'_> {
    /// Emission order: after its operands. A node's powers, trig pair and the extracted
    /// values built on it follow it directly; a parent node always has a larger id than
    /// the bases of its operands.
    fn key(&self, v: Val) -> (Id, u8, Rational, u32) {
        match v {
            Val::Node(id) => (id, 0, Rational::ONE, 0),
            Val::Pow(b, a) => (b, 1, a, 0),
            Val::Trig(a) => (a, 2, Rational::ONE, 0),
            Val::Virt(n) => (self.virt_base[n as usize], 3, Rational::ONE, n),
        }
    }

    fn operands(&self, v: Val) -> Vec<Val> {
        let mut ops = self.raw_operands(v);
        for o in &mut ops {
            *o = self.resolve(*o);
        }
        ops
    }

    fn raw_operands(&self, v: Val) -> Vec<Val> {
        if let Some(op) = self.ops.get(&v) {
            return match op {
                Op::Sum { terms, .. } => terms.iter().map(|&(_, t)| t).collect(),
                Op::Prod { num, den, .. } => num.iter().chain(den).copied().collect(),
            };
        }
        let g = self.g;
        match v {
            Val::Node(id) => match g.node(id) {
                Node::Sin(a) | Node::Cos(a) => {
                    vec![if self.pairs.contains(a) {
                        Val::Trig(*a)
                    } else {
                        Val::Node(*a)
                    }]
                }
                _ => vec![],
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
            Val::Virt(_) => vec![],
        }
    }

    fn is_leaf(&self, v: Val) -> bool {
        matches!(v, Val::Node(id) if matches!(self.g.node(id), Node::Const(_) | Node::Sym(_)))
    }

    /// The value `v` stands for when extraction left it as a bare copy of another value
    /// (a sum of one term with coefficient 1, or a product of one factor).
    fn resolve(&self, mut v: Val) -> Val {
        loop {
            match self.ops.get(&v) {
                Some(Op::Sum { constant, terms })
                    if *constant == 0.0 && terms.len() == 1 && terms[0].0 == 1.0 =>
                {
                    v = terms[0].1;
                }
                Some(Op::Prod { coeff, num, den })
                    if *coeff == 1.0 && num.len() == 1 && den.is_empty() =>
                {
                    v = num[0];
                }
                _ => return v,
            }
        }
    }

    /// The expression of `v` where it is used.
    fn use_expr(&self, v: Val) -> Expr {
        let v = self.resolve(v);
        if let Val::Node(id) = v {
            match self.g.node(id) {
                Node::Sin(a) if self.pairs.contains(a) => {
                    return Expr::Var(Var::Temp(self.sin_of[a]));
                }
                Node::Cos(a) if self.pairs.contains(a) => {
                    return Expr::Var(Var::Temp(self.cos_of[a]));
                }
                _ => {}
            }
        }
        match self.temps.get(&v) {
            Some(&t) => Expr::Var(Var::Temp(t)),
            None => self.def_expr(v),
        }
    }

    /// The expression that computes `v` from its operands.
    fn def_expr(&self, v: Val) -> Expr {
        match self.ops.get(&v) {
            Some(Op::Sum { constant, terms }) => {
                return Expr::Sum {
                    terms: terms.iter().map(|&(k, t)| (k, self.use_expr(t))).collect(),
                    constant: *constant,
                };
            }
            Some(Op::Prod { coeff, num, den }) => {
                return Expr::Product {
                    coeff: *coeff,
                    num: num.iter().map(|&t| self.use_expr(t)).collect(),
                    den: den.iter().map(|&t| self.use_expr(t)).collect(),
                };
            }
            None => {}
        }
        match v {
            Val::Node(id) => match self.g.node(id) {
                Node::Const(c) => Expr::Const(c.get()),
                Node::Sym(s) => Expr::Var(Var::Sym(*s)),
                Node::Sin(a) => {
                    Expr::Call(MathFn::Sin, Box::new(self.use_expr(Val::Node(*a))), 0.0)
                }
                Node::Cos(a) => {
                    Expr::Call(MathFn::Cos, Box::new(self.use_expr(Val::Node(*a))), 0.0)
                }
                Node::Add(..) | Node::Mul(..) => {
                    unreachable!("sums and products are in the op table")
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
            Val::Virt(_) => unreachable!("extracted values are in the op table"),
        }
    }

    /// Common-pair extraction: a pair of operands (two terms with their coefficients, or
    /// two factors) that occurs in two or more sums (products) becomes a value of its own,
    /// computed once. Greedy, most frequent pair first, in rounds so that pairs of pairs
    /// are found too. Deterministic: candidates are ordered by count, then by key.
    fn extract_pairs(&mut self, sums: bool) {
        type PairKey = ((Val, F), (Val, F));
        for _ in 0..CSE_ROUNDS {
            let mut owners: Vec<Val> = self
                .ops
                .iter()
                .filter(|(_, op)| matches!(op, Op::Sum { .. }) == sums)
                .map(|(&v, _)| v)
                .collect();
            owners.sort_unstable_by_key(|&v| self.key(v));
            let mut index: FxHashMap<PairKey, Vec<Val>> = FxHashMap::default();
            for &o in &owners {
                let items = self.pair_items(o);
                if items.len() < 2 || items.len() > CSE_MAX_OPERANDS {
                    continue;
                }
                for i in 0..items.len() {
                    for j in i + 1..items.len() {
                        let (a, b) = (items[i], items[j]);
                        let k = if self.key(a.0) <= self.key(b.0) {
                            (a, b)
                        } else {
                            (b, a)
                        };
                        index.entry(k).or_default().push(o);
                    }
                }
            }
            let mut cands: Vec<(PairKey, Vec<Val>)> =
                index.into_iter().filter(|(_, us)| us.len() >= 2).collect();
            if cands.is_empty() {
                return;
            }
            cands.sort_unstable_by(|(ka, ua), (kb, ub)| {
                ub.len().cmp(&ua.len()).then_with(|| {
                    let f = |k: &PairKey| {
                        (
                            self.key(k.0.0),
                            k.0.1.get().to_bits(),
                            self.key(k.1.0),
                            k.1.1.get().to_bits(),
                        )
                    };
                    f(ka).cmp(&f(kb))
                })
            });
            let mut changed = false;
            for (((a, ka), (b, kb)), users) in cands {
                let users: Vec<Val> = users
                    .into_iter()
                    .filter(|&u| self.contains_pair(u, (a, ka), (b, kb)))
                    .collect();
                if users.len() < 2 {
                    continue;
                }
                let n = self.virt_base.len() as u32;
                let v = Val::Virt(n);
                self.virt_base.push(self.key(a).0.max(self.key(b).0));
                let op = if sums {
                    Op::Sum {
                        constant: 0.0,
                        terms: vec![(ka.get(), a), (kb.get(), b)],
                    }
                } else {
                    Op::Prod {
                        coeff: 1.0,
                        num: vec![a, b],
                        den: vec![],
                    }
                };
                self.ops.insert(v, op);
                // A user holding the pair twice (`a·a·b·b`) is listed twice; check again
                // before each replacement, since the first may have used its operands.
                for u in users {
                    if self.contains_pair(u, (a, ka), (b, kb)) {
                        self.replace_pair(u, (a, ka), (b, kb), v);
                    }
                }
                changed = true;
            }
            if !changed {
                return;
            }
        }
    }

    /// Shared reciprocals: a denominator that two or more products divide by is inverted
    /// once, and those products multiply by its reciprocal (one division and k
    /// multiplications instead of k divisions, which are many times slower).
    fn share_reciprocals(&mut self) {
        let mut owners: Vec<Val> = self
            .ops
            .iter()
            .filter(|(_, op)| matches!(op, Op::Prod { den, .. } if !den.is_empty()))
            .map(|(&v, _)| v)
            .collect();
        owners.sort_unstable_by_key(|&v| self.key(v));
        // A divisor b^k (small integer k) where b itself divides elsewhere becomes k
        // factors b, so that it shares b's reciprocal: 1/b² = (1/b)·(1/b), one
        // multiplication instead of a division.
        let mut plain: FxHashSet<Val> = FxHashSet::default();
        for &o in &owners {
            if let Op::Prod { den, .. } = &self.ops[&o] {
                plain.extend(den.iter().map(|&d| self.resolve(d)));
            }
        }
        for &o in &owners {
            if let Some(Op::Prod { den, .. }) = self.ops.get_mut(&o) {
                let mut split = Vec::with_capacity(den.len());
                for &d in den.iter() {
                    match d {
                        Val::Pow(b, k)
                            if k.is_integer()
                                && (2..=4).contains(&k.num())
                                && plain.contains(&Val::Node(b)) =>
                        {
                            split.extend(core::iter::repeat_n(Val::Node(b), k.num() as usize));
                        }
                        _ => split.push(d),
                    }
                }
                *den = split;
            }
        }
        let mut users: FxHashMap<Val, Vec<Val>> = FxHashMap::default();
        for &o in &owners {
            if let Op::Prod { den, .. } = &self.ops[&o] {
                for &d in den {
                    users.entry(self.resolve(d)).or_default().push(o);
                }
            }
        }
        let mut shared: Vec<(Val, Vec<Val>)> =
            users.into_iter().filter(|(_, u)| u.len() >= 2).collect();
        shared.sort_unstable_by_key(|(d, _)| self.key(*d));
        for (d, us) in shared {
            let v = Val::Virt(self.virt_base.len() as u32);
            self.virt_base.push(self.key(d).0);
            self.ops.insert(
                v,
                Op::Prod {
                    coeff: 1.0,
                    num: vec![],
                    den: vec![d],
                },
            );
            for u in us {
                let resolved: Vec<Val> = match &self.ops[&u] {
                    Op::Prod { den, .. } => den.iter().map(|&x| self.resolve(x)).collect(),
                    Op::Sum { .. } => continue,
                };
                if let Some(Op::Prod { num, den, .. }) = self.ops.get_mut(&u) {
                    if let Some(i) = resolved.iter().position(|&x| x == d) {
                        den.remove(i);
                        num.push(v);
                    }
                }
            }
        }
    }

    /// The operands of `o` that pair extraction considers: terms with their coefficients
    /// for sums, numerator factors (coefficient 1) for products.
    fn pair_items(&self, o: Val) -> Vec<(Val, F)> {
        match &self.ops[&o] {
            Op::Sum { terms, .. } => terms.iter().map(|&(k, t)| (t, F::new(k))).collect(),
            Op::Prod { num, .. } => num.iter().map(|&t| (t, F::new(1.0))).collect(),
        }
    }

    fn contains_pair(&self, o: Val, a: (Val, F), b: (Val, F)) -> bool {
        let items = self.pair_items(o);
        let ia = items.iter().position(|&x| x == a);
        let ib = items.iter().rposition(|&x| x == b);
        matches!((ia, ib), (Some(i), Some(j)) if i != j)
    }

    fn replace_pair(&mut self, o: Val, a: (Val, F), b: (Val, F), v: Val) {
        match self.ops.get_mut(&o) {
            // Both positions first (the caller checked `contains_pair`): nothing is
            // removed unless the whole pair is there.
            Some(Op::Sum { terms, .. }) => {
                let i = terms.iter().position(|&(k, t)| (t, F::new(k)) == a);
                let j = terms.iter().rposition(|&(k, t)| (t, F::new(k)) == b);
                if let (Some(i), Some(j)) = (i, j)
                    && i != j
                {
                    terms.remove(i.max(j));
                    terms.remove(i.min(j));
                    terms.push((1.0, v));
                }
            }
            Some(Op::Prod { num, .. }) => {
                let i = num.iter().position(|&t| t == a.0);
                let j = num.iter().rposition(|&t| t == b.0);
                if let (Some(i), Some(j)) = (i, j)
                    && i != j
                {
                    num.remove(i.max(j));
                    num.remove(i.min(j));
                    num.push(v);
                }
            }
            None => {}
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
    let mut ops: FxHashMap<Val, Op> = FxHashMap::default();
    for &id in &reach {
        match g.node(id) {
            Node::Add(c, ts) => {
                let terms = ts.iter().map(|&(t, k)| (k.get(), Val::Node(t))).collect();
                ops.insert(
                    Val::Node(id),
                    Op::Sum {
                        constant: c.get(),
                        terms,
                    },
                );
            }
            Node::Mul(c, fs) => {
                let num = fs
                    .iter()
                    .filter(|(_, e)| e.num() > 0)
                    .map(|&(b, e)| power_val(b, e))
                    .collect();
                let den = fs
                    .iter()
                    .filter(|(_, e)| e.num() < 0)
                    .map(|&(b, e)| power_val(b, e))
                    .collect();
                ops.insert(
                    Val::Node(id),
                    Op::Prod {
                        coeff: c.get(),
                        num,
                        den,
                    },
                );
            }
            _ => {}
        }
    }
    let mut lw = Lowering {
        g,
        pairs,
        ops,
        virt_base: Vec::new(),
        temps: FxHashMap::default(),
        sin_of: FxHashMap::default(),
        cos_of: FxHashMap::default(),
    };
    lw.share_reciprocals();
    lw.extract_pairs(false);
    lw.extract_pairs(true);
    // Operands that extraction reduced to bare copies point at what they copy.
    let keys: Vec<Val> = lw.ops.keys().copied().collect();
    for k in keys {
        let resolved: Op = match &lw.ops[&k] {
            Op::Sum { constant, terms } => Op::Sum {
                constant: *constant,
                terms: terms.iter().map(|&(c, t)| (c, lw.resolve(t))).collect(),
            },
            Op::Prod { coeff, num, den } => Op::Prod {
                coeff: *coeff,
                num: num.iter().map(|&t| lw.resolve(t)).collect(),
                den: den.iter().map(|&t| lw.resolve(t)).collect(),
            },
        };
        lw.ops.insert(k, resolved);
    }

    // Use counts of every value reachable from the outputs.
    let mut uses: FxHashMap<Val, u32> = FxHashMap::default();
    let mut stack: Vec<Val> = Vec::new();
    let mut seen: FxHashSet<Val> = FxHashSet::default();
    for &r in &roots {
        let v = lw.resolve(Val::Node(r));
        *uses.entry(v).or_default() += 1;
        stack.push(v);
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
    vals.sort_unstable_by_key(|&v| lw.key(v));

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
        let mut stack: Vec<Val> = stage_roots
            .iter()
            .map(|&r| lw.resolve(Val::Node(r)))
            .collect();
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
        need.sort_unstable_by_key(|&v| lw.key(v));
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
