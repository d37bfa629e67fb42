//! Dimensions of the derivation: every kinetic and potential energy must be an
//! energy, every equation of motion consistent and of the dimension of energy per
//! unit of its coordinate, every reaction a force. A model whose statements are
//! dimensionally sound passes by construction; this catches what the statements
//! cannot show alone (a body whose inertia and mass disagree in kind, a
//! coordinate whose unit does not fit how it is used).

use crate::derivation::Derivation;
use crate::model::Model;
use sym::{Dimension, DimensionError, Id};

/// One dimension problem of the derivation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DerivedDimensionProblem {
    /// What was checked: "the kinetic energy of `rod`", "the equation of `X`".
    pub what: String,
    /// What is wrong.
    pub problem: String,
}

/// The dimension of `e` in `model`, or the sentence that says why it has none.
pub fn dimension_in(model: &Model, e: Id) -> Result<Option<Dimension>, String> {
    model
        .cx
        .dimension_of(e, &|s| model.symbol_dimension(s))
        .map_err(|err| describe(model, err))
}

/// A dimension error in words, with the offending term.
pub fn describe(model: &Model, err: DimensionError) -> String {
    match err {
        DimensionError::Sum {
            term,
            found,
            expected,
        } => format!(
            "its terms disagree: `{}` is {found}, the others {expected}",
            model.cx.to_plain(term)
        ),
        DimensionError::Argument { argument, found } => format!(
            "a function's argument `{}` is {found}, not dimensionless",
            model.cx.to_plain(argument)
        ),
    }
}

/// Checks the energies, equations and reactions of `d`.
///
/// ```
/// use sym::Dimension;
/// let mut m = mech::Model::new("falling");
/// let y = m.coordinate("y");
/// let mass = m.parameter("m", None);
/// let g = m.parameter("g", None);
/// let zero = m.cx.zero();
/// m.add_particle("p", mass, [zero, y]);
/// m.set_gravity(g);
/// m.coordinates[0].dimension = Some(Dimension::length());
/// m.parameters[0].dimension = Some(Dimension::mass());
/// // g in m/s: the potential m g y is not an energy
/// m.parameters[1].dimension = Some(Dimension::length().over(Dimension::time()));
/// let d = mech::derive(&mut m).unwrap();
/// let problems = mech::dimensions::derivation_dimensions(&m, &d);
/// assert!(problems.iter().any(|p| p.what == "the potential energy"));
/// ```
pub fn derivation_dimensions(model: &Model, d: &Derivation) -> Vec<DerivedDimensionProblem> {
    let energy = Dimension::energy();
    let mut out = Vec::new();
    let mut expect = |what: String, e: Id, expected: Option<Dimension>| {
        // 0 has every dimension
        if matches!(model.cx.node(e), sym::Node::Num(r) if r.is_zero()) {
            return;
        }
        match dimension_in(model, e) {
            Err(problem) => out.push(DerivedDimensionProblem { what, problem }),
            Ok(Some(found)) => {
                if let Some(x) = expected {
                    if found != x {
                        out.push(DerivedDimensionProblem {
                            what,
                            problem: format!("it is {found}, not {x}"),
                        });
                    }
                }
            }
            Ok(None) => {}
        }
    };
    for (b, &t) in d.body_kinetic_energies.iter().enumerate() {
        expect(
            format!("the kinetic energy of `{}`", model.bodies[b].name),
            t,
            Some(energy),
        );
    }
    expect("the kinetic energy".into(), d.kinetic_energy, Some(energy));
    expect(
        "the potential energy".into(),
        d.potential_energy,
        Some(energy),
    );
    for (i, c) in model.coordinates.iter().enumerate() {
        let name = &model.cx.symbol(c.symbol).name;
        let per = c.dimension.map(|q| energy.over(q));
        expect(format!("the equation of `{name}`"), d.equations[i], per);
        expect(
            format!("the generalized force on `{name}`"),
            d.generalized_forces[i],
            per,
        );
    }
    for r in &d.reactions {
        for (k, &f) in r.force.iter().enumerate() {
            expect(
                format!(
                    "the reaction at `{}` ({})",
                    model.joints[r.joint].name,
                    ["x", "y", "z"][k]
                ),
                f,
                Some(Dimension::force()),
            );
        }
    }
    out
}
