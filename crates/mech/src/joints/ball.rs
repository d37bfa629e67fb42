//! A ball joint: the child turns freely about the joint's point, by a rotation
//! relative to the parent (three angles of any sequence, or an axis and angle).
//! It has no single axis or relative rate, so neither friction nor a damper
//! acts on it.

use crate::geometry::Rotation;

/// R_rel of a ball joint: the rotation it is turned by.
pub(super) fn turn(rotation: &Rotation) -> Rotation {
    rotation.clone()
}
