//! The analyses as JSON: what `lagrange linearize` and `lagrange equilibria`
//! write with `--format json`, and the Python package returns.

use crate::{Equilibrium, Linearization, Modes};
use serde_json::{json, Value};
use sym::Id;

/// A matrix as rows.
pub fn numbers(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// The modes and eigenvalues.
fn modes_json(modes: &Modes) -> Value {
    json!({
        "stability": format!("{:?}", modes.stability).to_lowercase(),
        "undamped": modes.undamped.iter().map(|m| json!({
            "omega_squared": m.omega_squared,
            "omega": if m.omega.is_finite() { json!(m.omega) } else { Value::Null },
            "frequency_hz": if m.omega.is_finite() { json!(m.hertz()) } else { Value::Null },
            "shape": m.shape,
        })).collect::<Vec<_>>(),
        "eigenvalues": modes.eigenvalues.iter().map(|e| json!({
            "re": e.re,
            "im": e.im,
            "natural_frequency": e.natural(),
            "damping_ratio": if e.damping_ratio().is_finite() { json!(e.damping_ratio()) } else { Value::Null },
        })).collect::<Vec<_>>(),
    })
}

/// The linearization as `lagrange linearize --format json` writes it.
pub fn linearization(model: &mech::Model, lin: &Linearization, modes: &Modes) -> Value {
    let cx = &model.cx;
    let n = lin.numeric.mass.len();
    let sym = |m: &[Vec<Id>]| -> Value {
        json!(m
            .iter()
            .map(|r| r.iter().map(|&e| cx.to_plain(e)).collect::<Vec<_>>())
            .collect::<Vec<_>>())
    };
    let about: serde_json::Map<String, Value> = (0..n)
        .map(|i| (lin.states[i].clone(), json!(cx.to_plain(lin.point.q[i]))))
        .chain((0..n).map(|i| {
            (
                lin.states[n + i].clone(),
                json!(cx.to_plain(lin.point.qd[i])),
            )
        }))
        .collect();
    json!({
        "model": model.name,
        "about": about,
        "equilibrium": lin.equilibrium,
        "states": lin.states,
        "inputs": lin.inputs,
        "outputs": lin.outputs,
        "symbolic": lin.symbolic.as_ref().map(|s| json!({
            "M0": sym(&s.mass), "C0": sym(&s.damping), "K0": sym(&s.stiffness), "B0": sym(&s.input),
        })),
        "M0": lin.numeric.mass,
        "C0": lin.numeric.damping,
        "K0": lin.numeric.stiffness,
        "B0": lin.numeric.input,
        "A": numbers(&lin.a),
        "B": numbers(&lin.b),
        "C": numbers(&lin.c),
        "D": numbers(&lin.d),
        "modes": modes_json(modes),
    })
}

/// The equilibria as `lagrange equilibria --format json` writes them.
pub fn equilibria(model: &mech::Model, found: &[Equilibrium]) -> Value {
    let names: Vec<String> = model
        .coordinates
        .iter()
        .map(|c| model.cx.symbol(c.symbol).name.clone())
        .collect();
    json!({
        "model": model.name,
        "coordinates": names,
        "equilibria": found.iter().map(|e| json!({
            "q": e.q,
            "exact": e.exact.iter().map(|&x| model.cx.to_plain(x)).collect::<Vec<_>>(),
            "stability": format!("{:?}", e.stability()).to_lowercase(),
            "modes": modes_json(&e.modes),
        })).collect::<Vec<_>>(),
    })
}
