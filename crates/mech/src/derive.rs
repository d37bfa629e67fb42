//! The pipeline of the Lagrange derivation: kinematics, T, V, L, every Lagrange
//! term, generalized forces by virtual work, joint reactions, Coulomb joint
//! friction in its sliding modes, the equations and their mass-matrix form.

use crate::constraints::{closure_reactions, constraint_forms};
use crate::contacts::{contact_forms, contact_loads, impact_laws};
use crate::derivation::{Derivation, Reaction};
use crate::error::{settled, DeriveError};
use crate::friction::{friction_modes, with_holding};
use crate::kinematics::body_kinematics;
use crate::lagrange::{
    coordinate_pairs, element_contributions, kinetic_energies, lagrange_terms, virtual_work,
};
use crate::linsolve;
use crate::mass_matrix::mass_matrix_form;
use crate::model::Model;
use crate::reactions::joint_reactions;
use crate::validate::{friction_without_motion, validate};
use sym::{Id, SymId};

/// Derives the equations of motion of `model` with Lagrange's equations.
pub fn derive(model: &mut Model) -> Result<Derivation, DeriveError> {
    validate(model)?;
    let kin = body_kinematics(model);
    for (b, k) in kin.iter().enumerate() {
        let mut parts: Vec<Id> = k.position.to_vec();
        parts.extend(k.velocity);
        parts.extend(k.acceleration);
        parts.extend(k.angular_velocity_body);
        parts.extend(k.angular_acceleration_body);
        settled(
            &model.cx,
            &parts,
            || format!("the kinematics of `{}`", model.bodies[b].name),
            model.bodies[b].origin,
        )?;
    }
    if let Some(k) = friction_without_motion(model, Some(&kin)) {
        let j = model.frictions[k].joint;
        return Err(DeriveError::FrictionWithoutMotion {
            joint: model.joints[j].name.clone(),
        });
    }

    let body_kinetic_energies = kinetic_energies(model, &kin)?;
    let t = model.cx.add(&body_kinetic_energies);
    let kinetic_energy = model.cx.simplify(t);
    let contributions = element_contributions(model, &kin)?;
    let (potentials, loads) = (&contributions.potentials, &contributions.loads);
    let v: Vec<Id> = potentials.iter().flatten().copied().collect();
    let v = model.cx.add(&v);
    let potential_energy = model.cx.simplify(v);
    let l = model.cx.sub(kinetic_energy, potential_energy);
    let lagrangian = model.cx.simplify(l);
    settled(&model.cx, &[lagrangian], || "the Lagrangian".into(), None)?;
    let terms = lagrange_terms(model, lagrangian)?;

    // the constraints' forces where they act at points (rolling contacts, joints
    // closing loops) enter the reactions with their multipliers as unknowns
    let constraints = constraint_forms(model, &kin)?;
    let mut located: Vec<_> = constraints
        .iter()
        .flat_map(|c| c.loads(&mut model.cx))
        .collect();
    // so do the contacts' forces, their multipliers unknown (zero while open)
    located.extend(contact_loads(&mut model.cx, &model.contacts));
    // the reactions take every element's forces, the generalized forces only the
    // loads of elements whose energy is not already in V
    let all: Vec<_> = loads.iter().flatten().chain(&located).copied().collect();
    let mut reaction_forces = joint_reactions(model, &kin, &all);
    for (j, r) in closure_reactions(model, &constraints) {
        reaction_forces[j] = r;
    }
    for (j, r) in reaction_forces.iter().enumerate() {
        settled(
            &model.cx,
            r,
            || format!("the reaction at `{}`", model.joints[j].name),
            model.joints[j].origin,
        )?;
    }
    let normals = crate::reactions::rolling_normals(model, &kin, &all);
    let q = nonconservative_work(model, &kin, &contributions);
    let frictions = friction_modes(model, &kin, &reaction_forces);
    let generalized_forces: Vec<Id> = q
        .into_iter()
        .enumerate()
        .map(|(i, qi)| {
            let mut parts = vec![qi];
            parts.extend(frictions.iter().map(|f| f.generalized_force[i]));
            let s = model.cx.add(&parts);
            model.cx.simplify(s)
        })
        .collect();
    settled(
        &model.cx,
        &generalized_forces,
        || "the generalized forces".into(),
        None,
    )?;

    let equations: Vec<Id> = terms
        .iter()
        .zip(&generalized_forces)
        .map(|(t, &q)| {
            let lhs = model.cx.sub(t.momentum_rate, t.coordinate_derivative);
            let e = model.cx.sub(lhs, q);
            model.cx.simplify(e)
        })
        .collect();
    settled(
        &model.cx,
        &equations,
        || "the equations of motion".into(),
        None,
    )?;
    let (mass_matrix, forcing) = mass_matrix_form(model, &equations)?;
    let n = mass_matrix.len();
    // (with constraints a coordinate may carry no inertia of its own: the
    // constraints determine it)
    let constrained = !model.constraints.is_empty() || !model.rolling.is_empty();
    if let Some(i) = (0..n).find(|&i| !constrained && model.cx.is_zero(mass_matrix[i][i])) {
        return Err(DeriveError::NoInertia {
            coordinate: model.cx.symbol(model.coordinates[i].symbol).name.clone(),
        });
    }
    let pairs: Vec<(Id, Id)> = (0..n)
        .flat_map(|i| ((i + 1)..n).map(move |j| (i, j)))
        .map(|(i, j)| (mass_matrix[i][j], mass_matrix[j][i]))
        .collect();
    let symmetric = pairs.into_iter().all(|(a, b)| model.cx.equivalent(a, b));
    let mut contacts = contact_forms(model, &kin)?;
    impact_laws(model, &mut contacts, &mass_matrix)?;

    let reactions = reaction_forces
        .iter()
        .enumerate()
        .map(|(j, &force)| Reaction {
            joint: j,
            force,
            eliminated: None,
        })
        .collect();
    let frictions = if model.constraints.is_empty() && model.rolling.is_empty() {
        with_holding(model, frictions, &equations)
    } else {
        // the holding effort of a locked joint involves the multipliers too: it is
        // found numerically
        frictions
    };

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
        constraints,
        minimal: None,
        normals,
        contacts,
    })
}

/// Eliminates q̈ from the reactions with the equations of motion (Cramer's rule on
/// M q̈ = f), for systems of at most [`linsolve::MAX_SYMBOLIC_SOLVE`] coordinates.
/// Kept apart from [`derive`] because it is for display: the simulator uses the
/// numeric q̈.
pub fn eliminate_accelerations(model: &mut Model, d: &mut Derivation) {
    // with constraints (or contacts) q̈ also depends on λ: M q̈ = f alone does not give it
    if !d.constraints.is_empty() || !d.contacts.is_empty() {
        return;
    }
    let Some(qdd) = linsolve::solve(&mut model.cx, &d.mass_matrix, &d.forcing) else {
        return;
    };
    let map: Vec<(SymId, Id)> = model
        .accelerations()
        .into_iter()
        .zip(qdd.iter().copied())
        .collect();
    for r in &mut d.reactions {
        let f = r.force.map(|x| {
            let s = model.cx.substitute(x, &map);
            model.cx.simplify(s)
        });
        r.eliminated = Some(f);
    }
}

/// Qᵢ of the loads of the elements that have no potential (those with one are
/// in V), by virtual work; unsimplified.
fn nonconservative_work(
    model: &mut Model,
    kin: &[crate::kinematics::BodyKinematics],
    contributions: &crate::lagrange::Contributions,
) -> Vec<Id> {
    let nonconservative: Vec<_> = contributions
        .loads
        .iter()
        .zip(&contributions.potentials)
        .filter(|(_, v)| v.is_none())
        .flat_map(|(l, _)| l.iter().copied())
        .collect();
    let coords = coordinate_pairs(model);
    virtual_work(&mut model.cx, &coords, kin, &nonconservative)
}

/// What simulating a tree-structured model with the recursive right-hand side
/// needs of a derivation, without Lagrange's equations (which for a 100-link
/// chain take minutes): the model validated as [`derive`] validates it, the
/// kinematics, the potential energy V and the generalized forces of the
/// nonconservative loads (for the work they do). The kinetic energy, equations,
/// mass matrix, forcing and reactions are left empty or zero: the recursive
/// sweeps compute T, q̈ and the reactions numerically.
///
/// ```
/// let mut model = mech::Model::new("pendulum");
/// let theta = model.coordinate("theta");
/// let x = model.cx.parse("l*sin(theta)").unwrap();
/// let y = model.cx.parse("-l*cos(theta)").unwrap();
/// let m = model.cx.parse("m").unwrap();
/// model.add_particle("bob", m, [x, y]);
/// let g = model.cx.parse("g").unwrap();
/// model.set_gravity(g);
/// let d = mech::derive_energies(&mut model).unwrap();
/// assert_eq!(model.cx.to_plain(d.potential_energy), "-g*l*m*cos(theta)");
/// assert!(d.mass_matrix.is_empty());
/// # let _ = theta;
/// ```
pub fn derive_energies(model: &mut Model) -> Result<Derivation, DeriveError> {
    validate(model)?;
    let kin = body_kinematics(model);
    let contributions = element_contributions(model, &kin)?;
    let potentials = &contributions.potentials;
    let v: Vec<Id> = potentials.iter().flatten().copied().collect();
    let v = model.cx.add(&v);
    let potential_energy = model.cx.simplify(v);
    let q = nonconservative_work(model, &kin, &contributions);
    let generalized_forces: Vec<Id> = q.into_iter().map(|e| model.cx.simplify(e)).collect();
    let zero = model.cx.zero();
    let reactions = (0..model.joints.len())
        .map(|joint| Reaction {
            joint,
            force: [zero; 3],
            eliminated: None,
        })
        .collect();
    Ok(Derivation {
        kinematics: kin,
        body_kinetic_energies: Vec::new(),
        kinetic_energy: zero,
        potential_energy,
        lagrangian: zero,
        terms: Vec::new(),
        generalized_forces,
        equations: Vec::new(),
        mass_matrix: Vec::new(),
        forcing: Vec::new(),
        reactions,
        frictions: Vec::new(),
        symmetric: true,
        constraints: Vec::new(),
        minimal: None,
        normals: Vec::new(),
        contacts: Vec::new(),
    })
}
