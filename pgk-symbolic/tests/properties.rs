//! Property tests: random expressions, random points.
//!
//! Expressions come from [`Tree`], a tiny expression type of this file with its own plain
//! `f64` evaluator, built into a [`Graph`] through the canonicalising constructors. Every
//! generated expression is smooth and finite everywhere: divisions are by `1 + b²`, square
//! roots are of `2 + a²` or `3 − a²/(1 + a²)`, integer powers are `0..=3`, so no property needs to dodge a
//! singularity. Points are drawn from `[-2, 2]`.
//!
//! Numerical comparisons use one error model (see [`scale`]): evaluating an expression in
//! floating point is wrong by at most about `c·ε·S`, where `S` is a first-order bound of
//! the sensitivity of the expression to rounding (sums add their operands' scales, products
//! multiply them, and so on) and `c` grows slowly with the depth. All tolerances are in the
//! one table [`tol`].

use pgk_symbolic::{Env, Graph, Id, Node, Result, Symbol, TimeDerivative};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

/// All tolerances and steps, each with its reason.
mod tol {
    /// Rounding budget, relative to the error scale `S`: `|a − b| ≤ ROUND·S` for two
    /// evaluations of the same real function in different operation orders (the
    /// canonical form sorts and flattens sums, folds constants, merges powers; the plain
    /// tree does none of that). First-order error analysis bounds each evaluation by
    /// about `n·ε/2·S`, `n` the number of roundings on a path: at most 4 levels of tree
    /// operations of up to 3 roundings each, so `n ≤ 12` and `|a − b| ≤ ~24ε·S` with the
    /// factor 2 of the product rule. `64ε` is above that worst case; the largest ratio
    /// seen in 2·10⁴ cases of each property was `2.2ε`. A wrong rewrite is off by
    /// `O(|value|)`, many orders of magnitude more.
    pub const ROUND: f64 = 64.0 * f64::EPSILON;

    /// Central-difference step, relative to `max(1, |x|)`. A power of two, so `x ± h` is
    /// exact for the moderate `x` used here. With Richardson extrapolation (steps `h`,
    /// `h/2`, `h/4`) the truncation error is `O(h⁴·f⁽⁵⁾) ≈ 1e-12·f⁽⁵⁾`, and rounding is
    /// amplified by only `~1/h ≈ 1e3`, so both stay far below the tolerance a wrong
    /// derivative would exceed.
    pub const FD_STEP: f64 = 1.0 / 1024.0;

    /// Rounding amplification of the extrapolated difference `R = (4·D(h/4) − D(h/2))/3`:
    /// each evaluation is off by at most `ROUND·S`, `D(h/4)` by `ROUND·S/(h/4)` and
    /// `D(h/2)` by `ROUND·S/(h/2)`, so `R` by `(16 + 2)/3 = 6` times `ROUND·S/h`.
    pub const FD_NOISE: f64 = 6.0;

    /// A finite-difference estimate is trusted only if its own truncation-error estimate
    /// (the change between two successive extrapolations) is below this fraction of the
    /// derivative. Otherwise the function is too wiggly at that point for the step (say
    /// `sin(x²⁷)` at `x = 2`) and the case is rejected rather than tested loosely. Such
    /// rejections are rare (about one in 10⁴ derivatives), and proptest fails a test that
    /// rejects too many. Where the estimate is trusted, it is also part of the allowed
    /// error: it bounds the error of the finer extrapolation about 15 times over (the
    /// largest `|symbolic − extrapolated| / estimate` seen was `1/15`, as theory says).
    pub const FD_RESOLVED: f64 = 1e-4;
}

// ----- random expressions --------------------------------------------------------------

/// A plain expression tree, evaluated by recursion in `f64` with no rewriting at all.
#[derive(Clone, Debug)]
enum Tree {
    Var(usize),
    Num(f64),
    Add(Box<Tree>, Box<Tree>),
    Sub(Box<Tree>, Box<Tree>),
    Mul(Box<Tree>, Box<Tree>),
    Neg(Box<Tree>),
    /// `a / (1 + b²)`.
    DivSafe(Box<Tree>, Box<Tree>),
    /// `a^n`, `0 ≤ n ≤ 3`.
    Powi(Box<Tree>, i32),
    /// `√(2 + a²)`.
    SqrtSafe(Box<Tree>),
    /// `√(3 − a²/(1 + a²))`: the root of a sum with a negative term, whose sign must not
    /// be pulled out of the root.
    SqrtDiff(Box<Tree>),
    Sin(Box<Tree>),
    Cos(Box<Tree>),
}

/// Error scale of `b^e` from the value `b` and error scale `s` of the base: the value plus
/// the first-order propagation `|e|·|b|^(e−1)·s` of the base's error.
fn power_scale(b: f64, s: f64, e: f64) -> f64 {
    let b = b.abs();
    if b == 0.0 {
        // A zero base: `b¹` passes its error on, higher powers make it second order, and
        // a root or a negative power is infinitely sensitive.
        return if e == 1.0 {
            s
        } else if e > 1.0 {
            0.0
        } else {
            f64::INFINITY
        };
    }
    b.powf(e) + e.abs() * b.powf(e - 1.0) * s
}

impl Tree {
    /// Value and error scale at `x`.
    fn eval(&self, x: &[f64]) -> (f64, f64) {
        match self {
            Tree::Var(i) => (x[*i], x[*i].abs()),
            Tree::Num(c) => (*c, c.abs()),
            Tree::Add(a, b) => {
                let ((va, sa), (vb, sb)) = (a.eval(x), b.eval(x));
                (va + vb, sa + sb)
            }
            Tree::Sub(a, b) => {
                let ((va, sa), (vb, sb)) = (a.eval(x), b.eval(x));
                (va - vb, sa + sb)
            }
            Tree::Mul(a, b) => {
                let ((va, sa), (vb, sb)) = (a.eval(x), b.eval(x));
                (va * vb, sa * sb)
            }
            Tree::Neg(a) => {
                let (v, s) = a.eval(x);
                (-v, s)
            }
            Tree::DivSafe(a, b) => {
                let ((va, sa), (vb, sb)) = (a.eval(x), b.eval(x));
                let den = 1.0 + vb * vb;
                let s_den = 1.0 + power_scale(vb, sb, 2.0);
                (va / den, sa * power_scale(den, s_den, -1.0))
            }
            Tree::Powi(a, n) => {
                let (v, s) = a.eval(x);
                if *n == 0 {
                    (1.0, 1.0)
                } else {
                    (v.powi(*n), power_scale(v, s, f64::from(*n)))
                }
            }
            Tree::SqrtSafe(a) => {
                let (v, s) = a.eval(x);
                let inner = 2.0 + v * v;
                (
                    inner.sqrt(),
                    power_scale(inner, 2.0 + power_scale(v, s, 2.0), 0.5),
                )
            }
            Tree::SqrtDiff(a) => {
                let (v, s) = a.eval(x);
                let den = 1.0 + v * v;
                let s_sq = power_scale(v, s, 2.0);
                let s_q = s_sq * power_scale(den, 1.0 + s_sq, -1.0);
                let inner = 3.0 - v * v / den;
                (inner.sqrt(), power_scale(inner, 3.0 + s_q, 0.5))
            }
            Tree::Sin(a) => {
                let (v, s) = a.eval(x);
                (v.sin(), 1.0 + s)
            }
            Tree::Cos(a) => {
                let (v, s) = a.eval(x);
                (v.cos(), 1.0 + s)
            }
        }
    }

    /// Builds the tree in `g`, with `vars[i]` for `Var(i)`. With `commute`, every
    /// commutative operation gets its operands the other way round and `a − b` is built as
    /// `(−b) + a`: a different construction order of the same structure.
    fn build(&self, g: &mut Graph, vars: &[Id], commute: bool) -> Result<Id> {
        let pair = |g: &mut Graph, a: &Tree, b: &Tree| -> Result<(Id, Id)> {
            let a = a.build(g, vars, commute)?;
            let b = b.build(g, vars, commute)?;
            Ok(if commute { (b, a) } else { (a, b) })
        };
        Ok(match self {
            Tree::Var(i) => vars[*i],
            Tree::Num(c) => g.constant(*c)?,
            Tree::Add(a, b) => {
                let (a, b) = pair(g, a, b)?;
                g.add(a, b)
            }
            Tree::Sub(a, b) => {
                let (a, b) = (a.build(g, vars, commute)?, b.build(g, vars, commute)?);
                if commute {
                    let nb = g.neg(b);
                    g.add(nb, a)
                } else {
                    g.sub(a, b)
                }
            }
            Tree::Mul(a, b) => {
                let (a, b) = pair(g, a, b)?;
                g.mul(a, b)
            }
            Tree::Neg(a) => {
                let a = a.build(g, vars, commute)?;
                g.neg(a)
            }
            Tree::DivSafe(a, b) => {
                let a = a.build(g, vars, commute)?;
                let b = b.build(g, vars, commute)?;
                let (one, b2) = (g.int(1), g.powi(b, 2)?);
                let den = if commute {
                    g.add(b2, one)
                } else {
                    g.add(one, b2)
                };
                g.div(a, den)?
            }
            Tree::Powi(a, n) => {
                let a = a.build(g, vars, commute)?;
                g.powi(a, i64::from(*n))?
            }
            Tree::SqrtSafe(a) => {
                let a = a.build(g, vars, commute)?;
                let (two, a2) = (g.int(2), g.mul(a, a));
                let inner = if commute {
                    g.add(a2, two)
                } else {
                    g.add(two, a2)
                };
                g.sqrt(inner)?
            }
            Tree::SqrtDiff(a) => {
                let a = a.build(g, vars, commute)?;
                let (one, three, a2) = (g.int(1), g.int(3), g.powi(a, 2)?);
                let den = if commute {
                    g.add(a2, one)
                } else {
                    g.add(one, a2)
                };
                let q = g.div(a2, den)?;
                let inner = if commute {
                    let nq = g.neg(q);
                    g.add(nq, three)
                } else {
                    g.sub(three, q)
                };
                g.sqrt(inner)?
            }
            Tree::Sin(a) => {
                let a = a.build(g, vars, commute)?;
                g.sin(a)
            }
            Tree::Cos(a) => {
                let a = a.build(g, vars, commute)?;
                g.cos(a)
            }
        })
    }

    /// The tree with `Var(i)` replaced by `map[i]` where given (simultaneously).
    fn substitute(&self, map: &[Option<Tree>]) -> Tree {
        let s = |t: &Tree| Box::new(t.substitute(map));
        match self {
            Tree::Var(i) => map.get(*i).cloned().flatten().unwrap_or(Tree::Var(*i)),
            Tree::Num(c) => Tree::Num(*c),
            Tree::Add(a, b) => Tree::Add(s(a), s(b)),
            Tree::Sub(a, b) => Tree::Sub(s(a), s(b)),
            Tree::Mul(a, b) => Tree::Mul(s(a), s(b)),
            Tree::Neg(a) => Tree::Neg(s(a)),
            Tree::DivSafe(a, b) => Tree::DivSafe(s(a), s(b)),
            Tree::Powi(a, n) => Tree::Powi(s(a), *n),
            Tree::SqrtSafe(a) => Tree::SqrtSafe(s(a)),
            Tree::SqrtDiff(a) => Tree::SqrtDiff(s(a)),
            Tree::Sin(a) => Tree::Sin(s(a)),
            Tree::Cos(a) => Tree::Cos(s(a)),
        }
    }
}

/// Exact small constants, so that constant folding in different orders stays exact.
const CONSTANTS: &[f64] = &[-3.0, -2.0, -1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 3.0];

/// Random trees over `nvars` variables: at most 4 levels of operations.
fn tree(nvars: usize) -> impl Strategy<Value = Tree> {
    let leaf = prop_oneof![
        3 => (0..nvars).prop_map(Tree::Var),
        1 => prop::sample::select(CONSTANTS).prop_map(Tree::Num),
    ];
    leaf.prop_recursive(4, 24, 2, |t| {
        let b = t.prop_map(Box::new);
        prop_oneof![
            3 => (b.clone(), b.clone()).prop_map(|(a, b)| Tree::Add(a, b)),
            2 => (b.clone(), b.clone()).prop_map(|(a, b)| Tree::Sub(a, b)),
            3 => (b.clone(), b.clone()).prop_map(|(a, b)| Tree::Mul(a, b)),
            1 => b.clone().prop_map(Tree::Neg),
            2 => (b.clone(), b.clone()).prop_map(|(a, b)| Tree::DivSafe(a, b)),
            2 => (b.clone(), 0..=3_i32).prop_map(|(a, n)| Tree::Powi(a, n)),
            1 => b.clone().prop_map(Tree::SqrtSafe),
            1 => b.clone().prop_map(Tree::SqrtDiff),
            1 => b.clone().prop_map(Tree::Sin),
            1 => b.prop_map(Tree::Cos),
        ]
    })
}

/// A random point with `N` coordinates in `[-2, 2]`.
fn point<const N: usize>() -> impl Strategy<Value = [f64; N]> {
    prop::array::uniform(-2.0..=2.0_f64)
}

// ----- shared test code --------------------------------------------------------------

const NAMES: [&str; 4] = ["x", "y", "z", "w"];

/// A graph with the symbols `names`, declared in order.
fn setup(names: &[&str]) -> (Graph, Vec<Symbol>, Vec<Id>) {
    let mut g = Graph::new();
    let syms: Vec<Symbol> = names.iter().map(|n| g.symbol(n)).collect();
    let vars = syms.iter().map(|&s| g.sym(s)).collect();
    (g, syms, vars)
}

fn env(syms: &[Symbol], x: &[f64]) -> Env {
    let mut env = Env::new();
    env.set_all(syms, x);
    env
}

/// Value and error scale of a graph expression at `env`, with the same rules as
/// [`Tree::eval`] (sums add scales, products multiply power scales, `sin`/`cos` add 1).
fn scale(g: &Graph, e: Id, env: &Env) -> Result<(f64, f64)> {
    let order = g.reachable(&[e]);
    let values = g.eval(&order, env)?;
    let mut s = vec![0.0_f64; order.last().map_or(0, |l| l.index() + 1)];
    let mut v = vec![0.0_f64; s.len()];
    for (&id, &value) in order.iter().zip(&values) {
        v[id.index()] = value;
        s[id.index()] = match g.node(id) {
            Node::Const(_) | Node::Sym(_) => value.abs(),
            Node::Add(c, ts) => ts.iter().fold(c.get().abs(), |acc, &(t, k)| {
                acc + k.get().abs() * s[t.index()]
            }),
            Node::Mul(c, fs) => fs.iter().fold(c.get().abs(), |acc, &(b, e)| {
                acc * power_scale(v[b.index()], s[b.index()], e.to_f64())
            }),
            Node::Sin(a) | Node::Cos(a) => 1.0 + s[a.index()],
        };
    }
    Ok((v[e.index()], s[e.index()]))
}

fn close(a: f64, b: f64, s: f64) -> bool {
    (a - b).abs() <= tol::ROUND * s
}

/// A derivative by central differences with Richardson extrapolation, with its error
/// budget.
struct Fd {
    value: f64,
    /// Estimated truncation error: the change between two extrapolations (about 15 times
    /// the error of the finer one, so a conservative bound).
    trunc: f64,
    /// Bound of the rounding error.
    noise: f64,
}

/// `d f/dx` at `x`; `f` returns a value and its error scale.
fn central_difference(mut f: impl FnMut(f64) -> Result<(f64, f64)>, x: f64) -> Result<Fd> {
    let h = tol::FD_STEP * x.abs().max(1.0);
    let mut max_scale = 0.0_f64;
    let mut d = |h: f64| -> Result<f64> {
        let (fp, sp) = f(x + h)?;
        let (fm, sm) = f(x - h)?;
        max_scale = max_scale.max(sp).max(sm);
        Ok((fp - fm) / (2.0 * h))
    };
    let (d1, d2, d4) = (d(h)?, d(h / 2.0)?, d(h / 4.0)?);
    let (r1, r2) = ((4.0 * d2 - d1) / 3.0, (4.0 * d4 - d2) / 3.0);
    Ok(Fd {
        value: r2,
        trunc: (r1 - r2).abs(),
        noise: tol::FD_NOISE * tol::ROUND * max_scale / h,
    })
}

/// Checks a symbolic derivative (value and error scale) against finite differences, or
/// rejects the case if the differences cannot resolve it.
fn check_fd(what: &str, sym: (f64, f64), fd: &Fd) -> std::result::Result<(), TestCaseError> {
    if fd.trunc > tol::FD_RESOLVED * (fd.value.abs() + fd.noise) {
        return Err(TestCaseError::reject(
            "finite differences do not resolve the derivative",
        ));
    }
    let allowed = fd.trunc + fd.noise + tol::ROUND * sym.1;
    prop_assert!(
        (sym.0 - fd.value).abs() <= allowed,
        "{what}: symbolic {} vs finite differences {} (allowed {allowed:e})",
        sym.0,
        fd.value
    );
    Ok(())
}

/// A plain `f64` with its error scale, for reference computations: sums add scales,
/// products multiply them, `sin` and `cos` add one (as in [`Tree::eval`]).
#[derive(Clone, Copy, Debug)]
struct V {
    v: f64,
    s: f64,
}

impl V {
    const fn new(v: f64, s: f64) -> V {
        V { v, s }
    }
    fn add(self, o: V) -> V {
        V::new(self.v + o.v, self.s + o.s)
    }
    fn sub(self, o: V) -> V {
        V::new(self.v - o.v, self.s + o.s)
    }
    fn mul(self, o: V) -> V {
        V::new(self.v * o.v, self.s * o.s)
    }
    fn neg(self) -> V {
        V::new(-self.v, self.s)
    }
    fn sin(self) -> V {
        V::new(self.v.sin(), 1.0 + self.s)
    }
    fn cos(self) -> V {
        V::new(self.v.cos(), 1.0 + self.s)
    }
    fn dot(a: &[V; 3], b: &[V; 3]) -> V {
        a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2]))
    }
    fn cross(a: &[V; 3], b: &[V; 3]) -> [V; 3] {
        [0, 1, 2].map(|i| {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            a[j].mul(b[k]).sub(a[k].mul(b[j]))
        })
    }
}

// ----- properties ----------------------------------------------------------------------

proptest! {
    #![proptest_config(ProptestConfig {
        // Rejections (finite differences that cannot resolve a derivative, see
        // `tol::FD_RESOLVED`) are about one in 10⁴; this bound only stops a runaway.
        max_global_rejects: 4096,
        ..ProptestConfig::default()
    })]

    /// (b) Canonicalisation preserves the value: the graph and the plain tree agree.
    #[test]
    fn canonical_form_preserves_value(t in tree(4), x in point::<4>()) {
        let (mut g, syms, vars) = setup(&NAMES);
        let e = t.build(&mut g, &vars, false)?;
        let got = g.eval1(e, &env(&syms, &x))?;
        let (want, s) = t.eval(&x);
        prop_assert!(close(got, want, s), "graph {got} vs tree {want} (scale {s}) for {}", g.to_string(e));
    }

    /// (c) Hash-consing: the same tree built twice, or with every commutative operation
    /// reversed, is the same node; and the same construction gives the same arena.
    #[test]
    fn hash_consing(t in tree(4)) {
        let (mut g, _, vars) = setup(&NAMES);
        let e = t.build(&mut g, &vars, false)?;
        let n = g.len();
        prop_assert_eq!(t.build(&mut g, &vars, false)?, e);
        prop_assert_eq!(g.len(), n, "building again made new nodes");
        let c = t.build(&mut g, &vars, true)?;
        prop_assert_eq!(c, e, "commuted: {} vs {}", g.to_string(c), g.to_string(e));
        let (mut h, _, hv) = setup(&NAMES);
        prop_assert_eq!(t.build(&mut h, &hv, false)?, e);
        prop_assert_eq!(h.nodes(), &g.nodes()[..h.len()]);
    }

    /// (a) `diff` agrees with central finite differences, for every variable.
    #[test]
    fn diff_matches_finite_differences(t in tree(4), x in point::<4>()) {
        let (mut g, syms, vars) = setup(&NAMES);
        let f = t.build(&mut g, &vars, false)?;
        for (i, &s) in syms.iter().enumerate() {
            let d = g.diff(f, s)?;
            let sym = scale(&g, d, &env(&syms, &x))?;
            let fd = central_difference(|xi| {
                let mut y = x;
                y[i] = xi;
                scale(&g, f, &env(&syms, &y))
            }, x[i])?;
            check_fd(&format!("d/d{} of {}", NAMES[i], g.to_string(f)), sym, &fd)?;
        }
    }

    /// (d) `TimeDerivative` agrees with finite differences along a smooth path with
    /// constant accelerations: `q(t) = q₀ + v·t + a·t²/2`, `q̇(t) = v + a·t`, `q̈ = a`, a
    /// symbol `s` with the declared rate `ds/dt = q₂` (so `s(t) = s₀ + ∫q₂`), and a
    /// parameter `p` constant in time.
    #[test]
    fn time_derivative_along_a_path(
        t in tree(6),
        q0 in point::<2>(),
        v in point::<2>(),
        a in point::<2>(),
        s0 in -2.0..=2.0_f64,
        p in -2.0..=2.0_f64,
        t0 in -0.5..=0.5_f64,
    ) {
        // The tree's variables are q1, q2, u1, u2, s, p; the accelerations a1, a2 appear
        // only in the derivative.
        let names = ["q1", "q2", "u1", "u2", "s", "p", "a1", "a2"];
        let (mut g, syms, vars) = setup(&names);
        let f = t.build(&mut g, &vars[..6], false)?;
        let mut dt = TimeDerivative::new(&g, &syms[0..2], &syms[2..4], &syms[6..8]);
        dt.rate(syms[4], vars[1]);
        let df = dt.apply(&mut g, f)?;
        let state = |t: f64| -> [f64; 8] {
            let q = |i: usize| q0[i] + v[i] * t + a[i] * t * t / 2.0;
            let u = |i: usize| v[i] + a[i] * t;
            let s = s0 + q0[1] * t + v[1] * t * t / 2.0 + a[1] * t * t * t / 6.0;
            [q(0), q(1), u(0), u(1), s, p, a[0], a[1]]
        };
        let sym = scale(&g, df, &env(&syms, &state(t0)))?;
        let fd = central_difference(|t| scale(&g, f, &env(&syms, &state(t))), t0)?;
        check_fd(&format!("d/dt of {}", g.to_string(f)), sym, &fd)?;
    }

    /// (e) Substituting expressions for symbols, then evaluating, equals evaluating with
    /// the substituted values (the substitution is simultaneous: `x ↦ g₁`, `y ↦ g₂`, and
    /// `g₁`, `g₂` may use `x` and `y`).
    #[test]
    fn substitute_then_eval(
        t in tree(4),
        g1 in tree(4),
        g2 in tree(4),
        x in point::<4>(),
    ) {
        let (mut g, syms, vars) = setup(&NAMES);
        let f = t.build(&mut g, &vars, false)?;
        let (e1, e2) = (g1.build(&mut g, &vars, false)?, g2.build(&mut g, &vars, false)?);
        let sub = g.substitute(&[f], &[(syms[0], e1), (syms[1], e2)])?[0];
        let got = g.eval1(sub, &env(&syms, &x))?;
        let at = env(&syms, &x);
        let [v1, v2] = [g.eval1(e1, &at)?, g.eval1(e2, &at)?];
        let want = g.eval1(f, &env(&syms, &[v1, v2, x[2], x[3]]))?;
        let (_, s) = t.substitute(&[Some(g1.clone()), Some(g2.clone())]).eval(&x);
        prop_assert!(close(got, want, s), "{got} vs {want} (scale {s}) for {}", g.to_string(sub));
        // Substituting nothing, or a symbol for itself, changes nothing.
        prop_assert_eq!(g.substitute(&[f], &[])?[0], f);
        prop_assert_eq!(g.substitute(&[f], &[(syms[2], vars[2])])?[0], f);
    }

    /// (f) Printing then parsing gives the same node in the same graph, and the same value
    /// in a fresh graph.
    #[test]
    fn print_parse_round_trip(t in tree(4), x in point::<4>()) {
        let (mut g, _, vars) = setup(&NAMES);
        let e = t.build(&mut g, &vars, false)?;
        let text = g.to_string(e);
        prop_assert_eq!(g.parse(&text)?, e, "{}", text);
        let (mut h, hsyms, _) = setup(&NAMES);
        let back = h.parse(&text)?;
        let (want, s) = t.eval(&x);
        let got = h.eval1(back, &env(&hsyms, &x))?;
        prop_assert!(close(got, want, s), "{got} vs {want} (scale {s}) for {text}");
    }

    /// (g) The Hessian is symmetric and matches finite differences of the gradient (so
    /// both mixed partials are checked, against two different difference quotients).
    #[test]
    fn hessian_matches_gradient_differences(t in tree(4), x in point::<4>()) {
        let (mut g, syms, vars) = setup(&NAMES);
        let f = t.build(&mut g, &vars, false)?;
        let grad = g.gradient(f, &syms)?;
        let h = g.hessian(f, &syms)?;
        for i in 0..4 {
            for j in 0..4 {
                prop_assert_eq!(h[i][j], h[j][i]);
                let sym = scale(&g, h[i][j], &env(&syms, &x))?;
                let fd = central_difference(|xj| {
                    let mut y = x;
                    y[j] = xj;
                    scale(&g, grad[i], &env(&syms, &y))
                }, x[j])?;
                check_fd(&format!("H[{i}][{j}] of {}", g.to_string(f)), sym, &fd)?;
            }
        }
        prop_assert_eq!(g.jacobian(&[f], &syms)?, vec![grad]);
    }

    /// The vector functions agree with plain `f64` linear algebra on the evaluated operands
    /// (with the reference's error scale computed alongside, see [`V`]); `a·(a×b) = 0`;
    /// and `R·Rᵀ` is exactly the identity for a symbolic angle (the Pythagorean rule).
    #[test]
    fn linalg_helpers(
        a in prop::array::uniform3(tree(4)),
        b in prop::array::uniform3(tree(4)),
        theta in tree(4),
        x in point::<4>(),
    ) {
        let (mut g, syms, vars) = setup(&NAMES);
        let at = env(&syms, &x);
        let build3 = |g: &mut Graph, t: &[Tree; 3]| -> Result<[Id; 3]> {
            Ok([t[0].build(g, &vars, false)?, t[1].build(g, &vars, false)?, t[2].build(g, &vars, false)?])
        };
        let (ga, gb) = (build3(&mut g, &a)?, build3(&mut g, &b)?);
        let th = theta.build(&mut g, &vars, false)?;
        let value = |g: &Graph, e: Id| -> Result<V> { scale(g, e, &at).map(|(v, s)| V { v, s }) };
        let value3 = |g: &Graph, e: [Id; 3]| -> Result<[V; 3]> {
            Ok([value(g, e[0])?, value(g, e[1])?, value(g, e[2])?])
        };
        let (va, vb) = (value3(&g, ga)?, value3(&g, gb)?);
        let vt = value(&g, th)?;
        let agree = |g: &Graph, e: Id, want: V, what: &str| -> std::result::Result<(), TestCaseError> {
            let got = value(g, e)?;
            prop_assert!(
                (got.v - want.v).abs() <= tol::ROUND * (got.s + want.s),
                "{what}: {} vs {} (scales {}, {})", got.v, want.v, got.s, want.s
            );
            Ok(())
        };

        let gc = g.cross(ga, gb);
        let vc = V::cross(&va, &vb);
        for i in 0..3 {
            agree(&g, gc[i], vc[i], "cross")?;
        }
        let d = g.dot(ga, gb);
        agree(&g, d, V::dot(&va, &vb), "dot")?;
        let orth = g.dot(ga, gc);
        agree(&g, orth, V { v: 0.0, s: V::dot(&va, &vc).s }, "a·(a×b)")?;

        let (c, s) = (vt.cos(), vt.sin());
        let (zero, one, ns) = (V::new(0.0, 0.0), V::new(1.0, 1.0), s.neg());
        let rotations = [
            (g.rot_x(th), [[one, zero, zero], [zero, c, ns], [zero, s, c]]),
            (g.rot_y(th), [[c, zero, s], [zero, one, zero], [ns, zero, c]]),
            (g.rot_z(th), [[c, ns, zero], [s, c, zero], [zero, zero, one]]),
        ];
        for (r, vr) in &rotations {
            let ra = g.mat_vec(r, ga);
            for i in 0..3 {
                agree(&g, ra[i], V::dot(&vr[i], &va), "R·a")?;
            }
            let rt = g.transpose(r);
            for i in 0..3 {
                for j in 0..3 {
                    prop_assert_eq!(rt[i][j], r[j][i]);
                }
            }
            let rrt = g.mat_mul(r, &rt);
            let symbolic = g.as_const(th).is_none();
            for (i, row) in rrt.iter().enumerate() {
                for (j, &m) in row.iter().enumerate() {
                    let want = if i == j { one } else { zero };
                    if symbolic {
                        let want = g.constant(want.v)?;
                        prop_assert_eq!(m, want, "R·Rᵀ[{}][{}] = {}", i, j, g.to_string(m));
                    } else {
                        agree(&g, m, want, "R·Rᵀ")?;
                    }
                }
            }
        }
        let (r1, r2) = (&rotations[0].0, &rotations[2].0);
        let m = g.mat_mul(r1, r2);
        let (v1, v2) = (&rotations[0].1, &rotations[2].1);
        for i in 0..3 {
            for j in 0..3 {
                let want = V::dot(&v1[i], &[v2[0][j], v2[1][j], v2[2][j]]);
                agree(&g, m[i][j], want, "Rx·Rz")?;
            }
        }
    }
}
