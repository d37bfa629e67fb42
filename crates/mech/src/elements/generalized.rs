//! A generalized force acting directly on a coordinate: Q_q gains its value (a
//! moment on an angle, a force on a length), for loads that have no body to act
//! on in the model (a torque on the frame of a point mass, a drive).

use crate::element::{Element, Load};
use crate::motion::Scene;
use crate::parts::Origin;
use sym::{Id, SymId};

/// Q_q += value.
#[derive(Clone, Debug)]
pub struct GeneralizedForce {
    /// The coordinate q.
    pub coordinate: SymId,
    /// The effort (may depend on q, q̇, t and inputs).
    pub value: Id,
    /// Its declaration.
    pub origin: Option<Origin>,
}

impl Element for GeneralizedForce {
    fn kind(&self) -> &'static str {
        "generalized force"
    }

    fn origin(&self) -> Option<Origin> {
        self.origin
    }

    fn loads(&self, s: &mut Scene) -> Vec<Load> {
        let q = s.cx.sym(self.coordinate);
        let rate = s.cx.time_derivative(q);
        vec![Load::Effort {
            measure: Some(q),
            rate,
            value: self.value,
        }]
    }
}
