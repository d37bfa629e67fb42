//! The independent derivation used by `check`: Newton–Euler / d'Alembert in
//! Kane's form. For every coordinate qᵢ,
//!
//! Σ_b (m_b a_b − F_b)·∂v_b/∂q̇ᵢ + (I_b α_b + ω_b × I_b ω_b − M_b)·∂ω_b/∂q̇ᵢ = 0,
//!
//! with Newton's law for each mass centre and Euler's equations in body axes,
//! accelerations differentiated directly from positions, every load applied as
//! what it is — a force at a material point, a moment on a body, an effort on a
//! measure — and projected on partial velocities: no energy function, no ∂/∂q.
//! Only potentials written by the user (which have no force form) enter as −∂V/∂qᵢ.

use crate::derivation::Derivation;
use crate::element::Load;
use crate::geometry::vector;
use crate::kinematics::body_kinematics;
use crate::model::Model;
use crate::motion::Scene;
use crate::motion::{angular_velocity, material_velocity, BodyKinematics};
use crate::parts::Inertia;
use sym::{Context, Id};

/// A change made to the Newton–Euler side only, so that a test can see the
/// checker catch a wrong model.
#[derive(Clone, Copy, Debug)]
pub enum Perturbation {
    /// Replace a body's I_zz.
    Inertia {
        /// Index into the model's bodies.
        body: usize,
        /// The replacement.
        izz: Id,
    },
    /// Scale the force of one constraint (index into the derivation's
    /// constraints) as Newton–Euler applies it.
    Constraint {
        /// Index into the derivation's constraints.
        index: usize,
        /// The factor.
        factor: Id,
    },
    /// Scale one element's loads (or, for a potential, its energy).
    Element {
        /// Index into the model's elements.
        index: usize,
        /// The factor.
        factor: Id,
    },
}

/// Options of [`check`].
#[derive(Clone, Debug, Default)]
pub struct CheckOptions {
    /// A perturbation of the Newton–Euler side, to test the checker itself.
    pub perturbation: Option<Perturbation>,
}

/// The loads of every element as Newton–Euler applies them, with the
/// perturbation of the options (if any) made: every load with its value, and the
/// user potentials (which have no loads).
pub(crate) fn applied(
    model: &mut Model,
    kin: &[BodyKinematics],
    options: &CheckOptions,
) -> (Vec<Load>, Vec<Id>) {
    let mut loads = Vec::new();
    let mut potentials = Vec::new();
    for (i, e) in model.elements.iter().enumerate() {
        let mut s = Scene {
            cx: &mut model.cx,
            bodies: &model.bodies,
            kinematics: kin,
            joints: &model.joints,
        };
        let factor = match options.perturbation {
            Some(Perturbation::Element { index, factor }) if index == i => Some(factor),
            _ => None,
        };
        let mine = e.loads(&mut s);
        if mine.is_empty() {
            if let Some(v) = e.potential_energy(&mut s) {
                potentials.push(match factor {
                    Some(f) => s.cx.mul2(f, v),
                    None => v,
                });
            }
            continue;
        }
        loads.extend(mine.into_iter().map(|l| match factor {
            Some(f) => scaled(s.cx, l, f),
            None => l,
        }));
    }
    (loads, potentials)
}

fn scaled(cx: &mut Context, l: Load, f: Id) -> Load {
    match l {
        Load::Force { body, point, force } => Load::Force {
            body,
            point,
            force: vector::scale(cx, f, force),
        },
        Load::Moment { body, moment } => Load::Moment {
            body,
            moment: vector::scale(cx, f, moment),
        },
        Load::Effort {
            measure,
            rate,
            value,
        } => Load::Effort {
            measure,
            rate,
            value: cx.mul2(f, value),
        },
    }
}

/// The Newton–Euler equations Eᵢ (same sign convention as the Lagrange ones:
/// inertia minus applied, the constraint forces among the applied ones),
/// simplified. `options` may perturb one side of the
/// comparison (a body's inertia, an element's loads) to test the checker itself.
pub fn newton_euler_equations(
    model: &mut Model,
    derivation: &Derivation,
    options: &CheckOptions,
) -> Vec<Id> {
    let kin = body_kinematics(model);
    let (mut loads, potentials) = applied(model, &kin, options);
    // the constraint forces, their multipliers as unknowns: at their points where
    // they have points (rolling contacts, joints closing loops), else on the
    // measure each constraint holds
    for (k, c) in derivation.constraints.iter().enumerate() {
        let mine = if c.forces.is_empty() {
            let lambda = model.cx.sym(c.multiplier);
            vec![Load::Effort {
                measure: (c.kind == crate::constraints::ConstraintKind::Holonomic)
                    .then_some(c.expression),
                rate: c.velocity,
                value: model.cx.neg(lambda),
            }]
        } else {
            c.loads(&mut model.cx)
        };
        loads.extend(mine.into_iter().map(|l| match options.perturbation {
            Some(Perturbation::Constraint { index, factor }) if index == k => {
                scaled(&mut model.cx, l, factor)
            }
            _ => l,
        }));
    }
    let extra_v = model.cx.add(&potentials);
    let coords: Vec<(sym::SymId, sym::SymId)> = model
        .coordinates
        .iter()
        .map(|c| (c.symbol, c.velocity))
        .collect();
    let inertias: Vec<Inertia> = model
        .bodies
        .iter()
        .enumerate()
        .map(|(b, body)| match options.perturbation {
            Some(Perturbation::Inertia { body: pb, izz }) if pb == b => {
                let mut i = body.inertia;
                i.moments[2] = izz;
                i
            }
            _ => body.inertia,
        })
        .collect();
    let cx = &mut model.cx;
    // inertia of each body: m a_G (ground frame) and I α + ω × I ω (body frame)
    let euler: Vec<_> = kin
        .iter()
        .zip(&inertias)
        .map(|(k, inertia)| {
            let ia = inertia.apply(cx, k.angular_acceleration_body);
            let iw = inertia.apply(cx, k.angular_velocity_body);
            let gyro = vector::cross(cx, k.angular_velocity_body, iw);
            vector::add(cx, ia, gyro)
        })
        .collect();
    // the velocity each load's work is done through
    let load_rates: Vec<vector::Vec3> = loads
        .iter()
        .map(|l| match *l {
            Load::Force {
                body: Some(b),
                point,
                ..
            } => material_velocity(cx, &kin, b, point),
            Load::Force {
                body: None, point, ..
            } => vector::rate(cx, point),
            Load::Moment { body, .. } => angular_velocity(cx, &kin, body),
            Load::Effort { rate, .. } => [rate, cx.zero(), cx.zero()],
        })
        .collect();
    let mut out = Vec::with_capacity(coords.len());
    for &(q, qd) in &coords {
        let mut terms: Vec<Id> = Vec::new();
        for (b, k) in kin.iter().enumerate() {
            let dv = vector::partial(cx, k.velocity, qd);
            let ma = vector::scale(cx, model.bodies[b].mass, k.acceleration);
            terms.push(vector::dot(cx, ma, dv));
            let dw = vector::partial(cx, k.angular_velocity_body, qd);
            terms.push(vector::dot(cx, euler[b], dw));
        }
        for (l, &rate) in loads.iter().zip(&load_rates) {
            let partial = vector::partial(cx, rate, qd);
            let work = match *l {
                Load::Force { force, .. } => vector::dot(cx, force, partial),
                Load::Moment { moment, .. } => vector::dot(cx, moment, partial),
                Load::Effort { value, .. } => cx.mul2(value, partial[0]),
            };
            terms.push(cx.neg(work));
        }
        for f in &derivation.frictions {
            // the friction effort acts on the relative rate of its joint
            let p = cx.diff(f.relative_rate, qd);
            let w = cx.mul2(f.moment, p);
            terms.push(cx.neg(w));
        }
        terms.push(cx.diff(extra_v, q));
        let e = cx.add(&terms);
        out.push(cx.simplify(e));
    }
    out
}

/// The impact law by Newton–Euler in impulsive form, the independent side of
/// `check`'s impact comparison: over an impact each body's momentum m Δv_G and
/// angular momentum I Δω (body axes) jump by the impulses on it, Δv_G and Δω
/// being ∂v_G/∂q̇ and ∂ω/∂q̇ times the rates' jumps `jumps` (one symbol per
/// coordinate); projected on the partial velocities, the joints' impulses do no
/// virtual work and drop out. For every coordinate qᵢ:
///
/// Σ_b m Δv_G·∂v_G/∂q̇ᵢ + (I Δω)·∂ω/∂q̇ᵢ − Σ_k Λ_k (n·∂v_C/∂q̇ᵢ − n·∂v_S/∂q̇ᵢ) = 0,
///
/// each contact's impulse Λ n (and Λ_t t with friction) applied at its point C
/// on the point's body and opposite on the surface's (a gap written as an
/// expression: Λ on its measure), the constraints' impulses as their forces with
/// the multipliers standing for impulses.
pub fn impulsive_equations(model: &mut Model, derivation: &Derivation, jumps: &[Id]) -> Vec<Id> {
    let kin = body_kinematics(model);
    let mut loads: Vec<Load> = Vec::new();
    for c in &derivation.constraints {
        if c.forces.is_empty() {
            let lambda = model.cx.sym(c.multiplier);
            loads.push(Load::Effort {
                measure: None,
                rate: c.velocity,
                value: model.cx.neg(lambda),
            });
        } else {
            loads.extend(c.loads(&mut model.cx));
        }
    }
    for c in &derivation.contacts {
        let impulse = model.cx.sym(c.impulse);
        let Some(p) = c.point else {
            loads.push(Load::Effort {
                measure: Some(c.gap),
                rate: c.velocity,
                value: impulse,
            });
            continue;
        };
        let cx = &mut model.cx;
        let mut force = vector::scale(cx, impulse, p.normal);
        if let Some(t) = &c.tangent {
            let lt = cx.sym(t.impulse);
            let along = vector::scale(cx, lt, p.tangent);
            force = vector::add(cx, force, along);
        }
        let opposite = vector::neg(cx, force);
        for (body, force) in [(p.body, force), (p.surface, opposite)] {
            loads.push(Load::Force {
                body: Some(body),
                point: p.point,
                force,
            });
        }
    }
    let cx = &mut model.cx;
    let rates: Vec<sym::SymId> = model.coordinates.iter().map(|c| c.velocity).collect();
    // Δv_G and Δω (body axes) of every body, linear in the jumps
    let jump_of = |cx: &mut Context, v: vector::Vec3| -> vector::Vec3 {
        let mut out = vector::zero(cx);
        for (&qd, &d) in rates.iter().zip(jumps) {
            let dv = vector::partial(cx, v, qd);
            let dv = vector::scale(cx, d, dv);
            out = vector::add(cx, out, dv);
        }
        out
    };
    let momenta: Vec<(vector::Vec3, vector::Vec3)> = kin
        .iter()
        .zip(&model.bodies)
        .map(|(k, b)| {
            let dv = jump_of(cx, k.velocity);
            let dw = jump_of(cx, k.angular_velocity_body);
            (vector::scale(cx, b.mass, dv), b.inertia.apply(cx, dw))
        })
        .collect();
    let load_rates: Vec<vector::Vec3> = loads
        .iter()
        .map(|l| match *l {
            Load::Force {
                body: Some(b),
                point,
                ..
            } => material_velocity(cx, &kin, b, point),
            Load::Force {
                body: None, point, ..
            } => vector::rate(cx, point),
            Load::Moment { body, .. } => angular_velocity(cx, &kin, body),
            Load::Effort { rate, .. } => [rate, cx.zero(), cx.zero()],
        })
        .collect();
    let mut out = Vec::with_capacity(rates.len());
    for &qd in &rates {
        let mut terms: Vec<Id> = Vec::new();
        for (k, (p, h)) in kin.iter().zip(&momenta) {
            let dv = vector::partial(cx, k.velocity, qd);
            terms.push(vector::dot(cx, *p, dv));
            let dw = vector::partial(cx, k.angular_velocity_body, qd);
            terms.push(vector::dot(cx, *h, dw));
        }
        for (l, &rate) in loads.iter().zip(&load_rates) {
            let partial = vector::partial(cx, rate, qd);
            let work = match *l {
                Load::Force { force, .. } => vector::dot(cx, force, partial),
                Load::Moment { moment, .. } => vector::dot(cx, moment, partial),
                Load::Effort { value, .. } => cx.mul2(value, partial[0]),
            };
            terms.push(cx.neg(work));
        }
        let e = cx.add(&terms);
        out.push(cx.simplify(e));
    }
    out
}
