//! The loads on a system, in the two forms the derivations need: scalar loads
//! (a generalized effort on a scalar measure of the configuration, for virtual
//! work) and force vectors on bodies (for Newton's law on a subtree).
//!
//! A scalar load is a value W acting on a measure s(q, t) — a force component on
//! a coordinate of a point, a moment on an angle, a damper force on a distance.
//! Its virtual work is W δs, so its generalized force is Qᵢ = W ∂s/∂qᵢ; the
//! Newton–Euler path projects with the partial rate ∂ṡ/∂q̇ᵢ instead.

use crate::derive::settled;
use crate::error::DeriveError;
use crate::kinematics::{dot, scale, sub, vector_rate};
use crate::model::{Attachment, DamperKind, Model, SpringKind, Vec2};
use sym::Id;

/// W acting on the measure s (with ṡ already formed).
#[derive(Clone, Copy, Debug)]
pub struct ScalarLoad {
    /// The measure s(q, t).
    pub measure: Id,
    /// Its rate ṡ.
    pub rate: Id,
    /// The effort W.
    pub value: Id,
}

/// A force on a body, for Newton's law on a subtree.
#[derive(Clone, Copy, Debug)]
pub struct BodyForce {
    /// The body pushed.
    pub body: usize,
    /// The force.
    pub force: Vec2,
}

fn distance(model: &mut Model, p1: usize, p2: usize) -> (Id, Vec2) {
    let (a, b) = (model.points[p1].position, model.points[p2].position);
    let d = sub(model, b, a);
    let dd = dot(model, d, d);
    let len = model.cx.sqrt(dd);
    (len, d)
}

fn point_body(model: &Model, p: usize) -> Option<usize> {
    match model.points[p].body {
        Attachment::Body(b) => Some(b),
        Attachment::Ground => None,
    }
}

/// Force vector of a spring or damper between points p1 → p2 whose tension (along
/// p1 → p2, positive pulling the points together) is `tension`: on p2 it is
/// −tension·u, on p1 +tension·u.
fn pair_forces(model: &mut Model, p1: usize, p2: usize, tension: Id, out: &mut Vec<BodyForce>) {
    let (len, d) = distance(model, p1, p2);
    let inv = model.cx.powi(len, -1);
    let u = scale(model, inv, d);
    let on2 = {
        let m = model.cx.neg(tension);
        scale(model, m, u)
    };
    let on1 = scale(model, tension, u);
    if let Some(b) = point_body(model, p2) {
        out.push(BodyForce {
            body: b,
            force: on2,
        });
    }
    if let Some(b) = point_body(model, p1) {
        out.push(BodyForce {
            body: b,
            force: on1,
        });
    }
}

/// Tension of a point spring: k (|d| − L₀).
fn spring_tension(model: &mut Model, k: Id, l0: Id, len: Id) -> Id {
    let stretch = model.cx.sub(len, l0);
    model.cx.mul2(k, stretch)
}

/// Rate of a measure, simplified.
pub fn rate(model: &mut Model, s: Id) -> Id {
    let d = model.cx.time_derivative(s);
    model.cx.simplify(d)
}

/// Which dampers [`nonconservative_loads`] includes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointDampers {
    /// All of them (the virtual-work path).
    Included,
    /// Not those `between` two points, which the Newton–Euler path applies as
    /// forces at the points instead.
    AsForces,
}

/// The nonconservative scalar loads other than joint friction: applied forces and
/// moments, dampers.
pub fn nonconservative_loads(model: &mut Model, point_dampers: PointDampers) -> Vec<ScalarLoad> {
    let mut out = Vec::new();
    for i in 0..model.forces.len() {
        let f = model.forces[i].clone();
        for k in 0..2 {
            let r = rate(model, f.position[k]);
            out.push(ScalarLoad {
                measure: f.position[k],
                rate: r,
                value: f.vector[k],
            });
        }
    }
    for i in 0..model.moments.len() {
        let m = model.moments[i].clone();
        let phi = model.bodies[m.body].angle;
        let r = rate(model, phi);
        out.push(ScalarLoad {
            measure: phi,
            rate: r,
            value: m.value,
        });
        if let Some(other) = m.reaction {
            let phi = model.angle_of(other);
            let r = rate(model, phi);
            let v = model.cx.neg(m.value);
            out.push(ScalarLoad {
                measure: phi,
                rate: r,
                value: v,
            });
        }
    }
    for i in 0..model.dampers.len() {
        let d = model.dampers[i].clone();
        let s = match d.kind {
            DamperKind::On(s) => s,
            DamperKind::Between(..) if point_dampers == PointDampers::AsForces => continue,
            DamperKind::Between(p1, p2) => distance(model, p1, p2).0,
            DamperKind::Joint(j) => relative_angle(model, j),
        };
        let r = rate(model, s);
        let c = model.cx.mul2(d.coefficient, r);
        let v = model.cx.neg(c);
        out.push(ScalarLoad {
            measure: s,
            rate: r,
            value: v,
        });
    }
    out
}

/// φ_child − φ_parent of a joint.
pub fn relative_angle(model: &mut Model, joint: usize) -> Id {
    let (p, c) = (model.joints[joint].parent, model.joints[joint].child);
    let pc = model.bodies[c].angle;
    let pp = model.angle_of(p);
    let d = model.cx.sub(pc, pp);
    model.cx.simplify(d)
}

/// Conservative loads as forces, for Newton–Euler: spring tensions on their
/// measures (coordinate springs) — point springs and gravity are body forces.
pub fn spring_scalar_loads(model: &mut Model) -> Vec<ScalarLoad> {
    let mut out = Vec::new();
    for i in 0..model.springs.len() {
        let s = model.springs[i].clone();
        if let SpringKind::On(measure) = s.kind {
            let t = spring_tension(model, s.stiffness, s.free_length, measure);
            let v = model.cx.neg(t);
            let r = rate(model, measure);
            out.push(ScalarLoad {
                measure,
                rate: r,
                value: v,
            });
        }
    }
    out
}

/// Every force on a body that has a place: gravity, applied forces on known
/// bodies, point springs and point dampers. Used for joint reactions and by the
/// Newton–Euler path.
pub fn body_forces(
    model: &mut Model,
    include_gravity: bool,
) -> Result<Vec<BodyForce>, DeriveError> {
    let mut out = Vec::new();
    if let (Some(g), true) = (model.gravity.clone(), include_gravity) {
        for b in 0..model.bodies.len() {
            let mg = model.cx.mul2(model.bodies[b].mass, g.g);
            let force = scale(model, mg, g.direction);
            out.push(BodyForce { body: b, force });
        }
    }
    for i in 0..model.forces.len() {
        if let Some(Attachment::Body(b)) = model.forces[i].body {
            out.push(BodyForce {
                body: b,
                force: model.forces[i].vector,
            });
        }
    }
    for i in 0..model.springs.len() {
        let s = model.springs[i].clone();
        if let SpringKind::Between(p1, p2) = s.kind {
            let (len, _) = distance(model, p1, p2);
            let t = spring_tension(model, s.stiffness, s.free_length, len);
            let from = out.len();
            pair_forces(model, p1, p2, t, &mut out);
            let fs: Vec<Id> = out[from..].iter().flat_map(|f| f.force).collect();
            settled(model, &fs, || "the force of a spring".into(), s.origin)?;
        }
    }
    for i in 0..model.dampers.len() {
        let d = model.dampers[i].clone();
        if let DamperKind::Between(p1, p2) = d.kind {
            let (len, _) = distance(model, p1, p2);
            let r = rate(model, len);
            let t = model.cx.mul2(d.coefficient, r);
            let from = out.len();
            pair_forces(model, p1, p2, t, &mut out);
            let fs: Vec<Id> = out[from..].iter().flat_map(|f| f.force).collect();
            settled(model, &fs, || "the force of a damper".into(), d.origin)?;
        }
    }
    Ok(out)
}

/// Velocity of a point expression (for partial velocities).
pub fn point_velocity(model: &mut Model, r: Vec2) -> Vec2 {
    vector_rate(model, r)
}
