//! Linear springs: on a scalar measure of the configuration, V = k (s − L₀)²/2 with
//! the effort −k (s − L₀) on s; or between two points, V = k (|d| − L₀)²/2 with the
//! tension k (|d| − L₀) pulling the points together.

use super::pair::{length, pair_forces};
use crate::element::{Anchor, Element, Load};
use crate::geometry::vector;
use crate::motion::Scene;
use crate::parts::Origin;
use sym::Id;

/// What a spring stretches.
#[derive(Clone, Debug)]
pub enum SpringTarget {
    /// A scalar expression s(q): it has no place in space, so it adds nothing to
    /// the joint reactions.
    Measure(Id),
    /// The distance between two points.
    Between(Anchor, Anchor),
}

/// A linear spring.
#[derive(Clone, Debug)]
pub struct Spring {
    /// Stiffness k.
    pub stiffness: Id,
    /// Free length L₀ (0 when not given).
    pub free_length: Id,
    /// What it stretches.
    pub target: SpringTarget,
    /// Its declaration.
    pub origin: Option<Origin>,
}

impl Element for Spring {
    fn kind(&self) -> &'static str {
        "spring"
    }

    fn origin(&self) -> Option<Origin> {
        self.origin
    }

    fn endpoints(&self) -> Option<(Anchor, Anchor)> {
        match &self.target {
            SpringTarget::Between(a, b) => Some((*a, *b)),
            _ => None,
        }
    }

    fn potential_energy(&self, s: &mut Scene) -> Option<Id> {
        let stretch2 = match &self.target {
            SpringTarget::Measure(e) => {
                let d = s.cx.sub(*e, self.free_length);
                s.cx.powi(d, 2)
            }
            SpringTarget::Between(a, b) => {
                let d = vector::sub(s.cx, b.position, a.position);
                let dd = vector::dot(s.cx, d, d);
                if s.cx.is_zero(self.free_length) {
                    dd
                } else {
                    let len = s.cx.sqrt(dd);
                    let e = s.cx.sub(len, self.free_length);
                    s.cx.powi(e, 2)
                }
            }
        };
        let half = s.cx.frac(1, 2);
        Some(s.cx.mul(&[half, self.stiffness, stretch2]))
    }

    fn loads(&self, s: &mut Scene) -> Vec<Load> {
        match &self.target {
            SpringTarget::Measure(e) => {
                let stretch = s.cx.sub(*e, self.free_length);
                let t = s.cx.mul2(self.stiffness, stretch);
                let rate = s.cx.time_derivative(*e);
                vec![Load::Effort {
                    measure: Some(*e),
                    rate,
                    value: s.cx.neg(t),
                }]
            }
            SpringTarget::Between(a, b) => {
                let d = vector::sub(s.cx, b.position, a.position);
                let len = length(s, d);
                let stretch = s.cx.sub(len, self.free_length);
                let tension = s.cx.mul2(self.stiffness, stretch);
                pair_forces(s, a, b, tension)
            }
        }
    }
}
