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

/// The normal force of every rolling contact whose wheel hangs from no joint
/// and carries no other contact: Newton's law on the wheel's subtree along the
/// plane's normal, N = n·(Σ m a − Σ F) (the contact's own force in the plane,
/// among `loads`, has no part along n).
pub fn rolling_normals(
    model: &mut Model,
    kin: &[BodyKinematics],
    loads: &[Load],
) -> Vec<crate::derivation::RollingNormal> {
    let mut out = Vec::new();
    for (k, r) in model.rolling.clone().iter().enumerate() {
        let hangs = model
            .joints
            .iter()
            .any(|j| j.closure.is_none() && j.child == r.body);
        let subtree = model.subtree(r.body);
        let others = model
            .rolling
            .iter()
            .enumerate()
            .any(|(i, o)| i != k && subtree.contains(&o.body));
        if hangs || others {
            continue;
        }
        let cx = &mut model.cx;
        let mut parts: Vec<sym::Id> = Vec::new();
        for &b in &subtree {
            let ma = vector::scale(cx, model.bodies[b].mass, kin[b].acceleration);
            parts.push(vector::dot(cx, r.normal, ma));
        }
        for l in loads {
            if let Load::Force {
                body: Some(Attachment::Body(b)),
                force,
                ..
            } = l
            {
                if subtree.contains(b) {
                    let f = vector::dot(cx, r.normal, *force);
                    parts.push(cx.neg(f));
                }
            }
        }
        let sum = cx.add(&parts);
        let force = cx.simplify(sum);
        out.push(crate::derivation::RollingNormal { rolling: k, force });
    }
    out
}
