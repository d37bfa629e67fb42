//! What a joint allows: the direction of its relative motion and the rate of it,
//! which joint friction and joint dampers act on. A pin measures the relative
//! angular velocity about its axis, a slider the relative velocity along its
//! direction at the joint; a ball joint has no single such rate.

use crate::element::Scene;
use crate::geometry::{vector, Vec3};
use crate::kinematics::{angular_velocity, material_velocity};
use crate::model::{Attachment, JointKind};
use sym::Id;

/// The unit direction of joint `j`'s axis (pin) or sliding direction (slider),
/// in the ground frame; `None` for a ball joint.
pub fn axis(s: &mut Scene, j: usize) -> Option<Vec3> {
    let a = match &s.joints[j].kind {
        JointKind::Pin { axis } | JointKind::Slider { axis } => *axis,
        JointKind::Ball => return None,
    };
    let n2 = vector::dot(s.cx, a, a);
    let n2 = s.cx.simplify(n2);
    let inv = s.cx.pow(n2, sym::Rational::new(-1, 2));
    let u = vector::scale(s.cx, inv, a);
    Some(vector::simplified(s.cx, u))
}

/// The rate of joint `j`'s relative motion: (ω_child − ω_parent)·u for a pin,
/// (v_child − v_parent)·u at the joint point for a slider (simplified); `None`
/// for a ball joint.
///
/// ```
/// use mech::{Attachment, Joint, JointKind, Model};
/// let mut m = Model::new("cart-pendulum");
/// let x = m.coordinate("X");
/// let th = m.coordinate("th");
/// let one = m.cx.one();
/// let zero = m.cx.zero();
/// m.add_particle("cart", one, [x, zero]);
/// let (px, py) = (m.cx.parse("X + sin(th)").unwrap(), m.cx.parse("-cos(th)").unwrap());
/// m.add_rigid_body("rod", one, one, [px, py], th);
/// m.joints.push(Joint {
///     name: "pivot".into(),
///     kind: JointKind::Pin { axis: [zero, zero, one] },
///     parent: Attachment::Body(0),
///     child: 1,
///     position: [x, zero, zero],
///     closure: None,
///     origin: None,
/// });
/// let kin = mech::body_kinematics(&mut m);
/// let mut s = mech::Scene { cx: &mut m.cx, bodies: &m.bodies, kinematics: &kin, joints: &m.joints };
/// let w = mech::joints::relative_rate(&mut s, 0).unwrap();
/// assert_eq!(m.cx.to_plain(w), "th_dot");
/// ```
pub fn relative_rate(s: &mut Scene, j: usize) -> Option<Id> {
    let u = axis(s, j)?;
    let joint = &s.joints[j];
    let (parent, child, point) = (joint.parent, Attachment::Body(joint.child), joint.position);
    let rel = match joint.kind {
        JointKind::Pin { .. } => {
            let wc = angular_velocity(s.cx, s.kinematics, child);
            let wp = angular_velocity(s.cx, s.kinematics, parent);
            vector::sub(s.cx, wc, wp)
        }
        JointKind::Slider { .. } => {
            let vc = material_velocity(s.cx, s.kinematics, child, point);
            let vp = material_velocity(s.cx, s.kinematics, parent, point);
            vector::sub(s.cx, vc, vp)
        }
        JointKind::Ball => return None,
    };
    let w = vector::dot(s.cx, rel, u);
    Some(s.cx.simplify(w))
}
