//! Lowering: from a set of outputs in the DAG to a straight-line [`Program`].
//!
//! Every value that is used more than once becomes a temporary computed once; values used
//! once are written inline into their single user (up to a depth limit, so expressions
//! stay shallow); nodes that no output reaches are never visited. `sin(a)` and `cos(a)` of
//! one `a` come from one `sin_cos`, and powers are built from multiplications (`x²`, `x³`,
//! `(x^⌊n/2⌋)²·x`, `x^k·√x`) with every distinct power of a base computed once.
//!
//! [`lower`] is a driver over named steps: [`Lowering::new`] (the operand table of every
//! reachable sum and product), [`Lowering::share_reciprocals`],
//! [`Lowering::extract_pairs`] (products, then sums), [`Lowering::resolve_copies`],
//! [`Lowering::count_uses`], [`Lowering::choose_temporaries`] and
//! [`Lowering::emit`].
//!
//! **Deterministic by construction:** a [`Val`]'s order is its emission order (after its
//! operands: a node's powers, `sin_cos` pair and the values extracted from it follow the
//! node), and every table that is iterated is a `BTreeMap` or `BTreeSet` keyed by it, so
//! no step sorts and no hash order can reach the output. Tables that are only looked up
//! are hash maps.

use std::cmp::Ordering;
use std::collections::{BTreeMap, BTreeSet};

use rustc_hash::{FxHashMap, FxHashSet};

use pgk_symbolic::{Graph, Id, Node, Rational, Symbol, power_cost};

use crate::program::{Def, Expr, Program, Stmt, Unary, Var};

/// Deepest expression tree written inline before a temporary is forced.
const MAX_INLINE_DEPTH: u32 = 12;

/// Rounds of common-pair extraction (each round can pair the previous round's pairs).
const CSE_ROUNDS: usize = 6;

/// Sums or products with more operands than this are left out of pair extraction, which
/// looks at every pair of operands.
const CSE_MAX_OPERANDS: usize = 48;

/// A value of the program: a DAG node, a positive power `≠ 1` of a node, the
/// `(sin a, cos a)` pair of a node `a`, or a sum or product of two values that
/// common-subexpression extraction introduced (number `n`, emitted after `base`, the
/// largest base id among its operands).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Val {
    Node(Id),
    Pow(Id, Rational),
    Trig(Id),
    Virt { base: Id, n: u32 },
}

impl Val {
    /// Emission order: after its operands. A node's powers, trig pair and the extracted
    /// values built on it follow it directly; a parent node always has a larger id than
    /// the bases of its operands. Distinct values have distinct keys.
    fn key(self) -> (Id, u8, Rational, u32) {
        match self {
            Val::Node(id) => (id, 0, Rational::ONE, 0),
            Val::Pow(b, a) => (b, 1, a, 0),
            Val::Trig(a) => (a, 2, Rational::ONE, 0),
            Val::Virt { base, n } => (base, 3, Rational::ONE, n),
        }
    }

    /// The node whose position orders this value.
    fn base(self) -> Id {
        self.key().0
    }
}

impl Ord for Val {
    fn cmp(&self, other: &Val) -> Ordering {
        self.key().cmp(&other.key())
    }
}

impl PartialOrd for Val {
    fn partial_cmp(&self, other: &Val) -> Option<Ordering> {
        Some(self.cmp(other))
    }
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

/// An operand as pair extraction sees it: the value and its coefficient's bits (1 for
/// factors).
type Item = (Val, u64);

/// A candidate pair, in the order `(a, ka, b, kb)` with `a ≤ b`.
type PairKey = (Item, Item);

fn item(v: Val, k: f64) -> Item {
    (v, pgk_symbolic::F::new(k).get().to_bits())
}

fn coefficient(bits: u64) -> f64 {
    f64::from_bits(bits)
}

struct Lowering<'g> {
    g: &'g Graph,
    /// Nodes `a` with both `sin a` and `cos a` reachable.
    pairs: FxHashSet<Id>,
    /// The operand lists of every sum and product node, and of the extracted values.
    ops: BTreeMap<Val, Op>,
    /// How many extracted values there are.
    virtuals: u32,
    /// Use counts of every value the outputs reach.
    uses: BTreeMap<Val, u32>,
    /// Values computed into temporaries.
    is_temp: FxHashSet<Val>,
    temps: FxHashMap<Val, usize>,
    sin_of: FxHashMap<Id, usize>,
    cos_of: FxHashMap<Id, usize>,
}

/// Lowers `outputs` (one list of elements per output) to a straight-line program, with
/// the bindings `lets` (only those the outputs need) computed first, in order.
pub fn lower(g: &Graph, lets: &[(Symbol, Id)], outputs: &[Vec<Id>]) -> Program {
    let lets = needed_lets(g, lets, outputs);
    let mut roots: Vec<Id> = lets.iter().map(|&(_, e)| e).collect();
    roots.extend(outputs.iter().flatten().copied());
    let mut lw = Lowering::new(g, &roots);
    lw.share_reciprocals();
    lw.extract_pairs(false);
    lw.extract_pairs(true);
    lw.resolve_copies();
    lw.count_uses(&roots);
    lw.choose_temporaries();
    lw.emit(&lets, outputs)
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

/// The value a factor `b^e` of a product refers to.
fn power_val(b: Id, e: Rational) -> Val {
    let a = Rational::new(e.num().abs(), e.den()).unwrap_or(e);
    if a == Rational::ONE {
        Val::Node(b)
    } else {
        Val::Pow(b, a)
    }
}

impl<'g> Lowering<'g> {
    /// The operand table of every sum and product that `roots` reach, and the nodes whose
    /// `sin` and `cos` are both needed.
    fn new(g: &'g Graph, roots: &[Id]) -> Lowering<'g> {
        let reach = g.reachable(roots);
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
        let mut ops = BTreeMap::new();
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
        Lowering {
            g,
            pairs,
            ops,
            virtuals: 0,
            uses: BTreeMap::new(),
            is_temp: FxHashSet::default(),
            temps: FxHashMap::default(),
            sin_of: FxHashMap::default(),
            cos_of: FxHashMap::default(),
        }
    }

    /// A new extracted value, emitted after `base`.
    fn new_virtual(&mut self, base: Id, op: Op) -> Val {
        let v = Val::Virt {
            base,
            n: self.virtuals,
        };
        self.virtuals += 1;
        self.ops.insert(v, op);
        v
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
        match v {
            Val::Node(id) => match self.g.node(id) {
                Node::Sin(a) | Node::Cos(a) => {
                    vec![if self.pairs.contains(a) {
                        Val::Trig(*a)
                    } else {
                        Val::Node(*a)
                    }]
                }
                _ => vec![],
            },
            Val::Pow(b, a) => power_operands(b, a),
            Val::Trig(a) => vec![Val::Node(a)],
            Val::Virt { .. } => vec![],
        }
    }

    fn is_leaf(&self, v: Val) -> bool {
        matches!(v, Val::Node(id) if matches!(self.g.node(id), Node::Const(_) | Node::Sym(_)))
    }

    /// Whether `v` is `sin a` or `cos a` of a `sin_cos` pair.
    fn is_pair_member(&self, v: Val) -> bool {
        matches!(v, Val::Node(id) if matches!(self.g.node(id),
            Node::Sin(a) | Node::Cos(a) if self.pairs.contains(a)))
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

    /// Shared reciprocals: a denominator that two or more products divide by is inverted
    /// once, and those products multiply by its reciprocal (one division and k
    /// multiplications instead of k divisions, which are many times slower).
    fn share_reciprocals(&mut self) {
        let owners: Vec<Val> = self
            .ops
            .iter()
            .filter(|(_, op)| matches!(op, Op::Prod { den, .. } if !den.is_empty()))
            .map(|(&v, _)| v)
            .collect();
        self.split_divisor_powers(&owners);
        let mut users: BTreeMap<Val, Vec<Val>> = BTreeMap::new();
        for &o in &owners {
            if let Op::Prod { den, .. } = &self.ops[&o] {
                for &d in den {
                    users.entry(self.resolve(d)).or_default().push(o);
                }
            }
        }
        for (d, us) in users {
            if us.len() < 2 {
                continue;
            }
            let v = self.new_virtual(
                d.base(),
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

    /// A divisor `b^k` (small integer `k`) where `b` itself divides elsewhere becomes `k`
    /// factors `b`, so that it shares `b`'s reciprocal: `1/b² = (1/b)·(1/b)`, one
    /// multiplication instead of a division.
    fn split_divisor_powers(&mut self, owners: &[Val]) {
        let mut plain: FxHashSet<Val> = FxHashSet::default();
        for &o in owners {
            if let Op::Prod { den, .. } = &self.ops[&o] {
                plain.extend(den.iter().map(|&d| self.resolve(d)));
            }
        }
        for &o in owners {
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
    }

    /// Common-pair extraction: a pair of operands (two terms with their coefficients, or
    /// two factors) that occurs in two or more sums (products) becomes a value of its own,
    /// computed once. Greedy, most frequent pair first (ties in key order), in rounds so
    /// that pairs of pairs are found too.
    fn extract_pairs(&mut self, sums: bool) {
        for _ in 0..CSE_ROUNDS {
            let mut cands: Vec<(PairKey, Vec<Val>)> = self
                .pair_index(sums)
                .into_iter()
                .filter(|(_, us)| us.len() >= 2)
                .collect();
            if cands.is_empty() {
                return;
            }
            // Stable: equal counts stay in key order.
            cands.sort_by_key(|(_, users)| std::cmp::Reverse(users.len()));
            let mut changed = false;
            for ((a, b), users) in cands {
                let users: Vec<Val> = users
                    .into_iter()
                    .filter(|&u| self.contains_pair(u, a, b))
                    .collect();
                if users.len() < 2 {
                    continue;
                }
                let op = if sums {
                    Op::Sum {
                        constant: 0.0,
                        terms: vec![(coefficient(a.1), a.0), (coefficient(b.1), b.0)],
                    }
                } else {
                    Op::Prod {
                        coeff: 1.0,
                        num: vec![a.0, b.0],
                        den: vec![],
                    }
                };
                let v = self.new_virtual(a.0.base().max(b.0.base()), op);
                // A user holding the pair twice (`a·a·b·b`) is listed twice; check again
                // before each replacement, since the first may have used its operands.
                for u in users {
                    if self.contains_pair(u, a, b) {
                        self.replace_pair(u, a, b, v);
                    }
                }
                changed = true;
            }
            if !changed {
                return;
            }
        }
    }

    /// Every pair of operands of the sums (or products) of at most `CSE_MAX_OPERANDS`
    /// operands, with the owners holding it, in owner order.
    fn pair_index(&self, sums: bool) -> BTreeMap<PairKey, Vec<Val>> {
        let mut index: BTreeMap<PairKey, Vec<Val>> = BTreeMap::new();
        for (&o, op) in &self.ops {
            if matches!(op, Op::Sum { .. }) != sums {
                continue;
            }
            let items = self.pair_items(o);
            if items.len() < 2 || items.len() > CSE_MAX_OPERANDS {
                continue;
            }
            for i in 0..items.len() {
                for j in i + 1..items.len() {
                    let (a, b) = (items[i], items[j]);
                    let k = if a.0 <= b.0 { (a, b) } else { (b, a) };
                    index.entry(k).or_default().push(o);
                }
            }
        }
        index
    }

    /// The operands of `o` that pair extraction considers: terms with their coefficients
    /// for sums, numerator factors (coefficient 1) for products.
    fn pair_items(&self, o: Val) -> Vec<Item> {
        match &self.ops[&o] {
            Op::Sum { terms, .. } => terms.iter().map(|&(k, t)| item(t, k)).collect(),
            Op::Prod { num, .. } => num.iter().map(|&t| item(t, 1.0)).collect(),
        }
    }

    fn contains_pair(&self, o: Val, a: Item, b: Item) -> bool {
        let items = self.pair_items(o);
        let ia = items.iter().position(|&x| x == a);
        let ib = items.iter().rposition(|&x| x == b);
        matches!((ia, ib), (Some(i), Some(j)) if i != j)
    }

    fn replace_pair(&mut self, o: Val, a: Item, b: Item, v: Val) {
        match self.ops.get_mut(&o) {
            // Both positions first (the caller checked `contains_pair`): nothing is
            // removed unless the whole pair is there.
            Some(Op::Sum { terms, .. }) => {
                let i = terms.iter().position(|&(k, t)| item(t, k) == a);
                let j = terms.iter().rposition(|&(k, t)| item(t, k) == b);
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

    /// Operands that extraction reduced to bare copies point at what they copy.
    fn resolve_copies(&mut self) {
        let resolved: Vec<(Val, Op)> = self
            .ops
            .iter()
            .map(|(&k, op)| {
                let op = match op {
                    Op::Sum { constant, terms } => Op::Sum {
                        constant: *constant,
                        terms: terms.iter().map(|&(c, t)| (c, self.resolve(t))).collect(),
                    },
                    Op::Prod { coeff, num, den } => Op::Prod {
                        coeff: *coeff,
                        num: num.iter().map(|&t| self.resolve(t)).collect(),
                        den: den.iter().map(|&t| self.resolve(t)).collect(),
                    },
                };
                (k, op)
            })
            .collect();
        self.ops.extend(resolved);
    }

    /// Use counts of every value reachable from `roots`.
    fn count_uses(&mut self, roots: &[Id]) {
        let mut uses: BTreeMap<Val, u32> = BTreeMap::new();
        let mut stack: Vec<Val> = Vec::new();
        let mut seen: FxHashSet<Val> = FxHashSet::default();
        for &r in roots {
            let v = self.resolve(Val::Node(r));
            *uses.entry(v).or_default() += 1;
            stack.push(v);
        }
        while let Some(v) = stack.pop() {
            if !seen.insert(v) {
                continue;
            }
            for o in self.operands(v) {
                *uses.entry(o).or_default() += 1;
                stack.push(o);
            }
        }
        self.uses = uses;
    }

    /// Temporaries: shared values, trig pairs, and values whose inline tree is too deep.
    /// Visited in emission order, so each value's operands are decided first.
    fn choose_temporaries(&mut self) {
        let mut depth: FxHashMap<Val, u32> = FxHashMap::default();
        for (&v, &n) in &self.uses {
            if self.is_leaf(v) || self.is_pair_member(v) {
                depth.insert(v, 0);
                continue;
            }
            let d = 1 + self
                .operands(v)
                .iter()
                .map(|o| {
                    if self.is_temp.contains(o) {
                        0
                    } else {
                        depth[o]
                    }
                })
                .max()
                .unwrap_or(0);
            if matches!(v, Val::Trig(_)) || n >= 2 || d > MAX_INLINE_DEPTH {
                self.is_temp.insert(v);
                depth.insert(v, 0);
            } else {
                depth.insert(v, d);
            }
        }
    }

    /// Emission, stage by stage: each binding after the temporaries it needs, then the
    /// outputs after theirs. Within a stage temporaries go in emission order, which puts
    /// every value after its operands.
    fn emit(mut self, lets: &[(Symbol, Id)], outputs: &[Vec<Id>]) -> Program {
        let mut stmts = Vec::new();
        let mut next = 0usize;
        let mut emitted: FxHashSet<Val> = FxHashSet::default();
        let stages = lets
            .iter()
            .map(|&(s, e)| (Some(s), vec![e]))
            .chain(std::iter::once((
                None,
                outputs.iter().flatten().copied().collect(),
            )));
        for (bind, stage_roots) in stages {
            for v in self.stage_temporaries(&stage_roots, &emitted) {
                emitted.insert(v);
                let expr = self.def_expr(v);
                if let Val::Trig(a) = v {
                    self.sin_of.insert(a, next);
                    self.cos_of.insert(a, next + 1);
                    stmts.push(Stmt {
                        def: Def::SinCos(next, next + 1),
                        expr,
                    });
                    next += 2;
                } else {
                    self.temps.insert(v, next);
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
                    expr: self.use_expr(Val::Node(stage_roots[0])),
                });
            }
        }
        let outs: Vec<Vec<Expr>> = outputs
            .iter()
            .map(|o| o.iter().map(|&id| self.use_expr(Val::Node(id))).collect())
            .collect();
        Program::new(stmts, outs)
    }

    /// The temporaries a stage needs that earlier stages did not emit, in emission order.
    fn stage_temporaries(&self, roots: &[Id], emitted: &FxHashSet<Val>) -> BTreeSet<Val> {
        let mut need = BTreeSet::new();
        let mut stack: Vec<Val> = roots.iter().map(|&r| self.resolve(Val::Node(r))).collect();
        let mut visited: FxHashSet<Val> = FxHashSet::default();
        while let Some(v) = stack.pop() {
            if emitted.contains(&v) || !visited.insert(v) {
                continue;
            }
            if self.is_temp.contains(&v) {
                need.insert(v);
            }
            stack.extend(self.operands(v));
        }
        need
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
        let call = |f: Unary, a: Id| Expr::Call(f, Box::new(self.use_expr(Val::Node(a))));
        match v {
            Val::Node(id) => match self.g.node(id) {
                Node::Const(c) => Expr::Const(c.get()),
                Node::Sym(s) => Expr::Var(Var::Sym(*s)),
                Node::Sin(a) => call(Unary::Sin, *a),
                Node::Cos(a) => call(Unary::Cos, *a),
                Node::Add(..) | Node::Mul(..) => {
                    unreachable!("every reachable sum and product is in the op table")
                }
            },
            Val::Pow(b, a) if a == Rational::HALF => call(Unary::Sqrt, b),
            Val::Pow(b, a) if !a.is_integer() && a.den() != 2 => Expr::Powf {
                base: Box::new(self.use_expr(Val::Node(b))),
                exponent: a.to_f64(),
            },
            Val::Pow(..) => Expr::Product {
                coeff: 1.0,
                num: self
                    .operands(v)
                    .into_iter()
                    .map(|o| self.use_expr(o))
                    .collect(),
                den: vec![],
            },
            Val::Trig(a) => self.use_expr(Val::Node(a)),
            Val::Virt { .. } => {
                unreachable!("new_virtual puts every extracted value in the op table")
            }
        }
    }
}

/// The factors `b^a` (a positive power ≠ 1) is built from: `b·b`, `b·b·b`,
/// `(b^⌊a/2⌋)²·b`, or the powers of [`power_cost`]'s half-integer chain.
fn power_operands(b: Id, a: Rational) -> Vec<Val> {
    if a.is_integer() && a.num() <= 3 {
        return vec![Val::Node(b); a.num() as usize];
    }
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
