//! An applied moment on a body, optionally with its reaction on another.

use crate::element::{Element, Load};
use crate::geometry::{vector, Vec3};
use crate::motion::Scene;
use crate::parts::{Attachment, Origin};

/// A moment (torque) applied to a body, in ground-frame components (about z in a
/// planar model).
#[derive(Clone, Debug)]
pub struct AppliedMoment {
    /// The body it turns.
    pub body: usize,
    /// The body that takes the equal and opposite moment, if any.
    pub reaction: Option<Attachment>,
    /// The moment.
    pub value: Vec3,
    /// Its declaration.
    pub origin: Option<Origin>,
}

impl Element for AppliedMoment {
    fn kind(&self) -> &'static str {
        "moment"
    }

    fn origin(&self) -> Option<Origin> {
        self.origin
    }

    fn loads(&self, s: &mut Scene) -> Vec<Load> {
        let mut out = vec![Load::Moment {
            body: Attachment::Body(self.body),
            moment: self.value,
        }];
        if let Some(other) = self.reaction {
            out.push(Load::Moment {
                body: other,
                moment: vector::neg(s.cx, self.value),
            });
        }
        out
    }
}
