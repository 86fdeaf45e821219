//! Canonical forms, data-driven: every case is one line `input => printed canonical form`.
//!
//! Each case is parsed into a fresh graph in which the symbols `x`, `y`, `z`, `w`, `q_1`
//! are declared first, in that order. Sums and products are ordered by node id, so with
//! the symbols declared up front the printed order is deterministic: `x < y < z < w`, and
//! compound nodes come after the symbols (in the order the parser first builds them).
//!
//! Beyond the printed form, [`check`] also asserts that printing is an inverse of
//! parsing on canonical forms: `parse(display(e))` is the very same node.

use pgk_symbolic::{Graph, Id, Result, TimeDerivative};

/// The symbols every case may use, declared in this order.
const SYMBOLS: [&str; 5] = ["x", "y", "z", "w", "q_1"];

fn graph() -> Graph {
    let mut g = Graph::new();
    for s in SYMBOLS {
        g.symbol(s);
    }
    g
}

/// Parses `input`, checks the printed canonical form against `expected`, and checks that
/// printing then parsing gives back the same node. Returns a description of the first
/// problem, if any.
fn check(input: &str, expected: &str) -> std::result::Result<(), String> {
    let mut g = graph();
    let e = g
        .parse(input)
        .map_err(|err| format!("{input:?}: parse error {err}"))?;
    let printed = g.to_string(e);
    if printed != expected {
        return Err(format!(
            "{input:?}: printed {printed:?}, expected {expected:?}"
        ));
    }
    let back = g
        .parse(&printed)
        .map_err(|err| format!("{input:?}: reparse error {err}"))?;
    if back != e {
        return Err(format!(
            "{input:?}: parse(display(e)) is a different node: {:?} printed {:?}",
            g.node(back),
            g.to_string(back)
        ));
    }
    Ok(())
}

/// Runs a table and reports every failing case at once.
fn check_table(table: &[(&str, &str)]) {
    let failures: Vec<String> = table
        .iter()
        .filter_map(|&(input, expected)| check(input, expected).err())
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        table.len(),
        { failures.join("\n") }
    );
}

const SUMS: &[(&str, &str)] = &[
    ("x + 0", "x"),
    ("0 + x", "x"),
    ("x + x", "2*x"),
    ("x - x", "0"),
    ("x + y", "x + y"),
    ("y + x", "x + y"),
    ("x + y - x", "y"),
    ("x + 2*x", "3*x"),
    ("x - 2*x", "-x"),
    ("-(-x)", "x"),
    ("2 + 3", "5"),
    ("x + 1 + 2", "x + 3"),
    ("1 - x", "-x + 1"),
    ("-x - 1", "-x - 1"),
    ("(x + y) + (z + w)", "x + y + z + w"),
    ("x + (y + (z + w))", "x + y + z + w"),
    ("w + z + y + x", "x + y + z + w"),
    ("x - (y - z)", "x - y + z"),
    ("x*y - y*x", "0"),
    ("2*x + 3*y + 1 - 1", "2*x + 3*y"),
    ("x/2 + x/2", "x"),
    ("0.5*x + 0.25*x", "0.75*x"),
    ("-(x + y)", "-x - y"),
    // A constant factor of a sum is distributed, however it is written, so that
    // `2*(x + y)` and `2*x + 2*y` are one node.
    ("2*(x + y)", "2*x + 2*y"),
    ("(x + y)*2", "2*x + 2*y"),
    ("(x + y)*(-1)", "-x - y"),
    ("(x + y)/2", "0.5*x + 0.5*y"),
    ("2*(x + y) - 2*x", "2*y"),
    ("3*(x - 1) + 3", "3*x"),
    ("x + y*z", "x + y*z"),
    ("3*x*y + x*y", "4*x*y"),
    ("x*y + 2", "x*y + 2"),
    ("2*x/y + x/y", "3*x/y"),
    ("1/x + 1/x", "2/x"),
    ("x - 2/y", "x - 2/y"),
    ("x + 0.5/y", "x + 0.5/y"),
    ("x - sqrt(y)", "x - sqrt(y)"),
    ("-x^2 + 1", "-x^2 + 1"),
    ("-x*y - z", "-z - x*y"),
];

const PRODUCTS: &[(&str, &str)] = &[
    ("0*x", "0"),
    ("x*0", "0"),
    ("0/x", "0"),
    ("1*x", "x"),
    ("2*3", "6"),
    ("2*x*3", "6*x"),
    ("x*y", "x*y"),
    ("y*x", "x*y"),
    ("x*x", "x^2"),
    ("x*x*x", "x^3"),
    ("x*(y*z)", "x*y*z"),
    ("(x*y)*(z*w)", "x*y*z*w"),
    ("w*z*y*x", "x*y*z*w"),
    ("-x*-y", "x*y"),
    ("x*(-1)", "-x"),
    ("-2*x*y", "-2*x*y"),
    ("x/x", "1"),
    ("x*y/x", "y"),
    ("x/y", "x/y"),
    ("1/x", "1/x"),
    ("2/x", "2/x"),
    ("-1/x", "-1/x"),
    ("-2/x", "-2/x"),
    ("x/y/z", "x/(y*z)"),
    ("x/(y/z)", "x*z/y"),
    ("1/(1/x)", "x"),
    ("x*(x + y)", "x*(x + y)"),
    ("(x + y)*(x + y)", "(x + y)^2"),
    ("(x + y)*(y + x)", "(x + y)^2"),
    ("(x + y)/(x + y)", "1"),
    ("(x + 1)*(x - 1)", "(x + 1)*(x - 1)"),
    ("x/(y + 1)", "x/(y + 1)"),
    ("2*x/(y*(z + 1))", "2*x/(y*(z + 1))"),
    ("sin(x)*cos(x)", "sin(x)*cos(x)"),
    ("x^2*y^3/(x*y)", "x*y^2"),
    ("1/(2*x)", "0.5/x"),
    ("x*y/(2*z)", "0.5*x*y/z"),
    ("(x + y)/(3*x + 3*y)", "0.3333333333333333"),
    // A leading `-` negates the whole printed product, so these read back as themselves
    // (found by the print/parse property: `(-A)*B` distributes the sign into the sum A).
    (
        "-(3*x + x/(x^2 + 1))*(x - y)",
        "-(3*x + x/(x^2 + 1))*(x - y)",
    ),
    ("-(x + y)*z", "-z*(x + y)"),
    ("2*(x + y)*z", "2*z*(x + y)"),
    ("x*-(y + 1)", "-x*(y + 1)"),
];

const POWERS: &[(&str, &str)] = &[
    ("x^0", "1"),
    ("x^1", "x"),
    ("0^2", "0"),
    ("2^10", "1024"),
    ("x^2*x^3", "x^5"),
    ("x^2/x^2", "1"),
    ("x^3/x", "x^2"),
    ("x/x^3", "1/x^2"),
    ("x^-2", "1/x^2"),
    ("x^2^3", "x^8"),
    ("(x*y)^2", "x^2*y^2"),
    ("(2*x)^2", "4*x^2"),
    ("(-x)^2", "x^2"),
    ("(-x)^3", "-x^3"),
    ("(x/y)^2", "x^2/y^2"),
    ("(x^2)^3", "x^6"),
    ("(x^3)^-1", "1/x^3"),
    ("-x^2", "-x^2"),
    // No expansion of powers of sums.
    ("(x + y)^2", "(x + y)^2"),
    ("(x + y)^2/(x + y)", "x + y"),
    ("(x + 1)^(3/2)", "(x + 1)^(3/2)"),
    // Rational exponents: like factors are collected exactly.
    ("x^(1/2)", "sqrt(x)"),
    ("sqrt(x)^2", "x"),
    ("sqrt(x)*sqrt(x)", "x"),
    ("sqrt(x)^3", "x^(3/2)"),
    ("x*sqrt(x)", "x^(3/2)"),
    ("x/sqrt(x)", "sqrt(x)"),
    ("1/sqrt(x)", "1/sqrt(x)"),
    ("x^(1/2)*x^(1/3)", "x^(5/6)"),
    ("x^(2/3)*x^(1/3)", "x"),
    ("x^(3/2)/y", "x^(3/2)/y"),
    // Printed exponents read back exactly: `5/6` folds to the correctly rounded quotient.
    ("x^(5/6)", "x^(5/6)"),
    ("x^(3/7)*x^(1/7)", "x^(4/7)"),
    ("sqrt(x)*sqrt(x)*y", "x*y"),
    ("sqrt(x*y)^2", "x*y"),
    ("sqrt(x + 1)^2", "x + 1"),
    // No value-changing rewrite: sqrt(x^2) is |x|, sqrt(x)·sqrt(y) is not sqrt(x·y) for
    // negative x and y, (x^3)^(1/3) is NaN for negative x.
    ("sqrt(x^2)", "sqrt(x^2)"),
    ("(x^2)^(1/2)", "sqrt(x^2)"),
    ("sqrt(x*y)", "sqrt(x*y)"),
    ("sqrt(x)*sqrt(y)", "sqrt(x)*sqrt(y)"),
    ("(x^3)^(1/3)", "(x^3)^(1/3)"),
    ("sqrt(x^2)^2", "x^2"),
    // A sum as a factor gets leading coefficient 1 where that is exact, but a negative
    // one stays under a root.
    ("(2*x + 2)^2", "4*(x + 1)^2"),
    ("(-x - 1)^2", "(x + 1)^2"),
    ("(-x - 1)^3", "-(x + 1)^3"),
    ("(2*x + 2)*y", "2*y*(x + 1)"),
    ("(3*x + 1)^2", "(3*x + 1)^2"),
    ("sqrt(2*x + 2)", "1.4142135623730951*sqrt(x + 1)"),
    ("sqrt(1 - x)", "sqrt(-x + 1)"),
    ("sqrt(-2*x - 2)", "sqrt(-2*x - 2)"),
    ("(1 - x)^(3/2)", "(-x + 1)^(3/2)"),
    // ... and is applied to the collected exponent, however the power is built (found by
    // the hash-consing property).
    ("(1 - x)^2", "(x - 1)^2"),
    ("sqrt(1 - x)*sqrt(1 - x)", "-x + 1"),
    ("sqrt(1 - x)*(1 - x)", "(-x + 1)^(3/2)"),
    ("sqrt(1 - x)^3", "(-x + 1)^(3/2)"),
    ("(x*sqrt(1 - x))^2", "-x^2*(x - 1)"),
    ("(2*x + 2)*(x + 1)", "2*(x + 1)^2"),
    // Constants fold.
    ("sqrt(4)", "2"),
    ("4^(1/2)", "2"),
    ("4^(-1/2)", "0.5"),
    ("sqrt(2)", "1.4142135623730951"),
    ("2^-1", "0.5"),
];

const FUNCTIONS: &[(&str, &str)] = &[
    ("sin(0)", "0"),
    ("cos(0)", "1"),
    ("sin(-x)", "-sin(x)"),
    ("cos(-x)", "cos(x)"),
    ("sin(-2*x)", "-sin(2*x)"),
    ("cos(-2*x)", "cos(2*x)"),
    ("sin(-x*y)", "-sin(x*y)"),
    ("sin(y - x)", "-sin(x - y)"),
    ("cos(y - x)", "cos(x - y)"),
    ("sin(-x - y)", "-sin(x + y)"),
    // The sign that decides is that of the first printed term, not the constant.
    ("sin(x - 1)", "sin(x - 1)"),
    ("sin(1 - x)", "-sin(x - 1)"),
    ("cos(1 - x)", "cos(x - 1)"),
    ("sin(-(x - 1))", "-sin(x - 1)"),
    ("sin(x)*sin(x)", "sin(x)^2"),
    // The one trigonometric identity: k·m·sin²(a) + k·m·cos²(a) = k·m, for equal k·m.
    ("sin(x)^2 + cos(x)^2", "1"),
    ("2*sin(x)^2 + 2*cos(x)^2", "2"),
    ("y*sin(x)^2 + y*cos(x)^2", "y"),
    ("sin(x)^2 + z + cos(x)^2", "z + 1"),
    ("sin(x + y)^2 + cos(y + x)^2", "1"),
    ("sin(x)^2 + 2*cos(x)^2", "sin(x)^2 + 2*cos(x)^2"),
    ("sin(x)^2 - cos(x)^2", "sin(x)^2 - cos(x)^2"),
    ("sin(x)^2 + cos(y)^2", "sin(x)^2 + cos(y)^2"),
    ("sin(x + y) - sin(y + x)", "0"),
    ("cos(x)/cos(x)", "1"),
    ("sqrt(sin(x)^2)", "sqrt(sin(x)^2)"),
    ("sin(sqrt(x))", "sin(sqrt(x))"),
    ("1/sin(x)^2", "1/sin(x)^2"),
    ("2*sin(x)", "2*sin(x)"),
    ("sin(2*(x + y))", "sin(2*x + 2*y)"),
    ("cos(x)^(3/2)", "cos(x)^(3/2)"),
];

#[test]
fn sums() {
    check_table(SUMS);
}

#[test]
fn products() {
    check_table(PRODUCTS);
}

#[test]
fn powers() {
    check_table(POWERS);
}

#[test]
fn functions() {
    check_table(FUNCTIONS);
}

#[test]
fn enough_cases() {
    let n = SUMS.len() + PRODUCTS.len() + POWERS.len() + FUNCTIONS.len();
    assert!(n >= 40, "only {n} canonical-form cases");
}

/// Pairs of inputs that must be the same node of one graph.
const SAME: &[(&str, &str)] = &[
    ("x + y", "y + x"),
    ("x*y", "y*x"),
    ("x*y*z", "z*(y*x)"),
    ("(x + y) + z", "x + (y + z)"),
    ("2*(x + y)", "2*x + 2*y"),
    ("x - y", "-(y - x)"),
    ("sin(-x)", "-sin(x)"),
    ("x/y", "x*y^-1"),
    ("sqrt(x)", "x^(1/2)"),
    ("x^2", "x*x"),
    ("(x + y)^2", "(y + x)*(x + y)"),
    ("x*(y + z)", "(z + y)*x"),
    ("sin(x - y)", "-sin(y - x)"),
    ("x/(2*y)", "0.5*x/y"),
    ("(x*y)^3", "x^3*y*y*y"),
    ("sqrt(1 - x)^3", "sqrt(1 - x)*(1 - x)"),
];

#[test]
fn order_independence() -> Result<()> {
    let mut g = graph();
    for &(a, b) in SAME {
        let (ea, eb) = (g.parse(a)?, g.parse(b)?);
        assert_eq!(ea, eb, "{a:?} and {b:?} are not the same node");
    }
    Ok(())
}

#[test]
fn constructors_agree_with_parser() -> Result<()> {
    let mut g = graph();
    let [x, y, z] = ["x", "y", "z"].map(|n| g.var(n));
    let xy = g.add(x, y);
    assert_eq!(xy, g.add(y, x));
    assert_eq!(xy, g.parse("x + y")?);
    let s = g.sum(&[x, y, z]);
    let yz = g.add(y, z);
    assert_eq!(s, g.add(x, yz));
    assert_eq!(
        g.linear(1.0, &[(x, 2.0), (y, -1.0)]),
        g.parse("2*x - y + 1")?
    );
    let two = g.int(2);
    assert_eq!(g.scale(2.0, xy), g.mul(two, xy));
    assert_eq!(g.neg(xy), g.parse("-x - y")?);
    assert_eq!(g.sub(x, x), g.int(0));
    let p = g.product(&[x, y, z]);
    assert_eq!(p, g.parse("z*y*x")?);
    assert_eq!(g.recip(x)?, g.parse("1/x")?);
    assert_eq!(g.powi(x, -3)?, g.parse("x^-3")?);
    assert_eq!(g.sqrt(x)?, g.pow(x, pgk_symbolic::Rational::HALF)?);
    assert_eq!(g.div(xy, xy)?, g.int(1));
    let nx = g.neg(x);
    let snx = g.sin(nx);
    let sx = g.sin(x);
    assert_eq!(snx, g.neg(sx));
    assert_eq!(g.cos(nx), g.cos(x));
    assert_eq!(g.rational(1, 4)?, g.constant(0.25)?);
    Ok(())
}

/// `∂(input)/∂var`, printed.
const DIFFS: &[(&str, &str, &str)] = &[
    ("x^3", "x", "3*x^2"),
    ("x*y", "x", "y"),
    ("x*y", "z", "0"),
    ("sin(x)", "x", "cos(x)"),
    ("cos(x)", "x", "-sin(x)"),
    ("sqrt(x)", "x", "0.5/sqrt(x)"),
    ("1/x", "x", "-1/x^2"),
    ("x^(3/2)", "x", "1.5*sqrt(x)"),
    ("(x + y)^2", "x", "2*x + 2*y"),
    ("x^2*y + y", "y", "x^2 + 1"),
    ("sin(x)^2", "x", "2*sin(x)*cos(x)"),
    ("sin(x*y)", "y", "x*cos(x*y)"),
    ("sqrt(1 + x^2)", "x", "x/sqrt(x^2 + 1)"),
];

#[test]
fn derivatives() -> Result<()> {
    for &(input, var, expected) in DIFFS {
        let mut g = graph();
        let e = g.parse(input)?;
        let v = g.lookup(var)?;
        let d = g.diff(e, v)?;
        assert_eq!(g.to_string(d), expected, "d({input})/d{var}");
    }
    Ok(())
}

#[test]
fn time_derivative() -> Result<()> {
    let mut g = Graph::new();
    let [q, qd, qdd, m] = ["q", "qd", "qdd", "m"].map(|n| g.symbol(n));
    let mut dt = TimeDerivative::new(&g, &[q], &[qd], &[qdd]);
    let e = g.parse("m*q^2 + qd")?;
    let d = dt.apply(&mut g, e)?;
    assert_eq!(g.to_string(d), "qdd + 2*q*qd*m");
    let s = g.parse("sin(q)")?;
    let ds = dt.apply(&mut g, s)?;
    assert_eq!(g.to_string(ds), "qd*cos(q)");
    // A parameter is constant in time, unless it is given a rate.
    let pm = g.sym(m);
    let dpm = dt.apply(&mut g, pm)?;
    assert!(g.is_zero(dpm));
    let two = g.int(2);
    dt.rate(m, two);
    let dm = dt.apply(&mut g, e)?;
    assert_eq!(g.to_string(dm), "qdd + 2*q^2 + 2*q*qd*m");
    Ok(())
}

/// LaTeX output of a few shapes.
const LATEX: &[(&str, &str)] = &[
    ("x^2/y", "\\frac{x^{2}}{y}"),
    ("sqrt(x)", "\\sqrt{x}"),
    ("2*x + 1", "2 x + 1"),
    ("sin(q_1)^2", "\\sin\\left(q_{1}\\right)^{2}"),
    ("(x + y)^2", "\\left(x + y\\right)^{2}"),
    ("-1/x", "-\\frac{1}{x}"),
    ("x^(3/2)", "x^{3/2}"),
    ("y + 2/x", "y + \\frac{2}{x}"),
    ("2*x*y", "2 x y"),
    ("sqrt(x^2)", "\\sqrt{x^{2}}"),
    ("cos(x - y)", "\\cos\\left(x - y\\right)"),
    ("x/(x^2 + 1)", "\\frac{x}{x^{2} + 1}"),
    ("(x + 1)/(y + 1)", "\\frac{x + 1}{y + 1}"),
    ("2*(x + 1)/y", "\\frac{2 \\left(x + 1\\right)}{y}"),
];

#[test]
fn latex() -> Result<()> {
    for &(input, expected) in LATEX {
        let mut g = graph();
        let e = g.parse(input)?;
        assert_eq!(g.latex(e).to_string(), expected, "latex of {input:?}");
    }
    Ok(())
}

#[test]
fn display_matches_to_string() -> Result<()> {
    let mut g = graph();
    let e = g.parse("2*x + sin(y)^2 - 1")?;
    assert_eq!(format!("{}", g.display(e)), g.to_string(e));
    assert_eq!(g.to_string(e), "2*x + sin(y)^2 - 1");
    Ok(())
}

#[test]
fn count_ops_shares_common_subexpressions() -> Result<()> {
    let mut g = graph();
    let e = g.parse("x*y + sin(x*y)")?;
    let c = g.count_ops(&[e]);
    assert_eq!((c.add, c.mul, c.div, c.call), (1, 1, 0, 1), "{c}");
    // sin and cos of the same argument are one call; a shared node is counted once.
    let s = g.parse("sin(x*y)")?;
    let k = g.parse("cos(x*y)")?;
    let both = g.count_ops(&[e, s, k]);
    assert_eq!(
        (both.add, both.mul, both.div, both.call),
        (1, 1, 0, 1),
        "{both}"
    );
    Ok(())
}

/// Ids are a topological order and constructors are deterministic.
#[test]
fn ids_are_topological_and_deterministic() -> Result<()> {
    let build = || -> Result<(Graph, Id)> {
        let mut g = graph();
        let e = g.parse("sin(x*y)^2/(1 + z^2) - sqrt(2 + w^2)*x")?;
        Ok((g, e))
    };
    let (g1, e1) = build()?;
    let (g2, e2) = build()?;
    assert_eq!(e1, e2);
    assert_eq!(g1.nodes(), g2.nodes());
    for (i, node) in g1.nodes().iter().enumerate() {
        node.for_each_child(|c| assert!(c.index() < i, "child {c:?} of node {i}"));
    }
    Ok(())
}
