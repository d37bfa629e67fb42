//! Physical dimensions: SI base exponents, units as written (`kg*m^2/s^2`,
//! `N/m`, `rad/s`), and the dimension of an expression from those of its symbols.
//!
//! Angles are dimensionless (a radian is a metre per metre) but a unit made of
//! `rad` remembers that it names an angle, for messages.

use crate::context::Context;
use crate::node::{Func, Node};
use crate::{Id, SymId};
use std::fmt;

/// A small exact fraction for exponents (½ from a square root).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Exponent {
    num: i32,
    den: i32,
}

impl Exponent {
    /// n/d, reduced (d ≠ 0).
    pub fn new(n: i32, d: i32) -> Exponent {
        fn gcd(a: i32, b: i32) -> i32 {
            if b == 0 {
                a.abs().max(1)
            } else {
                gcd(b, a % b)
            }
        }
        let g = gcd(n, d);
        let s = if d < 0 { -1 } else { 1 };
        Exponent {
            num: s * n / g,
            den: (s * d / g).max(1),
        }
    }

    /// Zero.
    pub const ZERO: Exponent = Exponent { num: 0, den: 1 };

    fn add(self, o: Exponent) -> Exponent {
        Exponent::new(self.num * o.den + o.num * self.den, self.den * o.den)
    }

    fn mul(self, o: Exponent) -> Exponent {
        Exponent::new(self.num * o.num, self.den * o.den)
    }

    fn is_zero(self) -> bool {
        self.num == 0
    }

    /// Numerator and denominator.
    pub(crate) fn parts(self) -> (i32, i32) {
        (self.num, self.den)
    }
}

impl fmt::Display for Exponent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

/// The SI base quantities, in the order of [`Dimension`]'s exponents.
const BASE: [&str; 7] = ["kg", "m", "s", "A", "K", "mol", "cd"];

/// The SI units with names of their own, as exponents of kg, m, s, A, K, mol, cd:
/// what the printers name a dimension by when it is one of them.
pub(crate) const NAMED_UNITS: [(&str, [i32; 7]); 5] = [
    ("N", [1, 1, -2, 0, 0, 0, 0]),
    ("J", [1, 2, -2, 0, 0, 0, 0]),
    ("W", [1, 2, -3, 0, 0, 0, 0]),
    ("Pa", [1, -1, -2, 0, 0, 0, 0]),
    ("Hz", [0, 0, -1, 0, 0, 0, 0]),
];

/// The dimension of one of [`NAMED_UNITS`].
fn named_dimension(name: &str) -> Option<Dimension> {
    NAMED_UNITS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|&(_, e)| Dimension::from_exponents(e))
}

/// A physical dimension: the exponents of kg, m, s, A, K, mol and cd.
///
/// ```
/// use sym::Dimension;
/// let n = Dimension::parse_unit("kg*m/s^2").unwrap();
/// assert_eq!(n, Dimension::parse_unit("N").unwrap());
/// assert_eq!(Dimension::parse_unit("N*m").unwrap(), Dimension::parse_unit("J").unwrap());
/// assert_eq!(n.to_string(), "N");
/// assert!(Dimension::parse_unit("rad/s").unwrap().is_angle_rate());
/// assert!(Dimension::parse_unit("furlong").is_err());
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub struct Dimension {
    exponents: [Exponent; 7],
    /// Written with `rad` (an angle, or an angle per something): for messages only.
    angle: bool,
}

impl PartialEq for Dimension {
    fn eq(&self, o: &Dimension) -> bool {
        self.exponents == o.exponents
    }
}

impl Eq for Dimension {}

impl std::hash::Hash for Dimension {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        self.exponents.hash(h);
    }
}

impl Dimension {
    /// Dimensionless.
    pub const NONE: Dimension = Dimension {
        exponents: [Exponent::ZERO; 7],
        angle: false,
    };

    /// Length.
    pub fn length() -> Dimension {
        Dimension::NONE.with(1, 1)
    }

    /// Time.
    pub fn time() -> Dimension {
        Dimension::NONE.with(2, 1)
    }

    /// Mass.
    pub fn mass() -> Dimension {
        Dimension::NONE.with(0, 1)
    }

    /// Energy (J, also the dimension of a moment, N·m).
    pub fn energy() -> Dimension {
        Dimension::mass()
            .times(Dimension::length().pow(Exponent::new(2, 1)))
            .over(Dimension::time().pow(Exponent::new(2, 1)))
    }

    /// Force (N).
    pub fn force() -> Dimension {
        Dimension::energy().over(Dimension::length())
    }

    /// The dimension with these whole-number exponents of kg, m, s, A, K, mol, cd.
    pub(crate) fn from_exponents(e: [i32; 7]) -> Dimension {
        Dimension {
            exponents: e.map(|n| Exponent::new(n, 1)),
            angle: false,
        }
    }

    fn with(mut self, base: usize, n: i32) -> Dimension {
        self.exponents[base] = self.exponents[base].add(Exponent::new(n, 1));
        self
    }

    /// Is it dimensionless?
    pub fn is_none(&self) -> bool {
        self.exponents.iter().all(|e| e.is_zero())
    }

    /// The whole-number exponents of kg, m, s, A, K, mol and cd, with whether
    /// it was written with `rad`; `None` when an exponent is a fraction.
    ///
    /// ```
    /// let n = sym::Dimension::parse_unit("rad/s^2").unwrap();
    /// assert_eq!(n.integer_exponents(), Some(([0, 0, -2, 0, 0, 0, 0], true)));
    /// ```
    pub fn integer_exponents(&self) -> Option<([i32; 7], bool)> {
        let mut out = [0; 7];
        for (o, e) in out.iter_mut().zip(&self.exponents) {
            if e.den != 1 {
                return None;
            }
            *o = e.num;
        }
        Some((out, self.angle))
    }

    /// Was it written as an angle (with `rad`)?
    pub fn is_angle(&self) -> bool {
        self.angle && self.is_none()
    }

    /// An angle per unit of time (`rad/s`)?
    pub fn is_angle_rate(&self) -> bool {
        self.angle && *self == Dimension::NONE.with(2, -1)
    }

    /// The product of two dimensions.
    pub fn times(self, o: Dimension) -> Dimension {
        let mut r = self;
        for i in 0..7 {
            r.exponents[i] = r.exponents[i].add(o.exponents[i]);
        }
        r.angle = self.angle || o.angle;
        r
    }

    /// The quotient.
    pub fn over(self, o: Dimension) -> Dimension {
        self.times(o.pow(Exponent::new(-1, 1)))
    }

    /// A power.
    pub fn pow(self, e: Exponent) -> Dimension {
        let mut r = self;
        for x in r.exponents.iter_mut() {
            *x = x.mul(e);
        }
        r
    }

    /// The same dimension, marked as an angle (or a rate of one) or not.
    pub fn as_angle(mut self, angle: bool) -> Dimension {
        self.angle = angle;
        self
    }
}

impl Dimension {
    /// The dimension in LaTeX math (`\mathrm{kg\,m^{2}/s}`; named units by name).
    pub fn to_latex(&self) -> String {
        if self.is_none() {
            return if self.angle { "\\mathrm{rad}" } else { "1" }.to_string();
        }
        for named in ["N", "J", "W", "Pa", "Hz"] {
            if let Some(d) = named_dimension(named) {
                if d == *self {
                    return format!("\\mathrm{{{named}}}");
                }
            }
        }
        let power = |e: Exponent| {
            if e == Exponent::new(1, 1) {
                String::new()
            } else {
                format!("^{{{e}}}")
            }
        };
        let mut num = Vec::new();
        let mut den = Vec::new();
        for (k, e) in self.exponents.iter().enumerate() {
            if e.num > 0 {
                num.push(format!("{}{}", BASE[k], power(*e)));
            } else if e.num < 0 {
                den.push(format!(
                    "{}{}",
                    BASE[k],
                    power(Exponent::new(-e.num, e.den))
                ));
            }
        }
        let num = if num.is_empty() {
            "1".to_string()
        } else {
            num.join("\\,")
        };
        if den.is_empty() {
            format!("\\mathrm{{{num}}}")
        } else {
            format!("\\mathrm{{{num}/{}}}", den.join("\\,"))
        }
    }
}

impl fmt::Display for Dimension {
    /// SI: a named unit when it is one (N, J, W, Pa, Hz), else base units with
    /// powers (`kg·m²/s`); `1` (or `rad`) when dimensionless.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_none() {
            return f.write_str(if self.angle { "rad" } else { "1" });
        }
        for named in ["N", "J", "W", "Pa", "Hz"] {
            if let Some(d) = named_dimension(named) {
                if d == *self {
                    // a moment and an energy share J's dimension
                    return f.write_str(if named == "J" { "J (or N·m)" } else { named });
                }
            }
        }
        let sup = |e: Exponent| -> String {
            let t = e.to_string();
            if t == "1" {
                return String::new();
            }
            t.chars()
                .map(|c| match c {
                    '0' => '⁰',
                    '1' => '¹',
                    '2' => '²',
                    '3' => '³',
                    '4' => '⁴',
                    '5' => '⁵',
                    '6' => '⁶',
                    '7' => '⁷',
                    '8' => '⁸',
                    '9' => '⁹',
                    '-' => '⁻',
                    '/' => 'ᐟ',
                    c => c,
                })
                .collect()
        };
        let mut num = Vec::new();
        let mut den = Vec::new();
        for (k, e) in self.exponents.iter().enumerate() {
            if e.num > 0 {
                num.push(format!("{}{}", BASE[k], sup(*e)));
            } else if e.num < 0 {
                den.push(format!("{}{}", BASE[k], sup(Exponent::new(-e.num, e.den))));
            }
        }
        let mut text = if num.is_empty() {
            "1".to_string()
        } else {
            num.join("·")
        };
        if !den.is_empty() {
            text.push('/');
            if den.len() > 1 {
                text.push_str(&format!("({})", den.join("·")));
            } else {
                text.push_str(&den[0]);
            }
        }
        if self.angle {
            text = format!("rad·{text}");
        }
        f.write_str(&text)
    }
}

/// Why an expression has no consistent dimension.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DimensionError {
    /// Terms of a sum disagree: the term (an expression), its dimension, and the
    /// dimension of the other terms.
    Sum {
        /// The term that disagrees.
        term: Id,
        /// Its dimension.
        found: Dimension,
        /// The other terms'.
        expected: Dimension,
    },
    /// A function of something that is not dimensionless.
    Argument {
        /// The function's argument.
        argument: Id,
        /// Its dimension.
        found: Dimension,
    },
}

impl Context {
    /// The dimension of `e`, from the dimensions of its symbols (`None` for one
    /// whose dimension is unknown: then so is that of anything built on it, and
    /// sums check only their known terms). The error names the first
    /// disagreement found.
    ///
    /// ```
    /// use sym::{Context, Dimension};
    /// let mut cx = Context::new();
    /// let e = cx.parse("k*x + m*l^2*w^2*sin(th)").unwrap();
    /// let dims = |n: &str| Dimension::parse_unit(match n { "k" => "N/m", "x" | "l" => "m", "m" => "kg", "w" => "rad/s", _ => "rad" }).ok();
    /// let names: Vec<(sym::SymId, Option<Dimension>)> = ["k", "x", "m", "l", "w", "th"].iter()
    ///     .map(|n| (cx.lookup(n).unwrap(), dims(n))).collect();
    /// let err = cx.dimension_of(e, &|s| names.iter().find(|p| p.0 == s).and_then(|p| p.1)).unwrap_err();
    /// assert!(matches!(err, sym::DimensionError::Sum { .. }));
    /// ```
    pub fn dimension_of(
        &self,
        e: Id,
        of_symbol: &dyn Fn(SymId) -> Option<Dimension>,
    ) -> Result<Option<Dimension>, DimensionError> {
        let mut memo: rustc_hash::FxHashMap<Id, Option<Dimension>> = Default::default();
        self.dimension_rec(e, of_symbol, &mut memo)
    }

    fn dimension_rec(
        &self,
        e: Id,
        of_symbol: &dyn Fn(SymId) -> Option<Dimension>,
        memo: &mut rustc_hash::FxHashMap<Id, Option<Dimension>>,
    ) -> Result<Option<Dimension>, DimensionError> {
        if let Some(d) = memo.get(&e) {
            return Ok(*d);
        }
        let d = match self.node(e) {
            Node::Num(_) | Node::Undefined => Some(Dimension::NONE),
            Node::Sym(s) => of_symbol(*s),
            Node::Add(terms) => {
                let mut known: Option<(Id, Dimension)> = None;
                let mut any_unknown = false;
                for &t in terms.iter() {
                    // a bare number adds to anything dimensionless only; a zero-
                    // dimension constant term is checked like any other
                    match self.dimension_rec(t, of_symbol, memo)? {
                        None => any_unknown = true,
                        Some(dt) => match known {
                            None => known = Some((t, dt)),
                            Some((_, dk)) if dk == dt => {}
                            Some((_, dk)) => {
                                return Err(DimensionError::Sum {
                                    term: t,
                                    found: dt,
                                    expected: dk,
                                })
                            }
                        },
                    }
                }
                match known {
                    Some((_, d)) if !any_unknown => Some(d),
                    Some((_, d)) => Some(d),
                    None => None,
                }
            }
            Node::Mul(factors) => {
                let mut d = Dimension::NONE;
                for &f in factors.iter() {
                    match self.dimension_rec(f, of_symbol, memo)? {
                        Some(df) => d = d.times(df),
                        None => {
                            memo.insert(e, None);
                            return Ok(None);
                        }
                    }
                }
                Some(d)
            }
            Node::Pow(b, r) => {
                let (n, m) = r.numer_denom();
                let exp = i32::try_from(n)
                    .ok()
                    .zip(i32::try_from(m).ok())
                    .map(|(n, m)| Exponent::new(n, m));
                match (self.dimension_rec(*b, of_symbol, memo)?, exp) {
                    (Some(db), Some(x)) => Some(db.pow(x)),
                    (Some(db), None) if db.is_none() => Some(Dimension::NONE),
                    _ => None,
                }
            }
            Node::Fun(f, arg) => {
                let da = self.dimension_rec(*arg, of_symbol, memo)?;
                match f {
                    Func::Abs => da,
                    Func::Sign => Some(Dimension::NONE),
                    _ => match da {
                        Some(d) if !d.is_none() => {
                            return Err(DimensionError::Argument {
                                argument: *arg,
                                found: d,
                            })
                        }
                        _ => Some(Dimension::NONE),
                    },
                }
            }
        };
        memo.insert(e, d);
        Ok(d)
    }
}
