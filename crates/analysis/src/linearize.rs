//! Linearization about an operating point: with E(q, q̇, q̈, u, t) = 0 the
//! equations of motion (M q̈ − f), the small motions δq about (q₀, q̇₀, q̈₀, u₀)
//! obey M₀ δq̈ + C₀ δq̇ + K₀ δq = B₀ δu with M₀ = ∂E/∂q̈, C₀ = ∂E/∂q̇,
//! K₀ = ∂E/∂q and B₀ = −∂E/∂u at the point; in state form ẋ = A x + B u with
//! x = (δq, δq̇), and y = C x + D u for outputs h(q, q̇, u).
//!
//! The matrices are symbolic (in the parameters) when the point is written
//! exactly and is an equilibrium, and numeric always.

use crate::error::AnalysisError;
use crate::linear::{state_space, substitution};
use crate::linear::{Linearization, Matrices, Point};
use mech::{Derivation, Model};
use nalgebra::DMatrix;
use std::collections::HashMap;
use sym::{Id, SymId};

/// The equations with the model's definitions expanded and its input
/// definitions left as the input symbols (B₀ needs them as symbols).
fn equations(model: &mut Model, d: &Derivation) -> Vec<Id> {
    d.equations
        .iter()
        .map(|&e| model.expand_definitions(e))
        .collect()
}

/// Refuses what has no linearization: joint friction (not smooth at rest). A
/// constrained model is linearized in its independent coordinates.
pub fn linearizable(d: &Derivation) -> Result<(), AnalysisError> {
    if !d.frictions.is_empty() {
        return Err(AnalysisError::Friction);
    }
    Ok(())
}

/// Linearizes `d` about `point`, with `outputs` (expressions of q, q̇, u; the
/// coordinates when empty) for C and D.
pub fn linearize(
    model: &mut Model,
    d: &Derivation,
    point: &Point,
    outputs: &[(String, Id)],
    values: &HashMap<SymId, f64>,
) -> Result<Linearization, AnalysisError> {
    linearizable(d)?;
    if !d.constraints.is_empty() {
        return crate::constrained::linearize(model, d, point, outputs, values);
    }
    let n = model.coordinates.len();
    let coords = model.coordinates.clone();
    let inputs: Vec<SymId> = model.inputs.iter().map(|i| i.symbol).collect();
    let e = equations(model, d);
    // the point, exactly: q, q̇, u, t; input rates 0
    let at = substitution(model, point);
    let zero = model.cx.zero();
    // q̈₀ = 0 when E vanishes there with q̈ = 0: an equilibrium (exactly when it
    // simplifies to 0, else to round-off)
    let rest: Vec<(SymId, Id)> = coords.iter().map(|c| (c.acceleration, zero)).collect();
    let residual: Vec<Id> = e
        .iter()
        .map(|&x| {
            let x = model.cx.substitute(x, &at);
            let x = model.cx.substitute(x, &rest);
            model.cx.simplify(x)
        })
        .collect();
    let rates_zero = point.qd.iter().all(|&x| model.cx.is_zero(x));
    let exact_equilibrium = rates_zero && residual.iter().all(|&x| model.cx.is_zero(x));
    let eval = |model: &Model, x: Id| model.cx.eval(x, &|s| values.get(&s).copied());
    // q̈₀ numerically: M q̈ = f at the point
    let mass_at: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let m = model.expand_definitions(d.mass_matrix[i][j]);
                    let m = model.cx.substitute(m, &at);
                    eval(model, m)
                })
                .collect()
        })
        .collect();
    let r_num: Vec<f64> = residual.iter().map(|&x| eval(model, x)).collect();
    if r_num
        .iter()
        .chain(mass_at.iter().flatten())
        .any(|v| !v.is_finite())
    {
        return Err(AnalysisError::Undefined);
    }
    // E(q̈) = M q̈ + E(0) = 0 → q̈₀ = −M⁻¹ E(0)
    let m0 = DMatrix::from_fn(n, n, |i, j| mass_at[i][j]);
    let qdd0 = m0
        .clone()
        .lu()
        .solve(&nalgebra::DVector::from_fn(n, |i, _| -r_num[i]))
        .ok_or(AnalysisError::SingularMass)?;
    let scale = 1.0 + r_num.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let equilibrium =
        exact_equilibrium || (rates_zero && qdd0.iter().all(|v| v.abs() <= 1e-9 * scale));
    // the derivatives, at the point (q̈ at q̈₀)
    let qdd_at: Vec<(SymId, Id)> = coords
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let v = if equilibrium {
                zero
            } else {
                let q = sym::Rational::from_f64(qdd0[i]).unwrap_or(sym::Rational::ZERO);
                model.cx.num(q)
            };
            (c.acceleration, v)
        })
        .collect();
    let derivative = |model: &mut Model, x: Id, by: SymId| -> Id {
        let dx = model.cx.diff(x, by);
        let dx = model.cx.substitute(dx, &at);
        let dx = model.cx.substitute(dx, &qdd_at);
        model.cx.simplify(dx)
    };
    let mut sym_m = vec![vec![zero; n]; n];
    let mut sym_c = vec![vec![zero; n]; n];
    let mut sym_k = vec![vec![zero; n]; n];
    let mut sym_b = vec![vec![zero; inputs.len()]; n];
    for i in 0..n {
        for j in 0..n {
            sym_m[i][j] = derivative(model, e[i], coords[j].acceleration);
            sym_c[i][j] = derivative(model, e[i], coords[j].velocity);
            sym_k[i][j] = derivative(model, e[i], coords[j].symbol);
        }
        for (k, &u) in inputs.iter().enumerate() {
            let b = derivative(model, e[i], u);
            sym_b[i][k] = model.cx.neg(b);
        }
    }
    let num = |model: &Model, m: &[Vec<Id>]| -> Vec<Vec<f64>> {
        m.iter()
            .map(|r| r.iter().map(|&x| eval(model, x)).collect())
            .collect()
    };
    let numeric = Matrices {
        mass: num(model, &sym_m),
        damping: num(model, &sym_c),
        stiffness: num(model, &sym_k),
        input: num(model, &sym_b),
    };
    if numeric
        .mass
        .iter()
        .chain(&numeric.damping)
        .chain(&numeric.stiffness)
        .chain(&numeric.input)
        .flatten()
        .any(|v| !v.is_finite())
    {
        return Err(AnalysisError::Undefined);
    }
    // state space: x = (δq, δq̇)
    let (a, b) = state_space(&numeric)?;
    // outputs: the coordinates unless asked otherwise
    let outs: Vec<(String, Id)> = if outputs.is_empty() {
        coords
            .iter()
            .map(|c| {
                (
                    model.cx.symbol(c.symbol).name.clone(),
                    model.cx.sym(c.symbol),
                )
            })
            .collect()
    } else {
        outputs.to_vec()
    };
    let mut c_out = DMatrix::zeros(outs.len(), 2 * n);
    let mut d_out = DMatrix::zeros(outs.len(), inputs.len());
    for (r, (_, h)) in outs.iter().enumerate() {
        let h = model.expand_definitions(*h);
        for j in 0..n {
            let dq = derivative(model, h, coords[j].symbol);
            let dv = derivative(model, h, coords[j].velocity);
            c_out[(r, j)] = eval(model, dq);
            c_out[(r, n + j)] = eval(model, dv);
        }
        for (k, &u) in inputs.iter().enumerate() {
            let du = derivative(model, h, u);
            d_out[(r, k)] = eval(model, du);
        }
    }
    let names = |model: &Model, s: &[SymId]| -> Vec<String> {
        s.iter().map(|&x| model.cx.symbol(x).name.clone()).collect()
    };
    let mut states = names(model, &coords.iter().map(|c| c.symbol).collect::<Vec<_>>());
    states.extend(names(
        model,
        &coords.iter().map(|c| c.velocity).collect::<Vec<_>>(),
    ));
    let exact = exact_equilibrium
        && point.q.iter().chain(&point.u).all(|&x| {
            model.cx.free_symbols(x).iter().all(|&s| {
                values.contains_key(&s)
                    || matches!(model.cx.symbol(s).kind, sym::SymbolKind::Constant(_))
            })
        });
    Ok(Linearization {
        point: point.clone(),
        equilibrium,
        symbolic: exact.then_some(Matrices {
            mass: sym_m,
            damping: sym_c,
            stiffness: sym_k,
            input: sym_b,
        }),
        numeric,
        a,
        b,
        c: c_out,
        d: d_out,
        states,
        inputs: names(model, &inputs),
        outputs: outs.into_iter().map(|(n, _)| n).collect(),
    })
}
