//! The contacts' part of a derivation's document, in the lecture's style: each
//! gap with its normal velocity and acceleration, then the impact step by step —
//! the impulse, the momentum jump M (q̇⁺ − q̇⁻) = Jᵀ Λ, Newton's restitution
//! law, the rates after and the kinetic energy lost as a formula — and its data.

use crate::data::Data;
use crate::document::{Item, Label, Section};
use crate::labels::{body_label, show, sym_latex, sym_text};
use mech::{ContactForm, Derivation, Model};
use sym::Id;

/// What the contacts have in common, said once.
const LAW: &str = "Each contact keeps a gap g(q, t) ≥ 0, its normal velocity ġ = J q̇ + b and acceleration g̈ = J q̈ + c. While it is open nothing acts; in resting contact the equations are M q̈ = f + Jᵀ λ with λ ≥ 0 holding g̈ = 0, until λ would become negative and it lifts off. At an impact Lagrange's equations, integrated over an instant, keep only the impulsive forces: q, M and the other forces stay, the generalized momenta ∂T/∂q̇ jump by the impulse, M (q̇⁺ − q̇⁻) = Jᵀ Λ with Λ ≥ 0, and Newton's law gives the normal velocity after, ġ⁺ = −e ġ⁻. Contacts touching at the same instant are solved together: M Δq̇ = Σ Jₖᵀ Λₖ with, for each, Λₖ ≥ 0, ġₖ⁺ + eₖ ġₖ⁻ ≥ 0 and one of the two zero (with friction, Coulomb's law on the tangential impulse, |Λₜ| ≤ μ Λ: stuck, no tangential velocity after, or sliding, Λₜ = ∓μ Λ).";

/// The section of the contacts of `d`, `None` without contacts.
pub(crate) fn section(model: &mut Model, d: &Derivation) -> Option<Section> {
    if d.contacts.is_empty() {
        return None;
    }
    let mut items = vec![Item::Note(LAW.into())];
    let jumps = mech::rate_jumps(model);
    for c in &d.contacts {
        contact_items(model, d, c, &jumps, &mut items);
    }
    Some(Section {
        title: "Contacts and impacts".into(),
        items,
    })
}

/// One contact's gap and forms, and its impact alone step by step.
fn contact_items(
    model: &mut Model,
    d: &Derivation,
    c: &ContactForm,
    jumps: &[Id],
    items: &mut Vec<Item>,
) {
    let name = &c.name;
    let e = show(model, c.restitution);
    let e_text = model.cx.to_unicode(e);
    let friction = match c.friction {
        Some(mu) => {
            let mu = show(model, mu);
            format!(", friction μ = {}", model.cx.to_unicode(mu))
        }
        None => String::new(),
    };
    let (lam, big) = (sym_text(model, c.multiplier), sym_text(model, c.impulse));
    items.push(Item::Note(format!(
        "Contact {name} (restitution {e_text}{friction}): force {lam} while resting, impulse {big} at an impact."
    )));
    let g = show(model, c.gap);
    items.push(Item::Scalar(body_label("g", "g", name), g));
    let row: Vec<Id> = c.jacobian.iter().map(|&x| show(model, x)).collect();
    items.push(Item::Vector(body_label("J", "J", name), row));
    let b = show(model, c.velocity_rest);
    items.push(Item::Scalar(body_label("b", "b", name), b));
    let acc = show(model, c.acceleration_rest);
    items.push(Item::Scalar(body_label("c", "c", name), acc));
    let Some(law) = &c.impact else {
        items.push(Item::Note(format!(
            "The impact at {name} is solved numerically at each impact (M is too large to invert symbolically)."
        )));
        return;
    };
    let alone = if c.friction.is_some() {
        " without its friction (with friction the tangential impulse joins it by Coulomb's law, solved at each impact)"
    } else {
        ""
    };
    items.push(Item::Note(format!(
        "Impact at {name} alone{alone}, every expression in the rates just before it (q̇ = q̇⁻). The momentum jump M (q̇⁺ − q̇⁻) = Jᵀ {big}, one equation per coordinate:"
    )));
    let impulse = model.cx.sym(c.impulse);
    let n = jumps.len();
    for i in 0..n {
        let terms: Vec<Id> = (0..n)
            .map(|j| model.cx.mul2(d.mass_matrix[i][j], jumps[j]))
            .collect();
        let lhs = model.cx.add(&terms);
        let lhs = show(model, lhs);
        let rhs = model.cx.mul2(c.jacobian[i], impulse);
        let rhs = show(model, rhs);
        items.push(Item::Relation(lhs, rhs));
    }
    items.push(Item::Note(format!(
        "So q̇⁺ − q̇⁻ = M⁻¹ Jᵀ {big}, and the normal velocity jumps by W {big}, W = J M⁻¹ Jᵀ (the inverse of the mass the contact has along its normal):"
    )));
    let per_unit: Vec<Id> = law.rate_jump.iter().map(|&x| show(model, x)).collect();
    items.push(Item::Vector(
        body_label("M⁻¹Jᵀ", "M^{-1}J^T", name),
        per_unit,
    ));
    let w = show(model, law.inverse_mass);
    items.push(Item::Scalar(body_label("W", "W", name), w));
    items.push(Item::Note(format!(
        "Newton's restitution law ġ⁺ = −e ġ⁻ with ġ⁺ = ġ⁻ + W {big} gives the impulse {big} = −(1 + e) ġ⁻/W, and the rates after:"
    )));
    let impulse_value = show(model, law.impulse);
    items.push(Item::Scalar(
        Label::new(big.clone(), sym_latex(model, c.impulse)),
        impulse_value,
    ));
    let after: Vec<Id> = law.rates_after.iter().map(|&x| show(model, x)).collect();
    items.push(Item::Vector(body_label("q̇⁺", "\\dot q^+", name), after));
    items.push(Item::Note(format!(
        "The kinetic energy lost, T⁻ − T⁺ = −½ {big} J (q̇⁻ + q̇⁺) = (1 + e) ġ⁻ ((1 − e) ġ⁻ − 2 b)/(2 W) (for a surface at rest, (1 − e²) ġ⁻²/(2 W)); the run's W_nc takes it:"
    )));
    let lost = show(model, law.energy_lost);
    items.push(Item::Scalar(body_label("ΔT", "\\Delta T", name), lost));
}

fn e(model: &mut Model, x: Id) -> Data {
    Data::Expr(model.cx.display_form(x))
}

fn list(model: &mut Model, v: &[Id]) -> Data {
    Data::List(v.iter().map(|&x| e(model, x)).collect())
}

fn name(model: &Model, s: sym::SymId) -> Data {
    Data::Text(model.cx.symbol(s).name.clone())
}

/// The contacts' data, in the schema's order (see docs/json-schema.md).
pub(crate) fn data(model: &mut Model, d: &Derivation) -> Data {
    Data::List(
        d.contacts
            .iter()
            .map(|c| {
                let friction = c.friction.map_or(Data::Null, |mu| e(model, mu));
                let impact = match &c.impact {
                    Some(law) => Data::map([
                        ("rate_jump", list(model, &law.rate_jump)),
                        ("inverse_mass", e(model, law.inverse_mass)),
                        ("impulse", e(model, law.impulse)),
                        ("rates_after", list(model, &law.rates_after)),
                        ("energy_lost", e(model, law.energy_lost)),
                    ]),
                    None => Data::Null,
                };
                Data::map([
                    ("name", c.name.clone().into()),
                    ("gap", e(model, c.gap)),
                    ("restitution", e(model, c.restitution)),
                    ("friction", friction),
                    ("multiplier", name(model, c.multiplier)),
                    ("impulse", name(model, c.impulse)),
                    ("jacobian", list(model, &c.jacobian)),
                    ("velocity_rest", e(model, c.velocity_rest)),
                    ("acceleration_rest", e(model, c.acceleration_rest)),
                    ("impact", impact),
                ])
            })
            .collect(),
    )
}
