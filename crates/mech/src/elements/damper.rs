//! Viscous dampers: on a scalar measure (effort −c ṡ), between two points (a
//! tension c d|d|/dt along their line), or in a joint (effort −c w on the joint's
//! relative rate w: a moment in a pin, a force in a slider).

use super::pair::{length, pair_forces};
use crate::element::{Anchor, Element, Load};
use crate::geometry::vector;
use crate::motion::Scene;
use crate::parts::Origin;
use sym::Id;

/// What a damper resists.
#[derive(Clone, Debug)]
pub enum DamperTarget {
    /// The rate of a scalar expression s(q, t).
    Measure(Id),
    /// The rate of change of the distance between two points.
    Between(Anchor, Anchor),
    /// The relative rate of a joint (index into the model's joints).
    Joint(usize),
}

/// A viscous damper.
#[derive(Clone, Debug)]
pub struct Damper {
    /// Coefficient c.
    pub coefficient: Id,
    /// What it resists.
    pub target: DamperTarget,
    /// Its declaration.
    pub origin: Option<Origin>,
}

impl Element for Damper {
    fn kind(&self) -> &'static str {
        "damper"
    }

    fn origin(&self) -> Option<Origin> {
        self.origin
    }

    fn endpoints(&self) -> Option<(Anchor, Anchor)> {
        match &self.target {
            DamperTarget::Between(a, b) => Some((*a, *b)),
            _ => None,
        }
    }

    fn loads(&self, s: &mut Scene) -> Vec<Load> {
        let effort = |s: &mut Scene, measure: Option<Id>, rate: Id| {
            let c = s.cx.mul2(self.coefficient, rate);
            Load::Effort {
                measure,
                rate,
                value: s.cx.neg(c),
            }
        };
        match &self.target {
            DamperTarget::Measure(e) => {
                let rate = s.cx.time_derivative(*e);
                vec![effort(s, Some(*e), rate)]
            }
            DamperTarget::Joint(j) => match crate::joints::relative_rate(s, *j) {
                Some(w) => vec![effort(s, None, w)],
                None => Vec::new(),
            },
            DamperTarget::Between(a, b) => {
                let d = vector::sub(s.cx, b.position, a.position);
                let len = length(s, d);
                let rate = s.cx.time_derivative(len);
                let tension = s.cx.mul2(self.coefficient, rate);
                pair_forces(s, a, b, tension)
            }
        }
    }
}
