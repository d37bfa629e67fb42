//! Kinematics of every body: positions, velocities and accelerations of mass
//! centres, orientations, angular velocities (from ω̃ = Rᵀ Ṙ) and angular
//! accelerations, by the chain rule on the coordinates.

use crate::geometry::{vector, Mat3, Vec3};
use crate::model::{Attachment, Model};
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

/// The kinematics of every body, in body order.
pub fn body_kinematics(model: &mut Model) -> Vec<BodyKinematics> {
    (0..model.bodies.len())
        .map(|b| {
            let cx = &mut model.cx;
            let body = &model.bodies[b];
            let position = vector::simplified(cx, body.position);
            let velocity = vector::rate(cx, position);
            let acceleration = vector::rate(cx, velocity);
            let (rotation, angle, w, wb) = match &body.rotation {
                None => {
                    let z = vector::zero(cx);
                    (None, None, z, z)
                }
                Some(r) => {
                    let wb = r.angular_velocity_body(cx);
                    let w = r.angular_velocity(cx);
                    (Some(r.matrix), r.planar_angle(), w, wb)
                }
            };
            let alpha = vector::rate(cx, wb);
            BodyKinematics {
                position,
                velocity,
                acceleration,
                rotation,
                angle,
                angular_velocity: w,
                angular_velocity_body: wb,
                angular_acceleration_body: alpha,
            }
        })
        .collect()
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
