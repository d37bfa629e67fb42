//! `check`: the Lagrange equations against the independent Newton–Euler ones, and
//! properties the mass matrix must have.

use crate::derive::Derivation;
use crate::model::Model;
use crate::newton_euler::newton_euler_equations;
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

/// Options of [`check`] (perturbations exist to test the checker itself).
#[derive(Clone, Debug, Default)]
pub struct CheckOptions {
    /// Replace bodies' inertias in the Newton–Euler path only.
    pub inertia_override: Vec<(usize, Id)>,
}

/// Compares `derivation` with an independent Newton–Euler derivation of `model`.
pub fn check(model: &mut Model, derivation: &Derivation, options: &CheckOptions) -> CheckReport {
    let ne = newton_euler_equations(model, derivation, &options.inertia_override);
    let equations = derivation
        .equations
        .iter()
        .zip(ne)
        .enumerate()
        .map(|(i, (&el, en))| {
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
