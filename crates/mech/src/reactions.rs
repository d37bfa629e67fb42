//! Joint reactions by Newton's law on the subtree beyond each joint:
//! R = Σ_{b ∈ subtree} m_b r̈_b − Σ (external forces on the subtree).
//!
//! The subtree must connect to the rest of the system only through that joint.
//! Loads without a place (springs and dampers on a coordinate expression, extra
//! potentials) contribute no force here.

use crate::kinematics::{scale, BodyKinematics};
use crate::loads::BodyForce;
use crate::model::{Model, Vec2};

/// The force the parent exerts on the child at every joint, in (q, q̇, q̈, t),
/// simplified, in joint order.
pub fn joint_reactions(
    model: &mut Model,
    kin: &[BodyKinematics],
    forces: &[BodyForce],
) -> Vec<Vec2> {
    (0..model.joints.len())
        .map(|j| {
            let child = model.joints[j].child;
            let subtree = model.subtree(child);
            let mut rx = Vec::new();
            let mut ry = Vec::new();
            for &b in &subtree {
                let ma = scale(model, model.bodies[b].mass, kin[b].acceleration);
                rx.push(ma[0]);
                ry.push(ma[1]);
            }
            for f in forces.iter().filter(|f| subtree.contains(&f.body)) {
                rx.push(model.cx.neg(f.force[0]));
                ry.push(model.cx.neg(f.force[1]));
            }
            let x = model.cx.add(&rx);
            let y = model.cx.add(&ry);
            [model.cx.simplify(x), model.cx.simplify(y)]
        })
        .collect()
}
