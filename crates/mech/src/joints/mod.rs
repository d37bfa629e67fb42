//! Joints, one file per kind: what each allows — the direction of its relative
//! motion and the rate of it, which joint friction and joint dampers act on — and,
//! for a joint that places its child, the local law that places it (as
//! Pinocchio's joint models do): the child's pose from its parent's pose and the
//! joint's own coordinates. A pin measures the relative angular velocity about its
//! axis, a slider the relative velocity along its direction at the joint; a ball
//! joint has no single such rate.

mod ball;
mod pin;
mod slider;

use crate::geometry::{vector, Rotation, Vec3};
use crate::motion::Scene;
use crate::parts::{JointKind, JointMotion, Placement};
use sym::{Context, Id};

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
///     placement: None,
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
    let w = match joint.kind {
        JointKind::Pin { .. } => pin::relative_rate(s, joint, u),
        JointKind::Slider { .. } => slider::relative_rate(s, joint, u),
        JointKind::Ball => return None,
    };
    Some(s.cx.simplify(w))
}

/// A joint's local law: the child's pose relative to its parent's,
/// r = r_p + R_p a + R b with R = R_p R_rel.
#[derive(Clone, Debug)]
pub struct LocalLaw {
    /// `a`: from the parent's mass centre to the joint's point on the child, in
    /// the parent's axes (the slider's travel included).
    pub to_joint: Vec3,
    /// `b`: from the joint to the child's mass centre, in the child's axes.
    pub to_centre: Vec3,
    /// R_rel: the child's axes in the parent's.
    pub turn: Rotation,
}

/// The local law of a placing joint, from what it was placed by.
///
/// ```
/// use mech::{JointMotion, Placement};
/// let mut cx = sym::Context::new();
/// cx.coordinate("s");
/// let (z, o) = (cx.zero(), cx.one());
/// let s = cx.parse("s").unwrap();
/// let two = cx.int(2);
/// // a slider along (2, 0, 0) moved by s: the joint is s along x from the parent's centre
/// let p = Placement { from: [z, z, z], to: [o, z, z], motion: JointMotion::Distance { along: [two, z, z], distance: s } };
/// let law = mech::joints::local_law(&mut cx, &p);
/// assert_eq!(cx.to_plain(law.to_joint[0]), "s");
/// assert_eq!(cx.to_plain(law.to_centre[0]), "-1");
/// ```
pub fn local_law(cx: &mut Context, p: &Placement) -> LocalLaw {
    let (to_joint, turn) = match &p.motion {
        JointMotion::Angle { axis, angle } => (p.from, pin::turn(cx, *axis, *angle)),
        JointMotion::Distance { along, distance } => {
            let travel = slider::travel(cx, *along, *distance);
            let a = vector::add(cx, p.from, travel);
            (vector::simplified(cx, a), Rotation::identity(cx))
        }
        JointMotion::Turn(r) => (p.from, ball::turn(r)),
    };
    let to_centre = vector::neg(cx, p.to);
    LocalLaw {
        to_joint,
        to_centre,
        turn,
    }
}

/// What a placing joint gives: the child's pose, and the joint's point on the
/// child and its axis (zero for a ball joint) in the ground frame, simplified.
#[derive(Clone, Debug)]
pub struct Placed {
    /// The child's mass centre.
    pub position: Vec3,
    /// The child's orientation (R_p R_rel).
    pub rotation: Rotation,
    /// The joint's point on the child.
    pub point: Vec3,
    /// The joint's axis or sliding direction.
    pub axis: Vec3,
}

/// The pose of the child of a placing joint, from its parent's pose (the ground:
/// the origin, unturned; a particle: its placing frame, or unturned) — the law of
/// [`local_law`] written out in the ground frame.
///
/// ```
/// use mech::{JointMotion, Placement, Rotation};
/// let mut cx = sym::Context::new();
/// cx.coordinate("th");
/// let (z, o) = (cx.zero(), cx.one());
/// let th = cx.parse("th").unwrap();
/// let l = cx.parse("l").unwrap();
/// // a pendulum rod hanging from the origin by a pin, its pivot l above its centre
/// let p = Placement { from: [z, z, z], to: [z, l, z], motion: JointMotion::Angle { axis: [z, z, o], angle: th } };
/// let ground = Rotation::identity(&mut cx);
/// let placed = mech::joints::place(&mut cx, [z, z, z], &ground, &p);
/// assert_eq!(cx.to_plain(placed.position[0]), "l*sin(th)");
/// assert_eq!(cx.to_plain(placed.position[1]), "-l*cos(th)");
/// ```
pub fn place(cx: &mut Context, parent: Vec3, parent_rotation: &Rotation, p: &Placement) -> Placed {
    let from = parent_rotation.to_ground(cx, p.from);
    let joint_point = vector::add(cx, parent, from);
    let (rotation, point, axis) = match &p.motion {
        JointMotion::Angle { axis, angle } => {
            let rel = pin::turn(cx, *axis, *angle);
            (parent_rotation.then(cx, &rel), joint_point, *axis)
        }
        JointMotion::Distance { along, distance } => {
            let travel = slider::travel(cx, *along, *distance);
            let travel = parent_rotation.to_ground(cx, travel);
            let point = vector::add(cx, joint_point, travel);
            (parent_rotation.clone(), point, *along)
        }
        JointMotion::Turn(r) => {
            let rel = ball::turn(r);
            let z = vector::zero(cx);
            (parent_rotation.then(cx, &rel), joint_point, z)
        }
    };
    let arm = rotation.to_ground(cx, p.to);
    let position = vector::sub(cx, point, arm);
    let position = vector::simplified(cx, position);
    let axis = parent_rotation.to_ground(cx, axis);
    let axis = vector::simplified(cx, axis);
    let point = vector::simplified(cx, point);
    Placed {
        position,
        rotation,
        point,
        axis,
    }
}
