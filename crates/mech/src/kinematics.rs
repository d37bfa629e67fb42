//! Kinematics of every body: positions, velocities and accelerations of mass
//! centres, orientations, angular velocities (from ω̃ = Rᵀ Ṙ) and angular
//! accelerations, by the chain rule on the coordinates.

use crate::geometry::vector;
use crate::model::Model;
pub use crate::motion::BodyKinematics;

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
