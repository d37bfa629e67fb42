//! Hamilton's side of a derivation: the generalized momenta p = ∂L/∂q̇, written
//! p = M(q, t) q̇ + b(q, t); the Hamiltonian by the Legendre transform,
//! H = Σ pᵢ q̇ᵢ − L = ½ (p − b)ᵀ M⁻¹ (p − b) − L(q, 0, t); and Hamilton's
//! equations q̇ = ∂H/∂p, ṗ = −∂H/∂q + Q. M is inverted symbolically only for
//! a few coordinates; otherwise the equations keep M⁻¹ as a matrix, ṗ written
//! through the identity −∂H/∂q|ₚ = ∂L/∂q|_q̇ with q̇ = M⁻¹ (p − b).

use crate::derivation::Derivation;
use crate::error::{settled, DeriveError};
use crate::linsolve;
use crate::model::Model;
use sym::{Id, SymId, SymbolKind};

/// Largest Hamiltonian (in tree nodes) written out with M inverted; a larger
/// one keeps M⁻¹ as a matrix.
pub const MAX_INVERTED_SIZE: usize = 200_000;

/// The momenta, the Hamiltonian and Hamilton's equations of a derivation.
#[derive(Clone, Debug)]
pub struct Hamiltonian {
    /// The symbol pᵢ of each coordinate's momentum (`p_theta`).
    pub momentum_symbols: Vec<SymId>,
    /// pᵢ = ∂L/∂q̇ᵢ in (q, q̇, t).
    pub momenta: Vec<Id>,
    /// M = ∂p/∂q̇, the coefficients of the rates in the momenta.
    pub mass_matrix: Vec<Vec<Id>>,
    /// b = p(q, 0, t): the momenta at rest (nonzero where the positions move
    /// with t or T has terms linear in the rates).
    pub offset: Vec<Id>,
    /// L(q, 0, t) = T₀ − V.
    pub rest_lagrangian: Id,
    /// Qᵢ in (q, q̇, t), as the Lagrange derivation has them.
    pub generalized_forces: Vec<Id>,
    /// ṗᵢ = ∂L/∂qᵢ + Qᵢ in (q, q̇, t): Hamilton's second equation with the rates
    /// standing for M⁻¹ (p − b).
    pub momentum_rates_in_rates: Vec<Id>,
    /// Does H depend on t explicitly (∂L/∂t ≠ 0 or an input)?
    pub explicit_time: bool,
    /// The equations with M inverted, for systems small enough.
    pub inverted: Option<Inverted>,
}

/// Hamilton's equations written out in (q, p, t).
#[derive(Clone, Debug)]
pub struct Inverted {
    /// q̇ᵢ(q, p, t) = [M⁻¹ (p − b)]ᵢ, solving pᵢ = ∂L/∂q̇ᵢ for the rates.
    pub velocities: Vec<Id>,
    /// H(q, p, t).
    pub hamiltonian: Id,
    /// ∂H/∂pᵢ (= q̇ᵢ).
    pub dh_dp: Vec<Id>,
    /// ∂H/∂qᵢ.
    pub dh_dq: Vec<Id>,
    /// Qᵢ in (q, p, t).
    pub forces: Vec<Id>,
    /// ṗᵢ = −∂H/∂qᵢ + Qᵢ.
    pub momentum_rates: Vec<Id>,
}

/// The symbol of coordinate `i`'s momentum: `p_<q>`, or `p_<q>_2`, … when the
/// model already uses that name for something else.
///
/// ```
/// let mut model = mech::Model::new("m");
/// model.coordinate("theta");
/// let p = mech::momentum_symbol(&mut model, 0);
/// assert_eq!(model.cx.symbol(p).name, "p_theta");
/// assert_eq!(mech::momentum_symbol(&mut model, 0), p); // the same one again
/// ```
pub fn momentum_symbol(model: &mut Model, i: usize) -> SymId {
    let q = model.coordinates[i].symbol;
    let base = format!("p_{}", model.cx.symbol(q).name);
    let taken = |model: &Model, s: SymId| {
        model.parameters.iter().any(|p| p.symbol == s)
            || model.definitions.iter().any(|d| d.symbol == s)
            || !matches!(model.cx.symbol(s).kind, SymbolKind::Parameter)
    };
    let mut k = 1;
    loop {
        let name = if k == 1 {
            base.clone()
        } else {
            format!("{base}_{k}")
        };
        match model.cx.lookup(&name) {
            Some(s) if taken(model, s) => k += 1,
            Some(s) => return s,
            None => {
                let e = model.cx.parameter(&name);
                let s = model
                    .cx
                    .as_symbol(e)
                    .unwrap_or_else(|| unreachable!("a parameter is a symbol"));
                let latex = sym::latex_name(&model.cx.symbol(q).name);
                let suffix = if k == 1 {
                    String::new()
                } else {
                    format!(",{k}")
                };
                model.cx.set_latex(s, format!("p_{{{latex}{suffix}}}"));
                return s;
            }
        }
    }
}

/// Refuses what has no Hamiltonian form here: constraints (their multipliers
/// are unknowns of the equations, not functions of q and p) and joint
/// friction (its forces depend on the accelerations through the reactions).
///
/// ```
/// let mut model = mech::Model::new("free");
/// model.coordinate("x");
/// let (x, y, m) = (model.cx.parse("x").unwrap(), model.cx.zero(), model.cx.parse("m").unwrap());
/// model.add_particle("p", m, [x, y]);
/// let d = mech::derive(&mut model).unwrap();
/// assert!(mech::hamiltonian_form_blocked(&model, &d).is_none());
/// ```
pub fn hamiltonian_form_blocked(model: &Model, d: &Derivation) -> Option<DeriveError> {
    if !d.constraints.is_empty() {
        let names: Vec<&str> = d.constraints.iter().map(|c| c.name.as_str()).collect();
        return Some(DeriveError::NoHamiltonianForm {
            reason: format!(
                "the model has constraints ({}): their multipliers are unknowns beside q̈, not functions of q and p",
                names.join(", ")
            ),
        });
    }
    if let Some(f) = d.frictions.first() {
        return Some(DeriveError::NoHamiltonianForm {
            reason: format!(
                "joint `{}` has Coulomb friction: its force depends on the accelerations through the reaction",
                model.joints[f.joint].name
            ),
        });
    }
    if d.terms.len() != model.coordinates.len() {
        return Some(DeriveError::NoHamiltonianForm {
            reason: "the Lagrange equations were not derived".into(),
        });
    }
    None
}

/// Does `e` depend on t explicitly, or through an input?
pub(crate) fn depends_on_time(model: &mut Model, e: Id) -> bool {
    let e = model.expand_definitions(e);
    let t = model.cx.time();
    let dt = model.cx.diff(e, t);
    if !model.cx.is_zero(dt) {
        return true;
    }
    let inputs: Vec<SymId> = model.inputs.iter().map(|i| i.symbol).collect();
    model.cx.free_symbols(e).into_iter().any(|s| {
        inputs.contains(&s)
            || matches!(model.cx.symbol(s).kind, SymbolKind::Derivative { of, .. } if inputs.contains(&of))
    })
}

/// The momenta as p = M q̇ + b: M and b, each entry simplified.
///
/// ```
/// let mut model = mech::Model::new("m");
/// model.coordinate("x");
/// let p = model.cx.parse("m*x_dot + a*t").unwrap();
/// let (mass, b) = mech::momentum_form(&mut model, &[p]).unwrap();
/// let (m, at) = (model.cx.parse("m").unwrap(), model.cx.parse("a*t").unwrap());
/// assert!(model.cx.equivalent(mass[0][0], m) && model.cx.equivalent(b[0], at));
/// ```
pub fn momentum_form(
    model: &mut Model,
    momenta: &[Id],
) -> Result<(Vec<Vec<Id>>, Vec<Id>), DeriveError> {
    let rates = model.velocities();
    let mut mass = Vec::with_capacity(momenta.len());
    let mut offset = Vec::with_capacity(momenta.len());
    for (i, &p) in momenta.iter().enumerate() {
        let form = model.cx.linear_coefficients(p, &rates).map_err(|err| {
            DeriveError::NoHamiltonianForm {
                reason: format!(
                    "the momentum of `{}` is not linear in the rates ({err})",
                    model.cx.symbol(model.coordinates[i].symbol).name
                ),
            }
        })?;
        mass.push(form.coefficients);
        offset.push(form.rest);
    }
    Ok((mass, offset))
}

/// The momenta, the Hamiltonian and Hamilton's equations of `d`.
///
/// ```
/// let mut model = mech::Model::new("pendulum");
/// let th = model.coordinate("theta");
/// let x = model.cx.parse("l*sin(theta)").unwrap();
/// let y = model.cx.parse("-l*cos(theta)").unwrap();
/// let m = model.cx.parse("m").unwrap();
/// model.add_particle("bob", m, [x, y]);
/// let g = model.cx.parse("g").unwrap();
/// model.set_gravity(g);
/// let d = mech::derive(&mut model).unwrap();
/// let h = mech::hamiltonian(&mut model, &d).unwrap();
/// let inv = h.inverted.unwrap();
/// let want = model.cx.parse("p_theta^2/(2*m*l^2) - m*g*l*cos(theta)").unwrap();
/// assert!(model.cx.equivalent(inv.hamiltonian, want));
/// # let _ = th;
/// ```
pub fn hamiltonian(model: &mut Model, d: &Derivation) -> Result<Hamiltonian, DeriveError> {
    if let Some(e) = hamiltonian_form_blocked(model, d) {
        return Err(e);
    }
    let n = model.coordinates.len();
    let momentum_symbols: Vec<SymId> = (0..n).map(|i| momentum_symbol(model, i)).collect();
    let momenta: Vec<Id> = d.terms.iter().map(|t| t.momentum).collect();
    let (mass_matrix, offset) = momentum_form(model, &momenta)?;
    let zero = model.cx.zero();
    let at_rest: Vec<(SymId, Id)> = model.velocities().into_iter().map(|v| (v, zero)).collect();
    let l0 = model.cx.substitute(d.lagrangian, &at_rest);
    let rest_lagrangian = model.cx.simplify(l0);
    let momentum_rates_in_rates: Vec<Id> = (0..n)
        .map(|i| {
            let s = model
                .cx
                .add2(d.terms[i].coordinate_derivative, d.generalized_forces[i]);
            model.cx.simplify(s)
        })
        .collect();
    settled(
        &model.cx,
        &momentum_rates_in_rates,
        || "the momenta".into(),
        None,
    )?;
    let lagrangian = d.lagrangian;
    let explicit_time = depends_on_time(model, lagrangian);
    let mut h = Hamiltonian {
        momentum_symbols,
        momenta,
        mass_matrix,
        offset,
        rest_lagrangian,
        generalized_forces: d.generalized_forces.clone(),
        momentum_rates_in_rates,
        explicit_time,
        inverted: None,
    };
    h.inverted = invert(model, &h)?;
    Ok(h)
}

/// The coordinates in groups that M does not couple (no nonzero entry between
/// two groups), each in increasing order, the groups by their first member.
#[allow(clippy::needless_range_loop)] // entries (i, j) and (j, i) of one matrix
fn uncoupled_blocks(model: &mut Model, mass: &[Vec<Id>]) -> Vec<Vec<usize>> {
    let n = mass.len();
    let mut group: Vec<usize> = (0..n).collect();
    fn root(group: &mut [usize], mut i: usize) -> usize {
        while group[i] != i {
            group[i] = group[group[i]];
            i = group[i];
        }
        i
    }
    for i in 0..n {
        for j in i + 1..n {
            if !model.cx.is_zero(mass[i][j]) || !model.cx.is_zero(mass[j][i]) {
                let (a, b) = (root(&mut group, i), root(&mut group, j));
                group[a.max(b)] = a.min(b);
            }
        }
    }
    let mut blocks: Vec<Vec<usize>> = Vec::new();
    for i in 0..n {
        let r = root(&mut group, i);
        match blocks.iter_mut().find(|b| b[0] == r) {
            Some(b) => b.push(i),
            None => blocks.push(vec![i]),
        }
    }
    blocks
}

/// x with M x = r, solved block by block of M (so that an uncoupled
/// coordinate's rate is not divided by the others' determinant); `None` when a
/// block has more than [`linsolve::MAX_SYMBOLIC_SOLVE`] coordinates or is
/// singular.
fn solve_by_blocks(model: &mut Model, mass: &[Vec<Id>], r: &[Id]) -> Option<Vec<Id>> {
    let mut x = vec![model.cx.zero(); r.len()];
    for block in uncoupled_blocks(model, mass) {
        let a: Vec<Vec<Id>> = block
            .iter()
            .map(|&i| block.iter().map(|&j| mass[i][j]).collect())
            .collect();
        let b: Vec<Id> = block.iter().map(|&i| r[i]).collect();
        let part = linsolve::solve(&mut model.cx, &a, &b)?;
        for (&i, v) in block.iter().zip(part) {
            x[i] = v;
        }
    }
    Some(x)
}

/// Hamilton's equations in (q, p, t) with M inverted by Cramer's rule on each
/// block of coordinates M couples, for blocks of at most
/// [`linsolve::MAX_SYMBOLIC_SOLVE`] coordinates and a Hamiltonian of at most
/// [`MAX_INVERTED_SIZE`] nodes; `None` otherwise.
fn invert(model: &mut Model, h: &Hamiltonian) -> Result<Option<Inverted>, DeriveError> {
    let n = h.momenta.len();
    // p − b
    let relative: Vec<Id> = (0..n)
        .map(|i| {
            let p = model.cx.sym(h.momentum_symbols[i]);
            model.cx.sub(p, h.offset[i])
        })
        .collect();
    let Some(velocities) = solve_by_blocks(model, &h.mass_matrix, &relative) else {
        return Ok(None);
    };
    let velocities: Vec<Id> = velocities.iter().map(|&v| model.cx.simplify(v)).collect();
    // H = ½ (p − b)·q̇(q, p) − L(q, 0, t)
    let terms: Vec<Id> = relative
        .iter()
        .zip(&velocities)
        .map(|(&r, &v)| model.cx.mul2(r, v))
        .collect();
    let quadratic = model.cx.add(&terms);
    let half = model.cx.frac(1, 2);
    let quadratic = model.cx.mul2(half, quadratic);
    let hamiltonian = model.cx.sub(quadratic, h.rest_lagrangian);
    let hamiltonian = model.cx.simplify(hamiltonian);
    settled(&model.cx, &[hamiltonian], || "the Hamiltonian".into(), None)?;
    if model.cx.tree_size(hamiltonian) > MAX_INVERTED_SIZE {
        return Ok(None);
    }
    let rates: Vec<(SymId, Id)> = model
        .velocities()
        .into_iter()
        .zip(velocities.iter().copied())
        .collect();
    let mut inv = Inverted {
        velocities,
        hamiltonian,
        dh_dp: Vec::with_capacity(n),
        dh_dq: Vec::with_capacity(n),
        forces: Vec::with_capacity(n),
        momentum_rates: Vec::with_capacity(n),
    };
    for i in 0..n {
        let dp = model.cx.diff(hamiltonian, h.momentum_symbols[i]);
        inv.dh_dp.push(model.cx.simplify(dp));
        let dq = model.cx.diff(hamiltonian, model.coordinates[i].symbol);
        let dq = model.cx.simplify(dq);
        inv.dh_dq.push(dq);
        let q = model.cx.substitute(h.generalized_forces[i], &rates);
        let q = model.cx.simplify(q);
        inv.forces.push(q);
        let minus = model.cx.neg(dq);
        let rate = model.cx.add2(minus, q);
        inv.momentum_rates.push(model.cx.simplify(rate));
    }
    let all: Vec<Id> = inv
        .dh_dp
        .iter()
        .chain(&inv.momentum_rates)
        .copied()
        .collect();
    settled(&model.cx, &all, || "Hamilton's equations".into(), None)?;
    Ok(Some(inv))
}
