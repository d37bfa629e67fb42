//! Coulomb friction in joints.
//!
//! In a pin the friction moment on the child has magnitude μ e |N| and opposes the
//! relative rotation; in a slider the friction force has magnitude μ |N| and
//! opposes the relative sliding. Either is an effort −μ e s N on the joint's
//! relative rate w (e = 1 for a slider). N comes from the joint reaction, so it
//! depends on q̈: in a sliding mode (sign s fixed) the generalized force
//! −μ e s N ∂w/∂q̇ is moved to the left-hand side, where it changes the mass
//! matrix. `s` stands for sgn(w)·sgn(N), i.e. sgn w while N > 0 (the lecture's
//! case). While stuck (w = 0) the joint holds an effort τ; it stays stuck while
//! |τ| ≤ μ_s e |N|.

use crate::derivation::{FrictionMode, Holding};
use crate::geometry::{vector, Vec3};
use crate::linsolve;
use crate::mass_matrix::mass_matrix_form;
use crate::model::Model;
use crate::motion::BodyKinematics;
use crate::motion::Scene;
use crate::parts::NormalForce;
use sym::{Id, SymId};

/// The friction joints of `model`, with N taken from `reactions`.
pub fn friction_modes(
    model: &mut Model,
    kin: &[BodyKinematics],
    reactions: &[Vec3],
) -> Vec<FrictionMode> {
    (0..model.frictions.len())
        .filter_map(|k| {
            let fr = model.frictions[k].clone();
            let mut s = Scene {
                cx: &mut model.cx,
                bodies: &model.bodies,
                kinematics: kin,
                joints: &model.joints,
            };
            let axis = crate::joints::axis(&mut s, fr.joint)?;
            let relative_rate = crate::joints::relative_rate(&mut s, fr.joint)?;
            let cx = &mut model.cx;
            let r = reactions[fr.joint];
            let (normal, normal_symbol) = match fr.normal {
                NormalForce::Along(u) => {
                    let n = vector::dot(cx, r, u);
                    (cx.simplify(n), None)
                }
                NormalForce::Resultant => {
                    // the part of R perpendicular to the axis: |R − (R·u) u|
                    let along = vector::dot(cx, r, axis);
                    let axial = vector::scale(cx, along, axis);
                    let perp = vector::sub(cx, r, axial);
                    let rr = vector::dot(cx, perp, perp);
                    let rr = cx.simplify(rr);
                    let n = cx.sqrt(rr);
                    let name = format!("N_{}", model.joints[fr.joint].name);
                    let sym = cx.parameter(&name);
                    (n, cx.as_symbol(sym))
                }
            };
            let n_in_equations = match normal_symbol {
                Some(s) => cx.sym(s),
                None => normal,
            };
            let s = cx.sym(fr.direction);
            let lever = fr.lever(cx);
            let m = cx.mul(&[fr.coefficient, lever, s, n_in_equations]);
            let moment = cx.neg(m);
            let moment = cx.simplify(moment);
            let rates: Vec<SymId> = model.coordinates.iter().map(|c| c.velocity).collect();
            let generalized_force = rates
                .iter()
                .map(|&qd| {
                    let d = cx.diff(relative_rate, qd);
                    let g = cx.mul2(moment, d);
                    cx.simplify(g)
                })
                .collect();
            Some(FrictionMode {
                friction: k,
                joint: fr.joint,
                direction: fr.direction,
                relative_rate,
                normal,
                normal_symbol,
                moment,
                generalized_force,
                holding: None,
            })
        })
        .collect()
}

/// Adds the sticking condition to each friction joint: with the joint locked
/// (ẇ = 0) and its friction replaced by an unknown holding effort τ, solves
/// [M₀ −J; Jᵀ 0] [q̈; τ] = [f₀; −c] where M₀, f₀ are the equations without this
/// joint's friction and ẇ = J·q̈ + c.
pub fn with_holding(
    model: &mut Model,
    mut frictions: Vec<FrictionMode>,
    equations: &[Id],
) -> Vec<FrictionMode> {
    let n = model.coordinates.len();
    if n + 1 > linsolve::MAX_SYMBOLIC_SOLVE {
        return frictions;
    }
    let acc = model.accelerations();
    for f in frictions.iter_mut() {
        if f.normal_symbol.is_some() {
            continue;
        }
        // equations without this friction: E₀ = E + Q_f
        let e0: Vec<Id> = equations
            .iter()
            .zip(&f.generalized_force)
            .map(|(&e, &q)| {
                let s = model.cx.add2(e, q);
                model.cx.simplify(s)
            })
            .collect();
        let Ok((m0, f0)) = mass_matrix_form(model, &e0) else {
            continue;
        };
        let rates: Vec<SymId> = model.coordinates.iter().map(|c| c.velocity).collect();
        let jac: Vec<Id> = rates
            .iter()
            .map(|&qd| {
                let d = model.cx.diff(f.relative_rate, qd);
                model.cx.simplify(d)
            })
            .collect();
        let alpha = model.cx.time_derivative(f.relative_rate);
        let alpha = model.cx.simplify(alpha);
        let Ok(lf) = model.cx.linear_coefficients(alpha, &acc) else {
            continue;
        };
        let mut a: Vec<Vec<Id>> = Vec::with_capacity(n + 1);
        let mut b: Vec<Id> = Vec::with_capacity(n + 1);
        for i in 0..n {
            let mut row = m0[i].clone();
            row.push(model.cx.neg(jac[i]));
            a.push(row);
            b.push(f0[i]);
        }
        let mut row = lf.coefficients.clone();
        row.push(model.cx.zero());
        a.push(row);
        b.push(model.cx.neg(lf.rest));
        let Some(x) = linsolve::solve(&mut model.cx, &a, &b) else {
            continue;
        };
        let accelerations: Vec<Id> = x[..n].iter().map(|&v| model.cx.simplify(v)).collect();
        let map: Vec<(SymId, Id)> = acc
            .iter()
            .copied()
            .zip(accelerations.iter().copied())
            .collect();
        let nn = model.cx.substitute(f.normal, &map);
        let normal = model.cx.simplify(nn);
        let moment = model.cx.simplify(x[n]);
        f.holding = Some(Holding {
            moment,
            normal,
            accelerations,
        });
    }
    frictions
}
