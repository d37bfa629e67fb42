//! Unilateral contacts: a gap g(q, t) ≥ 0 at the velocity level ġ = J q̇ + b and
//! the acceleration level g̈ = J q̈ + c, the forces they apply where they act,
//! and the impact law of one contact, solved.
//!
//! # The impact law
//!
//! Lagrange's equations integrated over an impact of vanishing duration keep
//! only the impulsive forces: the generalized momenta ∂T/∂q̇ = M(q) q̇ + p(q, t)
//! jump by the generalized impulse, while q, M and p stay:
//!
//! M(q) (q̇⁺ − q̇⁻) = Jᵀ Λ,  Λ ≥ 0,
//!
//! J = ∂ġ/∂q̇ the contact's row (the normal velocity of the contact point per
//! unit rate, for a point against a surface). Newton's law closes it: the normal
//! velocity after is −e times the one before, v⁺ = −e v⁻ (0 ≤ e ≤ 1). For one
//! contact, Λ = −(1 + e) v⁻ / W with W = J M⁻¹ Jᵀ, and the kinetic energy lost is
//! T⁻ − T⁺ = ½ Λ J (q̇⁻ + q̇⁺)·(−1) = (1 + e) v⁻ ((1 − e) v⁻ − 2 b) / (2 W), which is
//! (1 − e²) v⁻² / (2 W) for a surface at rest. Several contacts that close at the
//! same instant are solved together by the simulator as a linear complementarity
//! problem (Newton's law per contact, Λ ≥ 0, v⁺ + e v⁻ ≥ 0, one of the two zero),
//! with friction Coulomb's law on the tangential impulse (Glocker and Pfeiffer,
//! "Multiple impacts with friction in rigid multibody systems", Nonlinear
//! Dynamics 7, 1995; Pfeiffer and Glocker, *Multibody Dynamics with Unilateral
//! Contacts*, Wiley 1996).

use crate::derivation::{ContactForm, ImpactLaw, TangentForm};
use crate::element::Load;
use crate::error::{settled, DeriveError};
use crate::geometry::vector;
use crate::linsolve;
use crate::model::Model;
use crate::motion::{material_velocity, BodyKinematics};
use crate::parts::{Attachment, Contact};
use sym::{Id, SymId};

/// How far below zero a gap may start (relative to the largest coordinate, at
/// least 1) and still be taken as touching: a gap more negative starts
/// penetrated, which the reader and the simulator refuse.
pub const PENETRATION: f64 = 1e-9;

/// The forces the contacts apply where they act, their multipliers as the
/// unknowns: λ n (+ λ_t t) on the point's body at the contact point and the
/// opposite on the surface's body. A gap written as an expression has no point:
/// its force acts through the coordinates only.
pub fn contact_loads(cx: &mut sym::Context, contacts: &[Contact]) -> Vec<Load> {
    let mut loads = Vec::new();
    for c in contacts {
        let Some(p) = c.point else { continue };
        let lambda = cx.sym(c.multiplier);
        let mut force = vector::scale(cx, lambda, p.normal);
        if let Some((lt, _)) = c.tangential {
            let lt = cx.sym(lt);
            let along = vector::scale(cx, lt, p.tangent);
            force = vector::add(cx, force, along);
        }
        let force = vector::simplified(cx, force);
        let opposite = vector::neg(cx, force);
        for (body, force) in [(p.body, force), (p.surface, opposite)] {
            if let Attachment::Body(_) = body {
                loads.push(Load::Force {
                    body: Some(body),
                    point: p.point,
                    force,
                });
            }
        }
    }
    loads
}

/// The velocity and acceleration forms of `e`, a function of (q, t) (a rate
/// expression when `rate`): (J, ġ, b, c) with ġ = J q̇ + b, g̈ = J q̈ + c.
fn forms(
    model: &mut Model,
    e: Id,
    rate: bool,
    name: &str,
) -> Result<(Vec<Id>, Id, Id, Id), DeriveError> {
    let rates: Vec<SymId> = model.velocities();
    let accelerations: Vec<SymId> = model.accelerations();
    let cx = &mut model.cx;
    let velocity = if rate { e } else { cx.time_derivative(e) };
    let velocity = cx.simplify(velocity);
    let not_linear = |e: sym::NotLinear| DeriveError::NotLinearInRates {
        constraint: name.to_string(),
        detail: e.to_string(),
    };
    let lf = cx
        .linear_coefficients(velocity, &rates)
        .map_err(not_linear)?;
    let jacobian: Vec<Id> = lf.coefficients.iter().map(|&x| cx.simplify(x)).collect();
    let rest = cx.simplify(lf.rest);
    let acc = cx.time_derivative(velocity);
    let acc = cx.simplify(acc);
    let af = cx
        .linear_coefficients(acc, &accelerations)
        .map_err(not_linear)?;
    let acceleration_rest = cx.simplify(af.rest);
    Ok((jacobian, velocity, rest, acceleration_rest))
}

/// Every contact of `model` in the forms the impact law and the simulator use
/// (without the impact law: [`impact_laws`] adds it once M is known).
pub fn contact_forms(
    model: &mut Model,
    kin: &[BodyKinematics],
) -> Result<Vec<ContactForm>, DeriveError> {
    let mut out = Vec::with_capacity(model.contacts.len());
    for c in model.contacts.clone() {
        let (jacobian, velocity, velocity_rest, acceleration_rest) =
            forms(model, c.gap, false, &c.name)?;
        let tangent = match (c.tangential, c.point) {
            (Some((multiplier, impulse)), Some(p)) => {
                let cx = &mut model.cx;
                let vp = material_velocity(cx, kin, p.body, p.point);
                let vs = material_velocity(cx, kin, p.surface, p.point);
                let rel = vector::sub(cx, vp, vs);
                let vt = vector::dot(cx, rel, p.tangent);
                let vt = cx.simplify(vt);
                let (j, v, b, a) = forms(model, vt, true, &c.name)?;
                Some(TangentForm {
                    jacobian: j,
                    velocity: v,
                    velocity_rest: b,
                    acceleration_rest: a,
                    multiplier,
                    impulse,
                })
            }
            _ => None,
        };
        let mut parts = vec![velocity, acceleration_rest];
        if let Some(t) = &tangent {
            parts.extend([t.velocity, t.acceleration_rest]);
        }
        settled(
            &model.cx,
            &parts,
            || format!("the contact `{}`", c.name),
            c.origin,
        )?;
        out.push(ContactForm {
            name: c.name,
            gap: c.gap,
            jacobian,
            velocity,
            velocity_rest,
            acceleration_rest,
            restitution: c.restitution,
            friction: c.friction,
            tangent,
            multiplier: c.multiplier,
            impulse: c.impulse,
            point: c.point,
            impact: None,
            origin: c.origin,
        });
    }
    Ok(out)
}

/// Solves the impact of each contact alone (without friction) with the mass
/// matrix `mass`, for systems of at most [`linsolve::MAX_SYMBOLIC_SOLVE`]
/// coordinates; larger systems are solved numerically at each impact.
///
/// ```
/// let mut model = mech::Model::new("ball");
/// model.coordinate("y");
/// let [y, m, g, e] = ["y", "m", "g", "e"].map(|s| model.cx.parse(s).unwrap());
/// let zero = model.cx.zero();
/// model.add_particle("ball", m, [zero, y]);
/// model.set_gravity(g);
/// let mut symbol = |name: &str| {
///     let p = model.cx.parameter(name);
///     model.cx.as_symbol(p).unwrap()
/// };
/// let (multiplier, impulse) = (symbol("lambda_floor"), symbol("Lambda_floor"));
/// model.contacts.push(mech::Contact {
///     name: "floor".into(),
///     gap: y,
///     restitution: e,
///     friction: None,
///     point: None,
///     multiplier,
///     impulse,
///     tangential: None,
///     origin: None,
/// });
/// let d = mech::derive(&mut model).unwrap(); // derive calls impact_laws
/// let law = d.contacts[0].impact.as_ref().unwrap();
/// assert_eq!(model.cx.to_plain(law.rates_after[0]), "-e*y_dot");
/// assert_eq!(model.cx.to_plain(law.inverse_mass), "1/m");
/// ```
pub fn impact_laws(
    model: &mut Model,
    forms: &mut [ContactForm],
    mass: &[Vec<Id>],
) -> Result<(), DeriveError> {
    if mass.len() > linsolve::MAX_SYMBOLIC_SOLVE {
        return Ok(());
    }
    let rates: Vec<Id> = model
        .velocities()
        .into_iter()
        .map(|s| model.cx.sym(s))
        .collect();
    for f in forms.iter_mut() {
        let cx = &mut model.cx;
        let Some(jump) = linsolve::solve(cx, mass, &f.jacobian) else {
            continue;
        };
        let w: Vec<Id> = f
            .jacobian
            .iter()
            .zip(&jump)
            .map(|(&a, &b)| cx.mul2(a, b))
            .collect();
        let w = cx.add(&w);
        let w = cx.simplify(w);
        if cx.is_zero(w) {
            continue;
        }
        let (one, two) = (cx.one(), cx.int(2));
        let e = f.restitution;
        let one_plus = cx.add2(one, e);
        let one_minus = cx.sub(one, e);
        let v = f.velocity;
        // Λ = −(1 + e) v / W
        let num = cx.mul2(one_plus, v);
        let num = cx.neg(num);
        let inv_w = cx.powi(w, -1);
        let impulse = cx.mul2(num, inv_w);
        let impulse = cx.simplify(impulse);
        let rates_after: Vec<Id> = rates
            .iter()
            .zip(&jump)
            .map(|(&q, &z)| {
                let d = cx.mul2(z, impulse);
                let a = cx.add2(q, d);
                cx.simplify(a)
            })
            .collect();
        // T⁻ − T⁺ = (1 + e) v ((1 − e) v − 2 b) / (2 W)
        let first = cx.mul2(one_minus, v);
        let twice_b = cx.mul2(two, f.velocity_rest);
        let bracket = cx.sub(first, twice_b);
        let lost = cx.mul(&[one_plus, v, bracket, inv_w]);
        let half = cx.frac(1, 2);
        let lost = cx.mul2(half, lost);
        let energy_lost = cx.simplify(lost);
        let jump: Vec<Id> = jump.iter().map(|&z| cx.simplify(z)).collect();
        let mut parts = vec![w, impulse, energy_lost];
        parts.extend(&rates_after);
        settled(
            cx,
            &parts,
            || format!("the impact law of `{}`", f.name),
            f.origin,
        )?;
        f.impact = Some(ImpactLaw {
            rate_jump: jump,
            inverse_mass: w,
            impulse,
            rates_after,
            energy_lost,
        });
    }
    Ok(())
}
