//! The batched printing: the same program as the scalar file, over `Lane` for everything
//! that depends on an array input, `f64` for what depends on the struct input alone, only
//! the chosen functions.

use pgk_codegen::{
    Error, FieldPath, Function, Input, LaneOptions, Options, generate, generate_with_lanes,
};
use pgk_symbolic::Graph;

/// `f`: `out = [k·sqrt(x) + sin(y)·cos(y), x/(y + k), 2·k, k·k + 1]` with `k` read from
/// the struct `p`, so that two outputs depend on `p` alone; `g`: `[x·y]`.
fn model() -> (Graph, Vec<Function>) {
    let mut g = Graph::new();
    let vars = ["x", "y"].map(|n| g.symbol(n));
    let k = g.symbol("k");
    let parse = |g: &mut Graph, s: &str| g.parse(s).expect("parses");
    let outs =
        ["k*sqrt(x) + sin(y)*cos(y)", "x/(y + k)", "2*k", "k*k + 1"].map(|s| parse(&mut g, s));
    let xy = parse(&mut g, "x*y");
    let f = Function::new("f", "Doc.")
        .input(Input::fields("p", "P", vec![(FieldPath::new("k", []), k)]))
        .input(Input::array("v", &vars))
        .output("out", outs.to_vec(), "four values");
    let h = Function::new("h", "Product.")
        .input(Input::array("v", &vars))
        .output("o", vec![xy], "one value");
    (g, vec![f, h])
}

fn lanes(functions: &[&str]) -> LaneOptions {
    LaneOptions {
        functions: functions.iter().map(|s| (*s).to_owned()).collect(),
        header: vec!["A test model.".into()],
    }
}

/// The body of function `name` in `text`, from its first statement to its end.
fn body<'t>(text: &'t str, name: &str) -> &'t str {
    let start = text.find(&format!("pub fn {name}(")).expect("the function");
    let rest = &text[start..];
    let open = rest.find(") {").expect("the signature's end") + 3;
    let close = rest[open..].find("\n}").expect("the end") + open;
    &rest[open..close]
}

#[test]
fn lanes_print_the_scalar_program_over_lane() {
    let (g, fs) = model();
    let (scalar, batched) =
        generate_with_lanes(&g, &fs, &[Options::default()], &lanes(&["f"])).unwrap();
    assert_eq!(
        scalar[0],
        generate(&g, &fs, &Options::default()).unwrap(),
        "the scalar file is generate's"
    );
    assert!(
        batched.contains("pub fn f(p: &P, v: &[Lane; 2], out: &mut [Lane; 4])"),
        "{batched}"
    );
    assert!(!batched.contains("pub fn h("), "only the chosen functions");
    assert!(batched.contains("// A test model."));
    assert!(batched.contains("fn sqrt(x: impl Into<Lane>) -> Lane"));
    assert!(batched.contains("fn sin_cos(x: impl Into<Lane>) -> (Lane, Lane)"));
    // The outputs of `p` alone are `f64`s put in every lane; the others are lanes.
    let b = body(&batched, "f");
    let s = body(&scalar[0], "f");
    assert_eq!(b.matches("Lane::from(").count(), 2, "{b}");
    assert!(b.contains("out[2] = Lane::from("), "{b}");
    assert!(b.contains("out[3] = Lane::from("), "{b}");
    // Apart from that, the same statements in the same order.
    let unwrap = |t: &str| -> String {
        t.lines()
            .map(|l| match l.split_once("= Lane::from(") {
                Some((lhs, rhs)) => format!("{lhs}= {}", rhs.trim_end_matches(");")) + ";",
                None => l.to_owned(),
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(unwrap(b), s);
    // The same operation count.
    let count = |t: &str| {
        t.lines()
            .find(|l| l.starts_with("//   f: "))
            .map(str::to_owned)
            .expect("f's count")
    };
    assert_eq!(count(&batched), count(&scalar[0]));
}

#[test]
fn lanes_refuse_a_function_the_model_lacks() {
    let (g, fs) = model();
    match generate_with_lanes(&g, &fs, &[], &lanes(&["f", "nope"])) {
        Err(Error::Model(m)) => assert!(m.contains("`nope`"), "{m}"),
        other => panic!("expected a model error, got {other:?}"),
    }
}
