//! What the elements acting between two points share: the pair of equal and
//! opposite forces of a tension, and a distance.

use crate::element::Anchor;
use crate::geometry::{vector, Vec3};
use crate::motion::Scene;
use sym::Id;

/// The equal and opposite forces of a tension T (positive pulling the anchors
/// together) between anchors `a` and `b`: +T u on a, −T u on b, u from a to b.
pub(crate) fn pair_forces(s: &mut Scene, a: &Anchor, b: &Anchor, tension: Id) -> Vec<crate::Load> {
    let d = vector::sub(s.cx, b.position, a.position);
    let len = length(s, d);
    let inv = s.cx.powi(len, -1);
    let u = vector::scale(s.cx, inv, d);
    let on_a = vector::scale(s.cx, tension, u);
    let on_b = vector::neg(s.cx, on_a);
    vec![
        crate::Load::Force {
            body: Some(a.body),
            point: a.position,
            force: on_a,
        },
        crate::Load::Force {
            body: Some(b.body),
            point: b.position,
            force: on_b,
        },
    ]
}

/// |d|.
pub(crate) fn length(s: &mut Scene, d: Vec3) -> Id {
    let dd = vector::dot(s.cx, d, d);
    s.cx.sqrt(dd)
}
