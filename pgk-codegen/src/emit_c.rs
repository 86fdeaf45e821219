//! The C backend: the program the Rust emitter prints, printed as C99, a header and a
//! source. Same checks and names ([`crate::check`]), same lowering, and every sum and
//! product written as its [`SumForm`] / [`ProductForm`], so the operation counts in the
//! header are the C code's as much as the Rust code's. No allocation, nothing from libc but
//! `math.h`, outputs `restrict`-qualified, `extern "C"` guards so that C++ includes it.

use std::fmt::Write as _;

use pgk_symbolic::{Graph, Symbol};
use rustc_hash::FxHashMap;

use crate::check::{Checked, Name, check};
use crate::program::{Def, Expr, Lead, Numerator, ProductForm, Program, Sign, SumForm, Unary, Var};
use crate::{Error, Function, Input, Result, Scalar};

/// Options of the C backend.
#[derive(Clone, Debug)]
pub struct COptions {
    /// Prefix of every function and type (`pgk_`): `mass_matrix` becomes `pgk_mass_matrix`.
    pub prefix: String,
    /// The header's file name without `.h` (the source includes it; its guard is made
    /// from it).
    pub header_name: String,
    /// Extra lines for both files' leading comment.
    pub header: Vec<String>,
    /// `double` ([`Scalar::F64`]) or `float` ([`Scalar::F32`]: every constant the
    /// nearest `float` with an `f` suffix, `sqrtf`/`sinf`/`cosf`/`powf`).
    pub scalar: Scalar,
}

impl Default for COptions {
    fn default() -> COptions {
        COptions {
            prefix: "pgk_".into(),
            header_name: "pgk_model".into(),
            header: Vec::new(),
            scalar: Scalar::F64,
        }
    }
}

/// A generated header and source.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CFiles {
    /// `<header_name>.h`.
    pub header: String,
    /// `<header_name>.c`.
    pub source: String,
}

/// C keywords, and C++ ones, which the header must also compile as.
const KEYWORDS: [&str; 58] = [
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "bool",
    "catch",
    "class",
    "delete",
    "explicit",
    "export",
    "friend",
    "mutable",
    "namespace",
    "new",
    "operator",
    "private",
    "protected",
    "public",
    "template",
    "this",
    "throw",
    "try",
    "typename",
    "using",
    "virtual",
    "asm",
    "true",
    "false",
];

fn keyword(name: &str) -> bool {
    KEYWORDS.contains(&name)
        || name.starts_with("__")
        || name.starts_with("_") && name.chars().nth(1).is_some_and(|c| c.is_ascii_uppercase())
}

/// [`crate::emit::comment_text`] (control characters escaped), with `*/` made harmless
/// for a `/* … */` comment.
fn comment_text(text: &str) -> String {
    crate::emit::comment_text(text).replace("*/", "* /")
}

/// Operator precedence of a printed expression, lowest first (C's, for the operators
/// used, orders them as Rust does).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Unary,
    Atom,
}

fn paren((text, prec): (String, Prec), min: Prec) -> String {
    if prec < min {
        format!("({text})")
    } else {
        text
    }
}

/// A C literal of `scalar` that reads back as `v` (for `float`, as `v`'s nearest
/// `float`, correctly rounded from `v`): Rust's shortest round-trip form, which always
/// has a `.` or an exponent (`2.0`, `0.05`, `1e-7`), with an `f` suffix for `float`.
fn lit(v: f64, scalar: Scalar) -> String {
    let text = match scalar {
        Scalar::F64 => format!("{:?}", v.abs()),
        Scalar::F32 => format!("{:?}f", (v as f32).abs()),
    };
    if v < 0.0 { format!("-{text}") } else { text }
}

/// The C type of `scalar`.
fn c_type(scalar: Scalar) -> &'static str {
    match scalar {
        Scalar::F64 => "double",
        Scalar::F32 => "float",
    }
}

/// The `math.h` name of `double` function `name` for `scalar` (`sqrt`, `sqrtf`).
fn math_name(name: &str, scalar: Scalar) -> String {
    match scalar {
        Scalar::F64 => name.to_owned(),
        Scalar::F32 => format!("{name}f"),
    }
}

struct Printer<'a> {
    names: &'a FxHashMap<Symbol, String>,
    scalar: Scalar,
}

impl Printer<'_> {
    fn lit(&self, v: f64) -> String {
        lit(v, self.scalar)
    }

    fn expr(&self, e: &Expr) -> (String, Prec) {
        match e {
            Expr::Const(c) => (
                self.lit(*c),
                if *c < 0.0 { Prec::Unary } else { Prec::Atom },
            ),
            Expr::Var(Var::Sym(s)) => (self.names[s].clone(), Prec::Atom),
            Expr::Var(Var::Temp(n)) => (format!("t{n}"), Prec::Atom),
            Expr::Sum { terms, constant } => self.sum(terms, *constant),
            Expr::Product { coeff, num, den } => self.product(*coeff, num, den),
            Expr::Call(f, a) => {
                let a = self.expr(a).0;
                let name = match f {
                    Unary::Sqrt => "sqrt",
                    Unary::Sin => "sin",
                    Unary::Cos => "cos",
                };
                (format!("{}({a})", math_name(name, self.scalar)), Prec::Atom)
            }
            Expr::Powf { base, exponent } => {
                let a = self.expr(base).0;
                let pow = math_name("pow", self.scalar);
                (format!("{pow}({a}, {})", self.lit(*exponent)), Prec::Atom)
            }
        }
    }

    /// `k·e` with `k > 0`.
    fn scaled(&self, k: f64, e: &Expr) -> String {
        if k == 1.0 {
            return paren(self.expr(e), Prec::Sum);
        }
        format!("{} * {}", self.lit(k), self.factor(e))
    }

    fn sum(&self, terms: &[(f64, Expr)], constant: f64) -> (String, Prec) {
        let form = SumForm::of(terms, constant);
        let mut out = match form.lead {
            Lead::Positive(t) => self.scaled(t.k, t.expr),
            Lead::Negated(e) => format!("-{}", paren(self.expr(e), Prec::Unary)),
            Lead::Negative(k, e) => format!("{} * {}", self.lit(k), self.factor(e)),
            Lead::Constant(c) => self.lit(c),
        };
        let op = |s: Sign| match s {
            Sign::Plus => "+",
            Sign::Minus => "-",
        };
        for (sign, t) in &form.rest {
            let _ = write!(out, " {} {}", op(*sign), self.scaled(t.k, t.expr));
        }
        if let Some((sign, c)) = form.constant {
            let _ = write!(out, " {} {}", op(sign), self.lit(c));
        }
        (out, Prec::Sum)
    }

    /// A factor of a product: a product without denominator is written without
    /// parentheses, as the Rust backend does.
    fn factor(&self, x: &Expr) -> String {
        match x {
            Expr::Product { den, .. } if den.is_empty() => paren(self.expr(x), Prec::Product),
            _ => paren(self.expr(x), Prec::Unary),
        }
    }

    fn factor_list(&self, xs: &[Expr]) -> String {
        xs.iter()
            .map(|x| self.factor(x))
            .collect::<Vec<_>>()
            .join(" * ")
    }

    fn product(&self, coeff: f64, num: &[Expr], den: &[Expr]) -> (String, Prec) {
        let form = ProductForm::of(coeff, num, den);
        let top = match form.numerator {
            Numerator::Coefficient(c) => self.lit(c),
            Numerator::Factors(f) => self.factor_list(f),
            Numerator::Negated(f) => {
                let first = paren(self.expr(&f[0]), Prec::Unary);
                if f.len() == 1 {
                    format!("-{first}")
                } else {
                    format!("-{first} * {}", self.factor_list(&f[1..]))
                }
            }
            Numerator::Scaled(k, f) => format!("{} * {}", self.lit(k), self.factor_list(f)),
        };
        if form.denominator.is_empty() {
            let prec = match form.numerator {
                Numerator::Factors([one]) => self.expr(one).1,
                Numerator::Negated([_]) => Prec::Unary,
                Numerator::Coefficient(c) if c < 0.0 => Prec::Unary,
                Numerator::Coefficient(_) => Prec::Atom,
                _ => Prec::Product,
            };
            return (top, prec);
        }
        let bottom = match form.denominator {
            [one] => paren(self.expr(one), Prec::Unary),
            many => format!("({})", self.factor_list(many)),
        };
        (format!("{top} / {bottom}"), Prec::Product)
    }
}

/// The C struct for a struct input: its fields in the order the input lists them, each an
/// array as deep as its indices go.
fn struct_definition(
    type_name: &str,
    fields: &[(crate::FieldPath, Symbol)],
    scalar: Scalar,
) -> String {
    let mut order: Vec<(String, Vec<usize>)> = Vec::new();
    for (path, _) in fields {
        let dims: Vec<usize> = path.indices.iter().map(|i| i + 1).collect();
        match order.iter_mut().find(|(f, _)| *f == path.field) {
            Some((_, d)) => {
                for (k, n) in dims.iter().enumerate() {
                    if let Some(x) = d.get_mut(k) {
                        *x = (*x).max(*n);
                    }
                }
            }
            None => order.push((path.field.clone(), dims)),
        }
    }
    let mut s = format!("typedef struct {type_name} {{\n");
    for (field, dims) in order {
        let dims: String = dims.iter().map(|n| format!("[{n}]")).collect();
        let _ = writeln!(s, "    {} {field}{dims};", c_type(scalar));
    }
    let _ = writeln!(s, "}} {type_name};");
    s
}

/// Generates the header and source of `functions` (all of whose expressions live in
/// `g`), in C99. A pure function of its inputs, like [`crate::generate`].
pub fn generate_c(g: &Graph, functions: &[Function], options: &COptions) -> Result<CFiles> {
    if !crate::check::is_identifier(&options.prefix) && !options.prefix.is_empty() {
        return Err(Error::InvalidName(format!("prefix `{}`", options.prefix)));
    }
    let mut lead = vec![format!(
        "/* @generated by pgk-codegen {}. Do not edit by hand.",
        env!("CARGO_PKG_VERSION")
    )];
    lead.extend(
        options
            .header
            .iter()
            .map(|h| format!(" * {}", comment_text(h))),
    );
    if options.scalar == Scalar::F32 {
        lead.push(" * Scalar type float: every constant rounded to the nearest float.".into());
    }
    lead.push(" *".into());
    lead.push(" * Operation counts (shared subexpressions counted once per function):".into());
    let mut types: Vec<(String, String)> = Vec::new();
    let mut prototypes = Vec::new();
    let mut bodies = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for f in functions {
        if !seen.insert(f.name.as_str()) {
            return Err(Error::InvalidName(format!(
                "function `{}` appears twice",
                f.name
            )));
        }
        let Checked { program, names } = check(g, f, &keyword)?;
        lead.push(format!(
            " *   {}{}: {}",
            options.prefix, f.name, program.ops
        ));
        for inp in &f.inputs {
            if let Input::Struct { ty, fields, .. } = inp {
                let c_type = format!("{}{}", options.prefix, ty.to_lowercase());
                if !types.iter().any(|(t, _)| *t == c_type) {
                    let def = struct_definition(&c_type, fields, options.scalar);
                    types.push((c_type.clone(), def));
                }
            }
        }
        crate::emit::check_range(f, &program, options.scalar)?;
        let (proto, body) = function(f, &program, &names, &options.prefix, options.scalar);
        prototypes.push(proto);
        bodies.push(body);
    }
    lead.push(" */".into());
    let lead = lead.join("\n");
    let guard: String = options
        .header_name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    let mut header = format!("{lead}\n\n#ifndef {guard}_H\n#define {guard}_H\n\n");
    header.push_str(
        "#ifdef __cplusplus\n#define PGK_RESTRICT __restrict\nextern \"C\" {\n#else\n\
         #define PGK_RESTRICT restrict\n#endif\n\n",
    );
    for (_, def) in &types {
        header.push_str(def);
        header.push('\n');
    }
    for p in &prototypes {
        header.push_str(p);
        header.push_str(";\n\n");
    }
    header.push_str("#ifdef __cplusplus\n}\n#endif\n\n#endif\n");
    let mut source = format!(
        "{lead}\n\n#include \"{}.h\"\n\n#include <math.h>\n\n",
        options.header_name
    );
    for b in &bodies {
        source.push_str(b);
        source.push('\n');
    }
    Ok(CFiles { header, source })
}

/// One function's prototype (with its documentation) and definition.
fn function(
    f: &Function,
    prog: &Program,
    names: &FxHashMap<Symbol, Name>,
    prefix: &str,
    scalar: Scalar,
) -> (String, String) {
    let ty = c_type(scalar);
    let c_names: FxHashMap<Symbol, String> = names
        .iter()
        .map(|(&s, n)| {
            let text = match n {
                Name::Element { input, index } => format!("{input}_{index}"),
                Name::Field { input, path } => {
                    let idx: String = path.indices.iter().map(|i| format!("[{i}]")).collect();
                    format!("{input}->{}{idx}", path.field)
                }
                Name::Binding(b) => b.clone(),
            };
            (s, text)
        })
        .collect();
    let mut params = Vec::new();
    let mut prologue = String::new();
    for inp in &f.inputs {
        match inp {
            Input::Array { name, symbols } => {
                params.push(format!("const {ty} *{name}"));
                let mut any = false;
                for (i, s) in symbols.iter().enumerate() {
                    let mine = names[s]
                        == Name::Element {
                            input: name.clone(),
                            index: i,
                        };
                    if mine && prog.used_symbols.contains(s) {
                        let _ = writeln!(prologue, "    const {ty} {name}_{i} = {name}[{i}];");
                        any = true;
                    }
                }
                if !any {
                    let _ = writeln!(prologue, "    (void){name};");
                }
            }
            Input::Struct { name, ty, fields } => {
                params.push(format!("const {prefix}{} *{name}", ty.to_lowercase()));
                if !fields.iter().any(|(_, s)| prog.used_symbols.contains(s)) {
                    let _ = writeln!(prologue, "    (void){name};");
                }
            }
        }
    }
    for o in &f.outputs {
        params.push(format!("{ty} *PGK_RESTRICT {}", o.name));
    }
    let mut doc = String::from("/*\n");
    for l in f.doc.lines() {
        let _ = writeln!(doc, " * {}", comment_text(l));
    }
    for o in &f.outputs {
        let _ = writeln!(
            doc,
            " * - `{}` ({} values): {}",
            o.name,
            o.values.len(),
            comment_text(&o.doc)
        );
    }
    let _ = writeln!(doc, " * Operation count: {}.\n */", prog.ops);
    let signature = format!("void {prefix}{}({})", f.name, params.join(", "));
    let pr = Printer {
        names: &c_names,
        scalar,
    };
    let (sin, cos) = (math_name("sin", scalar), math_name("cos", scalar));
    let mut body = format!("{signature}\n{{\n{prologue}");
    for s in &prog.stmts {
        let e = pr.expr(&s.expr).0;
        match s.def {
            Def::One(t) => {
                let _ = writeln!(body, "    const {ty} t{t} = {e};");
            }
            Def::Bind(sym) => {
                let _ = writeln!(body, "    const {ty} {} = {e};", c_names[&sym]);
            }
            Def::SinCos(a, b) => {
                // One argument, evaluated once; compilers fuse sin and cos of it.
                let _ = writeln!(body, "    const {ty} t{a}_arg = {e};");
                let _ = writeln!(body, "    const {ty} t{a} = {sin}(t{a}_arg);");
                let _ = writeln!(body, "    const {ty} t{b} = {cos}(t{a}_arg);");
            }
        }
    }
    for (o, exprs) in f.outputs.iter().zip(&prog.outputs) {
        for (i, e) in exprs.iter().enumerate() {
            let _ = writeln!(body, "    {}[{i}] = {};", o.name, pr.expr(e).0);
        }
    }
    body.push_str("}\n");
    (format!("{doc}{signature}"), body)
}
