//! Uniform gravity: V = −Σ m g (u · r_G), the forces m g u at the mass centres.

use crate::element::{Element, Load};
use crate::geometry::{vector, Vec3};
use crate::motion::Scene;
use crate::parts::{Attachment, Origin};
use sym::Id;

/// Uniform gravity acting on every body.
#[derive(Clone, Debug)]
pub struct Gravity {
    /// Field strength g.
    pub g: Id,
    /// Unit direction of the field.
    pub direction: Vec3,
    /// Its declaration.
    pub origin: Option<Origin>,
}

impl Element for Gravity {
    fn kind(&self) -> &'static str {
        "gravity"
    }

    fn origin(&self) -> Option<Origin> {
        self.origin
    }

    fn potential_energy(&self, s: &mut Scene) -> Option<Id> {
        let terms: Vec<Id> = (0..s.bodies.len())
            .map(|b| {
                let h = vector::dot(s.cx, self.direction, s.kinematics[b].position);
                let v = s.cx.mul(&[s.bodies[b].mass, self.g, h]);
                s.cx.neg(v)
            })
            .collect();
        Some(s.cx.add(&terms))
    }

    fn loads(&self, s: &mut Scene) -> Vec<Load> {
        (0..s.bodies.len())
            .map(|b| {
                let mg = s.cx.mul2(s.bodies[b].mass, self.g);
                Load::Force {
                    body: Some(Attachment::Body(b)),
                    point: s.kinematics[b].position,
                    force: vector::scale(s.cx, mg, self.direction),
                }
            })
            .collect()
    }
}
