//! Emission: straight-line programs to Rust tokens (`quote!`), checked by parsing them
//! with `syn`, formatted by `prettyplease`.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use rustc_hash::{FxHashMap, FxHashSet};

use pgk_symbolic::{Graph, OpCount, Symbol};

use crate::check::{Checked, Name, check};
use crate::lower::lower;
use crate::program::{Def, Expr, Lead, MathFn, Numerator, ProductForm, Sign, SumForm, Unary, Var};
use crate::varying::Varying;
use crate::{Error, Function, Input, Math, Options, Result, Scalar};

/// Functions of at most this many operations are marked `#[inline]`.
const INLINE_MAX_OPS: usize = 100;

/// How a function's values are held: one state per call in a scalar type, or one state
/// per lane of the type `Lane` ([`crate::LaneOptions`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Layout {
    /// `f64` or `f32` values, one state.
    Scalar(Scalar),
    /// `Lane` values for everything that depends on an array input, `f64` for the rest.
    Lanes,
}

impl Layout {
    /// The scalar type of the arithmetic and the literals.
    fn scalar(self) -> Scalar {
        match self {
            Layout::Scalar(s) => s,
            Layout::Lanes => Scalar::F64,
        }
    }

    /// The element type of the array inputs and outputs.
    fn element_type(self) -> Ident {
        match self {
            Layout::Scalar(s) => scalar_type(s),
            Layout::Lanes => format_ident!("Lane"),
        }
    }
}

/// Operator precedence of an emitted expression, lowest first.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Unary,
    Atom,
}

struct Emitter<'a> {
    names: &'a FxHashMap<Symbol, TokenStream>,
    scalar: Scalar,
}

/// A literal of `scalar` for the program's constant `v`: for `f64` the shortest literal
/// that reads back as `v`; for `f32` the shortest that reads back as `v as f32`, the
/// correctly rounded nearest `f32` (a literal printed from `v`'s decimal form would be
/// rounded twice).
fn lit(v: f64, scalar: Scalar) -> TokenStream {
    let l = match scalar {
        Scalar::F64 => Literal::f64_unsuffixed(v.abs()),
        Scalar::F32 => Literal::f32_unsuffixed((v as f32).abs()),
    };
    if v < 0.0 { quote!(-#l) } else { quote!(#l) }
}

/// The type's token, `f64` or `f32`.
fn scalar_type(scalar: Scalar) -> Ident {
    format_ident!("{}", scalar.name())
}

fn temp(n: usize) -> Ident {
    format_ident!("t{}", n)
}

fn paren(t: (TokenStream, Prec), min: Prec) -> TokenStream {
    if t.1 < min {
        let inner = t.0;
        quote!((#inner))
    } else {
        t.0
    }
}

impl Emitter<'_> {
    fn lit(&self, v: f64) -> TokenStream {
        lit(v, self.scalar)
    }

    fn var(&self, v: Var) -> TokenStream {
        match v {
            Var::Sym(s) => self.names[&s].clone(),
            Var::Temp(n) => {
                let t = temp(n);
                quote!(#t)
            }
        }
    }

    fn expr(&self, e: &Expr) -> (TokenStream, Prec) {
        match e {
            Expr::Const(c) => (
                self.lit(*c),
                if *c < 0.0 { Prec::Unary } else { Prec::Atom },
            ),
            Expr::Var(v) => (self.var(*v), Prec::Atom),
            Expr::Sum { terms, constant } => self.sum(terms, *constant),
            Expr::Product { coeff, num, den } => self.product(*coeff, num, den),
            Expr::Call(f, a) => {
                let a = self.expr(a).0;
                let t = match f {
                    Unary::Sqrt => quote!(sqrt(#a)),
                    Unary::Sin => quote!(sin(#a)),
                    Unary::Cos => quote!(cos(#a)),
                };
                (t, Prec::Atom)
            }
            Expr::Powf { base, exponent } => {
                let a = self.expr(base).0;
                let p = self.lit(*exponent);
                (quote!(powf(#a, #p)), Prec::Atom)
            }
        }
    }

    /// `k·e` with `k > 0`.
    fn scaled(&self, k: f64, e: &Expr) -> TokenStream {
        if k == 1.0 {
            return paren(self.expr(e), Prec::Sum);
        }
        let l = self.lit(k);
        let t = self.factor(e);
        quote!(#l * #t)
    }

    /// A sum, written as its [`SumForm`].
    fn sum(&self, terms: &[(f64, Expr)], constant: f64) -> (TokenStream, Prec) {
        let form = SumForm::of(terms, constant);
        let mut out = match form.lead {
            Lead::Positive(t) => self.scaled(t.k, t.expr),
            Lead::Negated(e) => {
                let t = paren(self.expr(e), Prec::Unary);
                quote!(-#t)
            }
            Lead::Negative(k, e) => {
                let l = self.lit(k);
                let t = self.factor(e);
                quote!(#l * #t)
            }
            Lead::Constant(c) => self.lit(c),
        };
        let join = |out: TokenStream, sign: Sign, t: TokenStream| match sign {
            Sign::Plus => quote!(#out + #t),
            Sign::Minus => quote!(#out - #t),
        };
        for (sign, t) in &form.rest {
            out = join(out, *sign, self.scaled(t.k, t.expr));
        }
        if let Some((sign, c)) = form.constant {
            out = join(out, sign, self.lit(c));
        }
        (out, Prec::Sum)
    }

    /// A factor of a product: a product without denominator is written without
    /// parentheses (`a * b * c`), which only re-associates the multiplications.
    fn factor(&self, x: &Expr) -> TokenStream {
        match x {
            Expr::Product { den, .. } if den.is_empty() => paren(self.expr(x), Prec::Product),
            _ => paren(self.expr(x), Prec::Unary),
        }
    }

    fn factor_list(&self, xs: &[Expr]) -> TokenStream {
        let mut out = TokenStream::new();
        for (i, x) in xs.iter().enumerate() {
            let t = self.factor(x);
            out = if i == 0 { t } else { quote!(#out * #t) };
        }
        out
    }

    /// A product, written as its [`ProductForm`].
    fn product(&self, coeff: f64, num: &[Expr], den: &[Expr]) -> (TokenStream, Prec) {
        let form = ProductForm::of(coeff, num, den);
        let top = match form.numerator {
            Numerator::Coefficient(c) => self.lit(c),
            Numerator::Factors(f) => self.factor_list(f),
            Numerator::Negated(f) => {
                let first = paren(self.expr(&f[0]), Prec::Unary);
                if f.len() == 1 {
                    quote!(-#first)
                } else {
                    let rest = self.factor_list(&f[1..]);
                    quote!(-#first * #rest)
                }
            }
            Numerator::Scaled(k, f) => {
                let l = self.lit(k);
                let f = self.factor_list(f);
                quote!(#l * #f)
            }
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
            many => {
                let d = self.factor_list(many);
                quote!((#d))
            }
        };
        (quote!(#top / #bottom), Prec::Product)
    }
}

/// One generated function: its tokens and its operation count.
pub(crate) struct Emitted {
    pub(crate) tokens: TokenStream,
    pub(crate) ops: OpCount,
    pub(crate) math: Vec<MathFn>,
}

fn ident(name: &str) -> Result<Ident> {
    syn::parse_str::<Ident>(name)
        .map_err(|_| Error::InvalidName(format!("`{name}` is not a Rust identifier")))
}

/// The checks and the lowering of `f`, once for every scalar type it is printed in.
fn prepare(g: &Graph, f: &Function) -> Result<Checked> {
    let rust_keyword = |n: &str| syn::parse_str::<Ident>(n).is_err();
    check(g, f, &rust_keyword)
}

/// Refuses a program whose constants `scalar` cannot hold (finite constants that round to
/// an infinity, or from non-zero to zero).
pub(crate) fn check_range(
    f: &Function,
    prog: &crate::program::Program,
    scalar: Scalar,
) -> Result<()> {
    if scalar == Scalar::F64 {
        return Ok(());
    }
    let holds = |v: f64| {
        let r = v as f32;
        r.is_finite() && (r != 0.0 || v == 0.0)
    };
    match prog.constants().into_iter().find(|&v| !holds(v)) {
        Some(value) => Err(Error::ConstantOutOfRange {
            function: f.name.clone(),
            value,
            scalar,
        }),
        None => Ok(()),
    }
}

/// The tokens of `f` in `layout`.
pub(crate) fn emit_function(f: &Function, checked: &Checked, layout: Layout) -> Result<Emitted> {
    let Checked {
        program: prog,
        names,
    } = checked;
    let scalar = layout.scalar();
    check_range(f, prog, scalar)?;
    let ty = layout.element_type();
    let fname = ident(&f.name)?;
    let mut provided: FxHashMap<Symbol, TokenStream> = FxHashMap::default();
    for (&s, name) in names {
        let t = match name {
            Name::Element { input, index } => {
                let v = format_ident!("{}_{}", input, index);
                quote!(#v)
            }
            Name::Field { input, path } => {
                let base = ident(input)?;
                let field = ident(&path.field)?;
                let idx = path.indices.iter().map(|&i| Literal::usize_unsuffixed(i));
                quote!(#base.#field #([#idx])*)
            }
            Name::Binding(n) => {
                let v = ident(n)?;
                quote!(#v)
            }
        };
        provided.insert(s, t);
    }

    let em = Emitter {
        names: &provided,
        scalar,
    };

    let mut sig = Vec::new();
    let mut prologue = Vec::new();
    for inp in &f.inputs {
        match inp {
            Input::Array { name, symbols } => {
                let n = Literal::usize_unsuffixed(symbols.len());
                let used: Vec<bool> = symbols
                    .iter()
                    .enumerate()
                    .map(|(i, s)| {
                        prog.used_symbols.contains(s)
                            && names[s]
                                == Name::Element {
                                    input: name.clone(),
                                    index: i,
                                }
                    })
                    .collect();
                if used.iter().any(|&u| u) {
                    let p = ident(name)?;
                    sig.push(quote!(#p: &[#ty; #n]));
                    let pats = used.iter().enumerate().map(|(i, &u)| {
                        if u {
                            let v = format_ident!("{}_{}", name, i);
                            quote!(#v)
                        } else {
                            quote!(_)
                        }
                    });
                    prologue.push(quote!(let [#(#pats),*] = *#p;));
                } else {
                    let p = format_ident!("_{}", name);
                    sig.push(quote!(#p: &[#ty; #n]));
                }
            }
            Input::Struct { name, ty, fields } => {
                let ty: syn::Type = syn::parse_str(ty)
                    .map_err(|_| Error::InvalidName(format!("type `{ty}` of `{name}`")))?;
                let used = fields.iter().any(|(_, s)| prog.used_symbols.contains(s));
                let p = if used {
                    ident(name)?
                } else {
                    format_ident!("_{}", name)
                };
                sig.push(quote!(#p: &#ty));
            }
        }
    }
    for o in &f.outputs {
        let p = ident(&o.name)?;
        let n = Literal::usize_unsuffixed(o.values.len());
        sig.push(quote!(#p: &mut [#ty; #n]));
    }

    let mut body = Vec::new();
    for s in &prog.stmts {
        match s.def {
            Def::One(t) => {
                let t = temp(t);
                let e = em.expr(&s.expr).0;
                body.push(quote!(let #t = #e;));
            }
            Def::Bind(sym) => {
                let t = &provided[&sym];
                let e = em.expr(&s.expr).0;
                body.push(quote!(let #t = #e;));
            }
            Def::SinCos(a, b) => {
                let (a, b) = (temp(a), temp(b));
                let e = em.expr(&s.expr).0;
                body.push(quote!(let (#a, #b) = sin_cos(#e);));
            }
        }
    }
    // In lanes, an output that depends on no array input is an `f64`, put in every lane.
    let varying = (layout == Layout::Lanes).then(|| Varying::of(prog, names));
    for (o, exprs) in f.outputs.iter().zip(&prog.outputs) {
        let p = ident(&o.name)?;
        for (i, e) in exprs.iter().enumerate() {
            let splat = varying.as_ref().is_some_and(|v| !v.expr(e));
            let e = em.expr(e).0;
            let i = Literal::usize_unsuffixed(i);
            body.push(if splat {
                quote!(#p[#i] = Lane::from(#e);)
            } else {
                quote!(#p[#i] = #e;)
            });
        }
    }

    let mut docs: Vec<String> = f.doc.lines().map(|l| format!(" {l}")).collect();
    docs.push(String::new());
    for o in &f.outputs {
        docs.push(format!(
            " - `{}` ({} values): {}",
            o.name,
            o.values.len(),
            o.doc
        ));
    }
    docs.push(String::new());
    if layout == Layout::Lanes {
        docs.push(
            " Batched: one state per lane of every `Lane` value, each lane computed as the \
             scalar function computes it."
                .to_owned(),
        );
        docs.push(String::new());
    }
    docs.push(format!(" Operation count: {}.", prog.ops));
    let docs = docs.iter().map(|d| quote!(#[doc = #d]));
    // Small functions may be inlined into their callers; large ones are better called,
    // so that a caller dispatching over several of them stays small.
    // Over lanes every function is inlined into its caller: the including crate wraps
    // each in copies compiled for different instruction sets (`#[target_feature]`), and a
    // function compiles with its caller's features only when inlined into it.
    let inline = if layout == Layout::Lanes {
        quote!(#[inline(always)])
    } else if prog.ops.total() <= INLINE_MAX_OPS {
        quote!(#[inline])
    } else {
        quote!()
    };
    let tokens = quote! {
        #(#docs)*
        #inline
        pub fn #fname(#(#sig),*) {
            #(#prologue)*
            #(#body)*
        }
    };
    Ok(Emitted {
        tokens,
        ops: prog.ops,
        math: prog.math.clone(),
    })
}

fn math_prelude(used: &[MathFn], math: &Math, scalar: Scalar) -> TokenStream {
    let t = scalar_type(scalar);
    // libm's name of each function for the scalar: `sqrt` / `sqrtf`, ….
    let libm_fn = |double: &str| match scalar {
        Scalar::F64 => format_ident!("{}", double),
        Scalar::F32 => format_ident!("{}f", double),
    };
    let mut out = TokenStream::new();
    for f in used {
        let (std, libm) = match f {
            MathFn::Sqrt | MathFn::Sin | MathFn::Cos => {
                let (name, libm_name) = match f {
                    MathFn::Sqrt => (format_ident!("sqrt"), libm_fn("sqrt")),
                    MathFn::Sin => (format_ident!("sin"), libm_fn("sin")),
                    _ => (format_ident!("cos"), libm_fn("cos")),
                };
                (
                    quote!(
                        fn #name(x: #t) -> #t {
                            x.#name()
                        }
                    ),
                    quote!(
                        fn #name(x: #t) -> #t {
                            libm::#libm_name(x)
                        }
                    ),
                )
            }
            MathFn::SinCos => {
                let libm_name = libm_fn("sincos");
                (
                    quote!(
                        fn sin_cos(x: #t) -> (#t, #t) {
                            x.sin_cos()
                        }
                    ),
                    quote!(
                        fn sin_cos(x: #t) -> (#t, #t) {
                            libm::#libm_name(x)
                        }
                    ),
                )
            }
            MathFn::Powf => {
                let libm_name = match scalar {
                    Scalar::F64 => format_ident!("pow"),
                    Scalar::F32 => format_ident!("powf"),
                };
                (
                    quote!(
                        fn powf(x: #t, y: #t) -> #t {
                            x.powf(y)
                        }
                    ),
                    quote!(
                        fn powf(x: #t, y: #t) -> #t {
                            libm::#libm_name(x, y)
                        }
                    ),
                )
            }
        };
        // `f64` `sin_cos` is libm's with or without `std`: one algorithm in every build,
        // which the batched `Lane::sin_cos` repeats lane by lane to the bit ([`Math`]).
        let libm_trig = *f == MathFn::SinCos && scalar == Scalar::F64;
        out.extend(match math {
            Math::Std => quote!(#[inline(always)] #std),
            Math::Libm => quote!(#[inline(always)] #libm),
            Math::StdFeature if libm_trig => quote!(#[inline(always)] #libm),
            Math::StdFeature => quote! {
                #[cfg(feature = "std")]
                #[inline(always)]
                #std
                #[cfg(not(feature = "std"))]
                #[inline(always)]
                #libm
            },
        });
    }
    out
}

/// `text` made safe for a `//` comment: every character Rust's `Debug` would escape, other
/// than quotes and the backslash, is written as its escape (`\r`, `\u{1b}`, `\u{202e}`):
/// control characters (a newline would end the comment and let the rest become code),
/// Unicode line and paragraph separators, and format characters such as the
/// bidirectional overrides, which rustc refuses in comments
/// (`text_direction_codepoint_in_comment`) and C compilers warn about. Everything else,
/// non-ASCII letters and symbols and combining marks included, is kept.
pub(crate) fn comment_text(text: &str) -> String {
    text.chars()
        .map(|c| {
            if unprintable(c) {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// Whether `Debug` escapes `c` (other than a quote or a backslash) after another
/// character: a control, separator, format, private-use or unassigned character (a
/// combining mark is escaped by `Debug` only at the start of a string).
fn unprintable(c: char) -> bool {
    let mut pair = String::from("a");
    pair.push(c);
    !matches!(c, '\\' | '\'' | '"') && pair.escape_debug().nth(1) == Some('\\')
}

/// Generates the source text of a file holding `functions`, all of whose expressions live
/// in `g`. The output is a pure function of its inputs: the same model gives the same
/// bytes on every run.
pub fn generate(g: &Graph, functions: &[Function], options: &Options) -> Result<String> {
    let mut texts = generate_each(g, functions, std::slice::from_ref(options))?;
    texts
        .pop()
        .ok_or_else(|| Error::Model("no options given".into()))
}

/// [`generate`] once per entry of `options` (for example an `f64` and an `f32` file), from
/// one check and lowering of each function: every file prints the same program.
pub fn generate_each(
    g: &Graph,
    functions: &[Function],
    options: &[Options],
) -> Result<Vec<String>> {
    let checked = prepare_all(g, functions)?;
    options
        .iter()
        .map(|o| file_text(functions, &checked, o))
        .collect()
}

/// Every function checked and lowered, its name distinct from the others'.
pub(crate) fn prepare_all(g: &Graph, functions: &[Function]) -> Result<Vec<Checked>> {
    let mut names = FxHashSet::default();
    let mut checked = Vec::with_capacity(functions.len());
    for f in functions {
        if !names.insert(f.name.as_str()) {
            return Err(Error::InvalidName(format!(
                "function `{}` appears twice",
                f.name
            )));
        }
        checked.push(prepare(g, f)?);
    }
    Ok(checked)
}

/// The `// @generated` line every file starts with.
pub(crate) fn generated_line() -> String {
    format!(
        "// @generated by pgk-codegen {}. Do not edit by hand.",
        env!("CARGO_PKG_VERSION")
    )
}

/// The text of one file: the header, the math prelude and the functions.
pub(crate) fn file_text(
    functions: &[Function],
    checked: &[Checked],
    options: &Options,
) -> Result<String> {
    let mut items = TokenStream::new();
    let mut math: Vec<MathFn> = Vec::new();
    let mut header = vec![generated_line()];
    header.extend(
        options
            .header
            .iter()
            .map(|h| format!("// {}", comment_text(h))),
    );
    if options.scalar != Scalar::F64 {
        header.push(format!(
            "// Scalar type {}: every constant rounded to the nearest {}.",
            options.scalar.name(),
            options.scalar.name()
        ));
    }
    header.push("//".to_owned());
    header
        .push("// Operation counts (shared subexpressions counted once per function):".to_owned());
    for (f, c) in functions.iter().zip(checked) {
        let e = emit_function(f, c, Layout::Scalar(options.scalar))?;
        header.push(format!("//   {}: {}", f.name, e.ops));
        items.extend(e.tokens);
        math.extend(e.math);
    }
    math.sort_unstable();
    math.dedup();
    let mut file_tokens = math_prelude(&math, &options.math, options.scalar);
    file_tokens.extend(items);
    file_string(&header, file_tokens)
}

/// The header's lines, a blank line, and the items of `tokens` checked by parsing them
/// and formatted.
pub(crate) fn file_string(header: &[String], tokens: TokenStream) -> Result<String> {
    let file: syn::File = syn::parse2(tokens).map_err(|e| Error::Syntax(e.to_string()))?;
    let mut text = header.join("\n");
    text.push_str("\n\n");
    text.push_str(&prettyplease::unparse(&file));
    Ok(text)
}

/// Operation counts of each function, without emitting code.
pub fn op_counts(g: &Graph, functions: &[Function]) -> Vec<(String, OpCount)> {
    functions
        .iter()
        .map(|f| {
            let outputs: Vec<Vec<_>> = f.outputs.iter().map(|o| o.values.clone()).collect();
            (f.name.clone(), lower(g, &f.lets, &outputs).ops)
        })
        .collect()
}
