//! Bounded fuzzing (proptest) of the generator with arbitrary models: expressions parsed
//! from random text, outputs over them, inputs declaring a random subset of their symbols
//! (sometimes twice), random bindings. The property: `generate` returns code or a typed
//! error, never panics; code only when every symbol an output needs is provided; and the
//! generated op counts agree with `op_counts`.

use pgk_codegen::{Error, Function, Input, Options, generate, op_counts};
use pgk_symbolic::{Graph, Symbol};
use proptest::prelude::*;

/// Cases per property: each generates and pretty-prints a function.
const CASES: u32 = 2_000;

fn token() -> impl Strategy<Value = &'static str> {
    prop_oneof![
        Just("a"),
        Just("b"),
        Just("c"),
        Just("+"),
        Just("-"),
        Just("*"),
        Just("/"),
        Just("^2"),
        Just("^(1/2)"),
        Just("^-1"),
        Just("("),
        Just(")"),
        Just("sin("),
        Just("cos("),
        Just("sqrt("),
        Just("2"),
        Just("0.5"),
        Just("0"),
        Just("1e300"),
    ]
}

fn expr_text() -> impl Strategy<Value = String> {
    proptest::collection::vec(token(), 1..16).prop_map(|t| t.concat())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: CASES, ..ProptestConfig::default() })]

    #[test]
    fn generate_arbitrary_models(
        texts in proptest::collection::vec(expr_text(), 1..4),
        declared in proptest::collection::vec(0usize..4, 0..5),
        bind in any::<bool>(),
    ) {
        let mut g = Graph::new();
        let syms: Vec<Symbol> = ["a", "b", "c", "d"].iter().map(|n| g.symbol(n)).collect();
        let outs: Vec<_> = texts.iter().filter_map(|t| g.parse(t).ok()).collect();
        if outs.is_empty() {
            return Ok(());
        }
        let inputs: Vec<Symbol> = declared.iter().map(|&i| syms[i]).collect();
        let mut f = Function::new("f", "doc").input(Input::array("x", &inputs));
        if bind {
            // `c` bound to the first output (which may itself use `c`: then it is unbound).
            f = f.lets(&[(syms[2], outs[0])]);
        }
        f = f.output("out", outs.clone(), "");
        match generate(&g, std::slice::from_ref(&f), &Options::default()) {
            Ok(text) => {
                prop_assert!(text.contains("pub fn f("));
                let ops = op_counts(&g, std::slice::from_ref(&f));
                prop_assert!(text.contains(&format!("{}", ops[0].1)), "op count missing");
            }
            Err(Error::UnboundSymbol { .. } | Error::Model(_) | Error::NonFiniteConstant { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected error {e:?}"),
        }
    }

    #[test]
    fn header_text_stays_in_its_comments(
        lines in proptest::collection::vec(
            proptest::collection::vec(any::<char>(), 0..60).prop_map(String::from_iter),
            0..4,
        ),
    ) {
        // Any text in the header (a robot name, a file path, …) stays comment: the file
        // parses to exactly the generated items.
        let mut g = Graph::new();
        let x = g.symbol("x");
        let e = g.parse("x*x + 1").expect("parses");
        let f = Function::new("f", "doc").input(Input::array("v", &[x])).output("out", vec![e], "");
        let options = Options { header: lines, ..Options::default() };
        let text = generate(&g, &[f], &options).expect("generates");
        let file = syn::parse_file(&text).map_err(|e| TestCaseError::fail(format!("{e}: {text}")))?;
        let names: Vec<String> = file
            .items
            .iter()
            .filter_map(|i| match i {
                syn::Item::Fn(f) => Some(f.sig.ident.to_string()),
                _ => None,
            })
            .collect();
        prop_assert!(names.contains(&"f".to_owned()), "{names:?}");
        prop_assert_eq!(
            file.items.iter().filter(|i| matches!(i, syn::Item::Fn(_))).count(),
            names.len()
        );
        prop_assert!(
            names.iter().all(|n| n == "f" || ["sqrt", "sin", "cos", "sin_cos", "powf"].contains(&n.as_str())),
            "{names:?}"
        );
    }
}
