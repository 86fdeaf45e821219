//! The generator rejects bad models with errors, never panics.

use pgk_codegen::{Error, Function, Input, Options, generate};
use pgk_symbolic::Graph;

fn gen_err(g: &Graph, f: Function) -> Error {
    generate(g, &[f], &Options::default()).expect_err("must be rejected")
}

#[test]
fn output_on_a_symbol_no_input_provides() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let e = g.parse("x*y + 1").unwrap();
    let f = Function::new("f", "doc")
        .input(Input::array("x", &[x]))
        .output("out", vec![e], "");
    match gen_err(&g, f) {
        Error::UnboundSymbol { function, symbol } => {
            assert_eq!((function.as_str(), symbol.as_str()), ("f", "y"))
        }
        e => panic!("wrong error {e:?}"),
    }
}

#[test]
fn non_finite_constant() {
    let mut g = Graph::new();
    let x = g.var("x");
    // Folding two finite constants can overflow; the generator must not emit `inf`.
    let big = g.constant(1e200).unwrap();
    let huge = g.mul(big, big);
    let e = g.mul(huge, x);
    let xs = g.symbol("x");
    let f = Function::new("f", "doc")
        .input(Input::array("x", &[xs]))
        .output("out", vec![e], "");
    assert!(matches!(gen_err(&g, f), Error::NonFiniteConstant { .. }));
}

#[test]
fn invalid_and_duplicate_names() {
    let mut g = Graph::new();
    let x = g.var("x");
    let xs = g.symbol("x");
    let bad = Function::new("not an ident", "")
        .input(Input::array("x", &[xs]))
        .output("o", vec![x], "");
    assert!(matches!(gen_err(&g, bad), Error::InvalidName(_)));
    let dup = Function::new("f", "")
        .input(Input::array("x", &[xs]))
        .output("x", vec![x], "");
    assert!(matches!(gen_err(&g, dup), Error::InvalidName(_)));
    let f = Function::new("f", "")
        .input(Input::array("x", &[xs]))
        .output("o", vec![x], "");
    let twice = generate(&g, &[f.clone(), f], &Options::default()).expect_err("duplicate fn");
    assert!(matches!(twice, Error::InvalidName(_)));
}

#[test]
fn shared_subexpressions_once_and_sin_cos_paired() {
    let mut g = Graph::new();
    let a = g.parse("sin(x)*cos(x) + (x + y)^2").unwrap();
    let b = g.parse("sqrt(x + y) + sin(x)").unwrap();
    let xs = [g.symbol("x"), g.symbol("y")];
    let f = Function::new("f", "")
        .input(Input::array("v", &xs))
        .output("o", vec![a, b], "");
    let text = generate(&g, &[f], &Options::default()).unwrap();
    assert_eq!(text.matches("= sin_cos(v_0)").count(), 1, "{text}");
    assert!(
        !text.contains(" sin(v_0)") && !text.contains(" cos(v_0)"),
        "{text}"
    );
    assert_eq!(text.matches("v_0 + v_1").count(), 1, "{text}");
    assert!(!text.contains("powi"), "{text}");
}

#[test]
fn one_symbol_in_two_input_slots() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let e = g.parse("2*x").unwrap();
    let f = Function::new("f", "doc")
        .input(Input::array("a", &[x]))
        .input(Input::array("b", &[x]))
        .output("out", vec![e], "");
    match gen_err(&g, f) {
        Error::Model(m) => assert!(m.contains("`x`") && m.contains("two inputs"), "{m}"),
        e => panic!("wrong error {e:?}"),
    }
}

#[test]
fn binding_that_uses_a_later_binding_or_an_input() {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let (a, b) = (g.symbol("a"), g.symbol("b"));
    let a_def = g.parse("b + 1").unwrap();
    let b_def = g.parse("x * x").unwrap();
    let out = g.parse("a * x").unwrap();
    // `a` needs `b`, which is bound only after it.
    let f = Function::new("f", "doc")
        .input(Input::array("x", &[x]))
        .lets(&[(a, a_def), (b, b_def)])
        .output("out", vec![out], "");
    match gen_err(&g, f) {
        Error::UnboundSymbol { symbol, .. } => assert_eq!(symbol, "b"),
        e => panic!("wrong error {e:?}"),
    }
    // A binding may not shadow an input.
    let f = Function::new("f", "doc")
        .input(Input::array("x", &[x]))
        .lets(&[(x, b_def)])
        .output("out", vec![out], "");
    assert!(matches!(gen_err(&g, f), Error::Model(m) if m.contains("both an input and a binding")));
}

#[test]
fn ids_and_symbols_from_another_graph() {
    let mut big = Graph::new();
    let mut small = Graph::new();
    let xs = small.symbol("x");
    for i in 0..50 {
        big.var(&format!("v{i}"));
    }
    let foreign = big.parse("v1 * v49 + v30").unwrap();
    let foreign_sym = big.symbol("v40");
    let f = Function::new("f", "doc")
        .input(Input::array("x", &[xs]))
        .output("out", vec![foreign], "");
    assert!(matches!(
        gen_err(&small, f),
        Error::Symbolic(pgk_symbolic::Error::InvalidId(_))
    ));
    let x = small.sym(xs);
    let f = Function::new("f", "doc")
        .input(Input::array("x", &[xs, foreign_sym]))
        .output("out", vec![x], "");
    assert!(matches!(
        gen_err(&small, f),
        Error::Symbolic(pgk_symbolic::Error::UnknownSymbol(_))
    ));
}
