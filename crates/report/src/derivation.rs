//! The derivation's document: sections of equations in the lecture's order
//! (positions, velocities, T, V, L, the Lagrange terms, Q, the equations, the
//! mass-matrix form, constraints, contacts and impacts, reactions, friction),
//! and its data.

use crate::document::{Document, Item, Label, Section};
use crate::labels::{body_label, show, sym_latex, sym_text};
use mech::{Attachment, Derivation, Model, NormalForce};
use sym::Id;

/// The components shown: (x, y) in a planar model, (x, y, z) otherwise.
fn shown(model: &mut Model, v: [Id; 3]) -> Vec<Id> {
    let n = if model.is_planar() { 2 } else { 3 };
    v[..n].iter().map(|&x| show(model, x)).collect()
}

fn section(title: impl Into<String>, items: Vec<Item>) -> Section {
    Section {
        title: title.into(),
        items,
    }
}

/// Builds the document of a derivation. Every expression is put in display form.
pub fn build(model: &mut Model, d: &Derivation) -> Document {
    let mut sections = vec![
        positions(model, d),
        velocities(model, d),
        kinetic_energy(model, d),
    ];
    let v = show(model, d.potential_energy);
    let l = show(model, d.lagrangian);
    sections.push(section(
        "Potential energy and Lagrangian",
        vec![
            Item::Scalar(Label::new("V", "V"), v),
            Item::Scalar(Label::new("L = T − V", "L = T - V"), l),
        ],
    ));
    if !d.has_equations() {
        sections.push(generalized_forces(model, d));
        sections.push(section(
            "Equations of motion",
            vec![Item::Note(format!(
                "Lagrange's equations were not derived: for a tree of {} coordinates q̈ is computed by the recursive (articulated-body) sweeps over the joints from the kinematics above, V and Q, in O(N) operations, where the dense M(q) q̈ = f grows as N³. `lagrange derive` derives them.",
                model.coordinates.len()
            ))],
        ));
        return Document {
            subject: "Kinematics and energies".into(),
            title: model.name.clone(),
            method: None,
            sections,
            data: crate::derivation_data::build(model, d),
        };
    }
    sections.extend(lagrange_terms(model, d));
    sections.push(generalized_forces(model, d));
    sections.push(equations(model, d));
    sections.push(mass_matrix_form(model, d));
    if !d.constraints.is_empty() {
        sections.push(constraints(model, d));
    }
    if let Some(minimal) = &d.minimal {
        sections.push(minimal_section(model, minimal));
    }
    sections.extend(crate::contacts::section(model, d));
    if let Some(s) = reactions(model, d) {
        sections.push(s);
    }
    for f in &d.frictions {
        sections.push(friction(model, f));
    }
    Document {
        subject: "Equations of motion".into(),
        title: model.name.clone(),
        method: Some(" by Lagrange's equations".into()),
        sections,
        data: crate::derivation_data::build(model, d),
    }
}

fn positions(model: &mut Model, d: &Derivation) -> Section {
    let coords = model.coordinates.clone();
    let mut items = vec![Item::Note(format!(
        "Generalized coordinates: {}.",
        coords
            .iter()
            .map(|c| sym_text(model, c.symbol))
            .collect::<Vec<_>>()
            .join(", ")
    ))];
    for (b, k) in d.kinematics.iter().enumerate() {
        let bname = model.bodies[b].name.clone();
        let p = shown(model, k.position);
        items.push(Item::Vector(body_label("r", "\\mathbf{r}", &bname), p));
        match (k.angle, k.rotation) {
            (Some(a), _) => {
                let a = show(model, a);
                items.push(Item::Scalar(body_label("φ", "\\varphi", &bname), a));
            }
            (None, Some(r)) => {
                let r = r.map(|row| row.map(|x| show(model, x)));
                items.push(Item::Matrix(body_label("R", "R", &bname), r));
            }
            (None, None) => {}
        }
    }
    section("Positions", items)
}

fn velocities(model: &mut Model, d: &Derivation) -> Section {
    let planar = model.is_planar();
    let mut items = Vec::new();
    for (b, k) in d.kinematics.iter().enumerate() {
        let bname = model.bodies[b].name.clone();
        let v = shown(model, k.velocity);
        items.push(Item::Vector(body_label("v", "\\mathbf{v}", &bname), v));
        if model.bodies[b].is_particle() {
            continue;
        }
        if planar {
            let w = show(model, k.angular_velocity[2]);
            items.push(Item::Scalar(body_label("ω", "\\omega", &bname), w));
        } else {
            // ω from ω̃ = Rᵀ Ṙ, in body axes
            let w = k.angular_velocity_body.map(|x| show(model, x)).to_vec();
            items.push(Item::Vector(
                body_label("ω_body", "\\boldsymbol{\\omega}^{b}", &bname),
                w,
            ));
        }
    }
    section("Velocities", items)
}

fn kinetic_energy(model: &mut Model, d: &Derivation) -> Section {
    let mut items = vec![Item::Note(if model.is_planar() {
        "T = Σ ½ m |v_G|² + ½ I_G ω² over the bodies.".into()
    } else {
        "T = Σ ½ m |v_G|² + ½ ω·I_G ω over the bodies, ω and I_G in body axes (ω̃ = Rᵀ Ṙ).".into()
    })];
    for (b, &t) in d.body_kinetic_energies.iter().enumerate() {
        let bname = model.bodies[b].name.clone();
        let t = show(model, t);
        items.push(Item::Scalar(body_label("T", "T", &bname), t));
    }
    let t = show(model, d.kinetic_energy);
    items.push(Item::Scalar(Label::new("T", "T"), t));
    section("Kinetic energy", items)
}

fn lagrange_terms(model: &mut Model, d: &Derivation) -> Vec<Section> {
    let mut sections = Vec::new();
    for (i, c) in model.coordinates.clone().iter().enumerate() {
        let (qt, qdt) = (sym_text(model, c.symbol), sym_text(model, c.velocity));
        let (ql, qdl) = (sym_latex(model, c.symbol), sym_latex(model, c.velocity));
        let terms = &d.terms[i];
        let p = show(model, terms.momentum);
        let dp = show(model, terms.momentum_rate);
        let dq = show(model, terms.coordinate_derivative);
        sections.push(section(
            format!("Lagrange terms for {}", sym_text(model, c.symbol)),
            vec![
                Item::Scalar(
                    Label::new(format!("∂L/∂{qdt}"), format!("\\frac{{\\partial L}}{{\\partial {qdl}}}")),
                    p,
                ),
                Item::Scalar(
                    Label::new(
                        format!("d/dt(∂L/∂{qdt})"),
                        format!("\\frac{{d}}{{dt}}\\left(\\frac{{\\partial L}}{{\\partial {qdl}}}\\right)"),
                    ),
                    dp,
                ),
                Item::Scalar(
                    Label::new(format!("∂L/∂{qt}"), format!("\\frac{{\\partial L}}{{\\partial {ql}}}")),
                    dq,
                ),
            ],
        ));
    }
    sections
}

fn generalized_forces(model: &mut Model, d: &Derivation) -> Section {
    let mut items = vec![Item::Note(if model.is_planar() {
        "Qᵢ = Σ F·∂r/∂qᵢ + Σ M·∂φ/∂qᵢ, by virtual work of the nonconservative forces and moments."
            .into()
    } else {
        "Qᵢ = Σ F·∂r/∂qᵢ + Σ M·∂ω/∂q̇ᵢ, by virtual work of the nonconservative forces and moments."
            .into()
    })];
    for (i, c) in model.coordinates.clone().iter().enumerate() {
        let q = show(model, d.generalized_forces[i]);
        items.push(Item::Scalar(
            Label::new(
                format!("Q_{}", sym_text(model, c.symbol)),
                format!("Q_{{{}}}", sym_latex(model, c.symbol)),
            ),
            q,
        ));
    }
    section("Generalized forces", items)
}

fn equations(model: &mut Model, d: &Derivation) -> Section {
    let mut items = vec![Item::Note(
        "d/dt(∂L/∂q̇ᵢ) − ∂L/∂qᵢ = Qᵢ for each coordinate:".into(),
    )];
    for i in 0..model.coordinates.len() {
        let lhs = model
            .cx
            .sub(d.terms[i].momentum_rate, d.terms[i].coordinate_derivative);
        let lhs = show(model, lhs);
        let rhs = show(model, d.generalized_forces[i]);
        items.push(Item::Relation(lhs, rhs));
    }
    section("Equations of motion", items)
}

fn mass_matrix_form(model: &mut Model, d: &Derivation) -> Section {
    let mass: Vec<Vec<Id>> = d
        .mass_matrix
        .iter()
        .map(|row| row.iter().map(|&e| show(model, e)).collect())
        .collect();
    let forcing: Vec<Id> = d.forcing.iter().map(|&e| show(model, e)).collect();
    let items = vec![
        Item::MatrixForm {
            mass,
            accelerations: model.accelerations(),
            forcing,
        },
        Item::Note(if d.symmetric {
            "M is symmetric.".into()
        } else {
            "M is not symmetric: joint friction couples the accelerations through the reaction."
                .into()
        }),
    ];
    section("Mass-matrix form", items)
}

fn constraints(model: &mut Model, d: &Derivation) -> Section {
    let mut items = vec![Item::Note(
        "With constraints the equations are M q̈ + Aᵀ λ = f, the constraint forces on the coordinates being −Aᵀ λ; each constraint holds at the velocity level (A q̇ + b = 0) and at the acceleration level (A q̈ + c = 0).".into(),
    )];
    for c in &d.constraints {
        let lam = sym_text(model, c.multiplier);
        let (gt, gl) = match c.kind {
            mech::ConstraintKind::Holonomic => (
                format!("g_{} (holonomic, = 0)", c.name),
                format!("g_{{\\mathrm{{{}}}}}", c.name.replace('_', "\\_")),
            ),
            mech::ConstraintKind::Rate => (
                format!("g_{} (on the rates, = 0)", c.name),
                format!("g_{{\\mathrm{{{}}}}}", c.name.replace('_', "\\_")),
            ),
        };
        items.push(Item::Note(format!(
            "Constraint {}, multiplier {lam}:",
            c.name
        )));
        let g = show(model, c.expression);
        items.push(Item::Scalar(Label::new(gt, gl), g));
        let row: Vec<Id> = c.jacobian.iter().map(|&x| show(model, x)).collect();
        items.push(Item::Vector(body_label("A", "A", &c.name), row));
        let b = show(model, c.velocity_rest);
        items.push(Item::Scalar(body_label("b", "b", &c.name), b));
        let acc = show(model, c.acceleration_rest);
        items.push(Item::Scalar(body_label("c", "c", &c.name), acc));
    }
    section("Constraints", items)
}

fn reactions(model: &mut Model, d: &Derivation) -> Option<Section> {
    let constraint_forces = constraint_force_items(model, d);
    if d.reactions.is_empty() && constraint_forces.is_empty() {
        return None;
    }
    let mut items = vec![Item::Note(if d.constraints.is_empty() {
        "R: the force the parent exerts on the child at each joint, from Newton's law on the subtree beyond it."
            .into()
    } else {
        "R: the force the parent exerts on the child at each joint, from Newton's law on the subtree beyond it; the forces of rolling contacts and of joints closing loops enter it with their multipliers as they are (a joint closing a loop exerts −λ), those of constraints between coordinates act through the coordinates only."
            .into()
    })];
    for r in &d.reactions {
        let j = model.joints[r.joint].clone();
        let parent = match j.parent {
            Attachment::Ground => "ground".to_string(),
            Attachment::Body(b) => model.bodies[b].name.clone(),
        };
        items.push(Item::Note(format!(
            "Joint {}: {} on {}.",
            j.name, parent, model.bodies[j.child].name
        )));
        let f = shown(model, r.force);
        items.push(Item::Vector(body_label("R", "\\mathbf{R}", &j.name), f));
        if let Some(e) = r.eliminated {
            let f = shown(model, e);
            items.push(Item::Note("With the accelerations eliminated:".into()));
            items.push(Item::Vector(body_label("R", "\\mathbf{R}", &j.name), f));
        }
    }
    items.extend(constraint_forces);
    Some(section("Reactions", items))
}

fn friction(model: &mut Model, f: &mech::FrictionMode) -> Section {
    let fr = model.frictions[f.friction].clone();
    let jname = model.joints[f.joint].name.clone();
    let s = sym_text(model, f.direction);
    let slider = matches!(model.joints[f.joint].kind, mech::JointKind::Slider { .. });
    let (effort, motion, w, mu_e) = if slider {
        ("force", "sliding", "v_rel", "μ |N|")
    } else {
        ("moment", "rotation", "ω_rel", "μ e |N|")
    };
    let kinetic = if fr.static_coefficient.is_some() {
        " (μ the kinetic coefficient)"
    } else {
        ""
    };
    let mut items = vec![Item::Note(match fr.normal {
        NormalForce::Along(_) => format!(
            "Coulomb friction in joint {jname}: {effort} of magnitude {mu_e}{kinetic} opposing the relative {motion}, N the reaction's component along the given direction. Sliding with {s} = sgn {w} (N > 0):"
        ),
        NormalForce::Resultant => format!(
            "Coulomb friction in joint {jname} (N the reaction across the joint's axis): {effort} of magnitude {mu_e}{kinetic} opposing the relative {motion}. Sliding with {s} = sgn {w}:"
        ),
    })];
    let n = show(model, f.normal);
    items.push(Item::Scalar(body_label("N", "N", &jname), n));
    let m = show(model, f.moment);
    let (ft, fl) = if slider {
        ("F_friction", "F^{f}")
    } else {
        ("M_friction", "M^{f}")
    };
    items.push(Item::Scalar(body_label(ft, fl, &jname), m));
    let wv = show(model, f.relative_rate);
    let wl = if slider { "v^{rel}" } else { "\\omega^{rel}" };
    items.push(Item::Scalar(body_label(w, wl, &jname), wv));
    let cap = if fr.static_coefficient.is_some() {
        mu_e.replace('μ', "μ_s")
    } else {
        mu_e.to_string()
    };
    match &f.holding {
        Some(h) => {
            items.push(Item::Note(format!(
                "Stuck ({w} = 0): the joint holds the {effort} τ below, and stays stuck while |τ| ≤ {cap}; once it cannot, it slips opposite to τ."
            )));
            let tau = show(model, h.moment);
            items.push(Item::Scalar(body_label("τ", "\\tau", &jname), tau));
            let n = show(model, h.normal);
            items.push(Item::Scalar(body_label("N_stuck", "N^{stuck}", &jname), n));
        }
        None => items.push(Item::Note(format!(
            "Stuck ({w} = 0): the holding {effort} is found numerically from the locked equations."
        ))),
    }
    section(format!("Coulomb friction at {jname}"), items)
}

/// The constraint forces that are not joint reactions, as the forces they are:
/// each rolling contact's force on its wheel (−Σ λ e at the contact point), and
/// for a constraint between coordinates its generalized force −λ A.
fn constraint_force_items(model: &mut Model, d: &Derivation) -> Vec<Item> {
    let mut items = Vec::new();
    let loop_names: Vec<String> = model
        .joints
        .iter()
        .filter(|j| j.closure.is_some())
        .flat_map(|j| ["x", "y", "z"].map(|a| format!("{}_{a}", j.name)))
        .collect();
    let closes_loop = |name: &str| loop_names.iter().any(|n| n == name);
    let mut k = 0;
    while k < d.constraints.len() {
        let c = &d.constraints[k];
        if closes_loop(&c.name) {
            k += 1;
            continue;
        }
        if c.forces.is_empty() {
            let lam = sym_text(model, c.multiplier);
            items.push(Item::Note(format!(
                "Constraint {}: its force on the coordinates, −{lam}·A_{}:",
                c.name, c.name
            )));
            let q: Vec<Id> = c
                .jacobian
                .iter()
                .map(|&a| {
                    let l = model.cx.sym(c.multiplier);
                    let t = model.cx.mul2(a, l);
                    let t = model.cx.neg(t);
                    let t = model.cx.simplify(t);
                    model.cx.display_form(t)
                })
                .collect();
            items.push(Item::Vector(body_label("Q", "Q", &c.name), q));
            k += 1;
            continue;
        }
        // a rolling contact: its constraints are consecutive, one origin, one point
        let first = c.forces[0];
        let mut parts = Vec::new();
        let mut names = Vec::new();
        while k < d.constraints.len()
            && d.constraints[k].origin == c.origin
            && d.constraints[k].forces.len() == 1
        {
            let f = d.constraints[k].forces[0];
            let l = model.cx.sym(d.constraints[k].multiplier);
            let minus = model.cx.neg(l);
            parts.push(mech::geometry::vector::scale(
                &mut model.cx,
                minus,
                f.direction,
            ));
            names.push(d.constraints[k].name.clone());
            k += 1;
        }
        let mut total = mech::geometry::vector::zero(&mut model.cx);
        for p in parts {
            total = mech::geometry::vector::add(&mut model.cx, total, p);
        }
        let total = mech::geometry::vector::simplified(&mut model.cx, total);
        let body = match first.body {
            Attachment::Ground => "ground".to_string(),
            Attachment::Body(b) => model.bodies[b].name.clone(),
        };
        let label = names
            .first()
            .and_then(|n| n.rsplit_once('_').map(|(base, _)| base.to_string()))
            .unwrap_or_default();
        items.push(Item::Note(format!(
            "Rolling contact {label}: the ground's force on {body} in the plane (its part along the normal is not a multiplier: the wheel's height follows from its coordinates), at the contact point C:"
        )));
        let point = shown(model, first.point);
        items.push(Item::Vector(body_label("C", "C", &label), point));
        let force = shown(model, total);
        items.push(Item::Vector(body_label("F", "\\mathbf{F}", &label), force));
        let normal = d
            .normals
            .iter()
            .find(|n| model.rolling[n.rolling].name == label)
            .map(|n| n.force);
        if let Some(normal) = normal {
            items.push(Item::Note(format!(
                "Its force along the plane's normal, by Newton's law on {body} and what it carries, N = n·(Σ m a − Σ F):"
            )));
            let shown_normal = show(model, normal);
            items.push(Item::Scalar(body_label("N", "N", &label), shown_normal));
        }
    }
    items
}

/// The minimal equations: independent coordinates, the dependent rates in terms
/// of theirs, and M_u q̈_u = f_u.
fn minimal_section(model: &mut Model, m: &mech::MinimalForm) -> Section {
    let coords = model.coordinates.clone();
    let independent: Vec<String> = m
        .independent
        .iter()
        .map(|&i| sym_text(model, coords[i].symbol))
        .collect();
    let dependent: Vec<String> = (0..coords.len())
        .filter(|i| !m.independent.contains(i))
        .map(|i| sym_text(model, coords[i].symbol))
        .collect();
    let mut items = vec![Item::Note(format!(
        "In the independent coordinates {} the constraints give the rates of {} (and, differentiated, their accelerations); projecting the equations on the motions the constraints allow removes the multipliers. The dependent coordinates themselves follow from the constraints.",
        independent.join(", "),
        dependent.join(", ")
    ))];
    for &(rate, e) in &m.dependent_rates {
        let r = model.cx.sym(rate);
        let e = model.cx.display_form(e);
        items.push(Item::Relation(r, e));
    }
    let mass: Vec<Vec<Id>> = m
        .mass_matrix
        .iter()
        .map(|row| row.iter().map(|&e| model.cx.display_form(e)).collect())
        .collect();
    let forcing: Vec<Id> = m
        .forcing
        .iter()
        .map(|&e| model.cx.display_form(e))
        .collect();
    items.push(Item::MatrixForm {
        mass,
        accelerations: m
            .independent
            .iter()
            .map(|&i| coords[i].acceleration)
            .collect(),
        forcing,
    });
    Section {
        title: "Minimal equations".into(),
        items,
    }
}
