//! The derivation's data: what `lagrange derive --format json` writes (schema
//! in `docs/json-schema.md`). Every expression in display form.

use crate::data::Data;
use mech::{Attachment, Derivation, Model, NormalForce};
use sym::Id;

/// Version tag of the schema; bumped on incompatible changes.
pub const SCHEMA: &str = "lagrange-derivation/1";

fn e(model: &mut Model, x: Id) -> Data {
    Data::Expr(model.cx.display_form(x))
}

/// A vector: (x, y) in a planar model, (x, y, z) otherwise.
fn vector(model: &mut Model, v: [Id; 3], planar: bool) -> Data {
    let n = if planar { 2 } else { 3 };
    Data::List(v[..n].iter().map(|&x| e(model, x)).collect())
}

fn matrix(model: &mut Model, m: [[Id; 3]; 3]) -> Data {
    Data::List(
        m.iter()
            .map(|row| Data::List(row.iter().map(|&x| e(model, x)).collect()))
            .collect(),
    )
}

fn list(model: &mut Model, v: &[Id]) -> Data {
    Data::List(v.iter().map(|&x| e(model, x)).collect())
}

fn rows(model: &mut Model, m: &[Vec<Id>]) -> Data {
    Data::List(m.iter().map(|row| list(model, row)).collect())
}

fn name(model: &Model, s: sym::SymId) -> Data {
    Data::Text(model.cx.symbol(s).name.clone())
}

fn attachment(model: &Model, a: Attachment) -> Data {
    match a {
        Attachment::Ground => "ground".into(),
        Attachment::Body(b) => model.bodies[b].name.clone().into(),
    }
}

/// The model's names: coordinates, parameters, definitions, inputs.
fn names(model: &mut Model) -> [(&'static str, Data); 4] {
    let coordinates = model
        .coordinates
        .clone()
        .iter()
        .map(|c| {
            Data::map([
                ("name", name(model, c.symbol)),
                ("velocity", name(model, c.velocity)),
                ("acceleration", name(model, c.acceleration)),
                ("initial", c.initial.map(|x| e(model, x)).into()),
                ("initial_rate", c.initial_rate.map(|x| e(model, x)).into()),
            ])
        })
        .collect();
    let parameters = model
        .parameters
        .clone()
        .iter()
        .map(|p| {
            Data::map([
                ("name", name(model, p.symbol)),
                ("value", p.value.map(|x| e(model, x)).into()),
                ("unit", p.unit.clone().into()),
            ])
        })
        .collect();
    let definitions = model
        .definitions
        .clone()
        .iter()
        .map(|df| {
            Data::map([
                ("name", name(model, df.symbol)),
                ("value", e(model, df.value)),
            ])
        })
        .collect();
    let inputs = model
        .inputs
        .clone()
        .iter()
        .map(|i| {
            Data::map([
                ("name", name(model, i.symbol)),
                ("definition", i.definition.map(|x| e(model, x)).into()),
            ])
        })
        .collect();
    [
        ("coordinates", Data::List(coordinates)),
        ("parameters", Data::List(parameters)),
        ("definitions", Data::List(definitions)),
        ("inputs", Data::List(inputs)),
    ]
}

fn bodies(model: &mut Model, d: &Derivation, planar: bool) -> Data {
    Data::List(
        (0..model.bodies.len())
            .map(|b| {
                let k = d.kinematics[b].clone();
                let body = model.bodies[b].clone();
                let zero = model.cx.zero();
                let angular_velocity = if planar {
                    e(model, k.angular_velocity[2])
                } else {
                    vector(model, k.angular_velocity, false)
                };
                let mut v = Data::map([
                    ("name", body.name.clone().into()),
                    (
                        "kind",
                        if body.is_particle() {
                            "particle"
                        } else {
                            "rigid"
                        }
                        .into(),
                    ),
                    ("mass", e(model, body.mass)),
                    ("inertia", e(model, body.inertia.izz())),
                    ("position", vector(model, k.position, planar)),
                    ("velocity", vector(model, k.velocity, planar)),
                    ("acceleration", vector(model, k.acceleration, planar)),
                    ("angle", e(model, k.angle.unwrap_or(zero))),
                    ("angular_velocity", angular_velocity),
                    (
                        "kinetic_energy",
                        d.body_kinetic_energies.get(b).map(|&t| e(model, t)).into(),
                    ),
                ]);
                if !planar {
                    v.push("inertia_tensor", matrix(model, body.inertia.matrix()));
                    v.push("rotation", k.rotation.map(|r| matrix(model, r)).into());
                    v.push(
                        "angular_velocity_body",
                        vector(model, k.angular_velocity_body, false),
                    );
                }
                v
            })
            .collect(),
    )
}

/// The Lagrange terms, the generalized forces and the equations, per coordinate.
fn per_coordinate(model: &mut Model, d: &Derivation) -> [(&'static str, Data); 3] {
    let mut terms = Vec::new();
    let mut gforces = Vec::new();
    let mut equations = Vec::new();
    for (i, c) in model.coordinates.clone().iter().enumerate() {
        let q = model.cx.symbol(c.symbol).name.clone();
        gforces.push((q.clone(), e(model, d.generalized_forces[i])));
        // the energies alone (a long tree) have no Lagrange terms
        let Some(t) = d.terms.get(i).cloned() else {
            continue;
        };
        terms.push((
            q.clone(),
            Data::map([
                ("dL_dqdot", e(model, t.momentum)),
                ("ddt_dL_dqdot", e(model, t.momentum_rate)),
                ("dL_dq", e(model, t.coordinate_derivative)),
            ]),
        ));
        let lhs = model.cx.sub(t.momentum_rate, t.coordinate_derivative);
        equations.push(Data::map([
            ("coordinate", q.into()),
            ("lhs", e(model, lhs)),
            ("rhs", e(model, d.generalized_forces[i])),
            ("residual", e(model, d.equations[i])),
        ]));
    }
    [
        ("lagrange_terms", Data::Map(terms)),
        ("generalized_forces", Data::Map(gforces)),
        ("equations", Data::List(equations)),
    ]
}

fn reactions(model: &mut Model, d: &Derivation, planar: bool) -> Data {
    Data::List(
        d.reactions
            .iter()
            .map(|r| {
                let j = model.joints[r.joint].clone();
                Data::map([
                    ("joint", j.name.clone().into()),
                    ("parent", attachment(model, j.parent)),
                    ("child", model.bodies[j.child].name.clone().into()),
                    ("force", vector(model, r.force, planar)),
                    (
                        "force_eliminated",
                        r.eliminated.map(|f| vector(model, f, planar)).into(),
                    ),
                ])
            })
            .collect(),
    )
}

fn normal_forces(model: &mut Model, d: &Derivation) -> Data {
    Data::List(
        d.normals
            .iter()
            .map(|n| {
                let r = model.rolling[n.rolling].clone();
                Data::map([
                    ("contact", r.name.clone().into()),
                    ("body", model.bodies[r.body].name.clone().into()),
                    ("force", e(model, n.force)),
                ])
            })
            .collect(),
    )
}

fn frictions(model: &mut Model, d: &Derivation) -> Data {
    Data::List(
        d.frictions
            .iter()
            .map(|f| {
                let fr = model.frictions[f.friction].clone();
                let kind = match fr.normal {
                    NormalForce::Along(_) => "along",
                    NormalForce::Resultant => "resultant",
                };
                Data::map([
                    ("joint", model.joints[f.joint].name.clone().into()),
                    ("model", kind.into()),
                    ("coefficient", e(model, fr.coefficient)),
                    ("radius", fr.radius.map(|r| e(model, r)).into()),
                    ("direction", name(model, f.direction)),
                    ("normal", e(model, f.normal)),
                    (
                        "normal_symbol",
                        f.normal_symbol.map(|s| name(model, s)).into(),
                    ),
                    ("relative_rate", e(model, f.relative_rate)),
                    ("moment", e(model, f.moment)),
                    (
                        "holding_moment",
                        f.holding.as_ref().map(|h| e(model, h.moment)).into(),
                    ),
                    (
                        "holding_normal",
                        f.holding.as_ref().map(|h| e(model, h.normal)).into(),
                    ),
                ])
            })
            .collect(),
    )
}

fn constraints(model: &mut Model, d: &Derivation, planar: bool) -> Data {
    Data::List(
        d.constraints
            .iter()
            .map(|c| {
                let kind = match c.kind {
                    mech::ConstraintKind::Holonomic => "holonomic",
                    mech::ConstraintKind::Rate => "rate",
                };
                let forces = c
                    .forces
                    .iter()
                    .map(|f| {
                        Data::map([
                            ("body", attachment(model, f.body)),
                            ("point", vector(model, f.point, planar)),
                            ("direction", vector(model, f.direction, planar)),
                        ])
                    })
                    .collect();
                Data::map([
                    ("name", c.name.clone().into()),
                    ("kind", kind.into()),
                    ("expression", e(model, c.expression)),
                    ("multiplier", name(model, c.multiplier)),
                    ("jacobian", list(model, &c.jacobian)),
                    ("velocity_rest", e(model, c.velocity_rest)),
                    ("acceleration_rest", e(model, c.acceleration_rest)),
                    ("forces", Data::List(forces)),
                ])
            })
            .collect(),
    )
}

fn minimal(model: &mut Model, m: &mech::MinimalForm) -> Data {
    let coords = model.coordinates.clone();
    let rates = m
        .dependent_rates
        .iter()
        .map(|&(r, x)| Data::map([("rate", name(model, r)), ("expression", e(model, x))]))
        .collect();
    Data::map([
        (
            "independent",
            Data::List(
                m.independent
                    .iter()
                    .map(|&i| name(model, coords[i].symbol))
                    .collect(),
            ),
        ),
        ("dependent_rates", Data::List(rates)),
        ("equations", list(model, &m.equations)),
        ("mass_matrix", rows(model, &m.mass_matrix)),
        ("forcing", list(model, &m.forcing)),
    ])
}

/// The derivation's data, in the schema's order.
pub fn build(model: &mut Model, d: &Derivation) -> Data {
    let planar = model.is_planar();
    let mut out = Data::map([
        ("schema", SCHEMA.into()),
        ("model", model.name.clone().into()),
        ("time", "t".into()),
    ]);
    for (k, v) in names(model) {
        out.push(k, v);
    }
    out.push("bodies", bodies(model, d, planar));
    out.push("kinetic_energy", e(model, d.kinetic_energy));
    out.push("potential_energy", e(model, d.potential_energy));
    out.push("lagrangian", e(model, d.lagrangian));
    for (k, v) in per_coordinate(model, d) {
        out.push(k, v);
    }
    out.push("mass_matrix", rows(model, &d.mass_matrix));
    out.push("forcing", list(model, &d.forcing));
    out.push("mass_matrix_symmetric", d.symmetric.into());
    out.push("reactions", reactions(model, d, planar));
    out.push("frictions", frictions(model, d));
    out.push("planar", planar.into());
    out.push("constraints", constraints(model, d, planar));
    out.push("normal_forces", normal_forces(model, d));
    if let Some(m) = &d.minimal {
        out.push("minimal", minimal(model, m));
    }
    // only with contacts: the documents of models without them stay as they were
    if !d.contacts.is_empty() {
        out.push("contacts", crate::contacts::data(model, d));
    }
    out
}
