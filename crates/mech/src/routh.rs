//! Routh's reduction: for cyclic coordinates φ (their momenta p_φ constant),
//! the Routhian R(q, q̇, p_φ, t) = L − Σ p_φ φ̇ with the cyclic rates solved
//! from p_φ = ∂L/∂φ̇, which is a Lagrangian for the other coordinates alone:
//! d/dt ∂R/∂q̇ − ∂R/∂q = Q. Its part without rates, −V_eff, gives the
//! effective potential, whose stationary points are the steady motions (the
//! reduced coordinates at rest, the cyclic ones turning at constant rates).

use crate::conserved::{conserved, NotCyclic};
use crate::derivation::{Derivation, LagrangeTerms};
use crate::error::{settled, DeriveError};
use crate::hamilton::{hamiltonian_form_blocked, momentum_form, momentum_symbol};
use crate::linsolve;
use crate::model::Model;
use sym::{Id, SymId};

/// The Routhian and the reduced equations.
#[derive(Clone, Debug)]
pub struct Routhian {
    /// The cyclic coordinates eliminated, by index.
    pub cyclic: Vec<usize>,
    /// The coordinates kept, by index.
    pub reduced: Vec<usize>,
    /// The momentum symbol of each cyclic coordinate (a constant of the motion).
    pub momentum_symbols: Vec<SymId>,
    /// Each cyclic rate φ̇ in (q, q̇ of the kept coordinates, p_φ, t).
    pub cyclic_rates: Vec<Id>,
    /// R = L − Σ p_φ φ̇.
    pub routhian: Id,
    /// R₂, R₁, R₀: R by degree in the kept rates (R₁ the gyroscopic part).
    pub parts: [Id; 3],
    /// V_eff = −R₀.
    pub effective_potential: Id,
    /// The Lagrange terms of R for each kept coordinate.
    pub terms: Vec<LagrangeTerms>,
    /// Qᵢ of the kept coordinates, the cyclic rates eliminated.
    pub generalized_forces: Vec<Id>,
    /// d/dt ∂R/∂q̇ᵢ − ∂R/∂qᵢ − Qᵢ for each kept coordinate.
    pub equations: Vec<Id>,
    /// The reduced equations as M q̈ = f in the kept accelerations.
    pub mass_matrix: Vec<Vec<Id>>,
    /// f.
    pub forcing: Vec<Id>,
}

fn name(model: &Model, i: usize) -> String {
    model.cx.symbol(model.coordinates[i].symbol).name.clone()
}

fn routh_error(detail: String) -> DeriveError {
    DeriveError::Routh { detail }
}

/// Why coordinate `i` cannot be eliminated, in words.
fn not_cyclic_reason(model: &Model, i: usize, why: &NotCyclic) -> String {
    let q = name(model, i);
    match why {
        NotCyclic::InLagrangian(e) => format!(
            "`{q}` is not cyclic: ∂L/∂{q} = {} is not 0",
            model.cx.to_plain(*e)
        ),
        NotCyclic::Force(e) => format!(
            "`{q}` is not cyclic: its generalized force Q_{q} = {} is not 0",
            model.cx.to_plain(*e)
        ),
        NotCyclic::Friction(j) => {
            format!("`{q}` is not cyclic: the friction in joint `{j}` acts along it")
        }
        NotCyclic::Constraint(c) => {
            format!("`{q}` is not cyclic: the force of constraint `{c}` acts along it")
        }
    }
}

/// The Routhian of `d` for the cyclic coordinates `cyclic` (indices), with the
/// reduced equations and the effective potential.
///
/// ```
/// let mut model = mech::Model::new("polar");
/// model.coordinate("r");
/// model.coordinate("phi");
/// let x = model.cx.parse("r*cos(phi)").unwrap();
/// let y = model.cx.parse("r*sin(phi)").unwrap();
/// let m = model.cx.parse("m").unwrap();
/// model.add_particle("p", m, [x, y]);
/// let d = mech::derive(&mut model).unwrap();
/// let r = mech::routhian(&mut model, &d, &[1]).unwrap();
/// // a free particle in the plane: V_eff = p_φ²/(2 m r²), the centrifugal barrier
/// let want = model.cx.parse("p_phi^2/(2*m*r^2)").unwrap();
/// assert!(model.cx.equivalent(r.effective_potential, want));
/// ```
pub fn routhian(
    model: &mut Model,
    d: &Derivation,
    cyclic: &[usize],
) -> Result<Routhian, DeriveError> {
    if let Some(e) = hamiltonian_form_blocked(model, d) {
        return Err(e);
    }
    let n = model.coordinates.len();
    if cyclic.is_empty() {
        return Err(routh_error("no coordinate to eliminate was named".into()));
    }
    if cyclic.len() >= n {
        return Err(routh_error(format!(
            "every coordinate would be eliminated: keep at least one of {}",
            (0..n)
                .map(|i| name(model, i))
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    if cyclic.len() > linsolve::MAX_SYMBOLIC_SOLVE {
        return Err(routh_error(format!(
            "at most {} cyclic coordinates are eliminated symbolically",
            linsolve::MAX_SYMBOLIC_SOLVE
        )));
    }
    let found = conserved(model, d);
    for &i in cyclic {
        if let Some(why) = &found.not_cyclic[i] {
            return Err(routh_error(not_cyclic_reason(model, i, why)));
        }
    }
    let reduced: Vec<usize> = (0..n).filter(|i| !cyclic.contains(i)).collect();
    let momentum_symbols: Vec<SymId> = cyclic.iter().map(|&i| momentum_symbol(model, i)).collect();
    let cyclic_rates = solve_cyclic_rates(model, d, cyclic, &reduced, &momentum_symbols)?;
    let map: Vec<(SymId, Id)> = cyclic
        .iter()
        .zip(&cyclic_rates)
        .map(|(&i, &e)| (model.coordinates[i].velocity, e))
        .collect();
    // R = L − Σ p_φ φ̇, the cyclic rates eliminated
    let mut parts = vec![model.cx.substitute(d.lagrangian, &map)];
    for (&p, &rate) in momentum_symbols.iter().zip(&cyclic_rates) {
        let p = model.cx.sym(p);
        let t = model.cx.mul2(p, rate);
        parts.push(model.cx.neg(t));
    }
    let r = model.cx.add(&parts);
    let routhian = model.cx.simplify(r);
    settled(&model.cx, &[routhian], || "the Routhian".into(), None)?;
    let by_degree = degrees(model, routhian, &reduced);
    let effective_potential = {
        let minus = model.cx.neg(by_degree[2]);
        model.cx.simplify(minus)
    };
    let mut generalized_forces = Vec::with_capacity(reduced.len());
    for &i in &reduced {
        let q = model.cx.substitute(d.generalized_forces[i], &map);
        let q = model.cx.simplify(q);
        if let Some(&c) = cyclic
            .iter()
            .find(|&&c| model.cx.depends_on(q, model.coordinates[c].symbol))
        {
            return Err(routh_error(format!(
                "the generalized force on `{}` depends on the cyclic coordinate `{}`: the reduced equations would not close",
                name(model, i),
                name(model, c)
            )));
        }
        generalized_forces.push(q);
    }
    let (terms, equations) = reduced_equations(model, routhian, &reduced, &generalized_forces)?;
    let accelerations: Vec<SymId> = reduced
        .iter()
        .map(|&i| model.coordinates[i].acceleration)
        .collect();
    let mut mass_matrix = Vec::with_capacity(reduced.len());
    let mut forcing = Vec::with_capacity(reduced.len());
    for (k, &e) in equations.iter().enumerate() {
        let form = model
            .cx
            .linear_coefficients(e, &accelerations)
            .map_err(|err| DeriveError::NotLinearInAccelerations {
                coordinate: name(model, reduced[k]),
                detail: err.to_string(),
            })?;
        mass_matrix.push(form.coefficients);
        let f = model.cx.neg(form.rest);
        forcing.push(model.cx.simplify(f));
    }
    Ok(Routhian {
        cyclic: cyclic.to_vec(),
        reduced,
        momentum_symbols,
        cyclic_rates,
        routhian,
        parts: by_degree,
        effective_potential,
        terms,
        generalized_forces,
        equations,
        mass_matrix,
        forcing,
    })
}

/// The cyclic rates from p_φ = ∂L/∂φ̇: M_cc φ̇ = p − b_c − M_cr q̇_r.
fn solve_cyclic_rates(
    model: &mut Model,
    d: &Derivation,
    cyclic: &[usize],
    reduced: &[usize],
    symbols: &[SymId],
) -> Result<Vec<Id>, DeriveError> {
    let momenta: Vec<Id> = cyclic.iter().map(|&i| d.terms[i].momentum).collect();
    let (mass, offset) = momentum_form(model, &momenta)?;
    let mcc: Vec<Vec<Id>> = mass
        .iter()
        .map(|row| cyclic.iter().map(|&j| row[j]).collect())
        .collect();
    let rhs: Vec<Id> = (0..cyclic.len())
        .map(|k| {
            let mut parts = vec![model.cx.sym(symbols[k])];
            parts.push(model.cx.neg(offset[k]));
            for &j in reduced {
                let v = model.cx.sym(model.coordinates[j].velocity);
                let t = model.cx.mul2(mass[k][j], v);
                parts.push(model.cx.neg(t));
            }
            model.cx.add(&parts)
        })
        .collect();
    let rates = linsolve::solve(&mut model.cx, &mcc, &rhs).ok_or_else(|| {
        routh_error(
            "the cyclic rates cannot be solved from their momenta: their block of the mass matrix is singular".into(),
        )
    })?;
    let rates: Vec<Id> = rates.iter().map(|&r| model.cx.simplify(r)).collect();
    settled(&model.cx, &rates, || "the cyclic rates".into(), None)?;
    Ok(rates)
}

/// R₂, R₁, R₀: the parts of `r` of degree 2, 1 and 0 in the kept rates.
fn degrees(model: &mut Model, r: Id, reduced: &[usize]) -> [Id; 3] {
    let zero = model.cx.zero();
    let rates: Vec<SymId> = reduced
        .iter()
        .map(|&i| model.coordinates[i].velocity)
        .collect();
    let at_rest: Vec<(SymId, Id)> = rates.iter().map(|&v| (v, zero)).collect();
    let r0 = model.cx.substitute(r, &at_rest);
    let r0 = model.cx.simplify(r0);
    let linear: Vec<Id> = rates
        .iter()
        .map(|&v| {
            let dv = model.cx.diff(r, v);
            let dv = model.cx.substitute(dv, &at_rest);
            let vs = model.cx.sym(v);
            model.cx.mul2(dv, vs)
        })
        .collect();
    let r1 = model.cx.add(&linear);
    let r1 = model.cx.simplify(r1);
    let lower = model.cx.add2(r1, r0);
    let r2 = model.cx.sub(r, lower);
    [model.cx.simplify(r2), r1, r0]
}

/// The Lagrange terms of R and the reduced equations.
fn reduced_equations(
    model: &mut Model,
    routhian: Id,
    reduced: &[usize],
    forces: &[Id],
) -> Result<(Vec<LagrangeTerms>, Vec<Id>), DeriveError> {
    let mut terms = Vec::with_capacity(reduced.len());
    let mut equations = Vec::with_capacity(reduced.len());
    for (k, &i) in reduced.iter().enumerate() {
        let c = model.coordinates[i].clone();
        let p = model.cx.diff(routhian, c.velocity);
        let momentum = model.cx.simplify(p);
        let dp = model.cx.time_derivative(momentum);
        let momentum_rate = model.cx.simplify(dp);
        let dq = model.cx.diff(routhian, c.symbol);
        let coordinate_derivative = model.cx.simplify(dq);
        let lhs = model.cx.sub(momentum_rate, coordinate_derivative);
        let e = model.cx.sub(lhs, forces[k]);
        let e = model.cx.simplify(e);
        settled(
            &model.cx,
            &[momentum_rate, coordinate_derivative, e],
            || format!("the reduced equation of `{}`", name(model, i)),
            None,
        )?;
        terms.push(LagrangeTerms {
            momentum,
            momentum_rate,
            coordinate_derivative,
        });
        equations.push(e);
    }
    Ok((terms, equations))
}
