//! An applied force at a point.

use crate::element::{Element, Load};
use crate::geometry::Vec3;
use crate::motion::Scene;
use crate::parts::{Attachment, Origin};

/// A force applied at a point (it may depend on q, q̇, t and inputs).
#[derive(Clone, Debug)]
pub struct AppliedForce {
    /// The body it acts on (for the reactions), when known.
    pub body: Option<Attachment>,
    /// Point of application in the ground frame.
    pub position: Vec3,
    /// The force.
    pub vector: Vec3,
    /// Its declaration.
    pub origin: Option<Origin>,
}

impl Element for AppliedForce {
    fn kind(&self) -> &'static str {
        "force"
    }

    fn origin(&self) -> Option<Origin> {
        self.origin
    }

    fn loads(&self, _s: &mut Scene) -> Vec<Load> {
        vec![Load::Force {
            body: self.body,
            point: self.position,
            force: self.vector,
        }]
    }
}
