//! What every backend needs before it prints a function: the function checked (names are
//! identifiers and distinct, every symbol an output needs comes from exactly one input or
//! an earlier binding, every constant is finite), the name of each symbol in the
//! generated code, and the lowered program. One statement of these rules, so the Rust and
//! C backends refuse the same models and name the same values.

use rustc_hash::{FxHashMap, FxHashSet};

use pgk_symbolic::{Graph, Id, Node, Symbol};

use crate::lower::{lower, needed_lets};
use crate::program::Program;
use crate::{Error, FieldPath, Function, Input, Result};

/// Where a symbol's value comes from in the generated function.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Name {
    /// Element `index` of the array input `input` (read into a local `input_index`).
    Element {
        /// The input's name.
        input: String,
        /// The element.
        index: usize,
    },
    /// A number inside the struct input `input`.
    Field {
        /// The input's name.
        input: String,
        /// Where in the struct.
        path: FieldPath,
    },
    /// A binding of the function, a local named after its symbol.
    Binding(String),
}

/// A function ready for a backend.
#[derive(Clone, Debug)]
pub struct Checked {
    /// The straight-line program of its outputs.
    pub program: Program,
    /// The name of every input symbol and binding.
    pub names: FxHashMap<Symbol, Name>,
}

/// Whether `name` is an identifier in Rust and in C: ASCII letters, digits and `_`, not
/// starting with a digit, not `_` alone. (Keywords are refused by the backend that has
/// them.)
pub fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && name != "_"
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn identifier(name: &str, keyword: &dyn Fn(&str) -> bool) -> Result<()> {
    if !is_identifier(name) {
        Err(Error::InvalidName(format!("`{name}` is not an identifier")))
    } else if keyword(name) {
        Err(Error::InvalidName(format!(
            "`{name}` is a keyword or a reserved name of the generated language"
        )))
    } else {
        Ok(())
    }
}

/// Checks `f` on `g` and lowers it; `keyword` tells the backend's reserved words.
pub fn check(g: &Graph, f: &Function, keyword: &dyn Fn(&str) -> bool) -> Result<Checked> {
    identifier(&f.name, keyword)?;
    let mut params = FxHashSet::default();
    for n in f
        .inputs
        .iter()
        .map(Input::name)
        .chain(f.outputs.iter().map(|o| o.name.as_str()))
    {
        identifier(n, keyword)?;
        if !params.insert(n) {
            return Err(Error::InvalidName(format!(
                "parameter `{n}` of `{}` appears twice",
                f.name
            )));
        }
    }
    let outputs: Vec<Vec<Id>> = f.outputs.iter().map(|o| o.values.clone()).collect();
    for &id in outputs.iter().flatten() {
        g.get(id)?;
    }
    // Every symbol the outputs depend on must come from an input, every constant be finite.
    let mut names: FxHashMap<Symbol, Name> = FxHashMap::default();
    // One symbol, one input slot: two slots for the same symbol would leave the generated
    // code reading one of them and silently ignoring the other.
    let mut provide = |s: Symbol, n: Name| {
        if names.insert(s, n).is_some() {
            Err(Error::Model(format!(
                "`{}` of `{}` is given by two inputs",
                g.name(s),
                f.name
            )))
        } else {
            Ok(())
        }
    };
    for inp in &f.inputs {
        match inp {
            Input::Array { name, symbols } => {
                for (index, &s) in symbols.iter().enumerate() {
                    g.get_symbol(s)?;
                    provide(
                        s,
                        Name::Element {
                            input: name.clone(),
                            index,
                        },
                    )?;
                }
            }
            Input::Struct { name, fields, .. } => {
                for (path, s) in fields {
                    g.get_symbol(*s)?;
                    identifier(&path.field, keyword)
                        .map_err(|_| Error::InvalidName(format!("field `{path}` of `{name}`")))?;
                    provide(
                        *s,
                        Name::Field {
                            input: name.clone(),
                            path: path.clone(),
                        },
                    )?;
                }
            }
        }
    }
    for &(_, e) in &f.lets {
        g.get(e)?;
    }
    let lets = needed_lets(g, &f.lets, &outputs);
    for &(s, e) in &lets {
        if names.contains_key(&s) {
            return Err(Error::Model(format!(
                "`{}` of `{}` is both an input and a binding",
                g.name(s),
                f.name
            )));
        }
        // A binding may use the inputs and earlier bindings only.
        for dep in g.free_symbols(&[e]) {
            if !names.contains_key(&dep) {
                return Err(Error::UnboundSymbol {
                    function: f.name.clone(),
                    symbol: g.name(dep).to_owned(),
                });
            }
        }
        identifier(g.name(s), keyword)?;
        names.insert(s, Name::Binding(g.name(s).to_owned()));
    }
    let mut roots: Vec<_> = outputs.iter().flatten().copied().collect();
    roots.extend(lets.iter().map(|&(_, e)| e));
    for id in g.reachable(&roots) {
        match g.node(id) {
            Node::Sym(s) if !names.contains_key(s) => {
                return Err(Error::UnboundSymbol {
                    function: f.name.clone(),
                    symbol: g.name(*s).to_owned(),
                });
            }
            Node::Const(c) if !c.get().is_finite() => {
                return Err(Error::NonFiniteConstant {
                    function: f.name.clone(),
                    value: c.get(),
                });
            }
            Node::Add(c, ts)
                if !c.get().is_finite() || ts.iter().any(|(_, k)| !k.get().is_finite()) =>
            {
                // The offending number: the constant, or the first non-finite coefficient.
                let value = std::iter::once(c.get())
                    .chain(ts.iter().map(|(_, k)| k.get()))
                    .find(|v| !v.is_finite())
                    .unwrap_or(f64::NAN);
                return Err(Error::NonFiniteConstant {
                    function: f.name.clone(),
                    value,
                });
            }
            Node::Mul(c, _) if !c.get().is_finite() => {
                return Err(Error::NonFiniteConstant {
                    function: f.name.clone(),
                    value: c.get(),
                });
            }
            _ => {}
        }
    }
    Ok(Checked {
        program: lower(g, &lets, &outputs),
        names,
    })
}
