//! The machine-readable derivation (schema in `docs/json-schema.md`). Every
//! expression is a string in the model's expression syntax, in display form.

use mech::{Attachment, Derivation, Model, NormalForce};
use serde_json::{json, Map, Value};
use sym::Id;

/// Version tag of the schema; bumped on incompatible changes.
pub const SCHEMA: &str = "lagrange-derivation/1";

fn e(model: &mut Model, x: Id) -> Value {
    let d = model.cx.display_form(x);
    Value::String(model.cx.to_plain(d))
}

/// A vector: (x, y) in a planar model, (x, y, z) otherwise.
fn vector(model: &mut Model, v: [Id; 3], planar: bool) -> Value {
    let n = if planar { 2 } else { 3 };
    Value::Array(v[..n].iter().map(|&x| e(model, x)).collect())
}

fn matrix(model: &mut Model, m: [[Id; 3]; 3]) -> Value {
    Value::Array(
        m.iter()
            .map(|row| Value::Array(row.iter().map(|&x| e(model, x)).collect()))
            .collect(),
    )
}

fn name(model: &Model, s: sym::SymId) -> String {
    model.cx.symbol(s).name.clone()
}

fn attachment(model: &Model, a: Attachment) -> String {
    match a {
        Attachment::Ground => "ground".into(),
        Attachment::Body(b) => model.bodies[b].name.clone(),
    }
}

/// The derivation as a JSON value.
pub fn to_json(model: &mut Model, d: &Derivation) -> Value {
    let coords = model.coordinates.clone();
    let coordinates: Vec<Value> = coords
        .iter()
        .map(|c| {
            json!({
                "name": name(model, c.symbol),
                "velocity": name(model, c.velocity),
                "acceleration": name(model, c.acceleration),
                "initial": c.initial.map(|x| e(model, x)),
                "initial_rate": c.initial_rate.map(|x| e(model, x)),
            })
        })
        .collect();
    let parameters: Vec<Value> = model
        .parameters
        .clone()
        .iter()
        .map(|p| {
            json!({
                "name": name(model, p.symbol),
                "value": p.value.map(|x| e(model, x)),
                "unit": p.unit,
            })
        })
        .collect();
    let definitions: Vec<Value> = model
        .definitions
        .clone()
        .iter()
        .map(|df| json!({"name": name(model, df.symbol), "value": e(model, df.value)}))
        .collect();
    let inputs: Vec<Value> = model
        .inputs
        .clone()
        .iter()
        .map(|i| json!({"name": name(model, i.symbol), "definition": i.definition.map(|x| e(model, x))}))
        .collect();
    let planar = model.is_planar();
    let bodies: Vec<Value> = (0..model.bodies.len())
        .map(|b| {
            let k = d.kinematics[b].clone();
            let body = model.bodies[b].clone();
            let zero = model.cx.zero();
            let mut v = json!({
                "name": body.name,
                "kind": if body.is_particle() { "particle" } else { "rigid" },
                "mass": e(model, body.mass),
                "inertia": e(model, body.inertia.izz()),
                "position": vector(model, k.position, planar),
                "velocity": vector(model, k.velocity, planar),
                "acceleration": vector(model, k.acceleration, planar),
                "angle": e(model, k.angle.unwrap_or(zero)),
                "angular_velocity": if planar {
                    e(model, k.angular_velocity[2])
                } else {
                    vector(model, k.angular_velocity, false)
                },
                "kinetic_energy": e(model, d.body_kinetic_energies[b]),
            });
            if !planar {
                let extra = json!({
                    "inertia_tensor": matrix(model, body.inertia.matrix()),
                    "rotation": k.rotation.map(|r| matrix(model, r)),
                    "angular_velocity_body": vector(model, k.angular_velocity_body, false),
                });
                if let (Value::Object(o), Value::Object(x)) = (&mut v, extra) {
                    o.extend(x);
                }
            }
            v
        })
        .collect();
    let mut terms = Map::new();
    let mut gforces = Map::new();
    let mut equations = Vec::new();
    for (i, c) in coords.iter().enumerate() {
        let t = d.terms[i].clone();
        terms.insert(
            name(model, c.symbol),
            json!({
                "dL_dqdot": e(model, t.momentum),
                "ddt_dL_dqdot": e(model, t.momentum_rate),
                "dL_dq": e(model, t.coordinate_derivative),
            }),
        );
        gforces.insert(name(model, c.symbol), e(model, d.generalized_forces[i]));
        let lhs = model.cx.sub(t.momentum_rate, t.coordinate_derivative);
        equations.push(json!({
            "coordinate": name(model, c.symbol),
            "lhs": e(model, lhs),
            "rhs": e(model, d.generalized_forces[i]),
            "residual": e(model, d.equations[i]),
        }));
    }
    let mass_matrix: Vec<Value> = d
        .mass_matrix
        .iter()
        .map(|row| Value::Array(row.iter().map(|&x| e(model, x)).collect()))
        .collect();
    let forcing: Vec<Value> = d.forcing.iter().map(|&x| e(model, x)).collect();
    let reactions: Vec<Value> = d
        .reactions
        .iter()
        .map(|r| {
            let j = model.joints[r.joint].clone();
            json!({
                "joint": j.name,
                "parent": attachment(model, j.parent),
                "child": model.bodies[j.child].name,
                "force": vector(model, r.force, planar),
                "force_eliminated": r.eliminated.map(|f| vector(model, f, planar)),
            })
        })
        .collect();
    let frictions: Vec<Value> = d
        .frictions
        .iter()
        .map(|f| {
            let fr = model.frictions[f.friction].clone();
            json!({
                "joint": model.joints[f.joint].name,
                "model": match fr.normal { NormalForce::Along(_) => "along", NormalForce::Resultant => "resultant" },
                "coefficient": e(model, fr.coefficient),
                "radius": fr.radius.map(|r| e(model, r)),
                "direction": name(model, f.direction),
                "normal": e(model, f.normal),
                "normal_symbol": f.normal_symbol.map(|s| name(model, s)),
                "relative_rate": e(model, f.relative_rate),
                "moment": e(model, f.moment),
                "holding_moment": f.holding.as_ref().map(|h| e(model, h.moment)),
                "holding_normal": f.holding.as_ref().map(|h| e(model, h.normal)),
            })
        })
        .collect();
    let constraints: Vec<Value> = d
        .constraints
        .iter()
        .map(|c| {
            json!({
                "name": c.name,
                "kind": match c.kind { mech::ConstraintKind::Holonomic => "holonomic", mech::ConstraintKind::Rate => "rate" },
                "expression": e(model, c.expression),
                "multiplier": name(model, c.multiplier),
                "jacobian": Value::Array(c.jacobian.iter().map(|&x| e(model, x)).collect()),
                "velocity_rest": e(model, c.velocity_rest),
                "acceleration_rest": e(model, c.acceleration_rest),
                "forces": Value::Array(c.forces.iter().map(|f| json!({
                    "body": attachment(model, f.body),
                    "point": vector(model, f.point, planar),
                    "direction": vector(model, f.direction, planar),
                })).collect()),
            })
        })
        .collect();
    let minimal = d.minimal.as_ref().map(|m| {
        let coords = model.coordinates.clone();
        json!({
            "independent": m.independent.iter().map(|&i| name(model, coords[i].symbol)).collect::<Vec<_>>(),
            "dependent_rates": m.dependent_rates.iter().map(|&(r, x)| json!({
                "rate": name(model, r),
                "expression": e(model, x),
            })).collect::<Vec<_>>(),
            "equations": m.equations.iter().map(|&x| e(model, x)).collect::<Vec<_>>(),
            "mass_matrix": m.mass_matrix.iter().map(|row| row.iter().map(|&x| e(model, x)).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "forcing": m.forcing.iter().map(|&x| e(model, x)).collect::<Vec<_>>(),
        })
    });
    let mut out = json!({
        "schema": SCHEMA,
        "model": model.name,
        "time": "t",
        "coordinates": coordinates,
        "parameters": parameters,
        "definitions": definitions,
        "inputs": inputs,
        "bodies": bodies,
        "kinetic_energy": e(model, d.kinetic_energy),
        "potential_energy": e(model, d.potential_energy),
        "lagrangian": e(model, d.lagrangian),
        "lagrange_terms": terms,
        "generalized_forces": gforces,
        "equations": equations,
        "mass_matrix": mass_matrix,
        "forcing": forcing,
        "mass_matrix_symmetric": d.symmetric,
        "reactions": reactions,
        "frictions": frictions,
        "planar": planar,
        "constraints": constraints,
    });
    if let Some(m) = minimal {
        out["minimal"] = m;
    }
    out
}
