//! How the bodies move, as data: each body's kinematics (positions, velocities,
//! accelerations, orientation, angular velocity and acceleration), the velocity
//! of a material point, and the [`Scene`] through which elements and joints read
//! the bodies with their motion. [`body_kinematics`](crate::body_kinematics)
//! computes it.

use crate::geometry::{vector, Mat3, Vec3};
use crate::parts::{Attachment, Body, Joint};
use sym::{Context, Id};

/// Motion of one body, every entry simplified.
#[derive(Clone, Debug)]
pub struct BodyKinematics {
    /// Mass-centre position r_G.
    pub position: Vec3,
    /// ṙ_G.
    pub velocity: Vec3,
    /// r̈_G (contains q̈).
    pub acceleration: Vec3,
    /// The rotation matrix (body frame to ground), for rigid bodies.
    pub rotation: Option<Mat3>,
    /// The angle about z, for a rigid body turning in the plane.
    pub angle: Option<Id>,
    /// ω in ground-frame components.
    pub angular_velocity: Vec3,
    /// ω in body-frame components.
    pub angular_velocity_body: Vec3,
    /// ω̇ in body-frame components (the angular acceleration, in body axes).
    pub angular_acceleration_body: Vec3,
}

/// What an element may read: the expressions, the bodies with their kinematics,
/// the joints.
pub struct Scene<'a> {
    /// The expressions' arena.
    pub cx: &'a mut Context,
    /// The model's bodies.
    pub bodies: &'a [Body],
    /// Their kinematics (positions, velocities, angular velocities), in body order.
    pub kinematics: &'a [BodyKinematics],
    /// The model's joints.
    pub joints: &'a [Joint],
}

/// The velocity of the material point of `body` that is at `point` now:
/// v_G + ω × (r − r_G) for a rigid body, v_G for a particle, 0 for the ground.
pub fn material_velocity(
    cx: &mut Context,
    kin: &[BodyKinematics],
    body: Attachment,
    point: Vec3,
) -> Vec3 {
    match body {
        Attachment::Ground => vector::zero(cx),
        Attachment::Body(b) => {
            let k = &kin[b];
            let arm = vector::sub(cx, point, k.position);
            let spin = vector::cross(cx, k.angular_velocity, arm);
            vector::add(cx, k.velocity, spin)
        }
    }
}

/// The angular velocity of an attachment (0 for the ground), ground frame.
pub fn angular_velocity(cx: &mut Context, kin: &[BodyKinematics], a: Attachment) -> Vec3 {
    match a {
        Attachment::Ground => vector::zero(cx),
        Attachment::Body(b) => kin[b].angular_velocity,
    }
}
