//! What the values of a model must satisfy to make sense: a mass is positive, a
//! stiffness, a damping coefficient, a friction coefficient, a radius and a
//! moment of inertia are not negative, a coefficient of restitution lies between
//! 0 and 1. The reader records one [`ValueRule`] per
//! quantity it checks against the values written in the file, so that every
//! other way a value gets in — `--set`, a sweep's grid, Python's `set=`, an
//! FMU's `fmi2SetReal` — can be held to the same rules.

use crate::parts::Origin;
use sym::Id;

/// The bound a quantity must keep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    /// > 0 (a mass).
    Positive,
    /// ≥ 0 (a stiffness, a coefficient, a radius).
    NonNegative,
    /// Between 0 and 1, both included (a coefficient of restitution).
    UnitInterval,
}

impl Bound {
    /// Does `v` keep the bound? (NaN never does.)
    pub fn holds(self, v: f64) -> bool {
        match self {
            Bound::Positive => v > 0.0,
            Bound::NonNegative => v >= 0.0,
            Bound::UnitInterval => (0.0..=1.0).contains(&v),
        }
    }

    /// `must be positive`, `must be zero or positive`, `must be between 0 and 1`.
    ///
    /// ```
    /// use mech::Bound;
    /// assert!(Bound::UnitInterval.holds(1.0) && !Bound::UnitInterval.holds(1.5));
    /// assert!(!Bound::UnitInterval.holds(f64::NAN));
    /// assert_eq!(Bound::UnitInterval.requirement(), "must be between 0 and 1");
    /// ```
    pub fn requirement(self) -> &'static str {
        match self {
            Bound::Positive => "must be positive",
            Bound::NonNegative => "must be zero or positive",
            Bound::UnitInterval => "must be between 0 and 1",
        }
    }
}

/// A quantity of the model (an expression of its parameters) with its bound.
#[derive(Clone, Debug)]
pub struct ValueRule {
    /// The quantity, as written (it may use parameters and `let`s).
    pub quantity: Id,
    /// What it must keep.
    pub bound: Bound,
    /// What it is, for messages: `the mass of \`bob\``, `a stiffness`.
    pub what: String,
    /// The statement that declared it.
    pub origin: Option<Origin>,
}

/// A rule that values break.
#[derive(Clone, Debug, PartialEq)]
pub struct BrokenRule {
    /// Its index in [`Model::value_rules`](crate::Model::value_rules).
    pub index: usize,
    /// What the quantity is.
    pub what: String,
    /// The bound it breaks.
    pub bound: Bound,
    /// Its value with the values given.
    pub value: f64,
}

impl std::fmt::Display for BrokenRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} would be {} with the values given: it {}",
            self.what,
            self.value,
            self.bound.requirement()
        )
    }
}
