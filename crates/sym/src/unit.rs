//! Units as written in a model (`kg`, `N/m`, `deg`, `rpm`, `mm`, `kN*m/rad`):
//! their dimension, and the exact factor that takes a value written in them to
//! SI (`30 deg` is 30 · π/180 rad, `500 g` is 500 · 1/1000 kg).
//!
//! The factor is kept exact — a rational times a power of π — so that a value
//! converted on reading stays an exact number in the derivation (`30 deg` is
//! π/6, not 0.5235987755982988).

use crate::dimension::{Dimension, Exponent, NAMED_UNITS};
use crate::rational::Rational;
use crate::{Context, Id};
use std::fmt;

/// A unit that could not be read, with the byte offset in its text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnitError {
    /// Byte offset of the offending part.
    pub at: usize,
    /// Its length.
    pub len: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for UnitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// The units [`Unit::parse`] knows.
pub const UNIT_NAMES: &str = "kg, g, m, s, A, K, mol, cd, N, J, W, Pa, Hz, C, V, rad, L, bar \
     (each with an SI prefix p, n, u, m, c, d, k, M or G: mm, kN, MPa, ms, mrad, …), \
     deg, rev, rpm, min, h, in, ft, lb, lbf, and 1 (dimensionless)";

/// The exact factor from a unit to SI: `factor · π^pi`.
///
/// ```
/// let deg = sym::Unit::parse("deg").unwrap().scale;
/// assert_eq!(deg.pi_power(), 1);
/// assert_eq!(*deg.factor(), sym::Rational::new(1, 180));
/// assert!((deg.to_f64() - std::f64::consts::PI / 180.0).abs() < 1e-18);
/// assert!(sym::Unit::parse("N/m").unwrap().scale.is_one());
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Scale {
    factor: Rational,
    pi: i32,
}

impl Scale {
    /// No conversion: the unit is SI already.
    pub const ONE: Scale = Scale {
        factor: Rational::ONE,
        pi: 0,
    };

    fn new(factor: Rational, pi: i32) -> Scale {
        Scale { factor, pi }
    }

    /// Is the unit SI (no conversion)?
    pub fn is_one(&self) -> bool {
        self.factor.is_one() && self.pi == 0
    }

    /// The rational part of the factor.
    pub fn factor(&self) -> &Rational {
        &self.factor
    }

    /// The power of π in the factor.
    pub fn pi_power(&self) -> i32 {
        self.pi
    }

    /// The factor as a double.
    pub fn to_f64(&self) -> f64 {
        self.factor.to_f64() * std::f64::consts::PI.powi(self.pi)
    }

    fn times(&self, o: &Scale) -> Scale {
        Scale::new(self.factor.mul(&o.factor), self.pi + o.pi)
    }

    /// The factor to a power, when it stays exact (a fractional power of a
    /// scaled unit, `mm^(1/2)`, does not).
    fn pow(&self, e: Exponent) -> Option<Scale> {
        let (n, d) = e.parts();
        let root = if d == 1 {
            self.factor.clone()
        } else {
            self.factor.exact_root(u32::try_from(d).ok()?)?
        };
        let pi = self.pi * n;
        if pi % d != 0 {
            return None;
        }
        Some(Scale::new(root.pow(i64::from(n))?, pi / d))
    }
}

impl fmt::Display for Scale {
    /// `1/180·π`, `1/1000`, `1`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.pi {
            0 => write!(f, "{}", self.factor),
            1 => write!(f, "{}·π", self.factor),
            k => write!(f, "{}·π^{k}", self.factor),
        }
    }
}

impl Context {
    /// The exact expression of a scale: its rational factor times a power of π.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let deg = sym::Unit::parse("deg").unwrap();
    /// let s = cx.unit_scale(&deg.scale);
    /// assert_eq!(cx.to_plain(s), "pi/180");
    /// ```
    pub fn unit_scale(&mut self, s: &Scale) -> Id {
        let factor = self.num(s.factor.clone());
        if s.pi == 0 {
            return factor;
        }
        let pi = self
            .lookup("pi")
            .unwrap_or_else(|| unreachable!("every context declares pi"));
        let pi = self.sym(pi);
        let power = self.pow(pi, Rational::int(i64::from(s.pi)));
        self.mul2(factor, power)
    }
}

/// A unit: its dimension and the factor that converts a value written in it to SI.
///
/// ```
/// use sym::{Dimension, Unit};
/// let u = Unit::parse("kN*m/rad").unwrap();
/// assert_eq!(u.dimension, Dimension::energy());
/// assert_eq!(u.scale.to_f64(), 1000.0);
/// let rpm = Unit::parse("rpm").unwrap();
/// assert!(rpm.dimension.is_angle_rate());
/// assert!((rpm.scale.to_f64() - 2.0 * std::f64::consts::PI / 60.0).abs() < 1e-15);
/// assert_eq!(Unit::parse("mm").unwrap().scale.to_f64(), 1e-3);
/// assert!(Unit::parse("furlong").is_err());
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unit {
    /// Its dimension.
    pub dimension: Dimension,
    /// value in SI = value in this unit × `scale`.
    pub scale: Scale,
}

impl Unit {
    /// Reads a unit: names from [`UNIT_NAMES`] joined by `*` (or `·`) and `/`,
    /// each with an optional integer power `^n` (negative allowed, `^(1/2)` too),
    /// parentheses for groups.
    pub fn parse(text: &str) -> Result<Unit, UnitError> {
        let mut p = UnitParser { s: text, i: 0 };
        let u = p.product()?;
        p.skip_space();
        if p.i < text.len() {
            return Err(p.error(1, "expected `*`, `/` or the end of the unit"));
        }
        Ok(u)
    }

    fn times(&self, o: &Unit) -> Unit {
        Unit {
            dimension: self.dimension.times(o.dimension),
            scale: self.scale.times(&o.scale),
        }
    }

    fn pow(&self, e: Exponent) -> Option<Unit> {
        Some(Unit {
            dimension: self.dimension.pow(e),
            scale: self.scale.pow(e)?,
        })
    }
}

/// One entry of the unit table: exponents of kg, m, s, A, K, mol, cd; whether
/// it is an angle; the factor to SI as (numerator, denominator, power of π).
struct Entry {
    name: &'static str,
    exponents: [i32; 7],
    angle: bool,
    factor: (i64, i64),
    pi: i32,
    /// Takes an SI prefix (`k`, `m`, …).
    prefixed: bool,
}

const fn si(name: &'static str, exponents: [i32; 7], prefixed: bool) -> Entry {
    Entry {
        name,
        exponents,
        angle: false,
        factor: (1, 1),
        pi: 0,
        prefixed,
    }
}

const fn scaled(name: &'static str, exponents: [i32; 7], factor: (i64, i64)) -> Entry {
    Entry {
        name,
        exponents,
        angle: false,
        factor,
        pi: 0,
        prefixed: false,
    }
}

const MASS: [i32; 7] = [1, 0, 0, 0, 0, 0, 0];
const LENGTH: [i32; 7] = [0, 1, 0, 0, 0, 0, 0];
const TIME: [i32; 7] = [0, 0, 1, 0, 0, 0, 0];
const FORCE: [i32; 7] = NAMED_UNITS[0].1;
const ENERGY: [i32; 7] = NAMED_UNITS[1].1;
const POWER: [i32; 7] = NAMED_UNITS[2].1;
const PRESSURE: [i32; 7] = NAMED_UNITS[3].1;
const FREQUENCY: [i32; 7] = NAMED_UNITS[4].1;
const NONE: [i32; 7] = [0; 7];

const TABLE: &[Entry] = &[
    si("kg", MASS, false),
    Entry {
        prefixed: true,
        ..scaled("g", MASS, (1, 1000))
    },
    si("m", LENGTH, true),
    si("s", TIME, true),
    si("A", [0, 0, 0, 1, 0, 0, 0], true),
    si("K", [0, 0, 0, 0, 1, 0, 0], true),
    si("mol", [0, 0, 0, 0, 0, 1, 0], true),
    si("cd", [0, 0, 0, 0, 0, 0, 1], true),
    si("N", FORCE, true),
    si("J", ENERGY, true),
    si("W", POWER, true),
    si("Pa", PRESSURE, true),
    si("Hz", FREQUENCY, true),
    si("C", [0, 0, 1, 1, 0, 0, 0], true),
    si("V", [1, 2, -3, -1, 0, 0, 0], true),
    Entry {
        angle: true,
        ..si("rad", NONE, true)
    },
    Entry {
        prefixed: true,
        ..scaled("L", [0, 3, 0, 0, 0, 0, 0], (1, 1000))
    },
    Entry {
        prefixed: true,
        ..scaled("bar", PRESSURE, (100_000, 1))
    },
    Entry {
        angle: true,
        pi: 1,
        ..scaled("deg", NONE, (1, 180))
    },
    Entry {
        angle: true,
        pi: 1,
        ..scaled("rev", NONE, (2, 1))
    },
    Entry {
        angle: true,
        pi: 1,
        ..scaled("rpm", [0, 0, -1, 0, 0, 0, 0], (1, 30))
    },
    scaled("min", TIME, (60, 1)),
    scaled("h", TIME, (3600, 1)),
    scaled("in", LENGTH, (254, 10_000)),
    scaled("ft", LENGTH, (3048, 10_000)),
    scaled("lb", MASS, (45_359_237, 100_000_000)),
    // the pound-force: a pound under standard gravity, 9.80665 m/s²
    scaled("lbf", FORCE, (45_359_237 * 980_665, 100_000_000 * 100_000)),
    si("1", NONE, false),
];

/// SI prefixes with their powers of ten.
const PREFIXES: &[(&str, i32)] = &[
    ("p", -12),
    ("n", -9),
    ("u", -6),
    ("m", -3),
    ("c", -2),
    ("d", -1),
    ("k", 3),
    ("M", 6),
    ("G", 9),
];

/// The unit named `name`: a table entry, or a prefix and a prefixable entry
/// (an entry's own name wins: `min` is a minute, `cd` a candela).
fn named(name: &str) -> Option<Unit> {
    let entry_unit = |e: &Entry| Unit {
        dimension: Dimension::from_exponents(e.exponents).as_angle(e.angle),
        scale: Scale::new(Rational::new(e.factor.0, e.factor.1), e.pi),
    };
    if let Some(e) = TABLE.iter().find(|e| e.name == name) {
        return Some(entry_unit(e));
    }
    PREFIXES.iter().find_map(|&(p, power)| {
        let base = name.strip_prefix(p)?;
        let e = TABLE.iter().find(|e| e.name == base && e.prefixed)?;
        let mut u = entry_unit(e);
        let ten = Rational::int(10).pow(i64::from(power))?;
        u.scale = u.scale.times(&Scale::new(ten, 0));
        Some(u)
    })
}

impl Dimension {
    /// Reads a unit's dimension; see [`Unit::parse`] for the syntax.
    pub fn parse_unit(text: &str) -> Result<Dimension, UnitError> {
        Unit::parse(text).map(|u| u.dimension)
    }
}

struct UnitParser<'a> {
    s: &'a str,
    i: usize,
}

impl UnitParser<'_> {
    fn skip_space(&mut self) {
        while self.s[self.i..].starts_with(' ') {
            self.i += 1;
        }
    }

    fn error(&self, len: usize, message: &str) -> UnitError {
        UnitError {
            at: self.i,
            len: len.max(1).min(self.s.len().saturating_sub(self.i).max(1)),
            message: message.to_string(),
        }
    }

    fn product(&mut self) -> Result<Unit, UnitError> {
        let mut u = self.factor()?;
        loop {
            self.skip_space();
            let rest = &self.s[self.i..];
            let (divide, len) = if rest.starts_with('*') {
                (false, 1)
            } else if rest.starts_with('·') {
                (false, '·'.len_utf8())
            } else if rest.starts_with('/') {
                (true, 1)
            } else {
                return Ok(u);
            };
            self.i += len;
            let at = self.i;
            let f = self.factor()?;
            u = if divide {
                let inverse = f.pow(Exponent::new(-1, 1)).ok_or_else(|| UnitError {
                    at,
                    len: self.i - at,
                    message: "this unit's factor cannot be inverted exactly".into(),
                })?;
                u.times(&inverse)
            } else {
                u.times(&f)
            };
        }
    }

    fn factor(&mut self) -> Result<Unit, UnitError> {
        self.skip_space();
        let start = self.i;
        let rest = &self.s[self.i..];
        if rest.starts_with('(') {
            self.i += 1;
            let u = self.product()?;
            self.skip_space();
            if !self.s[self.i..].starts_with(')') {
                return Err(self.error(1, "expected `)`"));
            }
            self.i += 1;
            return self.power(u, start);
        }
        let len = rest
            .char_indices()
            .find(|(_, c)| !(c.is_ascii_alphanumeric()))
            .map_or(rest.len(), |(k, _)| k);
        if len == 0 {
            return Err(self.error(1, "expected a unit name"));
        }
        let name = &rest[..len];
        let Some(u) = named(name) else {
            let message = if matches!(name, "degC" | "degF" | "C0" | "F") {
                format!("`{name}` is not a unit I can convert by a factor (a temperature scale has an offset): use `K`")
            } else if let Some((a, b)) = (1..name.len())
                .filter(|&k| name.is_char_boundary(k))
                .map(|k| name.split_at(k))
                .find(|(a, b)| named(a).is_some() && named(b).is_some())
            {
                format!("unknown unit `{name}`: a product is written with `*`, e.g. `{a}*{b}`")
            } else {
                format!("unknown unit `{name}` (known: {UNIT_NAMES})")
            };
            return Err(UnitError {
                at: self.i,
                len,
                message,
            });
        };
        self.i += len;
        self.power(u, start)
    }

    fn power(&mut self, u: Unit, start: usize) -> Result<Unit, UnitError> {
        self.skip_space();
        if !self.s[self.i..].starts_with('^') {
            return Ok(u);
        }
        self.i += 1;
        self.skip_space();
        let rest = &self.s[self.i..];
        let (body, wrapped) = if let Some(r) = rest.strip_prefix('(') {
            match r.find(')') {
                Some(k) => (&r[..k], true),
                None => return Err(self.error(1, "expected `)` after the power")),
            }
        } else {
            let len = rest
                .char_indices()
                .find(|&(k, c)| !(c.is_ascii_digit() || (k == 0 && c == '-')))
                .map_or(rest.len(), |(k, _)| k);
            (&rest[..len], false)
        };
        let parsed = match body.split_once('/') {
            Some((n, m)) => n
                .trim()
                .parse::<i32>()
                .ok()
                .zip(m.trim().parse::<i32>().ok().filter(|&m| m != 0))
                .map(|(n, m)| Exponent::new(n, m)),
            None => body.trim().parse::<i32>().ok().map(|n| Exponent::new(n, 1)),
        };
        let Some(e) = parsed.filter(|e| e.parts().0.abs() <= 12) else {
            return Err(self.error(
                body.len(),
                "a unit's power is a small whole number or fraction, e.g. `m^2`, `s^-1`, `m^(1/2)`",
            ));
        };
        self.i += body.len() + if wrapped { 2 } else { 0 };
        u.pow(e).ok_or_else(|| UnitError {
            at: start,
            len: self.i - start,
            message: "a fractional power of a unit other than SI has no exact factor: write this unit in SI (e.g. `m^(1/2)`, not `mm^(1/2)`)".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn factor(text: &str) -> f64 {
        Unit::parse(text).unwrap().scale.to_f64()
    }

    #[test]
    fn factors_are_the_definitions_of_the_units() {
        // each expected factor is the unit's definition in SI, written out by hand
        let pi = std::f64::consts::PI;
        for (text, want) in [
            ("deg", pi / 180.0),
            ("rev", 2.0 * pi),
            ("rpm", 2.0 * pi / 60.0),
            ("g", 1e-3),
            ("mg", 1e-6),
            ("mm", 1e-3),
            ("cm", 1e-2),
            ("km", 1e3),
            ("ms", 1e-3),
            ("min", 60.0),
            ("h", 3600.0),
            ("kN", 1e3),
            ("MPa", 1e6),
            ("GPa", 1e9),
            ("bar", 1e5),
            ("mbar", 100.0),
            ("L", 1e-3),
            ("in", 0.0254),
            ("ft", 0.3048),
            ("lb", 0.45359237),
            ("lbf", 4.4482216152605),
            ("km/h", 1000.0 / 3600.0),
            ("N*mm/deg", 1e-3 * 180.0 / pi),
            ("g*cm^2", 1e-3 * 1e-4),
            ("cd", 1.0),
            ("kg*m^2", 1.0),
        ] {
            let got = factor(text);
            assert!(
                (got - want).abs() <= 1e-15 * want.abs(),
                "{text}: {got} != {want}"
            );
        }
    }

    #[test]
    fn dimensions_do_not_depend_on_the_scale() {
        for (a, b) in [
            ("kN", "N"),
            ("mm", "m"),
            ("deg/s", "rad/s"),
            ("rpm", "rad/s"),
            ("h", "s"),
            ("lbf", "N"),
            ("g*cm^2", "kg*m^2"),
        ] {
            assert_eq!(
                Unit::parse(a).unwrap().dimension,
                Unit::parse(b).unwrap().dimension,
                "{a} vs {b}"
            );
        }
        assert!(Unit::parse("deg").unwrap().dimension.is_angle());
        assert!(Unit::parse("rpm").unwrap().dimension.is_angle_rate());
    }

    #[test]
    fn what_cannot_be_converted_is_refused_where_it_is() {
        let e = Unit::parse("degC").unwrap_err();
        assert!(e.message.contains("offset"), "{}", e.message);
        let e = Unit::parse("N*mm^(1/2)").unwrap_err();
        assert_eq!(&"N*mm^(1/2)"[e.at..e.at + e.len], "mm^(1/2)");
        assert!(Unit::parse("m^(1/2)").is_ok());
        // a factor with an exact root stays exact
        assert_eq!(factor("cm^(1/2)"), 0.1);
        let e = Unit::parse("Nm").unwrap_err();
        assert!(e.message.contains("`N*m`"), "{}", e.message);
        let e = Unit::parse("kN*furlong").unwrap_err();
        assert_eq!(&"kN*furlong"[e.at..e.at + e.len], "furlong");
    }
}
