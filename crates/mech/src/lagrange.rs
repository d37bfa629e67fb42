//! The Lagrange side: T, V and L, the three terms of each coordinate, and the
//! generalized forces of the loads by virtual work.

use crate::derivation::LagrangeTerms;
use crate::element::Load;
use crate::error::{settled, DeriveError};
use crate::geometry::vector;
use crate::model::Model;
use crate::motion::Scene;
use crate::motion::{angular_velocity, BodyKinematics};
use sym::{Context, Id, SymId};

/// Kinetic energy of each body: ½ m v_G·v_G + ½ ω·I_G ω (ω in body axes).
pub fn kinetic_energies(model: &mut Model, kin: &[BodyKinematics]) -> Result<Vec<Id>, DeriveError> {
    let half = model.cx.frac(1, 2);
    let mut out = Vec::with_capacity(kin.len());
    for (b, k) in kin.iter().enumerate() {
        let cx = &mut model.cx;
        let body = &model.bodies[b];
        let v2 = vector::dot(cx, k.velocity, k.velocity);
        let t = cx.mul(&[half, body.mass, v2]);
        let iw = body.inertia.apply(cx, k.angular_velocity_body);
        let w_iw = vector::dot(cx, k.angular_velocity_body, iw);
        let r = cx.mul2(half, w_iw);
        let s = cx.add2(t, r);
        let s = cx.simplify(s);
        let origin = body.origin;
        settled(
            &model.cx,
            &[s],
            || format!("the kinetic energy of `{}`", model.bodies[b].name),
            origin,
        )?;
        out.push(s);
    }
    Ok(out)
}

/// What every element contributes, in element order: its potential energy
/// (simplified; `None` for a nonconservative element) and its loads, each checked
/// against the budget (and for undefined values) with its statement named, so
/// that one too large to derive is named.
pub fn element_contributions(
    model: &mut Model,
    kin: &[BodyKinematics],
) -> Result<Contributions, DeriveError> {
    let mut potentials = Vec::with_capacity(model.elements.len());
    let mut loads = Vec::with_capacity(model.elements.len());
    for e in &model.elements {
        let mut s = Scene {
            cx: &mut model.cx,
            bodies: &model.bodies,
            kinematics: kin,
            joints: &model.joints,
        };
        let v = e.potential_energy(&mut s).map(|v| s.cx.simplify(v));
        if let Some(v) = v {
            settled(
                s.cx,
                &[v],
                || format!("the energy of a {}", e.kind()),
                e.origin(),
            )?;
        }
        let mine = e.loads(&mut s);
        let values: Vec<Id> = mine.iter().flat_map(load_values).collect();
        settled(
            s.cx,
            &values,
            || format!("the loads of a {}", e.kind()),
            e.origin(),
        )?;
        potentials.push(v);
        loads.push(mine);
    }
    Ok(Contributions { potentials, loads })
}

/// What the elements contribute, each entry in element order.
pub struct Contributions {
    /// Potential energies (`None` for nonconservative elements).
    pub potentials: Vec<Option<Id>>,
    /// Loads.
    pub loads: Vec<Vec<Load>>,
}

/// The expressions a load is made of.
fn load_values(l: &Load) -> Vec<Id> {
    match *l {
        Load::Force { point, force, .. } => point.into_iter().chain(force).collect(),
        Load::Moment { moment, .. } => moment.to_vec(),
        Load::Effort { rate, value, .. } => vec![rate, value],
    }
}

/// The three Lagrange terms of every coordinate.
pub fn lagrange_terms(
    model: &mut Model,
    lagrangian: Id,
) -> Result<Vec<LagrangeTerms>, DeriveError> {
    let mut terms = Vec::with_capacity(model.coordinates.len());
    for i in 0..model.coordinates.len() {
        let c = model.coordinates[i].clone();
        let cx = &mut model.cx;
        let p = cx.diff(lagrangian, c.velocity);
        let momentum = cx.simplify(p);
        let dp = cx.time_derivative(momentum);
        let momentum_rate = cx.simplify(dp);
        let dq = cx.diff(lagrangian, c.symbol);
        let coordinate_derivative = cx.simplify(dq);
        let name = cx.symbol(c.symbol).name.clone();
        settled(
            cx,
            &[momentum, momentum_rate, coordinate_derivative],
            || format!("the Lagrange terms of `{name}`"),
            None,
        )?;
        terms.push(LagrangeTerms {
            momentum,
            momentum_rate,
            coordinate_derivative,
        });
    }
    Ok(terms)
}

/// Generalized forces Qᵢ of `loads` by virtual work: F·∂r/∂qᵢ for a force at r,
/// M·∂ω/∂q̇ᵢ for a moment (the partial angular velocity: in space rotations have
/// no angle to differentiate), W ∂s/∂qᵢ for an effort on a measure s (W ∂w/∂q̇ᵢ
/// for one on a rate w). Unsimplified sums, one per coordinate.
pub fn virtual_work(
    cx: &mut Context,
    coordinates: &[(SymId, SymId)],
    kin: &[BodyKinematics],
    loads: &[Load],
) -> Vec<Id> {
    coordinates
        .iter()
        .map(|&(q, qd)| {
            let terms: Vec<Id> = loads
                .iter()
                .map(|l| match *l {
                    Load::Force { point, force, .. } => {
                        let dr = vector::partial(cx, point, q);
                        vector::dot(cx, force, dr)
                    }
                    Load::Moment { body, moment } => {
                        let w = angular_velocity(cx, kin, body);
                        let dw = vector::partial(cx, w, qd);
                        vector::dot(cx, moment, dw)
                    }
                    Load::Effort {
                        measure: Some(s),
                        value,
                        ..
                    } => {
                        let d = cx.diff(s, q);
                        cx.mul2(value, d)
                    }
                    Load::Effort {
                        measure: None,
                        rate,
                        value,
                    } => {
                        let d = cx.diff(rate, qd);
                        cx.mul2(value, d)
                    }
                })
                .collect();
            cx.add(&terms)
        })
        .collect()
}

/// The coordinates with their rates, as pairs of symbols.
pub fn coordinate_pairs(model: &Model) -> Vec<(SymId, SymId)> {
    model
        .coordinates
        .iter()
        .map(|c| (c.symbol, c.velocity))
        .collect()
}
