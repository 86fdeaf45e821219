//! The C backend: the program the Rust emitter prints, printed as C99, a header and a
//! source. Same checks and names ([`crate::check`]), same lowering, and every sum and
//! product written as its [`SumForm`] / [`ProductForm`], so the operation counts in the
//! header are the C code's as much as the Rust code's. No allocation, nothing from libc but
//! `math.h`, outputs `restrict`-qualified, `extern "C"` guards so that C++ includes it.
//! Whatever text and names the caller passes, the files compile or are refused: comment
//! text is escaped where C or C++ would read something in it, and the header name, the
//! prefix and the names they make are checked ([`check_header_name`], [`check_prefix`]).

use std::fmt::Write as _;

use pgk_symbolic::{Graph, Symbol};
use rustc_hash::FxHashMap;

use crate::check::{Checked, Name, check, is_identifier};
use crate::program::{Def, Expr, Lead, Numerator, ProductForm, Program, Sign, SumForm, Unary, Var};
use crate::{Error, Function, Input, Result, Scalar};

/// Options of the C backend.
#[derive(Clone, Debug)]
pub struct COptions {
    /// Prefix of every function and type (`pgk_`): `mass_matrix` becomes `pgk_mass_matrix`
    /// ([`check_prefix`]).
    pub prefix: String,
    /// The header's file name without `.h` (the source includes it; its guard is made
    /// from it; [`check_header_name`]).
    pub header_name: String,
    /// Extra lines for both files' leading comment, any text (escaped as
    /// [`generate_c`] says).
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

/// The keywords of C (to C23) and of C++ (to C++23, with the alternative tokens such as
/// `and`), whose names the header must avoid, as C and as C++. (The C keywords that begin
/// with `_` and a capital letter are reserved names, refused as such.)
const KEYWORDS: &[&str] = &[
    "alignas",
    "alignof",
    "and",
    "and_eq",
    "asm",
    "auto",
    "bitand",
    "bitor",
    "bool",
    "break",
    "case",
    "catch",
    "char",
    "char16_t",
    "char32_t",
    "char8_t",
    "class",
    "co_await",
    "co_return",
    "co_yield",
    "compl",
    "concept",
    "const",
    "const_cast",
    "consteval",
    "constexpr",
    "constinit",
    "continue",
    "decltype",
    "default",
    "delete",
    "do",
    "double",
    "dynamic_cast",
    "else",
    "enum",
    "explicit",
    "export",
    "extern",
    "false",
    "float",
    "for",
    "friend",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "mutable",
    "namespace",
    "new",
    "noexcept",
    "not",
    "not_eq",
    "nullptr",
    "operator",
    "or",
    "or_eq",
    "private",
    "protected",
    "public",
    "register",
    "reinterpret_cast",
    "requires",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "static_assert",
    "static_cast",
    "struct",
    "switch",
    "template",
    "this",
    "thread_local",
    "throw",
    "true",
    "try",
    "typedef",
    "typeid",
    "typename",
    "typeof",
    "typeof_unqual",
    "union",
    "unsigned",
    "using",
    "virtual",
    "void",
    "volatile",
    "wchar_t",
    "while",
    "xor",
    "xor_eq",
];

/// The macro the header defines, and the object-like macros of C99's `<math.h>`, which
/// the source includes: no name of the generated code may be replaced by one.
const MACROS: &[&str] = &[
    "PGK_RESTRICT",
    "INFINITY",
    "NAN",
    "HUGE_VAL",
    "HUGE_VALF",
    "HUGE_VALL",
    "FP_INFINITE",
    "FP_NAN",
    "FP_NORMAL",
    "FP_SUBNORMAL",
    "FP_ZERO",
    "FP_FAST_FMA",
    "FP_ILOGB0",
    "FP_ILOGBNAN",
    "MATH_ERRNO",
    "MATH_ERREXCEPT",
    "math_errhandling",
];

/// The functions of C99's `<math.h>` that take and return `double` (each also has a
/// `float` twin with the suffix `f` and a `long double` one with `l`), and POSIX's Bessel
/// functions: names no function or type of the generated code may take, since the
/// source declares them all by including the header.
const MATH_FUNCTIONS: &[&str] = &[
    "acos",
    "acosh",
    "asin",
    "asinh",
    "atan",
    "atan2",
    "atanh",
    "cbrt",
    "ceil",
    "copysign",
    "cos",
    "cosh",
    "erf",
    "erfc",
    "exp",
    "exp2",
    "expm1",
    "fabs",
    "fdim",
    "floor",
    "fma",
    "fmax",
    "fmin",
    "fmod",
    "frexp",
    "hypot",
    "ilogb",
    "ldexp",
    "lgamma",
    "llrint",
    "llround",
    "log",
    "log10",
    "log1p",
    "log2",
    "logb",
    "lrint",
    "lround",
    "modf",
    "nan",
    "nearbyint",
    "nextafter",
    "nexttoward",
    "pow",
    "remainder",
    "remquo",
    "rint",
    "round",
    "scalbln",
    "scalbn",
    "sin",
    "sinh",
    "sqrt",
    "tan",
    "tanh",
    "tgamma",
    "trunc",
    "j0",
    "j1",
    "jn",
    "y0",
    "y1",
    "yn",
];

/// Whether `name` is one of [`MATH_FUNCTIONS`], its `f` or its `l` twin.
fn math_function(name: &str) -> bool {
    let base = |n: &str| MATH_FUNCTIONS.contains(&n);
    base(name)
        || [name.strip_suffix('f'), name.strip_suffix('l')]
            .into_iter()
            .flatten()
            .any(base)
}

/// Whether C or C++ reserves `name` to the implementation: it begins with `_` and a
/// capital letter, or holds `__` (C reserves a leading `__`, C++ one anywhere).
fn reserved(name: &str) -> bool {
    name.contains("__")
        || name.starts_with('_') && name.chars().nth(1).is_some_and(|c| c.is_ascii_uppercase())
}

/// The names the generated C cannot use for a function, a parameter, a field or a
/// binding: the keywords of C and C++, the reserved names, the macros it sees and
/// the `<math.h>` functions a body calls (a local of that name would hide them).
fn keyword(name: &str) -> bool {
    KEYWORDS.contains(&name)
        || MACROS.contains(&name)
        || reserved(name)
        || ["sqrt", "sin", "cos", "pow"]
            .iter()
            .any(|f| name == *f || name.strip_suffix('f') == Some(f))
}

/// Why `name` cannot be a name at file scope, the prefix put before it, or `None`.
fn file_scope_problem(name: &str) -> Option<&'static str> {
    if !is_identifier(name) {
        Some("is not an identifier")
    } else if name.starts_with('_') {
        Some("begins with `_`, which C reserves at file scope")
    } else if math_function(name) {
        Some("is a function of <math.h>")
    } else if keyword(name) {
        Some("is a keyword or reserved in C or C++")
    } else {
        None
    }
}

/// What the refusal of a name that is not an identifier says.
pub const NOT_AN_IDENTIFIER: &str = "letters, digits and `_` only, not starting with a digit";

/// Headers a file `NAME.h` could shadow when its directory is on the include path: each
/// with what it is.
const SYSTEM_HEADERS: &[(&str, &[&str])] = &[
    (
        // C89 to C23.
        "C standard header",
        &[
            "assert",
            "complex",
            "ctype",
            "errno",
            "fenv",
            "float",
            "inttypes",
            "iso646",
            "limits",
            "locale",
            "math",
            "setjmp",
            "signal",
            "stdalign",
            "stdarg",
            "stdatomic",
            "stdbit",
            "stdbool",
            "stdckdint",
            "stddef",
            "stdint",
            "stdio",
            "stdlib",
            "stdnoreturn",
            "string",
            "tgmath",
            "threads",
            "time",
            "uchar",
            "wchar",
            "wctype",
        ],
    ),
    (
        // POSIX.1-2008 and -2024, those not in a directory (sys/, arpa/, net/, netinet/).
        "POSIX header",
        &[
            "aio",
            "cpio",
            "devctl",
            "dirent",
            "dlfcn",
            "endian",
            "fcntl",
            "fmtmsg",
            "fnmatch",
            "ftw",
            "glob",
            "grp",
            "iconv",
            "langinfo",
            "libgen",
            "libintl",
            "monetary",
            "mqueue",
            "ndbm",
            "netdb",
            "nl_types",
            "poll",
            "pthread",
            "pwd",
            "regex",
            "sched",
            "search",
            "semaphore",
            "spawn",
            "strings",
            "stropts",
            "syslog",
            "tar",
            "termios",
            "trace",
            "ulimit",
            "unistd",
            "utime",
            "utmpx",
            "wordexp",
        ],
    ),
    (
        // What <math.h> itself includes with glibc and musl (features.h), macOS
        // (Availability.h) and Windows (corecrt*.h, vcruntime.h, sal.h, vadefs.h), and a
        // few every platform has.
        "system header",
        &[
            "features",
            "Availability",
            "AvailabilityMacros",
            "corecrt",
            "corecrt_math",
            "vcruntime",
            "sal",
            "concurrencysal",
            "vadefs",
            "alloca",
            "malloc",
            "memory",
            "windows",
            "intrin",
        ],
    ),
];

/// Windows' device names, which no file (whatever its extension) can have there.
const WINDOWS_DEVICES: &[&str] = &[
    "con", "prn", "aux", "nul", "com1", "com2", "com3", "com4", "com5", "com6", "com7", "com8",
    "com9", "lpt1", "lpt2", "lpt3", "lpt4", "lpt5", "lpt6", "lpt7", "lpt8", "lpt9",
];

/// The include guard of the header `name`: `name` in capitals, then `_H`.
fn guard(name: &str) -> String {
    format!("{}_H", name.to_ascii_uppercase())
}

/// Checks `name` as [`COptions::header_name`]: the generated files are `NAME.h` and
/// `NAME.c`, the source includes `"NAME.h"`, and the header's guard is `NAME_H` in
/// capitals. So the name must be an identifier, not a keyword of C or C++, give no
/// reserved guard (no leading `_`, no `__`), and not be the name of a header of the C
/// standard, of POSIX or of the system, in any case (a case-insensitive file system finds
/// `Math.h` for `<math.h>`): with the output directory on the include path, the generated
/// file would be included in its place. Nor a device name of Windows. The error is the
/// reason, phrased to follow the name (`math: names the C standard header <math.h>, …`).
pub fn check_header_name(name: &str) -> std::result::Result<(), String> {
    if !is_identifier(name) {
        return Err(NOT_AN_IDENTIFIER.into());
    }
    if KEYWORDS.contains(&name) {
        return Err("a keyword of C or C++; choose another name".into());
    }
    let guard = guard(name);
    if name.starts_with('_') {
        return Err(format!(
            "begins with `_`, and its include guard `{guard}` is a name C reserves to the implementation; choose another name"
        ));
    }
    if name.contains("__") {
        return Err(format!(
            "holds `__`, and its include guard `{guard}` is a name C++ reserves to the implementation; choose another name"
        ));
    }
    for &(kind, headers) in SYSTEM_HEADERS {
        if let Some(h) = headers.iter().find(|h| h.eq_ignore_ascii_case(name)) {
            let case = if *h == name {
                ""
            } else {
                " on a case-insensitive file system"
            };
            return Err(format!(
                "names the {kind} <{h}.h>, which the generated {name}.h would shadow{case}; choose another name"
            ));
        }
    }
    if WINDOWS_DEVICES.iter().any(|d| d.eq_ignore_ascii_case(name)) {
        return Err(format!(
            "is the Windows device {}, so Windows cannot create {name}.h; choose another name",
            name.to_ascii_uppercase()
        ));
    }
    Ok(())
}

/// Checks `prefix` as [`COptions::prefix`], which begins every function and type name of
/// the generated code: empty, or an identifier that does not begin with `_` (C reserves
/// such names at file scope) and holds no `__` (C++ reserves those). The names it makes
/// are checked too, by [`generate_c`]. The error is the reason, phrased to follow the
/// prefix.
pub fn check_prefix(prefix: &str) -> std::result::Result<(), String> {
    if prefix.is_empty() {
        Ok(())
    } else if !is_identifier(prefix) {
        Err(NOT_AN_IDENTIFIER.into())
    } else if prefix.starts_with('_') {
        Err("begins with `_`, and C reserves the names it would begin at file scope to the implementation; choose another prefix".into())
    } else if prefix.contains("__") {
        Err("holds `__`, and C++ reserves the names it would be part of to the implementation; choose another prefix".into())
    } else {
        Ok(())
    }
}

/// `text` made safe for a line of a `/* … */` comment, in C (with trigraphs, as
/// `-std=c99` reads them) and in C++: [`crate::emit::comment_text`] (control, format and
/// other unprintable characters escaped as `\r`, `\u{1b}`, `\u{202e}`, so no line break,
/// NUL or bidirectional override reaches the file), and, in the same `\u{…}` notation,
/// the `*` of a `/*` (which `-Wcomment` refuses), the `/` of a `*/` (which would end the
/// comment), the second `?` of a trigraph (`??/` is a backslash) and a backslash that
/// ends the line (which would join the next line to this one). Everything else, `//`
/// and the backslashes of a Windows path included, is kept.
fn comment_text(text: &str) -> String {
    let chars: Vec<char> = crate::emit::comment_text(text).chars().collect();
    let mut out = String::with_capacity(chars.len());
    let mut last = None;
    for (i, &c) in chars.iter().enumerate() {
        let rest = &chars[i + 1..];
        let escape = match c {
            '*' => last == Some('/'),
            '/' => last == Some('*'),
            '?' => last == Some('?') && rest.first().is_some_and(|n| "=(/)'<!>-".contains(*n)),
            '\\' => rest.iter().all(|n| n.is_ascii_whitespace()),
            _ => false,
        };
        if escape {
            let _ = write!(out, "\\u{{{:x}}}", u32::from(c));
            last = Some('}');
        } else {
            out.push(c);
            last = Some(c);
        }
    }
    out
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
///
/// Whatever the options and documentation strings hold, the files compile (as C99 with
/// `-Wall -Wextra -pedantic`, the header as C++ too): the header name and prefix are
/// checked ([`check_header_name`], [`check_prefix`]), as is every name they make, and
/// the text that reaches a comment (header lines, function and output documentation) is
/// escaped where it would mean something there: control and format characters, `/*`,
/// `*/`, trigraphs, a backslash at the end of a line.
pub fn generate_c(g: &Graph, functions: &[Function], options: &COptions) -> Result<CFiles> {
    check_header_name(&options.header_name).map_err(|why| {
        Error::InvalidName(format!("header name `{}`: {why}", options.header_name))
    })?;
    check_prefix(&options.prefix)
        .map_err(|why| Error::InvalidName(format!("prefix `{}`: {why}", options.prefix)))?;
    // What the prefix makes: every function and type name, at file scope.
    let file_scope = |name: String, what: &str| match file_scope_problem(&name) {
        Some(why) => Err(Error::InvalidName(format!("{what} `{name}` {why}"))),
        None => Ok(name),
    };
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
        file_scope(format!("{}{}", options.prefix, f.name), "function")?;
        lead.push(format!(
            " *   {}{}: {}",
            options.prefix, f.name, program.ops
        ));
        for inp in &f.inputs {
            if let Input::Struct { ty, fields, .. } = inp {
                let c_type =
                    file_scope(format!("{}{}", options.prefix, ty.to_lowercase()), "type")?;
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
    let guard = guard(&options.header_name);
    let mut header = format!("{lead}\n\n#ifndef {guard}\n#define {guard}\n\n");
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
