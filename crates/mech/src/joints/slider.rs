//! A prismatic slider: the child moves along a direction fixed in the parent,
//! without turning relative to it.

use crate::geometry::{vector, Vec3};
use crate::motion::{material_velocity, Scene};
use crate::parts::{Attachment, Joint};
use sym::{Context, Id};

/// The travel of a slider moved by `distance` along `along` (parent axes; any
/// length): distance · along/|along|.
pub(super) fn travel(cx: &mut Context, along: Vec3, distance: Id) -> Vec3 {
    let n2 = vector::dot(cx, along, along);
    let n2 = cx.simplify(n2);
    let inv = cx.pow(n2, sym::Rational::new(-1, 2));
    let s = cx.mul2(distance, inv);
    vector::scale(cx, s, along)
}

/// (v_child − v_parent)·u at the joint's point: the sliding speed along the
/// unit direction `u`.
pub(super) fn relative_rate(s: &mut Scene, joint: &Joint, u: Vec3) -> Id {
    let point = joint.position;
    let vc = material_velocity(s.cx, s.kinematics, Attachment::Body(joint.child), point);
    let vp = material_velocity(s.cx, s.kinematics, joint.parent, point);
    let rel = vector::sub(s.cx, vc, vp);
    vector::dot(s.cx, rel, u)
}
