//! `check`: the Lagrange equations against the independent Newton–Euler ones, and
//! the symmetry the mass matrix must have. With constraints, the multiplier form
//! M q̈ + Aᵀλ − f (A from differentiating the constraints) is compared with
//! Newton–Euler taking the constraint forces as unknown loads where they act
//! (−λ at a rolling contact or a loop-closing joint, through that point's own
//! partial velocities; on its measure for a constraint between coordinates).
//! With contacts, the impact law M (q̇⁺ − q̇⁻) = Jᵀ Λ is compared with
//! Newton–Euler in impulsive form (each body's momentum jump against the
//! impulses on it, projected on the partial velocities).

use crate::derivation::Derivation;
use crate::model::Model;
use crate::newton_euler::{impulsive_equations, newton_euler_equations};
pub use crate::newton_euler::{CheckOptions, Perturbation};
use sym::Id;

/// The comparison of one equation.
#[derive(Clone, Debug)]
pub struct EquationCheck {
    /// The coordinate whose equation it is.
    pub coordinate: String,
    /// The Newton–Euler equation.
    pub newton_euler: Id,
    /// Lagrange − Newton–Euler, simplified (0 when they agree).
    pub difference: Id,
    /// Did the difference reduce to 0?
    pub agrees: bool,
}

/// Everything `check` found. (Positive definiteness of M is a numeric property,
/// sampled by the simulator's evaluator: see `sim::definiteness`.)
#[derive(Clone, Debug)]
pub struct CheckReport {
    /// One entry per coordinate.
    pub equations: Vec<EquationCheck>,
    /// Is M symmetric? (`None` when friction makes it non-symmetric by design.)
    pub symmetric: Option<bool>,
    /// With contacts, one entry per coordinate: the impact law M Δq̇ − Jᵀ Λ
    /// against Newton–Euler in impulsive form (empty without contacts).
    pub impacts: Vec<EquationCheck>,
}

impl CheckReport {
    /// Do both derivations agree and is M symmetric where it must be?
    pub fn passed(&self) -> bool {
        self.equations.iter().all(|e| e.agrees)
            && self.impacts.iter().all(|e| e.agrees)
            && self.symmetric.unwrap_or(true)
    }
}

/// Compares `derivation` with an independent Newton–Euler derivation of `model`.
pub fn check(model: &mut Model, derivation: &Derivation, options: &CheckOptions) -> CheckReport {
    let ne = newton_euler_equations(model, derivation, options);
    let equations = derivation
        .equations
        .iter()
        .zip(ne)
        .enumerate()
        .map(|(i, (&el, en))| {
            // the multiplier form: Eᵢ + Σₖ A_kᵢ λₖ
            let mut lhs = vec![el];
            for c in &derivation.constraints {
                let l = model.cx.sym(c.multiplier);
                lhs.push(model.cx.mul2(c.jacobian[i], l));
            }
            let el = model.cx.add(&lhs);
            let d = model.cx.sub(el, en);
            let d = model.expand_definitions(d);
            let difference = model.cx.simplify(d);
            EquationCheck {
                coordinate: model.cx.symbol(model.coordinates[i].symbol).name.clone(),
                newton_euler: en,
                difference,
                agrees: model.cx.is_zero(difference),
            }
        })
        .collect();
    let friction = !derivation.frictions.is_empty();
    let symmetric = (!friction).then_some(derivation.symmetric);
    let impacts = impact_check(model, derivation);
    CheckReport {
        equations,
        symmetric,
        impacts,
    }
}

/// The symbols standing for the rates' jumps Δq̇ in the impact comparison:
/// names no model file can declare (`Δx_dot`), typeset Δẋ.
pub fn rate_jumps(model: &mut Model) -> Vec<Id> {
    let coords = model.coordinates.clone();
    coords
        .iter()
        .map(|c| {
            let name = model.cx.symbol(c.symbol).name.clone();
            let latex = sym::latex_name(&format!("{name}_dot"));
            let d = model.cx.parameter(&format!("Δ{name}_dot"));
            if let Some(s) = model.cx.as_symbol(d) {
                model.cx.set_latex(s, format!("\\Delta {latex}"));
            }
            d
        })
        .collect()
}

/// The impact law by Lagrange, Σⱼ Mᵢⱼ Δq̇ⱼ − Σₖ Jₖᵢ Λₖ (+ Σ Aᵢ λ for the
/// constraints' impulses), against Newton–Euler in impulsive form, per coordinate.
fn impact_check(model: &mut Model, d: &Derivation) -> Vec<EquationCheck> {
    if d.contacts.is_empty() {
        return Vec::new();
    }
    let jumps = rate_jumps(model);
    let ne = impulsive_equations(model, d, &jumps);
    let n = model.coordinates.len();
    (0..n)
        .map(|i| {
            let mut lhs: Vec<Id> = (0..n)
                .map(|j| model.cx.mul2(d.mass_matrix[i][j], jumps[j]))
                .collect();
            for c in &d.contacts {
                let l = model.cx.sym(c.impulse);
                let t = model.cx.mul2(c.jacobian[i], l);
                lhs.push(model.cx.neg(t));
                if let Some(tf) = &c.tangent {
                    let l = model.cx.sym(tf.impulse);
                    let t = model.cx.mul2(tf.jacobian[i], l);
                    lhs.push(model.cx.neg(t));
                }
            }
            for c in &d.constraints {
                let l = model.cx.sym(c.multiplier);
                lhs.push(model.cx.mul2(c.jacobian[i], l));
            }
            let el = model.cx.add(&lhs);
            let diff = model.cx.sub(el, ne[i]);
            let diff = model.expand_definitions(diff);
            let difference = model.cx.simplify(diff);
            EquationCheck {
                coordinate: model.cx.symbol(model.coordinates[i].symbol).name.clone(),
                newton_euler: ne[i],
                difference,
                agrees: model.cx.is_zero(difference),
            }
        })
        .collect()
}
