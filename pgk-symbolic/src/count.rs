//! Operation counts of a set of outputs, each shared node counted once.

use core::fmt;
use core::ops::Add;

use rustc_hash::FxHashSet;

use crate::{Graph, Id, Node, Rational};

/// Floating-point operations needed to compute some outputs.
///
/// The cost model is the one pgk-codegen's lowering follows: a sum of `n` operands is
/// `n − 1` additions (subtractions and negations count as additions); a coefficient other
/// than ±1 is one multiplication; a product puts positive powers in the numerator and
/// negative ones in a single denominator (one division); `xⁿ` for integer `n` is computed
/// as [`power_cost`] says; each distinct power of a base is computed once; `sin(a)` and `cos(a)` of the same `a` are one call.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCount {
    /// Additions, subtractions and negations.
    pub add: usize,
    /// Multiplications.
    pub mul: usize,
    /// Divisions.
    pub div: usize,
    /// Calls of `sqrt`, `sin_cos` (or `sin`, `cos`) and `powf`.
    pub call: usize,
}

impl OpCount {
    /// All operations together.
    pub fn total(&self) -> usize {
        self.add + self.mul + self.div + self.call
    }
}

impl Add for OpCount {
    type Output = OpCount;
    fn add(self, o: OpCount) -> OpCount {
        OpCount {
            add: self.add + o.add,
            mul: self.mul + o.mul,
            div: self.div + o.div,
            call: self.call + o.call,
        }
    }
}

impl fmt::Display for OpCount {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ops ({} add, {} mul, {} div, {} call)",
            self.total(),
            self.add,
            self.mul,
            self.div,
            self.call
        )
    }
}

/// Cost of computing `x^a` for a positive exponent `a ≠ 1` from `x` and from the smaller
/// powers it is built on, which are returned (each is computed once, and counted on its
/// own). Integer `n`: `x²` and `x³` directly, larger `n` as `(x^⌊n/2⌋)²` times `x` if `n`
/// is odd; `x^(1/2)` one `sqrt`; `x^(n/2)` as `x^((n−1)/2) · √x`; any other rational one
/// `powf`.
pub fn power_cost(a: Rational) -> (OpCount, Vec<Rational>) {
    let mut c = OpCount::default();
    let mut sub = Vec::new();
    if a.is_integer() {
        let n = a.num();
        match n {
            2 => c.mul = 1,
            3 => c.mul = 2,
            _ => {
                c.mul = 1 + usize::from(n % 2 == 1);
                sub.push(Rational::int(n / 2));
            }
        }
    } else if a == Rational::HALF {
        c.call = 1;
    } else if a.den() == 2 {
        c.mul = 1;
        let k = (a.num() - 1) / 2;
        if k > 1 {
            sub.push(Rational::int(k));
        }
        sub.push(Rational::HALF);
    } else {
        c.call = 1;
    }
    (c, sub)
}

impl Graph {
    /// Operations to compute all of `roots` together, sharing every common node.
    pub fn count_ops(&self, roots: &[Id]) -> OpCount {
        let mut c = OpCount::default();
        let mut powers: FxHashSet<(Id, Rational)> = FxHashSet::default();
        let mut trig: FxHashSet<Id> = FxHashSet::default();
        for id in self.reachable(roots) {
            match self.node(id) {
                Node::Const(_) | Node::Sym(_) => {}
                Node::Add(k0, ts) => {
                    let n = ts.len() + usize::from(k0.get() != 0.0);
                    c.add += n - 1;
                    c.mul += ts.iter().filter(|(_, k)| k.get().abs() != 1.0).count();
                    // A sum with no positive term and no positive constant leads with
                    // its first term; a coefficient of −1 there is a negation.
                    if k0.get() <= 0.0
                        && ts.iter().all(|(_, k)| k.get() < 0.0)
                        && ts[0].1.get() == -1.0
                    {
                        c.add += 1;
                    }
                }
                Node::Mul(k, fs) => {
                    let k = k.get();
                    let num = fs.iter().filter(|(_, e)| e.num() > 0).count()
                        + usize::from(k.abs() != 1.0);
                    let den = fs.iter().filter(|(_, e)| e.num() < 0).count();
                    c.mul += num.saturating_sub(1) + den.saturating_sub(1);
                    c.div += usize::from(den > 0);
                    if k == -1.0 && num > 0 {
                        c.add += 1;
                    }
                    for &(b, e) in fs.iter() {
                        let mut todo = vec![Rational::new(e.num().abs(), e.den()).unwrap_or(e)];
                        while let Some(a) = todo.pop() {
                            if a != Rational::ONE && powers.insert((b, a)) {
                                let (pc, sub) = power_cost(a);
                                c = c + pc;
                                todo.extend(sub);
                            }
                        }
                    }
                }
                Node::Sin(a) | Node::Cos(a) => {
                    if trig.insert(*a) {
                        c.call += 1;
                    }
                }
            }
        }
        c
    }
}
