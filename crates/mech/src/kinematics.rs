//! Kinematics of every body: positions, velocities and accelerations of mass
//! centres, angles and their rates, by the chain rule on the coordinates.

use crate::model::{Model, Vec2};
use sym::Id;

/// Motion of one body, every entry simplified.
#[derive(Clone, Debug)]
pub struct BodyKinematics {
    /// Mass-centre position r_G.
    pub position: Vec2,
    /// ṙ_G.
    pub velocity: Vec2,
    /// r̈_G (contains q̈).
    pub acceleration: Vec2,
    /// Orientation angle φ.
    pub angle: Id,
    /// ω = φ̇.
    pub angular_velocity: Id,
    /// α = φ̈.
    pub angular_acceleration: Id,
}

/// Time derivative of a vector, simplified.
pub fn vector_rate(model: &mut Model, v: Vec2) -> Vec2 {
    let cx = &mut model.cx;
    let a = cx.time_derivative(v[0]);
    let b = cx.time_derivative(v[1]);
    [cx.simplify(a), cx.simplify(b)]
}

/// The kinematics of every body, in body order.
pub fn body_kinematics(model: &mut Model) -> Vec<BodyKinematics> {
    (0..model.bodies.len())
        .map(|b| {
            let position = model.bodies[b].position;
            let position = [
                model.cx.simplify(position[0]),
                model.cx.simplify(position[1]),
            ];
            let velocity = vector_rate(model, position);
            let acceleration = vector_rate(model, velocity);
            let angle = model.bodies[b].angle;
            let w = model.cx.time_derivative(angle);
            let angular_velocity = model.cx.simplify(w);
            let a = model.cx.time_derivative(angular_velocity);
            let angular_acceleration = model.cx.simplify(a);
            BodyKinematics {
                position,
                velocity,
                acceleration,
                angle,
                angular_velocity,
                angular_acceleration,
            }
        })
        .collect()
}

/// a · b for 2-vectors.
pub fn dot(model: &mut Model, a: Vec2, b: Vec2) -> Id {
    let cx = &mut model.cx;
    let x = cx.mul2(a[0], b[0]);
    let y = cx.mul2(a[1], b[1]);
    cx.add2(x, y)
}

/// a − b for 2-vectors.
pub fn sub(model: &mut Model, a: Vec2, b: Vec2) -> Vec2 {
    let cx = &mut model.cx;
    [cx.sub(a[0], b[0]), cx.sub(a[1], b[1])]
}

/// s · v.
pub fn scale(model: &mut Model, s: Id, v: Vec2) -> Vec2 {
    let cx = &mut model.cx;
    [cx.mul2(s, v[0]), cx.mul2(s, v[1])]
}
