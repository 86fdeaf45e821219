//! Printing: a readable infix form (which [`Graph::parse`] reads back) and LaTeX.

use core::fmt::{self, Write};

use crate::{Graph, Id, Node, Rational};

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Atom,
}

fn prec(node: &Node) -> Prec {
    match node {
        Node::Add(..) => Prec::Sum,
        Node::Mul(c, fs) => {
            if c.get() == 1.0 && fs.len() == 1 && fs[0].1.num() > 0 {
                Prec::Atom
            } else {
                Prec::Product
            }
        }
        Node::Const(c) if c.get() < 0.0 => Prec::Product,
        _ => Prec::Atom,
    }
}

/// Output flavour.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Style {
    Plain,
    Latex,
}

struct Printer<'g> {
    g: &'g Graph,
    style: Style,
}

impl Printer<'_> {
    fn expr(&self, out: &mut String, id: Id, min: Prec) {
        let node = self.g.node(id);
        if prec(node) < min {
            out.push_str(if self.style == Style::Latex {
                "\\left("
            } else {
                "("
            });
            self.bare(out, id);
            out.push_str(if self.style == Style::Latex {
                "\\right)"
            } else {
                ")"
            });
        } else {
            self.bare(out, id);
        }
    }

    fn number(&self, out: &mut String, v: f64) {
        let _ = write!(out, "{v}");
    }

    fn symbol(&self, out: &mut String, name: &str) {
        match (self.style, name.split_once('_')) {
            (Style::Latex, Some((a, b))) => {
                let _ = write!(out, "{a}_{{{b}}}");
            }
            _ => out.push_str(name),
        }
    }

    fn bare(&self, out: &mut String, id: Id) {
        match self.g.node(id) {
            Node::Const(c) => self.number(out, c.get()),
            Node::Sym(s) => self.symbol(out, self.g.name(*s)),
            Node::Add(c, ts) => {
                for (i, &(t, k)) in ts.iter().enumerate() {
                    let k = k.get();
                    match (i, k < 0.0) {
                        (0, false) => {}
                        (0, true) => out.push('-'),
                        (_, false) => out.push_str(" + "),
                        (_, true) => out.push_str(" - "),
                    }
                    let a = k.abs();
                    match self.g.node(t) {
                        // The coefficient joins the product: `2/x`, not `2*1/x`.
                        Node::Mul(m, fs) if m.get() == 1.0 => self.product(out, a, fs),
                        _ => {
                            if a != 1.0 {
                                self.number(out, a);
                                out.push_str(if self.style == Style::Latex { " " } else { "*" });
                            }
                            self.expr(out, t, Prec::Product);
                        }
                    }
                }
                let c = c.get();
                if c > 0.0 {
                    out.push_str(" + ");
                    self.number(out, c);
                } else if c < 0.0 {
                    out.push_str(" - ");
                    self.number(out, -c);
                }
            }
            Node::Mul(c, fs) => self.product(out, c.get(), fs),
            Node::Sin(a) => self.call(out, "sin", *a),
            Node::Cos(a) => self.call(out, "cos", *a),
        }
    }

    fn call(&self, out: &mut String, f: &str, a: Id) {
        if self.style == Style::Latex {
            let _ = write!(out, "\\{f}\\left(");
            self.bare(out, a);
            out.push_str("\\right)");
        } else {
            out.push_str(f);
            out.push('(');
            self.bare(out, a);
            out.push(')');
        }
    }

    fn power(&self, out: &mut String, b: Id, e: Rational) {
        if e == Rational::HALF {
            if self.style == Style::Latex {
                out.push_str("\\sqrt{");
                self.bare(out, b);
                out.push('}');
            } else {
                self.call(out, "sqrt", b);
            }
            return;
        }
        let base_is_power =
            matches!(self.g.node(b), Node::Mul(..)) || self.g.as_const(b).is_some_and(|v| v < 0.0);
        if base_is_power && e != Rational::ONE {
            out.push_str(if self.style == Style::Latex {
                "\\left("
            } else {
                "("
            });
            self.bare(out, b);
            out.push_str(if self.style == Style::Latex {
                "\\right)"
            } else {
                ")"
            });
        } else {
            self.expr(out, b, Prec::Atom);
        }
        if e == Rational::ONE {
            return;
        }
        match (self.style, e.is_integer()) {
            (Style::Latex, _) => {
                let _ = write!(out, "^{{{e}}}");
            }
            (Style::Plain, true) => {
                let _ = write!(out, "^{e}");
            }
            (Style::Plain, false) => {
                let _ = write!(out, "^({e})");
            }
        }
    }

    fn factors(&self, out: &mut String, fs: &[(Id, Rational)]) {
        for (i, &(b, e)) in fs.iter().enumerate() {
            if i > 0 {
                out.push_str(if self.style == Style::Latex { " " } else { "*" });
            }
            self.power(out, b, e);
        }
    }

    fn product(&self, out: &mut String, c: f64, fs: &[(Id, Rational)]) {
        let num: Vec<(Id, Rational)> = fs.iter().copied().filter(|(_, e)| e.num() > 0).collect();
        let den: Vec<(Id, Rational)> = fs
            .iter()
            .filter(|(_, e)| e.num() < 0)
            .map(|&(b, e)| (b, Rational::new(-e.num(), e.den()).unwrap_or(e)))
            .collect();
        let mut top = String::new();
        if c == -1.0 {
            out.push('-');
        } else if c != 1.0 || num.is_empty() {
            self.number(&mut top, if num.is_empty() { c.abs() } else { c });
            if c < 0.0 && num.is_empty() {
                out.push('-');
            }
        }
        // The braces of `\frac{}{}` group already: a lone factor there needs no
        // parentheses (`\frac{x}{y + 1}`).
        let lone = |fs: &[(Id, Rational)]| {
            self.style == Style::Latex && !den.is_empty() && matches!(fs, [(_, Rational::ONE)])
        };
        if !num.is_empty() {
            if !top.is_empty() {
                top.push_str(if self.style == Style::Latex { " " } else { "*" });
                self.factors(&mut top, &num);
            } else if lone(&num) {
                self.bare(&mut top, num[0].0);
            } else {
                self.factors(&mut top, &num);
            }
        } else if top.is_empty() {
            top.push('1');
        }
        if den.is_empty() {
            out.push_str(&top);
            return;
        }
        let mut bottom = String::new();
        if lone(&den) {
            self.bare(&mut bottom, den[0].0);
        } else {
            self.factors(&mut bottom, &den);
        }
        if self.style == Style::Latex {
            let _ = write!(out, "\\frac{{{top}}}{{{bottom}}}");
        } else {
            out.push_str(&top);
            out.push('/');
            if den.len() == 1 {
                out.push_str(&bottom);
            } else {
                let _ = write!(out, "({bottom})");
            }
        }
    }
}

/// A borrowed expression that prints in readable infix form (see [`Graph::display`]).
pub struct Display<'g> {
    g: &'g Graph,
    id: Id,
    style: Style,
}

impl fmt::Display for Display<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = String::new();
        Printer {
            g: self.g,
            style: self.style,
        }
        .bare(&mut s, self.id);
        f.write_str(&s)
    }
}

impl Graph {
    /// The expression in readable infix form, for example `2*x + sin(y)^2 - 1`.
    /// The output parses back with [`Graph::parse`] to the same expression (up to the
    /// rounding of printed constants, which Rust prints exactly).
    pub fn display(&self, id: Id) -> Display<'_> {
        Display {
            g: self,
            id,
            style: Style::Plain,
        }
    }

    /// The expression as LaTeX, for example `2 x + \sin\left(y\right)^{2} - 1`.
    pub fn latex(&self, id: Id) -> Display<'_> {
        Display {
            g: self,
            id,
            style: Style::Latex,
        }
    }

    /// Shorthand for `self.display(id).to_string()`.
    pub fn to_string(&self, id: Id) -> String {
        self.display(id).to_string()
    }
}
