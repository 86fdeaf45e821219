//! Bounded fuzzing (proptest) of the engine with text a user could type: the parser, and
//! everything done to what it accepts (printing, evaluation, differentiation,
//! substitution). The property: no panic; errors are typed; what parses prints back to
//! the same node.

use pgk_symbolic::{Env, Graph};
use proptest::prelude::*;

/// Cases per property.
const CASES: u32 = 10_000;

/// Tokens that make up expressions, with some that break them.
fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("x".to_owned()),
        Just("y".to_owned()),
        Just("z_1".to_owned()),
        Just("+".to_owned()),
        Just("-".to_owned()),
        Just("*".to_owned()),
        Just("/".to_owned()),
        Just("^".to_owned()),
        Just("(".to_owned()),
        Just(")".to_owned()),
        Just("sin(".to_owned()),
        Just("cos(".to_owned()),
        Just("sqrt(".to_owned()),
        Just("0".to_owned()),
        Just("2".to_owned()),
        Just("0.5".to_owned()),
        Just("1e308".to_owned()),
        Just("1e-320".to_owned()),
        Just("(1/3)".to_owned()),
        Just("-1".to_owned()),
        Just(" ".to_owned()),
        "[ -~]{1,3}",
    ]
}

fn text() -> impl Strategy<Value = String> {
    proptest::collection::vec(token(), 0..24).prop_map(|t| t.concat())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: CASES, ..ProptestConfig::default() })]

    #[test]
    fn parse_and_use_arbitrary_text(s in text(), vals in proptest::array::uniform3(-3.0..3.0_f64)) {
        let mut g = Graph::new();
        let Ok(e) = g.parse(&s) else { return Ok(()); };
        // Printing and parsing again gives the same node.
        let printed = g.to_string(e);
        let again = g.parse(&printed);
        prop_assert_eq!(again.ok(), Some(e), "{} printed as {}", s, printed);
        let _ = g.latex(e);
        // Evaluation: a value or a typed error (unbound symbol, domain), never a panic.
        let mut env = Env::new();
        for (name, v) in ["x", "y", "z_1"].iter().zip(vals) {
            if let Ok(sym) = g.lookup(name) {
                env.set(sym, v);
            }
        }
        let _ = g.eval1(e, &env);
        // Derivatives and substitution of every symbol in it.
        for name in ["x", "y", "z_1"] {
            if let Ok(sym) = g.lookup(name) {
                if let Ok(d) = g.diff(e, sym) {
                    let _ = g.eval1(d, &env);
                }
                let zero = g.int(0);
                let _ = g.substitute(&[e], &[(sym, zero)]);
            }
        }
    }
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let mut g = Graph::new();
    // The parser's limit is 200 levels (`MAX_NESTING` in parse.rs).
    for depth in [10, 199, 200, 1_000, 100_000] {
        let text = format!("{}x{}", "(".repeat(depth), ")".repeat(depth));
        let r = g.parse(&text);
        assert_eq!(r.is_ok(), depth < 200, "depth {depth}: {r:?}");
        let calls = format!("{}x{}", "sin(".repeat(depth), ")".repeat(depth));
        assert_eq!(g.parse(&calls).is_ok(), depth < 200, "sin depth {depth}");
        // Unary minus after an operator recurses too.
        let minus = format!("x*{}x", "-".repeat(depth));
        assert_eq!(g.parse(&minus).is_ok(), depth < 200, "minus depth {depth}");
    }
}

#[test]
fn text_that_folds_into_an_infinity_is_refused() {
    // Found by `parse_and_use_arbitrary_text`: `x/1e-320` folded into `inf*x`, which
    // printed as text that does not parse.
    let mut g = Graph::new();
    for text in [
        "x/1e-320",
        "1e308*10",
        "x + 1e308 + 1e308",
        "(1e200*x)*1e200*1e200",
    ] {
        assert!(
            matches!(
                g.parse(text),
                Err(pgk_symbolic::Error::NonFiniteConstant(v)) if v.is_infinite()
            ),
            "{text}"
        );
    }
}
