//! The independent derivation used by `check`: Newton–Euler / d'Alembert in
//! Kane's form. For every coordinate qᵢ,
//!
//! Σ_b (m_b r̈_b − F_b)·∂ṙ/∂q̇ᵢ + (I_b φ̈_b − M_b) ∂φ̇_b/∂q̇ᵢ = 0,
//!
//! with accelerations differentiated directly from positions, forces applied as
//! vectors at their points (gravity at mass centres, springs and dampers at their
//! end points) and projected on partial velocities ∂ṙ/∂q̇ᵢ — no energy function,
//! no ∂/∂q. Only extra potentials (which have no force form) enter as −∂V/∂qᵢ.

use crate::derive::Derivation;
use crate::kinematics::{body_kinematics, dot, scale, sub};
use crate::loads::{
    nonconservative_loads, point_velocity, rate, spring_scalar_loads, PointDampers,
};
use crate::model::{DamperKind, Model, SpringKind, Vec2};
use sym::{Id, SymId};

/// A force applied at a point, for projection on partial velocities.
struct PointForce {
    position: Vec2,
    force: Vec2,
}

fn point_forces(model: &mut Model) -> Vec<PointForce> {
    let mut out = Vec::new();
    if let Some(g) = model.gravity.clone() {
        for b in 0..model.bodies.len() {
            let mg = model.cx.mul2(model.bodies[b].mass, g.g);
            let force = scale(model, mg, g.direction);
            out.push(PointForce {
                position: model.bodies[b].position,
                force,
            });
        }
    }
    let mut pair =
        |model: &mut Model, p1: usize, p2: usize, tension_of: &dyn Fn(&mut Model, Id) -> Id| {
            let (r1, r2) = (model.points[p1].position, model.points[p2].position);
            let d = sub(model, r2, r1);
            let dd = dot(model, d, d);
            let len = model.cx.sqrt(dd);
            let tension = tension_of(model, len);
            let inv = model.cx.powi(len, -1);
            let u = scale(model, inv, d);
            let neg = model.cx.neg(tension);
            let f2 = scale(model, neg, u);
            let f1 = scale(model, tension, u);
            out.push(PointForce {
                position: r2,
                force: f2,
            });
            out.push(PointForce {
                position: r1,
                force: f1,
            });
        };
    for i in 0..model.springs.len() {
        let s = model.springs[i].clone();
        if let SpringKind::Between(p1, p2) = s.kind {
            pair(model, p1, p2, &|model, len| {
                let stretch = model.cx.sub(len, s.free_length);
                model.cx.mul2(s.stiffness, stretch)
            });
        }
    }
    for i in 0..model.dampers.len() {
        let d = model.dampers[i].clone();
        if let DamperKind::Between(p1, p2) = d.kind {
            pair(model, p1, p2, &|model, len| {
                let r = rate(model, len);
                model.cx.mul2(d.coefficient, r)
            });
        }
    }
    out
}

/// The Newton–Euler equations Eᵢ (same sign convention as the Lagrange ones:
/// inertia minus applied), simplified. `inertia_override` replaces the centroidal
/// inertia of the given bodies in this path only (to test the checker itself).
pub fn newton_euler_equations(
    model: &mut Model,
    derivation: &Derivation,
    inertia_override: &[(usize, Id)],
) -> Vec<Id> {
    let kin = body_kinematics(model);
    let point_forces = point_forces(model);
    // dampers between points act as the point forces above, not as scalar loads too
    let mut scalar_loads = nonconservative_loads(model, PointDampers::AsForces);
    scalar_loads.extend(spring_scalar_loads(model));
    let coords: Vec<(SymId, SymId)> = model
        .coordinates
        .iter()
        .map(|c| (c.symbol, c.velocity))
        .collect();
    let potentials: Vec<Id> = model.potentials.iter().map(|p| p.energy).collect();
    let extra_v = model.cx.add(&potentials);
    let mut out = Vec::with_capacity(coords.len());
    for &(q, qd) in &coords {
        let mut terms: Vec<Id> = Vec::new();
        for (b, k) in kin.iter().enumerate() {
            let partial = [
                model.cx.diff(k.velocity[0], qd),
                model.cx.diff(k.velocity[1], qd),
            ];
            let ma = scale(model, model.bodies[b].mass, k.acceleration);
            terms.push(dot(model, ma, partial));
            let inertia = inertia_override
                .iter()
                .find(|(ob, _)| *ob == b)
                .map_or(model.bodies[b].inertia, |&(_, i)| i);
            let pw = model.cx.diff(k.angular_velocity, qd);
            terms.push(model.cx.mul(&[inertia, k.angular_acceleration, pw]));
        }
        for pf in &point_forces {
            let v = point_velocity(model, pf.position);
            let partial = [model.cx.diff(v[0], qd), model.cx.diff(v[1], qd)];
            let w = dot(model, pf.force, partial);
            terms.push(model.cx.neg(w));
        }
        for l in &scalar_loads {
            let p = model.cx.diff(l.rate, qd);
            let w = model.cx.mul2(l.value, p);
            terms.push(model.cx.neg(w));
        }
        for f in &derivation.frictions {
            // the friction moment acts on the relative angle of its joint
            let p = model.cx.diff(f.relative_rate, qd);
            let w = model.cx.mul2(f.moment, p);
            terms.push(model.cx.neg(w));
        }
        terms.push(model.cx.diff(extra_v, q));
        let e = model.cx.add(&terms);
        out.push(model.cx.simplify(e));
    }
    out
}
