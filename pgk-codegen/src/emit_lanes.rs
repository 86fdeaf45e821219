//! The batched printing: the program the Rust emitter prints, with every value that
//! depends on a state held in the type `Lane` (one state per SIMD lane, structure of
//! arrays; [`LaneOptions`] says what `Lane` must provide). Expressions are printed by the
//! same [`crate::emit`] code as the scalar files, so each lane performs the scalar
//! function's operations in the scalar function's order; what differs is the element type
//! of the arrays, the math prelude (over `Lane`) and the `f64` outputs put in every lane.

use proc_macro2::TokenStream;
use quote::quote;

use pgk_symbolic::Graph;

use crate::check::Checked;
use crate::emit::{
    Layout, comment_text, emit_function, file_string, file_text as scalar_file_text,
    generated_line, prepare_all,
};
use crate::program::MathFn;
use crate::{Error, Function, LaneOptions, Options, Result};

/// [`crate::generate_each`], and the batched file of `lanes` ([`LaneOptions`]: the chosen
/// functions over the type `Lane`), all from one check and lowering of each function.
/// Returns the scalar files in the order of `options`, then the batched file.
pub fn generate_with_lanes(
    g: &Graph,
    functions: &[Function],
    options: &[Options],
    lanes: &LaneOptions,
) -> Result<(Vec<String>, String)> {
    let checked = prepare_all(g, functions)?;
    let scalar = options
        .iter()
        .map(|o| scalar_file_text(functions, &checked, o))
        .collect::<Result<Vec<_>>>()?;
    let batched = file_text(functions, &checked, lanes)?;
    Ok((scalar, batched))
}

/// The math functions of the batched file, over `Lane` (an `f64` argument is put in
/// every lane first), each calling `Lane`'s method of the same name.
fn prelude(used: &[MathFn]) -> TokenStream {
    let mut out = TokenStream::new();
    for f in used {
        out.extend(match f {
            MathFn::Sqrt => quote! {
                #[inline(always)]
                fn sqrt(x: impl Into<Lane>) -> Lane {
                    Into::<Lane>::into(x).sqrt()
                }
            },
            MathFn::Sin => quote! {
                #[inline(always)]
                fn sin(x: impl Into<Lane>) -> Lane {
                    Into::<Lane>::into(x).sin()
                }
            },
            MathFn::Cos => quote! {
                #[inline(always)]
                fn cos(x: impl Into<Lane>) -> Lane {
                    Into::<Lane>::into(x).cos()
                }
            },
            MathFn::SinCos => quote! {
                #[inline(always)]
                fn sin_cos(x: impl Into<Lane>) -> (Lane, Lane) {
                    Into::<Lane>::into(x).sin_cos()
                }
            },
            MathFn::Powf => quote! {
                #[inline(always)]
                fn powf(x: impl Into<Lane>, y: f64) -> Lane {
                    Into::<Lane>::into(x).powf(y)
                }
            },
        });
    }
    out
}

/// The batched file: the header, the prelude over `Lane` and the chosen functions.
pub(crate) fn file_text(
    functions: &[Function],
    checked: &[Checked],
    options: &LaneOptions,
) -> Result<String> {
    if let Some(missing) = options
        .functions
        .iter()
        .find(|n| !functions.iter().any(|f| &f.name == *n))
    {
        return Err(Error::Model(format!(
            "no function `{missing}` to print over lanes"
        )));
    }
    let mut header = vec![generated_line()];
    header.extend(
        options
            .header
            .iter()
            .map(|h| format!("// {}", comment_text(h))),
    );
    header.extend(
        [
            "// Batched: one state per lane of the type `Lane`, which the including module",
            "// defines (pgk_codegen::LaneOptions); each function is the scalar function of",
            "// its name, printed from the same lowered program in f64.",
            "//",
            "// Operation counts (per lane; shared subexpressions counted once per function):",
        ]
        .map(str::to_owned),
    );
    let mut items = TokenStream::new();
    let mut math: Vec<MathFn> = Vec::new();
    for (f, c) in functions.iter().zip(checked) {
        if !options.functions.contains(&f.name) {
            continue;
        }
        let e = emit_function(f, c, Layout::Lanes)?;
        header.push(format!("//   {}: {}", f.name, e.ops));
        items.extend(e.tokens);
        math.extend(e.math);
    }
    math.sort_unstable();
    math.dedup();
    let mut tokens = prelude(&math);
    tokens.extend(items);
    file_string(&header, tokens)
}
