//! The scalar option: an `f32` file prints the same program as its `f64` twin, with
//! `f32` types, math and constants (each the correctly rounded `f32` of the program's
//! constant), and refuses constants `f32` cannot hold.

use pgk_codegen::{
    COptions, Error, Function, Input, Math, Options, Scalar, generate, generate_c, generate_each,
};
use pgk_symbolic::Graph;

/// `out = [c·sqrt(x) + sin(y)·cos(y), x/(y + c)]` for a constant `c`.
fn model(c: &str) -> (Graph, Vec<Function>) {
    let mut g = Graph::new();
    let vars = ["x", "y"].map(|n| g.symbol(n));
    let a = g
        .parse(&format!("{c}*sqrt(x) + sin(y)*cos(y)"))
        .expect("parses");
    let b = g.parse(&format!("x/(y + {c})")).expect("parses");
    let f = Function::new("f", "Doc.")
        .input(Input::array("v", &vars))
        .output("out", vec![a, b], "two values");
    (g, vec![f])
}

fn options(scalar: Scalar, math: Math) -> Options {
    Options {
        scalar,
        math,
        ..Options::default()
    }
}

/// The float literals of `text` after its header, as written.
fn literals(text: &str) -> Vec<String> {
    let body = &text[text.find("fn f(").expect("the function")..];
    let mut out = Vec::new();
    let mut cur = String::new();
    for ch in body.chars().chain([' ']) {
        if ch.is_ascii_digit() || (ch == '.' && !cur.is_empty()) {
            cur.push(ch);
        } else {
            if cur.contains('.') {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
        }
    }
    out
}

#[test]
fn f32_prints_the_same_program_with_f32_types_and_math() {
    // 0.1 and 1/3 are not f32 numbers; 0.3333333333333333 as an f32 literal is 1/3's f32.
    let (g, fs) = model("0.1");
    let texts = generate_each(
        &g,
        &fs,
        &[
            options(Scalar::F64, Math::Std),
            options(Scalar::F32, Math::Libm),
        ],
    )
    .unwrap();
    assert_eq!(
        texts[0],
        generate(&g, &fs, &options(Scalar::F64, Math::Std)).unwrap(),
        "generate_each's f64 file is generate's"
    );
    let f32_text = &texts[1];
    assert!(f32_text.contains("pub fn f(v: &[f32; 2], out: &mut [f32; 2])"));
    assert!(f32_text.contains("libm::sqrtf(x)"));
    assert!(f32_text.contains("libm::sincosf(x)"));
    assert!(!f32_text.contains("f64"), "{f32_text}");
    // The same operation counts in the header.
    let counts = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| l.starts_with("//   "))
            .map(str::to_owned)
            .collect()
    };
    assert_eq!(counts(&texts[0]), counts(f32_text));
    // Both bodies are the same text up to the types, math names and literals.
    let strip = |t: &str| -> String {
        let body = &t[t.find("pub fn f(").unwrap()..];
        let mut s = body.replace("f32", "F").replace("f64", "F");
        for l in literals(t) {
            s = s.replace(&l, "K");
        }
        s
    };
    assert_eq!(strip(&texts[0]), strip(f32_text));
}

#[test]
fn f32_constants_are_the_nearest_f32_of_the_programs_constants() {
    for c in [
        "0.1",
        "0.3333333333333333",
        "1.7320508075688772",
        "2.5e-7",
        "12345.678",
    ] {
        let (g, fs) = model(c);
        let texts = generate_each(
            &g,
            &fs,
            &[
                options(Scalar::F64, Math::Std),
                options(Scalar::F32, Math::Std),
            ],
        )
        .unwrap();
        let (l64, l32) = (literals(&texts[0]), literals(&texts[1]));
        assert_eq!(l64.len(), l32.len(), "{c}: same constants");
        for (a, b) in l64.iter().zip(&l32) {
            let v: f64 = a.parse().unwrap();
            let w: f32 = b.parse().unwrap();
            assert_eq!(w, v as f32, "{c}: literal {b} for {a}");
            // The shortest digits that read back (Rust's `Display` of the f32, which
            // never uses an exponent): no digits beyond f32's.
            let shortest = format!("{w}");
            assert!(
                *b == shortest || *b == format!("{shortest}.0"),
                "{c}: literal {b}"
            );
        }
    }
}

#[test]
fn a_constant_f32_cannot_hold_is_refused() {
    for c in ["1e300", "1e-300"] {
        let (g, fs) = model(c);
        assert!(generate(&g, &fs, &options(Scalar::F64, Math::Std)).is_ok());
        match generate(&g, &fs, &options(Scalar::F32, Math::Std)) {
            Err(Error::ConstantOutOfRange {
                function, scalar, ..
            }) => {
                assert_eq!((function.as_str(), scalar), ("f", Scalar::F32));
            }
            other => panic!("{c}: {other:?}"),
        }
    }
}

#[test]
fn c_in_float() {
    let c_options = |scalar| COptions {
        scalar,
        ..COptions::default()
    };
    let (g, fs) = model("0.1");
    let files = generate_c(&g, &fs, &c_options(Scalar::F32)).unwrap();
    assert!(
        files
            .header
            .contains("void pgk_f(const float *v, float *PGK_RESTRICT out)")
    );
    assert!(
        files.source.contains("0.1f * sqrtf(v_0)"),
        "{}",
        files.source
    );
    assert!(files.source.contains("sinf(") && files.source.contains("cosf("));
    assert!(!files.source.contains("double"));
    let (g, fs) = model("1e300");
    assert!(matches!(
        generate_c(&g, &fs, &c_options(Scalar::F32)),
        Err(Error::ConstantOutOfRange { .. })
    ));
}
