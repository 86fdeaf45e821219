//! What a caller can get wrong comes back as an [`Error`], never as a panic. Every test
//! asserts the exact variant (and its payload).

use pgk_symbolic::{Env, Error, Graph, Rational, Result};

fn parse_error(position: usize, message: &str) -> Error {
    Error::Parse {
        position,
        message: message.to_owned(),
    }
}

#[test]
fn unbound_symbol_is_named() -> Result<()> {
    let mut g = Graph::new();
    let e = g.parse("x + sin(y)*z")?;
    let mut env = Env::new();
    env.set(g.lookup("x")?, 1.0).set(g.lookup("z")?, 2.0);
    let err = g.eval1(e, &env);
    assert_eq!(err, Err(Error::UnboundSymbol("y".into())));
    assert_eq!(
        g.eval(&[e], &Env::new()),
        Err(Error::UnboundSymbol("x".into()))
    );
    let msg = Error::UnboundSymbol("y".into()).to_string();
    assert!(msg.contains("`y`"), "{msg}");
    // Binding it is enough; a symbol the expression does not use need not be bound.
    let _ = g.var("unused");
    env.set(g.lookup("y")?, 0.0);
    assert_eq!(g.eval1(e, &env), Ok(1.0));
    Ok(())
}

#[test]
fn division_by_constant_zero() -> Result<()> {
    let mut g = Graph::new();
    let x = g.var("x");
    let zero = g.int(0);
    assert_eq!(g.div(x, zero), Err(Error::DivisionByZero));
    assert_eq!(g.powi(zero, -1), Err(Error::DivisionByZero));
    assert_eq!(g.powi(zero, -3), Err(Error::DivisionByZero));
    assert_eq!(g.recip(zero), Err(Error::DivisionByZero));
    let minus_half = Rational::new(-1, 2).ok_or(Error::DivisionByZero)?;
    assert_eq!(g.pow(zero, minus_half), Err(Error::DivisionByZero));
    assert_eq!(g.rational(1, 0), Err(Error::DivisionByZero));
    // A denominator that canonicalises to the constant zero is one too.
    let x_minus_x = g.sub(x, x);
    assert_eq!(g.div(x, x_minus_x), Err(Error::DivisionByZero));
    assert_eq!(
        g.power_product(2.0, &[(x, Rational::ONE), (zero, Rational::int(-2))]),
        { Err(Error::DivisionByZero) }
    );
    // Zero to a non-negative power is fine.
    assert_eq!(g.powi(zero, 0), Ok(g.int(1)));
    assert_eq!(g.powi(zero, 2), Ok(zero));
    for text in ["1/0", "x/(y - y)", "0^-1", "x^(1/0)", "(x - x)^-2"] {
        assert_eq!(g.parse(text), Err(Error::DivisionByZero), "{text}");
    }
    Ok(())
}

#[test]
fn square_root_of_negative_constant() -> Result<()> {
    let mut g = Graph::new();
    let m4 = g.int(-4);
    assert_eq!(
        g.sqrt(m4),
        Err(Error::Domain {
            function: "sqrt",
            argument: -4.0
        })
    );
    assert_eq!(
        g.pow(m4, Rational::HALF),
        Err(Error::Domain {
            function: "sqrt",
            argument: -4.0
        })
    );
    let third = Rational::new(1, 3).ok_or(Error::DivisionByZero)?;
    let m8 = g.int(-8);
    assert_eq!(
        g.pow(m8, third),
        Err(Error::Domain {
            function: "pow",
            argument: -8.0
        })
    );
    assert_eq!(
        g.parse("sqrt(-1)"),
        Err(Error::Domain {
            function: "sqrt",
            argument: -1.0
        })
    );
    assert_eq!(
        g.parse("(-2)^(3/2)"),
        Err(Error::Domain {
            function: "pow",
            argument: -2.0
        })
    );
    // Integer powers of negative constants are fine, and so is the root of −0.
    assert_eq!(g.powi(m4, 3).map(|e| g.as_const(e)), Ok(Some(-64.0)));
    let neg_zero = g.constant(-0.0)?;
    assert_eq!(g.sqrt(neg_zero), Ok(g.int(0)));
    Ok(())
}

#[test]
fn substitution_errors() -> Result<()> {
    let mut g = Graph::new();
    let x = g.symbol("x");
    let e = g.parse("y + 1/x")?;
    let zero = g.int(0);
    assert_eq!(g.substitute(&[e], &[(x, zero)]), Err(Error::DivisionByZero));
    let s = g.parse("sqrt(x)")?;
    let m4 = g.int(-4);
    assert_eq!(
        g.substitute(&[s], &[(x, m4)]),
        Err(Error::Domain {
            function: "sqrt",
            argument: -4.0
        })
    );
    // A substitution that canonicalises to zero is caught, too.
    let d = g.parse("1/(x - 2)")?;
    let two = g.int(2);
    assert_eq!(g.substitute(&[d], &[(x, two)]), Err(Error::DivisionByZero));
    Ok(())
}

#[test]
fn non_finite_constants_are_rejected() -> Result<()> {
    let mut g = Graph::new();
    assert!(matches!(g.constant(f64::NAN), Err(Error::NonFiniteConstant(v)) if v.is_nan()));
    assert_eq!(
        g.constant(f64::INFINITY),
        Err(Error::NonFiniteConstant(f64::INFINITY))
    );
    assert_eq!(
        g.constant(f64::NEG_INFINITY),
        Err(Error::NonFiniteConstant(f64::NEG_INFINITY))
    );
    assert!(g.is_empty(), "a rejected constant leaves no node behind");
    assert!(matches!(
        g.vec3_const([0.0, f64::NAN, 1.0]),
        Err(Error::NonFiniteConstant(v)) if v.is_nan()
    ));
    assert_eq!(
        g.parse("1e999"),
        Err(Error::NonFiniteConstant(f64::INFINITY))
    );
    assert_eq!(
        g.parse("-1e999"),
        Err(Error::NonFiniteConstant(f64::INFINITY))
    );
    assert_eq!(
        g.constant(f64::MAX).map(|c| g.as_const(c)),
        Ok(Some(f64::MAX))
    );
    Ok(())
}

#[test]
fn parse_errors_have_positions() {
    let cases: &[(&str, usize, &str)] = &[
        ("", 0, "unexpected end of input"),
        ("   ", 3, "unexpected end of input"),
        ("x +", 3, "unexpected end of input"),
        ("x * ", 4, "unexpected end of input"),
        ("(x + y", 6, "expected `)`"),
        ("sin(x", 5, "expected `)`"),
        ("x + * y", 4, "unexpected `*`"),
        ("x + $", 4, "unexpected `$`"),
        ("x + é", 4, "unexpected `é`"),
        ("sin()", 4, "unexpected `)`"),
        ("x y", 2, "unexpected trailing input"),
        ("x)", 1, "unexpected trailing input"),
        ("2 3", 2, "unexpected trailing input"),
        ("foo(x)", 0, "unknown function `foo`"),
        ("y + bar(x)", 4, "unknown function `bar`"),
        ("x^y", 2, "exponent must be a constant"),
        ("x^ y", 3, "exponent must be a constant"),
        (
            "x^0.1234567",
            2,
            "exponent 0.1234567 is not a small rational",
        ),
        ("1e", 0, "bad number `1e`"),
        ("x + 2e+", 4, "bad number `2e+`"),
    ];
    let mut g = Graph::new();
    for &(text, position, message) in cases {
        assert_eq!(
            g.parse(text),
            Err(parse_error(position, message)),
            "{text:?}"
        );
    }
    let shown = parse_error(3, "unexpected end of input").to_string();
    assert_eq!(shown, "parse error at byte 3: unexpected end of input");
}

#[test]
fn unknown_symbol_lookup() {
    let mut g = Graph::new();
    assert_eq!(g.lookup("x"), Err(Error::UnknownSymbol("x".into())));
    let x = g.symbol("x");
    assert_eq!(g.lookup("x"), Ok(x));
    assert_eq!(g.lookup("X"), Err(Error::UnknownSymbol("X".into())));
    assert_eq!(g.lookup("y"), Err(Error::UnknownSymbol("y".into())));
}

#[test]
fn id_from_another_graph() -> Result<()> {
    let mut big = Graph::new();
    let e = big.parse("x*y + sin(z)")?;
    let mut small = Graph::new();
    let _ = small.var("x");
    let n = u32::try_from(e.index()).map_err(|_| Error::InvalidId(u32::MAX))?;
    assert_eq!(small.get(e), Err(Error::InvalidId(n)));
    assert_eq!(small.eval(&[e], &Env::new()), Err(Error::InvalidId(n)));
    assert_eq!(small.eval1(e, &Env::new()), Err(Error::InvalidId(n)));
    Ok(())
}

#[test]
fn exponent_overflow() -> Result<()> {
    let overflow = || Err(Error::Shape("exponent overflow".into()));
    let mut g = Graph::new();
    let x = g.var("x");
    let big = g.powi(x, i64::MAX)?;
    assert_eq!(g.powi(big, 2), overflow());
    // `mul` cannot fail (it panics here, see its docs); `power_product` is the fallible
    // form of the same product.
    assert_eq!(
        g.power_product(1.0, &[(big, Rational::ONE), (big, Rational::ONE)]),
        overflow()
    );
    let half = 1_i64 << 62;
    let a = g.powi(x, -half)?;
    // −2⁶² − 2⁶² = i64::MIN, whose negation does not exist: refused, not a panic.
    assert_eq!(
        g.power_product(1.0, &[(a, Rational::ONE), (a, Rational::ONE)]),
        overflow()
    );
    assert_eq!(g.powi(x, i64::MIN), overflow());
    assert_eq!(Rational::new(i64::MIN, 1), None);
    assert_eq!(Rational::new(i64::MIN, 2), Rational::new(-(1 << 62), 1));
    assert_eq!(Rational::new(1, 0), None);
    Ok(())
}
