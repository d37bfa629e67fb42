//! Exact rational numbers: `i64` fractions on the fast path, big integers when a
//! result would overflow. Never loses precision, never overflows silently.

use num_bigint::BigInt;
use num_integer::Integer;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive};
use std::cmp::Ordering;
use std::fmt;

/// An exact rational number in lowest terms with a positive denominator.
///
/// Values that fit in `i64` numerator and denominator are stored inline; others
/// are stored as a boxed [`BigRational`]. The representation is canonical, so
/// derived `Eq` and `Hash` agree with numeric equality.
///
/// ```
/// use sym::Rational;
/// let a = Rational::new(1, 2);
/// let b = Rational::new(1, 3);
/// assert_eq!(a.add(&b), Rational::new(5, 6));
/// assert_eq!(Rational::parse_decimal("0.25").unwrap(), Rational::new(1, 4));
/// ```
#[derive(Clone, PartialEq, Eq)]
pub enum Rational {
    /// `num / den`, `den > 0`, gcd 1.
    Small(i64, i64),
    /// A value that does not fit the small form.
    Big(Box<BigRational>),
}

impl Rational {
    /// Zero.
    pub const ZERO: Rational = Rational::Small(0, 1);
    /// One.
    pub const ONE: Rational = Rational::Small(1, 1);
    /// Minus one.
    pub const MINUS_ONE: Rational = Rational::Small(-1, 1);

    /// `num / den` in lowest terms. Panics if `den == 0` (a programming error;
    /// user input goes through [`Rational::checked_div`]).
    pub fn new(num: i64, den: i64) -> Rational {
        assert!(den != 0, "Rational::new with zero denominator");
        Self::from_i128(num as i128, den as i128)
    }

    /// The exact value of a finite double (`None` for NaN and infinities).
    ///
    /// ```
    /// use sym::Rational;
    /// assert_eq!(Rational::from_f64(0.75), Some(Rational::new(3, 4)));
    /// assert_eq!(Rational::from_f64(f64::NAN), None);
    /// ```
    pub fn from_f64(x: f64) -> Option<Rational> {
        num_rational::BigRational::from_float(x).map(Self::from_big)
    }

    /// An integer.
    pub fn int(n: i64) -> Rational {
        Rational::Small(n, 1)
    }

    fn from_i128(num: i128, den: i128) -> Rational {
        let (mut n, mut d) = (num, den);
        if d < 0 {
            n = -n;
            d = -d;
        }
        let g = n.gcd(&d);
        if g > 1 {
            n /= g;
            d /= g;
        }
        match (i64::try_from(n), i64::try_from(d)) {
            (Ok(n), Ok(d)) => Rational::Small(n, d),
            _ => Rational::Big(Box::new(BigRational::new(BigInt::from(n), BigInt::from(d)))),
        }
    }

    fn from_big(r: BigRational) -> Rational {
        // BigRational::new already reduces; demote when it fits.
        if let (Some(n), Some(d)) = (r.numer().to_i64(), r.denom().to_i64()) {
            return Rational::Small(n, d);
        }
        Rational::Big(Box::new(r))
    }

    fn to_big(&self) -> BigRational {
        match self {
            Rational::Small(n, d) => BigRational::new_raw(BigInt::from(*n), BigInt::from(*d)),
            Rational::Big(b) => (**b).clone(),
        }
    }

    /// `n / d` from big integers (`d ≠ 0`).
    pub fn from_bigs(n: BigInt, d: BigInt) -> Rational {
        Self::from_big(BigRational::new(n, d))
    }

    /// Sum.
    pub fn add(&self, o: &Rational) -> Rational {
        if let (Rational::Small(a, b), Rational::Small(c, d)) = (self, o) {
            let (a, b, c, d) = (*a as i128, *b as i128, *c as i128, *d as i128);
            return Self::from_i128(a * d + c * b, b * d);
        }
        Self::from_big(self.to_big() + o.to_big())
    }

    /// Difference.
    pub fn sub(&self, o: &Rational) -> Rational {
        self.add(&o.neg())
    }

    /// Product.
    pub fn mul(&self, o: &Rational) -> Rational {
        if let (Rational::Small(a, b), Rational::Small(c, d)) = (self, o) {
            let (a, b, c, d) = (*a as i128, *b as i128, *c as i128, *d as i128);
            return Self::from_i128(a * c, b * d);
        }
        Self::from_big(self.to_big() * o.to_big())
    }

    /// Negation.
    pub fn neg(&self) -> Rational {
        match self {
            Rational::Small(n, d) => Self::from_i128(-(*n as i128), *d as i128),
            Rational::Big(b) => Self::from_big(-(**b).clone()),
        }
    }

    /// Reciprocal, `None` for zero.
    pub fn recip(&self) -> Option<Rational> {
        if self.is_zero() {
            return None;
        }
        Some(match self {
            Rational::Small(n, d) => Self::from_i128(*d as i128, *n as i128),
            Rational::Big(b) => Self::from_big(b.recip()),
        })
    }

    /// Quotient, `None` when dividing by zero.
    pub fn checked_div(&self, o: &Rational) -> Option<Rational> {
        Some(self.mul(&o.recip()?))
    }

    /// Integer power; `None` for `0^negative` or when the result would be too
    /// large to be sensible (an exponent past 4096, or more than
    /// [`Rational::MAX_POWER_BITS`] bits: a 2000-digit decimal to the 333rd
    /// power stays a power instead of taking a minute).
    pub fn pow(&self, e: i64) -> Option<Rational> {
        let trivial = self.is_one() || self.is_zero() || *self == Self::MINUS_ONE;
        if !trivial
            && (e.unsigned_abs() > 4096
                || self.bits().saturating_mul(e.unsigned_abs()) > Self::MAX_POWER_BITS)
        {
            return None;
        }
        if e < 0 {
            return self.recip()?.pow(-e);
        }
        let mut result = Rational::ONE;
        let mut base = self.clone();
        let mut k = e as u64;
        while k > 0 {
            if k & 1 == 1 {
                result = result.mul(&base);
            }
            k >>= 1;
            if k > 0 {
                base = base.mul(&base);
            }
        }
        Some(result)
    }

    /// The most bits (numerator and denominator together) a power may have.
    pub const MAX_POWER_BITS: u64 = 1 << 12;

    /// Bits of the numerator and the denominator together.
    fn bits(&self) -> u64 {
        match self {
            Rational::Small(n, d) => {
                u64::from(64 - n.unsigned_abs().leading_zeros())
                    + u64::from(64 - d.unsigned_abs().leading_zeros())
            }
            Rational::Big(b) => b.numer().bits() + b.denom().bits(),
        }
    }

    /// Is this 0?
    pub fn is_zero(&self) -> bool {
        matches!(self, Rational::Small(0, _))
    }

    /// Is this 1?
    pub fn is_one(&self) -> bool {
        matches!(self, Rational::Small(1, 1))
    }

    /// Is this an integer?
    pub fn is_integer(&self) -> bool {
        match self {
            Rational::Small(_, d) => *d == 1,
            Rational::Big(b) => b.is_integer(),
        }
    }

    /// Is this strictly negative?
    pub fn is_negative(&self) -> bool {
        match self {
            Rational::Small(n, _) => *n < 0,
            Rational::Big(b) => b.is_negative(),
        }
    }

    /// The value as `i64` if it is an integer that fits.
    pub fn to_i64(&self) -> Option<i64> {
        match self {
            Rational::Small(n, 1) => Some(*n),
            _ => None,
        }
    }

    /// Numerator and denominator as big integers.
    pub fn numer_denom(&self) -> (BigInt, BigInt) {
        match self {
            Rational::Small(n, d) => (BigInt::from(*n), BigInt::from(*d)),
            Rational::Big(b) => (b.numer().clone(), b.denom().clone()),
        }
    }

    /// Absolute value.
    pub fn abs(&self) -> Rational {
        if self.is_negative() {
            self.neg()
        } else {
            self.clone()
        }
    }

    /// Nearest `f64`.
    pub fn to_f64(&self) -> f64 {
        match self {
            Rational::Small(n, d) => *n as f64 / *d as f64,
            Rational::Big(b) => b.to_f64().unwrap_or(f64::NAN),
        }
    }

    /// Exact `p`-th root for small perfect powers (`4^(1/2) = 2`), else `None`.
    pub fn exact_root(&self, p: u32) -> Option<Rational> {
        let Rational::Small(n, d) = self else {
            return None;
        };
        if *n < 0 && p.is_multiple_of(2) {
            return None;
        }
        let r = |x: i64| -> Option<i64> {
            let neg = x < 0;
            let x = x.unsigned_abs();
            let guess = (x as f64).powf(1.0 / p as f64).round() as u64;
            for c in guess.saturating_sub(1)..=guess + 1 {
                if c.checked_pow(p) == Some(x) {
                    let c = c as i64;
                    return Some(if neg { -c } else { c });
                }
            }
            None
        };
        Some(Rational::new(r(*n)?, r(*d)?))
    }

    /// Parses an unsigned decimal literal (`12`, `0.5`, `1e-3`, `2.5E4`) exactly.
    pub fn parse_decimal(s: &str) -> Option<Rational> {
        let (mant, exp) = match s.find(['e', 'E']) {
            Some(i) => (&s[..i], s[i + 1..].parse::<i64>().ok()?),
            None => (s, 0),
        };
        let (int_part, frac_part) = match mant.find('.') {
            Some(i) => (&mant[..i], &mant[i + 1..]),
            None => (mant, ""),
        };
        if int_part.is_empty() && frac_part.is_empty() {
            return None;
        }
        let digits: String = format!("{int_part}{frac_part}");
        if !digits.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        let num: BigInt = digits.parse().ok()?;
        let scale = exp - frac_part.len() as i64;
        if scale.unsigned_abs() > 4096 {
            return None;
        }
        let ten = BigInt::from(10);
        let r = if scale >= 0 {
            BigRational::from_integer(num * num_traits::pow(ten, scale as usize))
        } else {
            BigRational::new(num, num_traits::pow(ten, (-scale) as usize))
        };
        Some(Self::from_big(r))
    }
}

// Written by hand: num-rational hashes a ratio through its continued fraction,
// recursively, which overflows the stack on a fraction of many terms. Both forms
// are canonical (lowest terms, positive denominator, small whenever it fits), so
// numerator and denominator identify the value.
impl std::hash::Hash for Rational {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        match self {
            Rational::Small(n, d) => {
                h.write_u8(0);
                n.hash(h);
                d.hash(h);
            }
            Rational::Big(b) => {
                h.write_u8(1);
                b.numer().hash(h);
                b.denom().hash(h);
            }
        }
    }
}

impl PartialOrd for Rational {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Rational {
    fn cmp(&self, o: &Self) -> Ordering {
        if let (Rational::Small(a, b), Rational::Small(c, d)) = (self, o) {
            return (*a as i128 * *d as i128).cmp(&(*c as i128 * *b as i128));
        }
        self.to_big().cmp(&o.to_big())
    }
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rational::Small(n, 1) => write!(f, "{n}"),
            Rational::Small(n, d) => write!(f, "{n}/{d}"),
            Rational::Big(b) if b.denom().is_one() => write!(f, "{}", b.numer()),
            Rational::Big(b) => write!(f, "{}/{}", b.numer(), b.denom()),
        }
    }
}

impl fmt::Debug for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl From<i64> for Rational {
    fn from(n: i64) -> Self {
        Rational::int(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overflow_promotes_to_big_and_back() {
        let big = Rational::int(i64::MAX).mul(&Rational::int(4));
        assert!(matches!(big, Rational::Big(_)));
        let back = big.checked_div(&Rational::int(4)).unwrap();
        assert_eq!(back, Rational::int(i64::MAX));
    }

    #[test]
    fn decimals_are_exact() {
        assert_eq!(Rational::parse_decimal("0.5"), Some(Rational::new(1, 2)));
        assert_eq!(
            Rational::parse_decimal("9.81"),
            Some(Rational::new(981, 100))
        );
        assert_eq!(
            Rational::parse_decimal("1e-3"),
            Some(Rational::new(1, 1000))
        );
        assert_eq!(Rational::parse_decimal("2.5E2"), Some(Rational::int(250)));
        assert_eq!(Rational::parse_decimal("."), None);
    }

    #[test]
    fn fractions_of_many_continued_fraction_terms_hash() {
        // consecutive Fibonacci numbers: the longest continued fraction for their
        // size (num-rational's own hash recursed once per term)
        let (mut a, mut b) = (BigInt::from(1), BigInt::from(1));
        for _ in 0..20_000 {
            let c = &a + &b;
            a = b;
            b = c;
        }
        let q = Rational::from_bigs(a, b);
        let mut h = std::collections::hash_map::DefaultHasher::new();
        std::hash::Hash::hash(&q, &mut h);
        let _ = std::hash::Hasher::finish(&h);
    }

    #[test]
    fn roots_and_powers() {
        assert_eq!(Rational::new(4, 9).exact_root(2), Some(Rational::new(2, 3)));
        assert_eq!(Rational::int(2).exact_root(2), None);
        assert_eq!(Rational::new(2, 3).pow(-2), Some(Rational::new(9, 4)));
        assert_eq!(Rational::ZERO.pow(-1), None);
        assert!(Rational::new(-1, 2) < Rational::new(1, 3));
    }
}
