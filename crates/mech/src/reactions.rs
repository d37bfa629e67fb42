//! Joint reactions by Newton's law on the subtree beyond each joint:
//! R = Σ_{b ∈ subtree} m_b r̈_b − Σ (external forces on the subtree).
//!
//! The subtree must connect to the rest of the system only through that joint.
//! Loads without a place (efforts on scalar measures, user potentials) contribute
//! no force here; forces transmitted through the joint itself (its damper, its
//! friction) are part of R.

use crate::element::Load;
use crate::geometry::{vector, Vec3};
use crate::model::Model;
use crate::motion::BodyKinematics;
use crate::parts::Attachment;

/// The force the parent exerts on the child at every joint, in (q, q̇, q̈, t),
/// simplified, in joint order.
pub fn joint_reactions(model: &mut Model, kin: &[BodyKinematics], loads: &[Load]) -> Vec<Vec3> {
    (0..model.joints.len())
        .map(|j| {
            let subtree = model.subtree(model.joints[j].child);
            let cx = &mut model.cx;
            let mut parts: [Vec<sym::Id>; 3] = Default::default();
            for &b in &subtree {
                let ma = vector::scale(cx, model.bodies[b].mass, kin[b].acceleration);
                for k in 0..3 {
                    parts[k].push(ma[k]);
                }
            }
            for l in loads {
                if let Load::Force {
                    body: Some(Attachment::Body(b)),
                    force,
                    ..
                } = l
                {
                    if subtree.contains(b) {
                        for k in 0..3 {
                            parts[k].push(cx.neg(force[k]));
                        }
                    }
                }
            }
            let sum = parts.map(|p| cx.add(&p));
            vector::simplified(cx, sum)
        })
        .collect()
}
