//! The hash-consed arena and the canonicalising constructors.

use rustc_hash::FxHashMap;

use crate::node::F;
use crate::{Error, Id, Node, Rational, Result, Symbol};

/// An arena of hash-consed expression nodes.
///
/// Every constructor returns the canonical form of what it builds (see [`Node`] for the
/// invariants), and structurally equal nodes are stored once, so two expressions with the
/// same canonical structure have the same [`Id`]. Ids are handed out in construction
/// order; nothing in the graph depends on hash-map iteration order, so the same sequence
/// of calls gives the same ids every time.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    index: FxHashMap<Node, Id>,
    names: Vec<String>,
    by_name: FxHashMap<String, Symbol>,
    sym_nodes: Vec<Id>,
    pub(crate) partials: FxHashMap<(Id, Symbol), Id>,
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Graph {
        Graph::default()
    }

    /// Number of nodes in the arena.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the arena holds no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind `id`. Panics only if `id` comes from another graph; use
    /// [`Graph::get`] for a checked lookup.
    pub fn node(&self, id: Id) -> &Node {
        &self.nodes[id.index()]
    }

    /// The node behind `id`, or an error if `id` is not from this graph.
    pub fn get(&self, id: Id) -> Result<&Node> {
        self.nodes.get(id.index()).ok_or(Error::InvalidId(id.0))
    }

    /// All nodes, in id order (children before parents).
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        debug_assert!({
            let n = self.nodes.len() as u32;
            let mut ok = true;
            node.for_each_child(|c| ok &= c.0 < n);
            ok
        });
        let id = Id(u32::try_from(self.nodes.len()).expect("more than 2^32 nodes"));
        self.nodes.push(node.clone());
        self.index.insert(node, id);
        id
    }

    // ----- leaves -------------------------------------------------------------------

    /// The symbol named `name`, created on first use.
    pub fn symbol(&mut self, name: &str) -> Symbol {
        if let Some(&s) = self.by_name.get(name) {
            return s;
        }
        let s = Symbol(self.names.len() as u32);
        self.names.push(name.to_owned());
        self.by_name.insert(name.to_owned(), s);
        let id = self.intern(Node::Sym(s));
        self.sym_nodes.push(id);
        s
    }

    /// A symbol already known by `name`.
    pub fn lookup(&self, name: &str) -> Result<Symbol> {
        self.by_name
            .get(name)
            .copied()
            .ok_or_else(|| Error::UnknownSymbol(name.to_owned()))
    }

    /// The expression of a symbol.
    pub fn sym(&self, s: Symbol) -> Id {
        self.sym_nodes[s.index()]
    }

    /// Shorthand: the expression of the symbol `name`, created on first use.
    pub fn var(&mut self, name: &str) -> Id {
        let s = self.symbol(name);
        self.sym(s)
    }

    /// The name of a symbol.
    pub fn name(&self, s: Symbol) -> &str {
        &self.names[s.index()]
    }

    /// The name of a symbol, or an error if `s` is not from this graph.
    pub fn get_symbol(&self, s: Symbol) -> Result<&str> {
        self.names
            .get(s.index())
            .map(String::as_str)
            .ok_or_else(|| Error::UnknownSymbol(format!("#{} (not from this graph)", s.index())))
    }

    /// Number of symbols.
    pub fn symbol_count(&self) -> usize {
        self.names.len()
    }

    /// A constant; NaN and infinities are rejected.
    pub fn constant(&mut self, v: f64) -> Result<Id> {
        if !v.is_finite() {
            return Err(Error::NonFiniteConstant(v));
        }
        Ok(self.num(v))
    }

    /// An integer constant.
    pub fn int(&mut self, n: i64) -> Id {
        self.num(n as f64)
    }

    /// The rational constant `p / q` (rounded to `f64`). `q == 0` is a division by zero.
    pub fn rational(&mut self, p: i64, q: i64) -> Result<Id> {
        if q == 0 {
            return Err(Error::DivisionByZero);
        }
        Ok(self.num(p as f64 / q as f64))
    }

    pub(crate) fn num(&mut self, v: f64) -> Id {
        self.intern(Node::Const(F::new(v)))
    }

    /// The constant value of `id`, if it is a constant.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(c) => Some(c.get()),
            _ => None,
        }
    }

    /// The symbol of `id`, if it is a symbol.
    pub fn as_symbol(&self, id: Id) -> Option<Symbol> {
        match self.node(id) {
            Node::Sym(s) => Some(*s),
            _ => None,
        }
    }

    /// Whether `id` is the constant zero.
    pub fn is_zero(&self, id: Id) -> bool {
        self.as_const(id) == Some(0.0)
    }

    // ----- sums ---------------------------------------------------------------------

    /// `a + b`.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        self.linear(0.0, &[(a, 1.0), (b, 1.0)])
    }

    /// `a − b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        self.linear(0.0, &[(a, 1.0), (b, -1.0)])
    }

    /// `−a`.
    pub fn neg(&mut self, a: Id) -> Id {
        self.scale(-1.0, a)
    }

    /// `k·a` for a constant `k`.
    pub fn scale(&mut self, k: f64, a: Id) -> Id {
        self.linear(0.0, &[(a, k)])
    }

    /// The sum of `terms`.
    pub fn sum(&mut self, terms: &[Id]) -> Id {
        let t: Vec<(Id, f64)> = terms.iter().map(|&t| (t, 1.0)).collect();
        self.linear(0.0, &t)
    }

    /// `c + Σ kᵢ·tᵢ` in canonical form: sums flattened, constants folded, like terms
    /// collected (`x + x → 2·x`), zero terms dropped.
    pub fn linear(&mut self, c: f64, terms: &[(Id, f64)]) -> Id {
        let mut constant = c;
        let mut acc: Vec<(Id, f64)> = Vec::with_capacity(terms.len());
        for &(t, k) in terms {
            if k == 0.0 {
                continue;
            }
            match self.node(t) {
                Node::Const(v) => constant += k * v.get(),
                Node::Add(c0, ts) => {
                    constant += k * c0.get();
                    acc.extend(ts.iter().map(|&(ti, ki)| (ti, k * ki.get())));
                }
                Node::Mul(m, fs) if m.get() != 1.0 => {
                    let (m, fs) = (m.get(), fs.clone());
                    let mono = self.monomial(1.0, fs.into_vec());
                    acc.push((mono, k * m));
                }
                _ => acc.push((t, k)),
            }
        }
        acc.sort_by_key(|&(t, _)| t);
        let mut merged: Vec<(Id, F)> = Vec::with_capacity(acc.len());
        let mut i = 0;
        while i < acc.len() {
            let (t, mut k) = acc[i];
            i += 1;
            while i < acc.len() && acc[i].0 == t {
                k += acc[i].1;
                i += 1;
            }
            if k != 0.0 {
                merged.push((t, F::new(k)));
            }
        }
        if let Some((i, j, rest)) = self.pythagorean_pair(&merged) {
            // k·m·sin²(a) + k·m·cos²(a) = k·m.
            let k = merged[i].1.get();
            let mut terms: Vec<(Id, f64)> = merged
                .iter()
                .enumerate()
                .filter(|&(n, _)| n != i && n != j)
                .map(|(_, &(t, k))| (t, k.get()))
                .collect();
            terms.push((rest, k));
            return self.linear(constant, &terms);
        }
        match merged.as_slice() {
            [] => self.num(constant),
            [(t, k)] if constant == 0.0 => {
                let (t, k) = (*t, k.get());
                if k == 1.0 {
                    t
                } else {
                    let fs = self.factors_of(t);
                    self.monomial(k, fs)
                }
            }
            _ => self.intern(Node::Add(F::new(constant), merged.into_boxed_slice())),
        }
    }

    /// Finds terms `i`, `j` of a merged sum that are `k·m·sin²(a)` and `k·m·cos²(a)` with
    /// the same `k` and `m`; returns them and the monomial `m`. Looks the partner up in the
    /// hash-cons table, so it creates no node unless a pair is found.
    fn pythagorean_pair(&mut self, merged: &[(Id, F)]) -> Option<(usize, usize, Id)> {
        for (i, &(t, k)) in merged.iter().enumerate() {
            let fs = self.factors_of(t);
            for (n, &(b, e)) in fs.iter().enumerate() {
                let Node::Sin(a) = *self.node(b) else {
                    continue;
                };
                if e != Rational::int(2) {
                    continue;
                }
                let Some(&cos_a) = self.index.get(&Node::Cos(a)) else {
                    continue;
                };
                let mut partner = fs.clone();
                partner[n] = (cos_a, e);
                partner.sort_by_key(|&(b, _)| b);
                let pid = if partner.len() == 1 && partner[0].1 == Rational::ONE {
                    Some(partner[0].0)
                } else {
                    self.index
                        .get(&Node::Mul(F::new(1.0), partner.into_boxed_slice()))
                        .copied()
                };
                let Some(pid) = pid else { continue };
                if let Ok(j) = merged.binary_search_by_key(&pid, |&(t, _)| t) {
                    if merged[j].1 == k {
                        let mut rest = fs.clone();
                        rest.remove(n);
                        let m = self.monomial(1.0, rest);
                        return Some((i, j, m));
                    }
                }
            }
        }
        None
    }

    // ----- products -----------------------------------------------------------------

    /// `a · b`. Panics only where [`Graph::product`] does.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        self.product(&[a, b])
    }

    /// The product of `factors`.
    ///
    /// # Panics
    ///
    /// If collecting like factors makes an exponent overflow `i64` (`x^(2⁶²)·x^(2⁶²)`);
    /// [`Graph::power_product`] is the fallible form. Exponent one never divides by zero
    /// nor leaves the real domain, so that is the only way a product can fail.
    pub fn product(&mut self, factors: &[Id]) -> Id {
        let fs: Vec<(Id, Rational)> = factors.iter().map(|&f| (f, Rational::ONE)).collect();
        match self.power_product(1.0, &fs) {
            Ok(id) => id,
            Err(e) => panic!("product: {e}"),
        }
    }

    /// `a / b`; an error if `b` is the constant zero.
    pub fn div(&mut self, a: Id, b: Id) -> Result<Id> {
        self.power_product(1.0, &[(a, Rational::ONE), (b, Rational::int(-1))])
    }

    /// `1 / a`; an error if `a` is the constant zero.
    pub fn recip(&mut self, a: Id) -> Result<Id> {
        self.pow(a, Rational::int(-1))
    }

    /// `a^n` for an integer `n`.
    pub fn powi(&mut self, a: Id, n: i64) -> Result<Id> {
        self.pow(a, Rational::int(n))
    }

    /// `a^e` for a rational `e`; a non-integer power of a negative constant is a domain
    /// error, a negative power of zero a division by zero.
    pub fn pow(&mut self, a: Id, e: Rational) -> Result<Id> {
        self.power_product(1.0, &[(a, e)])
    }

    /// `√a`; the square root of a negative constant is a domain error.
    pub fn sqrt(&mut self, a: Id) -> Result<Id> {
        if let Some(v) = self.as_const(a) {
            if v < 0.0 {
                return Err(Error::Domain {
                    function: "sqrt",
                    argument: v,
                });
            }
        }
        self.pow(a, Rational::HALF)
    }

    /// The factors of `id` seen as a product with coefficient one.
    fn factors_of(&self, id: Id) -> Vec<(Id, Rational)> {
        match self.node(id) {
            Node::Mul(m, fs) if m.get() == 1.0 => fs.to_vec(),
            _ => vec![(id, Rational::ONE)],
        }
    }

    /// `c · Π bᵢ^eᵢ` in canonical form: products flattened (integer powers of products
    /// distribute), constants folded, like factors collected (`x·x → x²`), unit factors
    /// dropped. `(x²)^(1/2)` stays as it is: it is `|x|`, not `x`.
    pub fn power_product(&mut self, c: f64, factors: &[(Id, Rational)]) -> Result<Id> {
        let mut coeff = c;
        let mut acc: Vec<(Id, Rational)> = Vec::with_capacity(factors.len());
        let mut stack: Vec<(Id, Rational)> = factors.iter().rev().copied().collect();
        while let Some((b, e)) = stack.pop() {
            if e == Rational::ZERO {
                continue;
            }
            if e.num() == i64::MIN {
                // `Rational::int(i64::MIN)` has no negation; refuse it like any overflow.
                return Err(Error::Shape("exponent overflow".into()));
            }
            match self.node(b) {
                Node::Const(v) => coeff = times_pow(coeff, v.get(), e)?,
                Node::Mul(m, fs) if e.is_integer() => {
                    coeff = times_pow(coeff, m.get(), e)?;
                    for &(bi, ei) in fs.iter().rev() {
                        let ee = ei
                            .checked_mul(e)
                            .ok_or(Error::Shape("exponent overflow".into()))?;
                        stack.push((bi, ee));
                    }
                }
                _ => acc.push((b, e)),
            }
        }
        if coeff == 0.0 {
            // 0 · anything is 0 (the factors are finite expressions by construction, or
            // their NaN is the caller's at evaluation); keep division by zero an error
            // only for constant denominators, checked above.
            return Ok(self.num(0.0));
        }
        let mut merged = merge_powers(acc)?;
        // A sum as a factor has leading coefficient 1: (k·s)^e = k^e · s^e, for integer e
        // or k > 0. Applied once like factors are collected, so that it sees the final
        // exponent: √s·√s = s gets it, and s^(3/2) for a sum s with k < 0 is one node
        // however it is built (√s·s would otherwise be −√s·(−s)).
        let mut changed = false;
        for (b, e) in &mut merged {
            if !matches!(self.node(*b), Node::Add(..)) {
                continue;
            }
            if let Some((k, s)) = self.primitive(*b) {
                if e.is_integer() || k > 0.0 {
                    coeff = times_pow(coeff, k, *e)?;
                    *b = s;
                    changed = true;
                }
            }
        }
        if changed {
            // `(2·x + 2)·(x + 1)`: the new bases may meet old ones.
            merged = merge_powers(merged)?;
        }
        Ok(self.monomial(coeff, merged))
    }

    /// For a sum `s = k·s'` whose first term has coefficient `k ≠ 1`, returns `(k, s')`
    /// when dividing every coefficient by `k` is exact (`k` a power of two, or every
    /// quotient an integer that multiplies back exactly).
    fn primitive(&mut self, s: Id) -> Option<(f64, Id)> {
        let Node::Add(c, ts) = self.node(s) else {
            return None;
        };
        let k = ts[0].1.get();
        if k == 1.0 {
            return None;
        }
        let exact = |x: f64| {
            let q = x / k;
            q * k == x && (q.fract() == 0.0 || (k.abs().log2().fract() == 0.0 && q.is_normal()))
        };
        let c = c.get();
        if !(exact(c) || c == 0.0) || !ts.iter().all(|(_, x)| exact(x.get())) {
            return None;
        }
        let terms: Vec<(Id, f64)> = ts.iter().map(|&(t, x)| (t, x.get() / k)).collect();
        let s2 = self.linear(c / k, &terms);
        Some((k, s2))
    }

    /// Interns `c · Π bᵢ^eᵢ` whose factors are already merged and sorted. A constant times
    /// a single sum, `c·s¹`, is distributed (`2·(x + y) → 2·x + 2·y`), as [`Graph::linear`]
    /// does for `scale`, so that `mul(2, s)` and `scale(2, s)` are one node and no sum
    /// hides inside a term of another sum.
    fn monomial(&mut self, c: f64, fs: Vec<(Id, Rational)>) -> Id {
        if c == 0.0 {
            return self.num(0.0);
        }
        match fs.as_slice() {
            [] => self.num(c),
            [(b, e)] if c == 1.0 && *e == Rational::ONE => *b,
            [(b, e)] if *e == Rational::ONE && matches!(self.node(*b), Node::Add(..)) => {
                let b = *b;
                self.linear(0.0, &[(b, c)])
            }
            _ => self.intern(Node::Mul(F::new(c), fs.into_boxed_slice())),
        }
    }

    // ----- functions ----------------------------------------------------------------

    /// `sin(a)`; folds constants and uses `sin(−u) = −sin(u)`.
    pub fn sin(&mut self, a: Id) -> Id {
        if let Some(v) = self.as_const(a) {
            return self.num(v.sin());
        }
        if let Some(pos) = self.negated(a) {
            let s = self.intern(Node::Sin(pos));
            return self.neg(s);
        }
        self.intern(Node::Sin(a))
    }

    /// `cos(a)`; folds constants and uses `cos(−u) = cos(u)`.
    pub fn cos(&mut self, a: Id) -> Id {
        if let Some(v) = self.as_const(a) {
            return self.num(v.cos());
        }
        if let Some(pos) = self.negated(a) {
            return self.intern(Node::Cos(pos));
        }
        self.intern(Node::Cos(a))
    }

    /// If `a` has a negative leading coefficient, `−a`. The leading coefficient of a sum
    /// is that of its first term (the one printed first, and the one
    /// [`Graph::power_product`] factors out), whatever the constant: `sin(x − 1)` stays,
    /// `sin(1 − x)` becomes `−sin(x − 1)`.
    fn negated(&mut self, a: Id) -> Option<Id> {
        match self.node(a) {
            Node::Mul(m, _) if m.get() < 0.0 => Some(self.neg(a)),
            Node::Add(_, ts) if ts[0].1.get() < 0.0 => Some(self.neg(a)),
            _ => None,
        }
    }

    /// The first non-finite number (constant, coefficient or term weight) reachable from
    /// `roots`, as an error. The infallible constructors fold constants, so `1e200·1e200`
    /// or `x/1e-320` can produce infinities; fallible consumers (the parser, the code
    /// generator) refuse them with this check.
    pub fn check_finite(&self, roots: &[Id]) -> Result<()> {
        for id in self.reachable(roots) {
            let bad = match self.node(id) {
                Node::Const(c) | Node::Mul(c, _) => (!c.get().is_finite()).then(|| c.get()),
                Node::Add(c, ts) => core::iter::once(c)
                    .chain(ts.iter().map(|(_, k)| k))
                    .map(|k| k.get())
                    .find(|k| !k.is_finite()),
                _ => None,
            };
            if let Some(v) = bad {
                return Err(Error::NonFiniteConstant(v));
            }
        }
        Ok(())
    }

    /// Nodes reachable from `roots`, in ascending id order (children first).
    pub fn reachable(&self, roots: &[Id]) -> Vec<Id> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<Id> = roots.to_vec();
        let mut out = Vec::new();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            out.push(id);
            self.nodes[id.index()].for_each_child(|c| {
                if !seen[c.index()] {
                    stack.push(c)
                }
            });
        }
        out.sort_unstable();
        out
    }

    /// Whether `e` depends on the symbol `s`.
    pub fn depends_on(&self, e: Id, s: Symbol) -> bool {
        let target = self.sym(s);
        self.reachable(&[e]).binary_search(&target).is_ok()
    }

    /// The symbols that `roots` depend on, in symbol order.
    pub fn free_symbols(&self, roots: &[Id]) -> Vec<Symbol> {
        let mut s: Vec<Symbol> = self
            .reachable(roots)
            .into_iter()
            .filter_map(|id| self.as_symbol(id))
            .collect();
        s.sort_unstable();
        s
    }
}

/// Sorts factors by base and adds the exponents of equal bases, dropping zero exponents.
fn merge_powers(mut acc: Vec<(Id, Rational)>) -> Result<Vec<(Id, Rational)>> {
    acc.sort_by_key(|&(b, _)| b);
    let mut merged: Vec<(Id, Rational)> = Vec::with_capacity(acc.len());
    for (b, e) in acc {
        match merged.last_mut() {
            Some((last, sum)) if *last == b => {
                *sum = sum
                    .checked_add(e)
                    .ok_or(Error::Shape("exponent overflow".into()))?;
            }
            _ => merged.push((b, e)),
        }
    }
    merged.retain(|&(_, e)| e != Rational::ZERO);
    Ok(merged)
}

/// `c · v^e`. A negative integer power divides (`c / v^|e|`), so that a folded constant
/// quotient such as `5/6` is the correctly rounded one, the same `f64` as the literal
/// `5.0 / 6.0` (which the parser needs to read a printed exponent `x^(5/6)` back).
fn times_pow(c: f64, v: f64, e: Rational) -> Result<f64> {
    if e.is_integer() && e.num() < 0 {
        if v == 0.0 {
            return Err(Error::DivisionByZero);
        }
        if let Some(p) = e.num().checked_neg() {
            return Ok(c / const_pow(v, Rational::int(p))?);
        }
    }
    Ok(c * const_pow(v, e)?)
}

/// `v^e` for a constant `v`, checking division by zero and the real domain.
fn const_pow(v: f64, e: Rational) -> Result<f64> {
    if v == 0.0 && e.num() < 0 {
        return Err(Error::DivisionByZero);
    }
    if e.is_integer() {
        return Ok(match i32::try_from(e.num()) {
            Ok(n) => v.powi(n),
            Err(_) => v.powf(e.to_f64()),
        });
    }
    if v < 0.0 {
        let function = if e == Rational::HALF { "sqrt" } else { "pow" };
        return Err(Error::Domain {
            function,
            argument: v,
        });
    }
    if e == Rational::HALF {
        return Ok(v.sqrt());
    }
    Ok(v.powf(e.to_f64()))
}
