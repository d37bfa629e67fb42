//! A revolute pin: the child turns about an axis fixed in the parent.

use crate::geometry::{vector, Rotation, Vec3};
use crate::motion::{angular_velocity, Scene};
use crate::parts::{Attachment, Joint};
use sym::{Context, Id};

/// R_rel of a pin turned by `angle` about `axis` (parent axes; any length):
/// Rodrigues' rotation, kept as an angle about ±z.
pub(super) fn turn(cx: &mut Context, axis: Vec3, angle: Id) -> Rotation {
    Rotation::axis_angle(cx, axis, angle)
}

/// (ω_child − ω_parent)·u: the rate of turning about the unit axis `u`.
pub(super) fn relative_rate(s: &mut Scene, joint: &Joint, u: Vec3) -> Id {
    let wc = angular_velocity(s.cx, s.kinematics, Attachment::Body(joint.child));
    let wp = angular_velocity(s.cx, s.kinematics, joint.parent);
    let rel = vector::sub(s.cx, wc, wp);
    vector::dot(s.cx, rel, u)
}
