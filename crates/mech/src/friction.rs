//! Coulomb friction in pin joints.
//!
//! The friction moment on the child has magnitude μ e |N| and opposes the relative
//! rotation ω_rel = φ̇_child − φ̇_parent. N comes from the joint reaction, so it
//! depends on q̈: in a sliding mode (sign s fixed) the generalized force
//! −μ e s N ∂φ_rel/∂q is moved to the left-hand side, where it changes the mass
//! matrix. `s` stands for sgn(ω_rel)·sgn(N), i.e. sgn ω_rel while N > 0 (the
//! lecture's case). While stuck (ω_rel = 0) the joint holds a moment τ; it stays
//! stuck while |τ| ≤ μ e |N|.

use crate::derive::mass_matrix_form;
use crate::kinematics::dot;
use crate::linsolve;
use crate::loads::{rate, relative_angle};
use crate::model::{Model, NormalForce, Vec2};
use sym::{Id, SymId};

/// The sticking condition of one friction joint.
#[derive(Clone, Debug)]
pub struct Holding {
    /// τ: the moment the locked joint must transmit to the child.
    pub moment: Id,
    /// N while locked.
    pub normal: Id,
    /// q̈ while locked.
    pub accelerations: Vec<Id>,
}

/// One friction joint in its sliding modes.
#[derive(Clone, Debug)]
pub struct FrictionMode {
    /// Index into the model's frictions.
    pub friction: usize,
    /// Index into the model's joints.
    pub joint: usize,
    /// The symbol s of the sliding direction.
    pub direction: SymId,
    /// φ_child − φ_parent.
    pub relative_angle: Id,
    /// ω_rel.
    pub relative_rate: Id,
    /// N in (q, q̇, q̈, t): R·u for the lecture's model, |R| for the journal bearing.
    pub normal: Id,
    /// For the journal-bearing model, the symbol standing for |R| in the equations
    /// (|R| is not linear in q̈, so it stays an unknown solved with them).
    pub normal_symbol: Option<SymId>,
    /// The friction moment on the child in a sliding mode: −μ e s N.
    pub moment: Id,
    /// Its generalized force on each coordinate.
    pub generalized_force: Vec<Id>,
    /// Sticking condition, when small enough to solve symbolically.
    pub holding: Option<Holding>,
}

/// The friction joints of `model`, with N taken from `reactions`.
pub fn friction_modes(model: &mut Model, reactions: &[Vec2]) -> Vec<FrictionMode> {
    (0..model.frictions.len())
        .map(|k| {
            let fr = model.frictions[k].clone();
            let r = reactions[fr.joint];
            let (normal, normal_symbol) = match fr.normal {
                NormalForce::Along(u) => {
                    let n = dot(model, r, u);
                    (model.cx.simplify(n), None)
                }
                NormalForce::Resultant => {
                    let rr = dot(model, r, r);
                    let rr = model.cx.simplify(rr);
                    let n = model.cx.sqrt(rr);
                    let name = format!("N_{}", model.joints[fr.joint].name);
                    let sym = model.cx.parameter(&name);
                    (n, model.cx.as_symbol(sym))
                }
            };
            let n_in_equations = match normal_symbol {
                Some(s) => model.cx.sym(s),
                None => normal,
            };
            let s = model.cx.sym(fr.direction);
            let m = model
                .cx
                .mul(&[fr.coefficient, fr.radius, s, n_in_equations]);
            let moment = model.cx.neg(m);
            let moment = model.cx.simplify(moment);
            let relative_angle = relative_angle(model, fr.joint);
            let relative_rate = rate(model, relative_angle);
            let coords: Vec<SymId> = model.coordinates.iter().map(|c| c.symbol).collect();
            let generalized_force = coords
                .iter()
                .map(|&q| {
                    let d = model.cx.diff(relative_angle, q);
                    let g = model.cx.mul2(moment, d);
                    model.cx.simplify(g)
                })
                .collect();
            FrictionMode {
                friction: k,
                joint: fr.joint,
                direction: fr.direction,
                relative_angle,
                relative_rate,
                normal,
                normal_symbol,
                moment,
                generalized_force,
                holding: None,
            }
        })
        .collect()
}

/// Adds the sticking condition to each friction joint: with the joint locked
/// (φ̈_rel = 0) and its friction replaced by an unknown holding moment τ,
/// solves [M₀ −J; Jᵀ 0] [q̈; τ] = [f₀; −c] where M₀, f₀ are the equations without
/// this joint's friction and φ̈_rel = J·q̈ + c.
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
        let coords: Vec<SymId> = model.coordinates.iter().map(|c| c.symbol).collect();
        let jac: Vec<Id> = coords
            .iter()
            .map(|&q| {
                let d = model.cx.diff(f.relative_angle, q);
                model.cx.simplify(d)
            })
            .collect();
        let alpha = rate(model, f.relative_rate);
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
