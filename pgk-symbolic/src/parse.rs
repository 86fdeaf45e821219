//! A small infix parser, the inverse of [`Graph::display`]; used by tests and tools.
//!
//! Grammar: sums of products of powers with `+ - * / ^`, parentheses, numbers, symbol
//! names (`[A-Za-z_][A-Za-z0-9_]*`) and the functions `sin`, `cos`, `sqrt`. Exponents
//! must be constant and rational (`x^2`, `x^(3/2)`, `x^-1`).

use crate::{Error, Graph, Id, Rational, Result};

/// Deepest nesting of parentheses, function calls and unary minus the parser accepts: it
/// descends recursively, and text nested deeper than this gets an error instead of
/// exhausting the stack.
const MAX_NESTING: usize = 200;

struct Parser<'a, 'g> {
    src: &'a [u8],
    pos: usize,
    depth: usize,
    g: &'g mut Graph,
}

impl Parser<'_, '_> {
    fn err<T>(&self, message: impl Into<String>) -> Result<T> {
        Err(Error::Parse {
            position: self.pos,
            message: message.into(),
        })
    }

    fn skip_ws(&mut self) {
        while self.pos < self.src.len() && self.src[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.src.get(self.pos).copied()
    }

    fn eat(&mut self, c: u8) -> bool {
        if self.peek() == Some(c) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn expr(&mut self) -> Result<Id> {
        let mut acc = self.term()?;
        loop {
            if self.eat(b'+') {
                let t = self.term()?;
                acc = self.g.add(acc, t);
            } else if self.eat(b'-') {
                let t = self.term()?;
                acc = self.g.sub(acc, t);
            } else {
                return Ok(acc);
            }
        }
    }

    /// A product is read whole: `-a*b/c` is one `power_product(−1, [a, b, c⁻¹])`, and a
    /// leading `-` negates the whole product, as in `-(a*b)`. That is what the printer
    /// means by `-(x + y)*z` or `2*(x + y)*z`; reading it as `(-(x + y))*z` instead would
    /// first distribute the sign into the sum and could give another node.
    fn term(&mut self) -> Result<Id> {
        let mut sign = 1.0;
        while self.eat(b'-') {
            sign = -sign;
        }
        let mut factors = vec![(self.unary()?, Rational::ONE)];
        loop {
            if self.eat(b'*') {
                factors.push((self.unary()?, Rational::ONE));
            } else if self.eat(b'/') {
                factors.push((self.unary()?, Rational::int(-1)));
            } else {
                return self.g.power_product(sign, &factors);
            }
        }
    }

    fn unary(&mut self) -> Result<Id> {
        if self.depth >= MAX_NESTING {
            return self.err(format!("nested deeper than {MAX_NESTING} levels"));
        }
        self.depth += 1;
        let r = if self.eat(b'-') {
            self.unary().map(|u| self.g.neg(u))
        } else {
            self.power()
        };
        self.depth -= 1;
        r
    }

    fn power(&mut self) -> Result<Id> {
        let base = self.atom()?;
        if !self.eat(b'^') {
            return Ok(base);
        }
        self.skip_ws();
        let at = self.pos;
        let e = self.unary()?;
        let Some(v) = self.g.as_const(e) else {
            self.pos = at;
            return self.err("exponent must be a constant");
        };
        let Some(r) = to_rational(v) else {
            self.pos = at;
            return self.err(format!("exponent {v} is not a small rational"));
        };
        self.g.pow(base, r)
    }

    fn atom(&mut self) -> Result<Id> {
        match self.peek() {
            Some(b'(') => {
                self.pos += 1;
                let e = self.expr()?;
                if !self.eat(b')') {
                    return self.err("expected `)`");
                }
                Ok(e)
            }
            Some(c) if c.is_ascii_digit() || c == b'.' => self.number(),
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => self.name(),
            Some(_) => {
                // `pos` only ever steps over ASCII, so it is on a character boundary.
                let c = core::str::from_utf8(&self.src[self.pos..])
                    .ok()
                    .and_then(|s| s.chars().next())
                    .unwrap_or(char::REPLACEMENT_CHARACTER);
                self.err(format!("unexpected `{c}`"))
            }
            None => self.err("unexpected end of input"),
        }
    }

    fn number(&mut self) -> Result<Id> {
        let start = self.pos;
        let digits = |p: &mut Self| {
            while p.pos < p.src.len() && p.src[p.pos].is_ascii_digit() {
                p.pos += 1;
            }
        };
        digits(self);
        if self.src.get(self.pos) == Some(&b'.') {
            self.pos += 1;
            digits(self);
        }
        if matches!(self.src.get(self.pos), Some(b'e' | b'E')) {
            self.pos += 1;
            if matches!(self.src.get(self.pos), Some(b'+' | b'-')) {
                self.pos += 1;
            }
            digits(self);
        }
        let text = core::str::from_utf8(&self.src[start..self.pos]).unwrap_or("");
        match text.parse::<f64>() {
            Ok(v) => self.g.constant(v),
            Err(_) => {
                self.pos = start;
                self.err(format!("bad number `{text}`"))
            }
        }
    }

    fn name(&mut self) -> Result<Id> {
        let start = self.pos;
        while self.pos < self.src.len()
            && (self.src[self.pos].is_ascii_alphanumeric() || self.src[self.pos] == b'_')
        {
            self.pos += 1;
        }
        let name = core::str::from_utf8(&self.src[start..self.pos])
            .unwrap_or("")
            .to_owned();
        if self.eat(b'(') {
            let a = self.expr()?;
            if !self.eat(b')') {
                return self.err("expected `)`");
            }
            return match name.as_str() {
                "sin" => Ok(self.g.sin(a)),
                "cos" => Ok(self.g.cos(a)),
                "sqrt" => self.g.sqrt(a),
                _ => {
                    self.pos = start;
                    self.err(format!("unknown function `{name}`"))
                }
            };
        }
        Ok(self.g.var(&name))
    }
}

/// The rational `p/q` with `q ≤ 64` equal to `v`, if any.
fn to_rational(v: f64) -> Option<Rational> {
    (1..=64_i64).find_map(|q| {
        let p = (v * q as f64).round();
        (p.abs() < 1e9 && p / q as f64 == v)
            .then(|| Rational::new(p as i64, q))
            .flatten()
    })
}

impl Graph {
    /// Parses infix text into this graph, creating symbols as they appear. Text whose
    /// numbers fold into an infinity is refused with [`Error::NonFiniteConstant`].
    pub fn parse(&mut self, text: &str) -> Result<Id> {
        let mut p = Parser {
            src: text.as_bytes(),
            pos: 0,
            depth: 0,
            g: self,
        };
        let e = p.expr()?;
        if p.peek().is_some() {
            return p.err("unexpected trailing input");
        }
        // Finite numbers can fold into infinite ones (`1e308*10`, `x/1e-320`).
        self.check_finite(&[e])?;
        Ok(e)
    }
}
