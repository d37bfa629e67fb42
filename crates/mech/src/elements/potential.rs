//! A potential energy written by the user: it has no force form, so both
//! derivations take it as −∂V/∂q.

use crate::element::{Element, Load};
use crate::motion::Scene;
use crate::parts::Origin;
use sym::Id;

/// An extra potential energy V(q).
#[derive(Clone, Debug)]
pub struct Potential {
    /// V.
    pub energy: Id,
    /// Its declaration.
    pub origin: Option<Origin>,
}

impl Element for Potential {
    fn kind(&self) -> &'static str {
        "potential"
    }

    fn origin(&self) -> Option<Origin> {
        self.origin
    }

    fn potential_energy(&self, _s: &mut Scene) -> Option<Id> {
        Some(self.energy)
    }

    fn loads(&self, _s: &mut Scene) -> Vec<Load> {
        Vec::new()
    }
}
