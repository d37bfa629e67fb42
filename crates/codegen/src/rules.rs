//! The rules a model's parameter values must keep — the ones the model reader
//! checks the model's own values against — for the doors through which other
//! values come in after reading: the FMU's `fmi2SetReal` of a parameter is
//! checked against them before the next step.
//!
//! Today they are read from the bodies: each mass positive, each moment of
//! inertia zero or positive. The stiffnesses, free lengths and damping
//! coefficients the reader also refuses when negative are held by elements
//! that do not show them; when the model carries its reader's rules
//! (`mech::Model::value_rules`), [`value_rules`] takes them from there.

use mech::Model;
use sym::{Id, SymId};

/// An expression of the parameters that must be positive (or zero or positive).
#[derive(Clone, Debug)]
pub struct ValueRule {
    /// The expression.
    pub expression: Id,
    /// Whether it must be positive; else zero or positive.
    pub strict: bool,
    /// What it says: `the mass of `cart` must be positive`.
    pub description: String,
}

/// The rules of `model` whose expressions depend on some parameter (the others
/// were checked when the model was read).
///
/// ```
/// let text = "parameter m = 2\nparameter I = 0.1\ncoordinate th = 0\n\
///             body rod mass m inertia I angle th at (0, 0)\n";
/// let mut f = model::read_model("rod.lag", text).unwrap();
/// let rules = codegen::value_rules(&mut f.model);
/// let said: Vec<&str> = rules.iter().map(|r| r.description.as_str()).collect();
/// assert_eq!(said, ["the mass of `rod` must be positive", "the moment of inertia I_zz of `rod` must be zero or positive"]);
/// ```
pub fn value_rules(model: &mut Model) -> Vec<ValueRule> {
    let planar = model.is_planar();
    let mut rules = Vec::new();
    for body in &model.bodies {
        rules.push(ValueRule {
            expression: body.mass,
            strict: true,
            description: format!("the mass of `{}` must be positive", body.name),
        });
        if body.is_particle() {
            continue;
        }
        let axes = if planar {
            &["zz"][..]
        } else {
            &["xx", "yy", "zz"]
        };
        let first = if planar { 2 } else { 0 };
        for (k, axis) in axes.iter().enumerate() {
            rules.push(ValueRule {
                expression: body.inertia.moments[first + k],
                strict: false,
                description: format!(
                    "the moment of inertia I_{axis} of `{}` must be zero or positive",
                    body.name
                ),
            });
        }
    }
    let parameters: Vec<SymId> = model.parameters.iter().map(|p| p.symbol).collect();
    let mut kept = Vec::new();
    for mut r in rules {
        r.expression = model.expand_definitions(r.expression);
        if parameters
            .iter()
            .any(|&p| model.cx.depends_on(r.expression, p))
        {
            kept.push(r);
        }
    }
    kept
}
