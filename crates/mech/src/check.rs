//! `check`: the Lagrange equations against the independent Newton–Euler ones, and
//! the symmetry the mass matrix must have. With constraints, the multiplier form
//! M q̈ + Aᵀλ − f (A from differentiating the constraints) is compared with
//! Newton–Euler taking the constraint forces as unknown loads where they act
//! (−λ at a rolling contact or a loop-closing joint, through that point's own
//! partial velocities; on its measure for a constraint between coordinates).

use crate::derivation::Derivation;
use crate::model::Model;
use crate::newton_euler::newton_euler_equations;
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
}

impl CheckReport {
    /// Do both derivations agree and is M symmetric where it must be?
    pub fn passed(&self) -> bool {
        self.equations.iter().all(|e| e.agrees) && self.symmetric.unwrap_or(true)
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
    CheckReport {
        equations,
        symmetric,
    }
}
