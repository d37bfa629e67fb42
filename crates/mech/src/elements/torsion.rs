//! A torsional spring between two bodies turning in the plane:
//! V = k (φ_b − φ_a − φ₀)²/2, the moment −k (φ_b − φ_a − φ₀) on b and its
//! reaction on a.

use crate::element::{Element, Load};
use crate::motion::Scene;
use crate::parts::{Attachment, Origin};
use sym::Id;

/// A torsional spring; each body's angle is its rotation about z (0 for the ground).
#[derive(Clone, Debug)]
pub struct TorsionSpring {
    /// Stiffness k (moment per radian).
    pub stiffness: Id,
    /// The body (or the ground) the spring's base turns with.
    pub from: Attachment,
    /// The body it turns.
    pub to: usize,
    /// The relative angle at which it is relaxed.
    pub rest_angle: Id,
    /// Its declaration.
    pub origin: Option<Origin>,
}

impl TorsionSpring {
    /// φ_b − φ_a − φ₀.
    fn twist(&self, s: &mut Scene) -> Id {
        let angle = |s: &mut Scene, a: Attachment| match a {
            Attachment::Ground => s.cx.zero(),
            Attachment::Body(b) => s.bodies[b].planar_angle().unwrap_or_else(|| s.cx.zero()),
        };
        let (pb, pa) = (angle(s, Attachment::Body(self.to)), angle(s, self.from));
        let rel = s.cx.sub(pb, pa);
        s.cx.sub(rel, self.rest_angle)
    }
}

impl Element for TorsionSpring {
    fn kind(&self) -> &'static str {
        "torsion spring"
    }

    fn origin(&self) -> Option<Origin> {
        self.origin
    }

    fn potential_energy(&self, s: &mut Scene) -> Option<Id> {
        let w = self.twist(s);
        let w2 = s.cx.powi(w, 2);
        let half = s.cx.frac(1, 2);
        Some(s.cx.mul(&[half, self.stiffness, w2]))
    }

    fn loads(&self, s: &mut Scene) -> Vec<Load> {
        let w = self.twist(s);
        let m = s.cx.mul2(self.stiffness, w);
        let z = s.cx.zero();
        let on_b = [z, z, s.cx.neg(m)];
        vec![
            Load::Moment {
                body: Attachment::Body(self.to),
                moment: on_b,
            },
            Load::Moment {
                body: self.from,
                moment: [z, z, m],
            },
        ]
    }
}
