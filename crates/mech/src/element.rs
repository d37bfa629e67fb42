//! The one interface every element of a model goes through — gravity, springs,
//! dampers, applied forces and moments, potentials — so that both derivations
//! and the reactions see every element, and a new kind is one file.
//!
//! An element gives its potential energy, when it has one, and the loads it
//! applies, as physical objects: forces at points of bodies, moments on bodies,
//! efforts on scalar measures. The Lagrange derivation takes the potential where
//! there is one and the virtual work of the loads otherwise; Newton–Euler takes
//! the loads, so that a conservative element is derived twice, independently; the
//! reactions take the forces.

use crate::geometry::Vec3;
use crate::motion::Scene;
use crate::parts::{Attachment, Origin};
use sym::Id;

/// A load an element applies.
#[derive(Clone, Copy, Debug)]
pub enum Load {
    /// A force on a body (or the ground) at a point.
    Force {
        /// The body it acts on, when known (`None`: a force at a moving position
        /// that belongs to no declared body — it has no place in the reactions).
        body: Option<Attachment>,
        /// Where it acts, in the ground frame.
        point: Vec3,
        /// The force.
        force: Vec3,
    },
    /// A moment on a body, in ground-frame components.
    Moment {
        /// The body it turns.
        body: Attachment,
        /// The moment.
        moment: Vec3,
    },
    /// An effort W on a scalar measure s(q, t) with rate w (linear in q̇): its
    /// virtual power is W w, so its generalized force is W ∂w/∂q̇ᵢ (= W ∂s/∂qᵢ).
    Effort {
        /// s, when the measure is a function of the configuration.
        measure: Option<Id>,
        /// w = ṡ.
        rate: Id,
        /// W.
        value: Id,
    },
}

/// An element of a model.
///
/// ```
/// use mech::{Element, Load, Scene};
/// // a constant generalized force on the first coordinate
/// #[derive(Debug)]
/// struct Push(sym::Id, sym::Id);
/// impl Element for Push {
///     fn kind(&self) -> &'static str { "push" }
///     fn origin(&self) -> Option<mech::Origin> { None }
///     fn loads(&self, s: &mut Scene) -> Vec<Load> {
///         let rate = s.cx.time_derivative(self.0);
///         vec![Load::Effort { measure: Some(self.0), rate, value: self.1 }]
///     }
/// }
/// let mut m = mech::Model::new("pushed");
/// let x = m.coordinate("x");
/// let one = m.cx.one();
/// let zero = m.cx.zero();
/// m.add_particle("p", one, [x, zero]);
/// let f = m.cx.parse("F").unwrap();
/// m.elements.push(Box::new(Push(x, f)));
/// let d = mech::derive(&mut m).unwrap();
/// assert_eq!(m.cx.to_plain(d.forcing[0]), "F");
/// assert!(mech::check(&mut m, &d, &Default::default()).passed());
/// ```
pub trait Element: std::fmt::Debug {
    /// The kind, as the model file names it (`spring`, `damper`, …).
    fn kind(&self) -> &'static str;

    /// The statement it came from.
    fn origin(&self) -> Option<Origin>;

    /// Its potential energy V(q), when it is conservative.
    fn potential_energy(&self, _scene: &mut Scene) -> Option<Id> {
        None
    }

    /// The loads it applies — for a conservative element too (the forces whose
    /// potential is [`Element::potential_energy`]); an element whose potential has
    /// no force form (a user-written potential) returns none.
    fn loads(&self, scene: &mut Scene) -> Vec<Load>;

    /// The two points it acts between, when it is drawn as a segment (a spring
    /// or a damper between points), for pictures of the mechanism.
    fn endpoints(&self) -> Option<(Anchor, Anchor)> {
        None
    }
}

/// A point of a body (or of the ground) where an element is attached.
#[derive(Clone, Copy, Debug)]
pub struct Anchor {
    /// What it moves with.
    pub body: Attachment,
    /// Its position in the ground frame.
    pub position: Vec3,
}
