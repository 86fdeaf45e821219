//! Exact rational exponents (integer and rational powers).

use core::fmt;

/// A reduced fraction `num / den` with `den > 0`, used for exponents.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Rational {
    num: i64,
    den: i64,
}

const fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

impl Rational {
    /// Zero.
    pub const ZERO: Rational = Rational { num: 0, den: 1 };
    /// One.
    pub const ONE: Rational = Rational { num: 1, den: 1 };
    /// One half, the exponent of `sqrt`.
    pub const HALF: Rational = Rational { num: 1, den: 2 };

    /// `num / den`, reduced. Returns `None` when `den == 0`, or when the reduced numerator
    /// or denominator is not in `−i64::MAX..=i64::MAX` (so that negating a rational never
    /// overflows).
    pub fn new(num: i64, den: i64) -> Option<Rational> {
        if den == 0 {
            return None;
        }
        // In i128, so that neither `|i64::MIN|` nor the sign flip can overflow.
        let g = i128::from(gcd(num.unsigned_abs(), den.unsigned_abs()));
        let s = if den < 0 { -1 } else { 1 };
        let (n, d) = (s * i128::from(num) / g, s * i128::from(den) / g);
        let fits = |v: i128| v.abs() <= i128::from(i64::MAX);
        (fits(n) && fits(d)).then_some(Rational {
            num: n as i64,
            den: d as i64,
        })
    }

    /// The integer `n` as a rational.
    pub const fn int(n: i64) -> Rational {
        Rational { num: n, den: 1 }
    }

    /// Numerator (carries the sign).
    pub const fn num(self) -> i64 {
        self.num
    }

    /// Denominator, always positive.
    pub const fn den(self) -> i64 {
        self.den
    }

    /// Whether this is an integer.
    pub const fn is_integer(self) -> bool {
        self.den == 1
    }

    /// The value as `f64`.
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// Sum; `None` on overflow.
    pub fn checked_add(self, o: Rational) -> Option<Rational> {
        let n = self
            .num
            .checked_mul(o.den)?
            .checked_add(o.num.checked_mul(self.den)?)?;
        Rational::new(n, self.den.checked_mul(o.den)?)
    }

    /// Product; `None` on overflow.
    pub fn checked_mul(self, o: Rational) -> Option<Rational> {
        Rational::new(self.num.checked_mul(o.num)?, self.den.checked_mul(o.den)?)
    }
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}
