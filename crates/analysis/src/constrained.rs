//! Linearization of a constrained model in its independent coordinates: the
//! minimal equations Eᵤ(q, q̇ᵤ, q̈ᵤ, u, t) = 0 (the multipliers eliminated,
//! `mech::constraints::eliminate`), with the independent coordinates chosen at
//! the operating point so that the dependent block of A is nonsingular there.
//! Dependent coordinates follow the independent ones through holonomic
//! constraints, δq_w = W δq_u with W = −A_w⁻¹ A_u; so
//! K₀ = ∂Eᵤ/∂q_u + ∂Eᵤ/∂q_w W, C₀ = ∂Eᵤ/∂q̇_u, M₀ = ∂Eᵤ/∂q̈_u, B₀ = −∂Eᵤ/∂u.
//! Under constraints on the rates the dependent coordinates may not occur in the
//! equations (a rolling disc's contact position does not): they are no state.

use crate::error::AnalysisError;
use crate::linear::{state_space, substitution, Linearization, Matrices, Point};
use mech::{ConstraintKind, Derivation, Model};
use nalgebra::{DMatrix, DVector};
use std::collections::HashMap;
use sym::{Id, SymId};

/// The independent coordinates at the point: a coordinate joins the dependent
/// ones when its column of A raises their rank, in the order `order`.
fn independent_at(a: &DMatrix<f64>, order: &[usize]) -> Option<Vec<usize>> {
    let (m, n) = a.shape();
    let scale = a.amax().max(f64::MIN_POSITIVE);
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut dependent = Vec::new();
    for &j in order {
        if dependent.len() == m {
            break;
        }
        let mut col = a.column(j).into_owned();
        for b in &basis {
            let p = b.iamax();
            col -= b * (col[p] / b[p]);
        }
        if col.amax() > 1e-9 * scale {
            basis.push(col);
            dependent.push(j);
        }
    }
    (dependent.len() == m).then(|| (0..n).filter(|j| !dependent.contains(j)).collect())
}

/// Values at the operating point: the point's substitution, then `extra` (q̈ at
/// its operating value), evaluated with the parameter values.
struct At<'a> {
    at: Vec<(SymId, Id)>,
    extra: Vec<(SymId, Id)>,
    values: &'a HashMap<SymId, f64>,
}

impl At<'_> {
    fn value(&self, model: &mut Model, x: Id) -> f64 {
        let x = model.expand_definitions(x);
        let x = model.cx.substitute(x, &self.at);
        let x = model.cx.substitute(x, &self.extra);
        model.cx.eval(x, &|s| self.values.get(&s).copied())
    }

    fn derivative(&self, model: &mut Model, x: Id, by: SymId) -> f64 {
        let dx = model.cx.diff(x, by);
        self.value(model, dx)
    }
}

/// The coordinates split at the point: (independent, dependent) and W, with
/// δq_w = W δq_u (zero under constraints on the rates, which fix no position).
struct Split {
    independent: Vec<usize>,
    dependent: Vec<usize>,
    w: DMatrix<f64>,
}

impl Split {
    /// ∂x/∂q_u(j) along the constraints: the direct part and through q_w.
    fn along(&self, model: &mut Model, at: &At, x: Id, j: usize) -> f64 {
        let coords = &model.coordinates;
        let direct = coords[self.independent[j]].symbol;
        let through: Vec<SymId> = self.dependent.iter().map(|&k| coords[k].symbol).collect();
        let mut v = at.derivative(model, x, direct);
        for (k, s) in through.into_iter().enumerate() {
            v += at.derivative(model, x, s) * self.w[(k, j)];
        }
        v
    }
}

/// Checks that the point is on the constraints and chooses the independent
/// coordinates there.
fn split(model: &mut Model, d: &Derivation, at: &At) -> Result<Split, AnalysisError> {
    let n = model.coordinates.len();
    let coords = model.coordinates.clone();
    for f in &d.constraints {
        let mut residuals = vec![at.value(model, f.velocity)];
        if f.kind == ConstraintKind::Holonomic {
            residuals.push(at.value(model, f.expression));
        }
        if let Some(&r) = residuals.iter().find(|r| r.is_nan() || r.abs() > 1e-9) {
            return Err(AnalysisError::OffConstraint {
                name: f.name.clone(),
                residual: r,
            });
        }
    }
    let m = d.constraints.len();
    let a = DMatrix::from_fn(m, n, |k, j| at.value(model, d.constraints[k].jacobian[j]));
    // dependent preferably: the coordinates whose initial values the constraints
    // determine, then those the equations do not involve, then positions
    // rather than angles (a rolling disc's contact position), then the
    // later-declared ones
    let mut order: Vec<usize> = (0..n).rev().collect();
    let involved: Vec<bool> = coords
        .iter()
        .map(|c| {
            d.equations
                .iter()
                .any(|&x| model.cx.depends_on(x, c.symbol))
        })
        .collect();
    order.sort_by_key(|&j| {
        let angle = coords[j].dimension.is_some_and(|d| d.is_angle());
        (coords[j].initial.is_some(), involved[j], angle)
    });
    let independent = independent_at(&a, &order).ok_or(AnalysisError::DependentConstraints)?;
    let dependent: Vec<usize> = (0..n).filter(|j| !independent.contains(j)).collect();
    let nu = independent.len();
    let holonomic = d
        .constraints
        .iter()
        .all(|f| f.kind == ConstraintKind::Holonomic);
    let w = if holonomic {
        let aw = DMatrix::from_fn(m, m, |k, j| a[(k, dependent[j])]);
        let au = DMatrix::from_fn(m, nu, |k, j| a[(k, independent[j])]);
        -aw.lu()
            .solve(&au)
            .ok_or(AnalysisError::DependentConstraints)?
    } else {
        DMatrix::zeros(m, nu)
    };
    Ok(Split {
        independent,
        dependent,
        w,
    })
}

/// Linearizes the constrained `d` about `point` (which must lie on the
/// constraints), in the independent coordinates.
pub(crate) fn linearize(
    model: &mut Model,
    d: &Derivation,
    point: &Point,
    outputs: &[(String, Id)],
    values: &HashMap<SymId, f64>,
) -> Result<Linearization, AnalysisError> {
    let coords = model.coordinates.clone();
    let inputs: Vec<SymId> = model.inputs.iter().map(|i| i.symbol).collect();
    let mut at = At {
        at: substitution(model, point),
        extra: Vec::new(),
        values,
    };
    let sp = split(model, d, &at)?;
    let independent = sp.independent.clone();
    let minimal = mech::constraints::eliminate(model, &d.equations, &d.constraints, &independent)
        .map_err(|e| AnalysisError::Missing(format!("the minimal equations: {e}")))?;
    let e: Vec<Id> = minimal
        .equations
        .iter()
        .map(|&x| model.expand_definitions(x))
        .collect();
    let holonomic = d
        .constraints
        .iter()
        .all(|f| f.kind == ConstraintKind::Holonomic);
    if let Some(&j) = sp
        .dependent
        .iter()
        .find(|&&j| !holonomic && e.iter().any(|&x| model.cx.depends_on(x, coords[j].symbol)))
    {
        return Err(AnalysisError::Missing(format!(
            "the minimal equations depend on `{}`, which constraints on the rates do not fix: it would be a state of its own",
            model.cx.symbol(coords[j].symbol).name
        )));
    }
    let nu = independent.len();
    // q̈_u at the point: M_u q̈_u = −E_u(q̈_u = 0)
    let zero = model.cx.zero();
    at.extra = coords.iter().map(|c| (c.acceleration, zero)).collect();
    let mu = DMatrix::from_fn(nu, nu, |i, j| at.value(model, minimal.mass_matrix[i][j]));
    let r0 = DVector::from_fn(nu, |i, _| at.value(model, e[i]));
    if mu.iter().chain(r0.iter()).any(|v| !v.is_finite()) {
        return Err(AnalysisError::Undefined);
    }
    let qdd0 = mu.lu().solve(&(-&r0)).ok_or(AnalysisError::SingularMass)?;
    let rates_zero = point.qd.iter().all(|&x| model.cx.is_zero(x));
    let equilibrium = rates_zero && qdd0.amax() <= 1e-9 * (1.0 + r0.amax());
    at.extra = independent
        .iter()
        .enumerate()
        .map(|(k, &i)| {
            let q = sym::Rational::from_f64(qdd0[k]).unwrap_or(sym::Rational::ZERO);
            (coords[i].acceleration, model.cx.num(q))
        })
        .collect();
    let mut numeric = Matrices {
        mass: vec![vec![0.0; nu]; nu],
        damping: vec![vec![0.0; nu]; nu],
        stiffness: vec![vec![0.0; nu]; nu],
        input: vec![vec![0.0; inputs.len()]; nu],
    };
    for (i, &ei) in e.iter().enumerate() {
        for j in 0..nu {
            let c = &coords[independent[j]];
            numeric.mass[i][j] = at.derivative(model, ei, c.acceleration);
            numeric.damping[i][j] = at.derivative(model, ei, c.velocity);
            numeric.stiffness[i][j] = sp.along(model, &at, ei, j);
        }
        for (k, &u) in inputs.iter().enumerate() {
            numeric.input[i][k] = -at.derivative(model, ei, u);
        }
    }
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
    let (a_state, b_state) = state_space(&numeric)?;
    let (outs, c_out, d_out) = output_matrices(model, &at, &sp, &minimal, outputs);
    let name = |model: &Model, s: SymId| model.cx.symbol(s).name.clone();
    let mut states: Vec<String> = independent
        .iter()
        .map(|&i| name(model, coords[i].symbol))
        .collect();
    states.extend(independent.iter().map(|&i| name(model, coords[i].velocity)));
    Ok(Linearization {
        point: point.clone(),
        equilibrium,
        symbolic: None,
        numeric,
        a: a_state,
        b: b_state,
        c: c_out,
        d: d_out,
        states,
        inputs: inputs.iter().map(|&u| name(model, u)).collect(),
        outputs: outs,
    })
}

/// C and D for `outputs` (the independent coordinates when empty), the
/// dependent rates written in the independent ones.
fn output_matrices(
    model: &mut Model,
    at: &At,
    sp: &Split,
    minimal: &mech::MinimalForm,
    outputs: &[(String, Id)],
) -> (Vec<String>, DMatrix<f64>, DMatrix<f64>) {
    let coords = model.coordinates.clone();
    let inputs: Vec<SymId> = model.inputs.iter().map(|i| i.symbol).collect();
    let nu = sp.independent.len();
    let outs: Vec<(String, Id)> = if outputs.is_empty() {
        sp.independent
            .iter()
            .map(|&i| {
                let c = &coords[i];
                (
                    model.cx.symbol(c.symbol).name.clone(),
                    model.cx.sym(c.symbol),
                )
            })
            .collect()
    } else {
        outputs.to_vec()
    };
    let mut c_out = DMatrix::zeros(outs.len(), 2 * nu);
    let mut d_out = DMatrix::zeros(outs.len(), inputs.len());
    for (r, (_, h)) in outs.iter().enumerate() {
        let h = model.expand_definitions(*h);
        let h = model.cx.substitute(h, &minimal.dependent_rates);
        for j in 0..nu {
            c_out[(r, j)] = sp.along(model, at, h, j);
            c_out[(r, nu + j)] = at.derivative(model, h, coords[sp.independent[j]].velocity);
        }
        for (k, &u) in inputs.iter().enumerate() {
            d_out[(r, k)] = at.derivative(model, h, u);
        }
    }
    (outs.into_iter().map(|(n, _)| n).collect(), c_out, d_out)
}
