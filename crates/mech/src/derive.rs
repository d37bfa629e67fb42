//! The Lagrange derivation: T, V, L, every Lagrange term, generalized forces by
//! virtual work, the equations and their mass-matrix form, joint reactions and
//! Coulomb joint friction in its sliding modes.

use crate::error::DeriveError;
use crate::friction::{friction_modes, FrictionMode};
use crate::kinematics::{body_kinematics, dot, sub, BodyKinematics};
use crate::linsolve;
use crate::loads::{body_forces, nonconservative_loads, PointDampers, ScalarLoad};
use crate::model::{Model, Origin, SpringKind, Vec2};
use crate::reactions::joint_reactions;
use sym::{Id, SymId};

/// The three Lagrange terms of one coordinate.
#[derive(Clone, Debug)]
pub struct LagrangeTerms {
    /// ∂L/∂q̇ᵢ
    pub momentum: Id,
    /// d/dt ∂L/∂q̇ᵢ
    pub momentum_rate: Id,
    /// ∂L/∂qᵢ
    pub coordinate_derivative: Id,
}

/// The reaction at a joint: the force its parent exerts on its child.
#[derive(Clone, Debug)]
pub struct Reaction {
    /// Index into the model's joints.
    pub joint: usize,
    /// In (q, q̇, q̈, t).
    pub force: Vec2,
    /// In (q, q̇, t) after eliminating q̈ with the equations of motion; filled by
    /// [`eliminate_accelerations`] for systems of at most
    /// [`linsolve::MAX_SYMBOLIC_SOLVE`] coordinates.
    pub eliminated: Option<Vec2>,
}

/// Everything the derivation produced, in the order a textbook shows it.
#[derive(Clone, Debug)]
pub struct Derivation {
    /// Positions, velocities and accelerations of every body.
    pub kinematics: Vec<BodyKinematics>,
    /// Kinetic energy of each body.
    pub body_kinetic_energies: Vec<Id>,
    /// T.
    pub kinetic_energy: Id,
    /// V.
    pub potential_energy: Id,
    /// L = T − V.
    pub lagrangian: Id,
    /// Lagrange terms per coordinate.
    pub terms: Vec<LagrangeTerms>,
    /// Qᵢ per coordinate (friction included; may contain q̈ through a reaction).
    pub generalized_forces: Vec<Id>,
    /// Eᵢ = d/dt ∂L/∂q̇ᵢ − ∂L/∂qᵢ − Qᵢ; the equations of motion are Eᵢ = 0.
    pub equations: Vec<Id>,
    /// M(q) in M q̈ = f.
    pub mass_matrix: Vec<Vec<Id>>,
    /// f(q, q̇, t).
    pub forcing: Vec<Id>,
    /// Reactions at every joint.
    pub reactions: Vec<Reaction>,
    /// Coulomb friction at joints, in sliding modes, with the sticking condition.
    pub frictions: Vec<FrictionMode>,
    /// Is M symmetric (it is without friction)?
    pub symmetric: bool,
}

/// Generalized forces Qᵢ = Σ W ∂s/∂qᵢ of scalar loads.
pub fn virtual_work(model: &mut Model, loads: &[ScalarLoad]) -> Vec<Id> {
    let coords: Vec<SymId> = model.coordinates.iter().map(|c| c.symbol).collect();
    coords
        .iter()
        .map(|&q| {
            let terms: Vec<Id> = loads
                .iter()
                .map(|l| {
                    let d = model.cx.diff(l.measure, q);
                    model.cx.mul2(l.value, d)
                })
                .collect();
            let s = model.cx.add(&terms);
            model.cx.simplify(s)
        })
        .collect()
}

/// Fails with [`DeriveError::Budget`] when the symbolic work has stopped on its
/// budget, or [`DeriveError::Undefined`] when one of `values` is undefined,
/// naming `what`.
pub(crate) fn settled(
    model: &Model,
    values: &[Id],
    what: impl FnOnce() -> String,
    origin: Option<Origin>,
) -> Result<(), DeriveError> {
    if let Some(reason) = model.cx.stop_reason() {
        return Err(DeriveError::Budget {
            what: what(),
            origin,
            reason,
        });
    }
    if values.iter().any(|&v| model.cx.is_undefined(v)) {
        return Err(DeriveError::Undefined {
            what: what(),
            origin,
        });
    }
    Ok(())
}

/// V: gravity, springs and extra potentials, each simplified on its own (so that
/// a contribution too large to derive is named), then summed.
pub fn potential_energy(model: &mut Model) -> Result<Id, DeriveError> {
    let mut terms = Vec::new();
    if let Some(g) = model.gravity.clone() {
        for b in 0..model.bodies.len() {
            // V = −m g (u · r_G)
            let r = model.bodies[b].position;
            let h = dot(model, g.direction, r);
            let mg = model.cx.mul2(model.bodies[b].mass, g.g);
            let v = model.cx.mul2(mg, h);
            let v = model.cx.neg(v);
            let v = model.cx.simplify(v);
            settled(model, &[v], || "the potential of gravity".into(), g.origin)?;
            terms.push(v);
        }
    }
    let half = model.cx.frac(1, 2);
    for i in 0..model.springs.len() {
        let s = model.springs[i].clone();
        let stretch2 = match s.kind {
            SpringKind::On(e) => {
                let d = model.cx.sub(e, s.free_length);
                model.cx.powi(d, 2)
            }
            SpringKind::Between(p1, p2) => {
                let d = sub(model, model.points[p2].position, model.points[p1].position);
                let dd = dot(model, d, d);
                if model.cx.is_zero(s.free_length) {
                    dd
                } else {
                    let len = model.cx.sqrt(dd);
                    let e = model.cx.sub(len, s.free_length);
                    model.cx.powi(e, 2)
                }
            }
        };
        let v = model.cx.mul(&[half, s.stiffness, stretch2]);
        let v = model.cx.simplify(v);
        settled(model, &[v], || "the potential of a spring".into(), s.origin)?;
        terms.push(v);
    }
    for p in model.potentials.clone() {
        let v = model.cx.simplify(p.energy);
        settled(model, &[v], || "a potential".into(), p.origin)?;
        terms.push(v);
    }
    let v = model.cx.add(&terms);
    let v = model.cx.simplify(v);
    settled(model, &[v], || "the potential energy V".into(), None)?;
    Ok(v)
}

/// Kinetic energy of each body: ½ m |ṙ_G|² + ½ I ω².
pub fn kinetic_energies(model: &mut Model, kin: &[BodyKinematics]) -> Result<Vec<Id>, DeriveError> {
    let half = model.cx.frac(1, 2);
    let mut out = Vec::with_capacity(model.bodies.len());
    for (b, k) in kin.iter().enumerate() {
        let v2 = dot(model, k.velocity, k.velocity);
        let t = model.cx.mul(&[half, model.bodies[b].mass, v2]);
        let w2 = model.cx.powi(k.angular_velocity, 2);
        let r = model.cx.mul(&[half, model.bodies[b].inertia, w2]);
        let s = model.cx.add2(t, r);
        let s = model.cx.simplify(s);
        let origin = model.bodies[b].origin;
        settled(
            model,
            &[s],
            || format!("the kinetic energy of `{}`", model.bodies[b].name),
            origin,
        )?;
        out.push(s);
    }
    Ok(out)
}

/// Splits equations Eᵢ = 0 into M q̈ = f.
pub fn mass_matrix_form(
    model: &mut Model,
    equations: &[Id],
) -> Result<(Vec<Vec<Id>>, Vec<Id>), DeriveError> {
    let acc = model.accelerations();
    let mut mass = Vec::with_capacity(equations.len());
    let mut forcing = Vec::with_capacity(equations.len());
    for (i, &e) in equations.iter().enumerate() {
        let lf = model.cx.linear_coefficients(e, &acc).map_err(|err| {
            DeriveError::NotLinearInAccelerations {
                coordinate: model.cx.symbol(model.coordinates[i].symbol).name.clone(),
                detail: err.to_string(),
            }
        })?;
        mass.push(lf.coefficients);
        let f = model.cx.neg(lf.rest);
        forcing.push(model.cx.simplify(f));
    }
    Ok((mass, forcing))
}

/// Derives the equations of motion of `model` with Lagrange's equations.
pub fn derive(model: &mut Model) -> Result<Derivation, DeriveError> {
    crate::validate::validate(model)?;
    let kin = body_kinematics(model);
    for (b, k) in kin.iter().enumerate() {
        let origin = model.bodies[b].origin;
        let mut parts = k.position.to_vec();
        parts.extend(k.velocity);
        parts.extend(k.acceleration);
        parts.extend([k.angle, k.angular_velocity, k.angular_acceleration]);
        settled(
            model,
            &parts,
            || format!("the kinematics of `{}`", model.bodies[b].name),
            origin,
        )?;
    }
    let body_kinetic_energies = kinetic_energies(model, &kin)?;
    let t = model.cx.add(&body_kinetic_energies);
    let kinetic_energy = model.cx.simplify(t);
    let potential_energy = potential_energy(model)?;
    let l = model.cx.sub(kinetic_energy, potential_energy);
    let lagrangian = model.cx.simplify(l);
    settled(model, &[lagrangian], || "the Lagrangian".into(), None)?;

    let mut terms = Vec::with_capacity(model.coordinates.len());
    for i in 0..model.coordinates.len() {
        let c = model.coordinates[i].clone();
        let p = model.cx.diff(lagrangian, c.velocity);
        let momentum = model.cx.simplify(p);
        let dp = model.cx.time_derivative(momentum);
        let momentum_rate = model.cx.simplify(dp);
        let dq = model.cx.diff(lagrangian, c.symbol);
        let coordinate_derivative = model.cx.simplify(dq);
        let name = model.cx.symbol(c.symbol).name.clone();
        settled(
            model,
            &[momentum, momentum_rate, coordinate_derivative],
            || format!("the Lagrange terms of `{name}`"),
            None,
        )?;
        terms.push(LagrangeTerms {
            momentum,
            momentum_rate,
            coordinate_derivative,
        });
    }

    let forces = body_forces(model, true)?;
    let reaction_forces = joint_reactions(model, &kin, &forces);
    for (j, r) in reaction_forces.iter().enumerate() {
        let origin = model.joints[j].origin;
        settled(
            model,
            r,
            || format!("the reaction at `{}`", model.joints[j].name),
            origin,
        )?;
    }
    let loads = nonconservative_loads(model, PointDampers::Included);
    let mut generalized_forces = virtual_work(model, &loads);
    settled(
        model,
        &generalized_forces,
        || "the generalized forces".into(),
        None,
    )?;
    let frictions = friction_modes(model, &reaction_forces);
    for f in &frictions {
        for (q, &fq) in generalized_forces.iter_mut().zip(&f.generalized_force) {
            let s = model.cx.add2(*q, fq);
            *q = model.cx.simplify(s);
        }
    }

    let equations: Vec<Id> = terms
        .iter()
        .zip(&generalized_forces)
        .map(|(t, &q)| {
            let lhs = model.cx.sub(t.momentum_rate, t.coordinate_derivative);
            let e = model.cx.sub(lhs, q);
            model.cx.simplify(e)
        })
        .collect();
    settled(model, &equations, || "the equations of motion".into(), None)?;
    let (mass_matrix, forcing) = mass_matrix_form(model, &equations)?;
    let n = mass_matrix.len();
    if let Some(i) = (0..n).find(|&i| model.cx.is_zero(mass_matrix[i][i])) {
        return Err(DeriveError::NoInertia {
            coordinate: model.cx.symbol(model.coordinates[i].symbol).name.clone(),
        });
    }
    let pairs: Vec<(Id, Id)> = (0..n)
        .flat_map(|i| ((i + 1)..n).map(move |j| (i, j)))
        .map(|(i, j)| (mass_matrix[i][j], mass_matrix[j][i]))
        .collect();
    let symmetric = pairs.into_iter().all(|(a, b)| model.cx.equivalent(a, b));

    let reactions = reaction_forces
        .iter()
        .enumerate()
        .map(|(j, &force)| Reaction {
            joint: j,
            force,
            eliminated: None,
        })
        .collect();
    let frictions = crate::friction::with_holding(model, frictions, &equations);

    Ok(Derivation {
        kinematics: kin,
        body_kinetic_energies,
        kinetic_energy,
        potential_energy,
        lagrangian,
        terms,
        generalized_forces,
        equations,
        mass_matrix,
        forcing,
        reactions,
        frictions,
        symmetric,
    })
}

/// Eliminates q̈ from the reactions with the equations of motion (Cramer's rule on
/// M q̈ = f), for systems of at most [`linsolve::MAX_SYMBOLIC_SOLVE`] coordinates.
/// Kept apart from [`derive`] because it is for display: the simulator uses the
/// numeric q̈.
pub fn eliminate_accelerations(model: &mut Model, d: &mut Derivation) {
    let Some(qdd) = linsolve::solve(&mut model.cx, &d.mass_matrix, &d.forcing) else {
        return;
    };
    let map: Vec<(SymId, Id)> = model
        .accelerations()
        .into_iter()
        .zip(qdd.iter().copied())
        .collect();
    for r in &mut d.reactions {
        let fx = model.cx.substitute(r.force[0], &map);
        let fy = model.cx.substitute(r.force[1], &map);
        r.eliminated = Some([model.cx.simplify(fx), model.cx.simplify(fy)]);
    }
}
