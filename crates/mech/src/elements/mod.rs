//! The kinds of element, one file each, all behind [`Element`](crate::Element).

mod damper;
mod force;
mod generalized;
mod gravity;
mod moment;
mod pair;
mod potential;
mod spring;
mod torsion;

pub use damper::{Damper, DamperTarget};
pub use force::AppliedForce;
pub use generalized::GeneralizedForce;
pub use gravity::Gravity;
pub use moment::AppliedMoment;
pub use potential::Potential;
pub use spring::{Spring, SpringTarget};
pub use torsion::TorsionSpring;

/// Every kind of element, as [`Element::kind`](crate::Element::kind) names it
/// (a test derives a model holding each, both ways).
pub const KINDS: &[&str] = &[
    "gravity",
    "spring",
    "damper",
    "force",
    "moment",
    "potential",
    "generalized force",
    "torsion spring",
];
