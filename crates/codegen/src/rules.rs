//! The rules a model's parameter values must keep (`mech::Model::value_rules`,
//! what the model reader checks the model's own values against: masses
//! positive; stiffnesses, free lengths, damping coefficients, inertias not
//! negative), in the form generated code checks them: the FMU holds every
//! value `fmi2SetReal` gives a parameter to them before the next step.

use mech::{Bound, Model};
use sym::{Id, SymbolKind};

/// A rule of the parameters' values.
#[derive(Clone, Debug)]
pub struct ParameterRule {
    /// The quantity, an expression of the parameters (definitions expanded).
    pub expression: Id,
    /// Whether it must be positive; else zero or positive.
    pub strict: bool,
    /// What it says: ``the mass of `cart` must be positive``.
    pub description: String,
    /// The parameters it depends on, as indices into the model's parameters.
    pub parameters: Vec<usize>,
}

/// The rules of `model` that depend on parameters alone (a rule of the
/// model's own constants was checked when it was read).
///
/// ```
/// let text = "parameter m = 2\nparameter I = 0.1\nparameter k = 5\ncoordinate th = 0\n\
///             body rod mass m inertia I angle th at (0, 0)\nspring stiffness 2*k on th\n";
/// let mut f = model::read_model("rod.lag", text).unwrap();
/// let rules = codegen::parameter_rules(&mut f.model);
/// let said: Vec<&str> = rules.iter().map(|r| r.description.as_str()).collect();
/// assert_eq!(said, [
///     "the mass of `rod` must be positive",
///     "the inertia of `rod` must be zero or positive",
///     "a stiffness must be zero or positive",
/// ]);
/// assert_eq!(rules[2].parameters, [2]);
/// ```
pub fn parameter_rules(model: &mut Model) -> Vec<ParameterRule> {
    let mut rules = Vec::new();
    for rule in model.value_rules.clone() {
        let expression = model.expand_definitions(rule.quantity);
        let symbols = model.cx.free_symbols(expression);
        let of_parameters = symbols
            .iter()
            .all(|&s| matches!(model.cx.symbol(s).kind, SymbolKind::Parameter));
        let parameters: Vec<usize> = model
            .parameters
            .iter()
            .enumerate()
            .filter(|(_, p)| symbols.contains(&p.symbol))
            .map(|(j, _)| j)
            .collect();
        if of_parameters && !parameters.is_empty() {
            rules.push(ParameterRule {
                expression,
                strict: rule.bound == Bound::Positive,
                description: format!("{} {}", rule.what, rule.bound.requirement()),
                parameters,
            });
        }
    }
    rules
}
