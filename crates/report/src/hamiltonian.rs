//! Hamilton's side of a derivation as sections that follow the Lagrange
//! derivation's (`derive --hamiltonian`, `derive --routh`): the momenta, the
//! Legendre transform, H, Hamilton's equations, the conserved quantities with
//! their reasons, and Routh's reduction with the effective potential; and the
//! same for machines.

use crate::data::Data;
use crate::document::{Document, Inline, Item, Label, Section};
use mech::{Conserved, Energy, Hamiltonian, Model, NotConserved, NotCyclic, Reason, Routhian};
use sym::{latex_name, unicode_name, Id, SymId};

/// What Hamilton's side adds to a derivation's document (see
/// [`crate::hamilton_document`]).
///
/// ```
/// let side = report::HamiltonSide::default();
/// assert!(side.hamiltonian.is_none() && side.routhian.is_none());
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub struct HamiltonSide<'a> {
    /// The momenta, H and Hamilton's equations (`--hamiltonian`).
    pub hamiltonian: Option<&'a Hamiltonian>,
    /// The conserved quantities and their reasons.
    pub conserved: Option<&'a Conserved>,
    /// Routh's reduction (`--routh`).
    pub routhian: Option<&'a Routhian>,
}

fn show(model: &mut Model, e: Id) -> Id {
    let d = model.cx.display_form(e);
    model.cx.collect_like(d)
}

fn e(model: &mut Model, x: Id) -> Data {
    Data::Expr(model.cx.display_form(x))
}

fn exprs(model: &mut Model, v: &[Id]) -> Data {
    Data::List(v.iter().map(|&x| e(model, x)).collect())
}

fn rows(model: &mut Model, m: &[Vec<Id>]) -> Data {
    Data::List(m.iter().map(|r| exprs(model, r)).collect())
}

fn text(model: &Model, s: SymId) -> String {
    unicode_name(&model.cx.symbol(s).name)
}

fn latex(model: &Model, s: SymId) -> String {
    let sym = model.cx.symbol(s);
    sym.latex.clone().unwrap_or_else(|| latex_name(&sym.name))
}

fn name(model: &Model, s: SymId) -> String {
    model.cx.symbol(s).name.clone()
}

fn section(title: impl Into<String>, items: Vec<Item>) -> Section {
    Section {
        title: title.into(),
        items,
    }
}

/// `label = e` with the label given as a symbol's text and LaTeX.
fn scalar(model: &mut Model, s: SymId, e: Id) -> Item {
    let label = Label::new(text(model, s), latex(model, s));
    Item::Scalar(label, show(model, e))
}

/// `doc` (the derivation's document) with Hamilton's side after it: the
/// method says which equations, the data gains `hamiltonian`, `conserved` and
/// `routhian`.
pub fn extend(model: &mut Model, mut doc: Document, side: HamiltonSide) -> Document {
    doc.method = Some(match (side.hamiltonian, side.routhian) {
        (Some(_), Some(_)) => {
            " by Lagrange's and Hamilton's equations, with Routh's reduction".into()
        }
        (Some(_), None) => " by Lagrange's and Hamilton's equations".into(),
        (None, Some(_)) => " by Lagrange's equations, with Routh's reduction".into(),
        (None, None) => " by Lagrange's equations".into(),
    });
    if let Some(h) = side.hamiltonian {
        doc.sections.extend(hamilton_sections(model, h));
        doc.data.push("hamiltonian", hamilton_data(model, h));
    }
    if let Some(c) = side.conserved {
        doc.sections.push(conserved_section(model, c));
        doc.data.push("conserved", conserved_data(model, c));
    }
    if let Some(r) = side.routhian {
        doc.sections.extend(routh_sections(model, r));
        doc.data.push("routhian", routh_data(model, r));
    }
    doc
}

fn hamilton_sections(model: &mut Model, h: &Hamiltonian) -> Vec<Section> {
    let coords = model.coordinates.clone();
    let mut momenta = vec![Item::Note("pᵢ = ∂L/∂q̇ᵢ for each coordinate:".into())];
    for (i, &p) in h.momenta.iter().enumerate() {
        momenta.push(scalar(model, h.momentum_symbols[i], p));
    }
    let mass: Vec<Vec<Id>> = h
        .mass_matrix
        .iter()
        .map(|r| r.iter().map(|&x| show(model, x)).collect())
        .collect();
    momenta.push(Item::Note(
        "Linear in the rates: p = M q̇ + b, M the mass matrix and b the momenta at rest.".into(),
    ));
    momenta.push(Item::Table(Label::new("M", "M"), mass));
    let b: Vec<Id> = h.offset.iter().map(|&x| show(model, x)).collect();
    momenta.push(Item::Vector(Label::new("b", "b"), b));
    let mut sections = vec![section("Generalized momenta", momenta)];
    let Some(inv) = &h.inverted else {
        sections.push(uninverted(model, h));
        return sections;
    };
    let mut legendre = vec![Item::Note(
        "The rates from the momenta, q̇ = M⁻¹ (p − b):".into(),
    )];
    for (c, &v) in coords.iter().zip(&inv.velocities) {
        legendre.push(scalar(model, c.velocity, v));
    }
    legendre.push(Item::Note(
        "H = Σ pᵢ q̇ᵢ − L at those rates (the Legendre transform):".into(),
    ));
    let hh = show(model, inv.hamiltonian);
    legendre.push(Item::Scalar(Label::new("H", "H"), hh));
    sections.push(section("Hamiltonian", legendre));
    let mut eqs = vec![Item::Note(
        "q̇ᵢ = ∂H/∂pᵢ, p\u{307}ᵢ = −∂H/∂qᵢ + Qᵢ for each coordinate:".into(),
    )];
    for (i, c) in coords.iter().enumerate() {
        let p = h.momentum_symbols[i];
        eqs.push(scalar(model, c.velocity, inv.dh_dp[i]));
        let (pt, pl) = (text(model, p), latex(model, p));
        let label = Label::new(dotted(&pt), format!("\\dot{{{pl}}}"));
        let rate = show(model, inv.momentum_rates[i]);
        eqs.push(Item::Scalar(label, rate));
    }
    eqs.push(Item::Note(if h.explicit_time {
        "H depends on t explicitly: it is not conserved.".into()
    } else {
        "H does not depend on t explicitly.".into()
    }));
    sections.push(section("Hamilton's equations", eqs));
    sections
}

/// H and Hamilton's equations with M⁻¹ kept as a matrix.
fn uninverted(model: &mut Model, h: &Hamiltonian) -> Section {
    let l0 = show(model, h.rest_lagrangian);
    let mut items = vec![
        Item::Note(
            "M is too large to invert symbolically: H = ½ (p − b)ᵀ M⁻¹ (p − b) − L(q, 0, t), with M⁻¹ as a matrix and"
                .into(),
        ),
        Item::Scalar(Label::new("L(q, 0, t)", "L(q, 0, t)"), l0),
        Item::Note(
            "Hamilton's equations: q̇ = M⁻¹ (p − b), and p\u{307}ᵢ = −∂H/∂qᵢ + Qᵢ = ∂L/∂qᵢ + Qᵢ at those rates:"
                .into(),
        ),
    ];
    for (i, &r) in h.momentum_rates_in_rates.iter().enumerate() {
        let p = h.momentum_symbols[i];
        let (pt, pl) = (text(model, p), latex(model, p));
        let label = Label::new(dotted(&pt), format!("\\dot{{{pl}}}"));
        let rate = show(model, r);
        items.push(Item::Scalar(label, rate));
    }
    section("Hamiltonian and Hamilton's equations", items)
}

/// `ṗ_φ` for `p_φ`: the dot on the p.
fn dotted(p: &str) -> String {
    match p.strip_prefix('p') {
        Some(rest) => format!("ṗ{rest}"),
        None => format!("{p}\u{307}"),
    }
}

fn coordinate_text(model: &Model, i: usize) -> String {
    text(model, model.coordinates[i].symbol)
}

/// Why the quantity is conserved, in a sentence.
fn reason_text(model: &Model, reason: &Reason) -> Vec<Inline> {
    match reason {
        Reason::Cyclic { coordinate } => {
            let q = coordinate_text(model, *coordinate);
            vec![Inline::text(format!(
                "{q} is cyclic: ∂L/∂{q} = 0 and Q_{q} = 0, so dp_{q}/dt = ∂L/∂{q} + Q_{q} = 0."
            ))]
        }
        Reason::Jacobi { no_forces } => {
            let forces = if *no_forces {
                "there are no generalized forces"
            } else {
                "the generalized forces do no work (Σ Qᵢ q̇ᵢ = 0)"
            };
            vec![Inline::text(format!(
                "h is conserved: L does not depend on t and {forces}, so dh/dt = −∂L/∂t + Σ Qᵢ q̇ᵢ = 0."
            ))]
        }
    }
}

fn not_cyclic_text(model: &Model, i: usize, why: &NotCyclic) -> Vec<Inline> {
    let q = coordinate_text(model, i);
    match why {
        NotCyclic::InLagrangian(e) => vec![
            Inline::text(format!("{q} is not cyclic: ∂L/∂{q} = ")),
            Inline::Math(*e),
            Inline::text(", not 0."),
        ],
        NotCyclic::Force(e) => vec![
            Inline::text(format!("{q} is not cyclic: Q_{q} = ")),
            Inline::Math(*e),
            Inline::text(", not 0."),
        ],
        NotCyclic::Constraint(c) => vec![
            Inline::text(format!("{q} is not cyclic: the force of constraint ")),
            Inline::Name(c.clone()),
            Inline::text(" acts along it."),
        ],
        NotCyclic::Friction(j) => vec![
            Inline::text(format!("{q} is not cyclic: the friction in joint ")),
            Inline::Name(j.clone()),
            Inline::text(" acts along it."),
        ],
    }
}

fn obstruction_text(why: &NotConserved) -> Vec<Inline> {
    match why {
        NotConserved::ExplicitTime { rate } => vec![
            Inline::text("h is not conserved: L depends on t, ∂L/∂t = "),
            Inline::Math(*rate),
            Inline::text(" (or through an input)."),
        ],
        NotConserved::Power { power } => vec![
            Inline::text("h is not conserved: the generalized forces do work, Σ Qᵢ q̇ᵢ = "),
            Inline::Math(*power),
            Inline::text("."),
        ],
        NotConserved::MovingConstraint { name } => vec![
            Inline::text("h is not conserved: constraint "),
            Inline::Name(name.clone()),
            Inline::text(" moves with t, and its force does work."),
        ],
        NotConserved::Friction { joint } => vec![
            Inline::text("h is not conserved: the Coulomb friction in joint "),
            Inline::Name(joint.clone()),
            Inline::text(" dissipates energy while it slides."),
        ],
    }
}

fn energy_text(model: &mut Model, energy: &Energy) -> Vec<Inline> {
    match energy {
        Energy::Equal => vec![Inline::text(
            "h = T + V: T is a quadratic form in the rates (T₁ = T₀ = 0).",
        )],
        Energy::Differs { linear, rest } => {
            let (t1, t0) = (show(model, *linear), show(model, *rest));
            vec![
                Inline::text("h = T₂ − T₀ + V, not T + V: T has parts of degree 1 and 0 in the rates because the positions move with t, T₁ = "),
                Inline::Math(t1),
                Inline::text(", T₀ = "),
                Inline::Math(t0),
                Inline::text("."),
            ]
        }
    }
}

fn conserved_section(model: &mut Model, c: &Conserved) -> Section {
    let mut items = Vec::new();
    for q in &c.quantities {
        let label = match q.symbol {
            Some(s) => Label::new(text(model, s), latex(model, s)),
            None => Label::new(
                "h = Σ q̇ᵢ ∂L/∂q̇ᵢ − L",
                "h = \\sum_i \\dot q_i \\frac{\\partial L}{\\partial \\dot q_i} - L",
            ),
        };
        let value = show(model, q.expression);
        items.push(Item::Scalar(label, value));
        items.push(Item::Fact {
            level: 0,
            text: reason_text(model, &q.reason),
        });
        if q.symbol.is_none() {
            let energy = energy_text(model, &c.jacobi.energy);
            items.push(Item::Fact {
                level: 1,
                text: energy,
            });
        }
    }
    for (i, why) in c.not_cyclic.iter().enumerate() {
        if let Some(why) = why {
            let shown = match why {
                NotCyclic::InLagrangian(x) => NotCyclic::InLagrangian(show(model, *x)),
                NotCyclic::Force(x) => NotCyclic::Force(show(model, *x)),
                other => other.clone(),
            };
            items.push(Item::Fact {
                level: 0,
                text: not_cyclic_text(model, i, &shown),
            });
        }
    }
    if let Some(why) = &c.jacobi.obstruction {
        let shown = match why {
            NotConserved::ExplicitTime { rate } => NotConserved::ExplicitTime {
                rate: show(model, *rate),
            },
            NotConserved::Power { power } => NotConserved::Power {
                power: show(model, *power),
            },
            other => other.clone(),
        };
        let jacobi = show(model, c.jacobi.expression);
        items.push(Item::Scalar(
            Label::new(
                "h = Σ q̇ᵢ ∂L/∂q̇ᵢ − L",
                "h = \\sum_i \\dot q_i \\frac{\\partial L}{\\partial \\dot q_i} - L",
            ),
            jacobi,
        ));
        items.push(Item::Fact {
            level: 0,
            text: obstruction_text(&shown),
        });
    }
    if c.quantities.is_empty() {
        items.insert(0, Item::Note("No conserved quantity was found.".into()));
    }
    section("Conserved quantities", items)
}

fn routh_sections(model: &mut Model, r: &Routhian) -> Vec<Section> {
    let coords = model.coordinates.clone();
    let cyclic: Vec<String> = r
        .cyclic
        .iter()
        .map(|&i| coordinate_text(model, i))
        .collect();
    let mut items = vec![Item::Note(format!(
        "R = L − Σ p_c q̇_c for the cyclic coordinates {}, their momenta constants of the motion and their rates solved from p_c = ∂L/∂q̇_c:",
        cyclic.join(", ")
    ))];
    for (k, &i) in r.cyclic.iter().enumerate() {
        items.push(scalar(model, coords[i].velocity, r.cyclic_rates[k]));
    }
    let routhian = show(model, r.routhian);
    items.push(Item::Scalar(Label::new("R", "R"), routhian));
    let [r2, r1, _] = r.parts;
    let (r2, r1) = (show(model, r2), show(model, r1));
    items.push(Item::Scalar(Label::new("R₂", "R_2"), r2));
    items.push(Item::Scalar(Label::new("R₁ (gyroscopic)", "R_1"), r1));
    let v = show(model, r.effective_potential);
    items.push(Item::Scalar(
        Label::new("V_eff = −R₀", "V_{\\mathrm{eff}} = -R_0"),
        v,
    ));
    items.push(Item::Note(
        "R is a Lagrangian for the other coordinates: d/dt(∂R/∂q̇ᵢ) − ∂R/∂qᵢ = Qᵢ; steady motions are the stationary points of V_eff."
            .into(),
    ));
    let mut sections = vec![section("Routhian", items)];
    for (k, &i) in r.reduced.iter().enumerate() {
        let c = &coords[i];
        let (qt, qdt) = (text(model, c.symbol), text(model, c.velocity));
        let (ql, qdl) = (latex(model, c.symbol), latex(model, c.velocity));
        let t = &r.terms[k];
        let (p, dp, dq) = (
            show(model, t.momentum),
            show(model, t.momentum_rate),
            show(model, t.coordinate_derivative),
        );
        sections.push(section(
            format!("Routh terms for {qt}"),
            vec![
                Item::Scalar(
                    Label::new(
                        format!("∂R/∂{qdt}"),
                        format!("\\frac{{\\partial R}}{{\\partial {qdl}}}"),
                    ),
                    p,
                ),
                Item::Scalar(
                    Label::new(
                        format!("d/dt(∂R/∂{qdt})"),
                        format!("\\frac{{d}}{{dt}}\\left(\\frac{{\\partial R}}{{\\partial {qdl}}}\\right)"),
                    ),
                    dp,
                ),
                Item::Scalar(
                    Label::new(
                        format!("∂R/∂{qt}"),
                        format!("\\frac{{\\partial R}}{{\\partial {ql}}}"),
                    ),
                    dq,
                ),
            ],
        ));
    }
    let mass: Vec<Vec<Id>> = r
        .mass_matrix
        .iter()
        .map(|row| row.iter().map(|&x| show(model, x)).collect())
        .collect();
    let forcing: Vec<Id> = r.forcing.iter().map(|&x| show(model, x)).collect();
    let accelerations = r.reduced.iter().map(|&i| coords[i].acceleration).collect();
    sections.push(section(
        "Reduced equations",
        vec![Item::MatrixForm {
            mass,
            accelerations,
            forcing,
        }],
    ));
    sections
}

fn hamilton_data(model: &mut Model, h: &Hamiltonian) -> Data {
    let coords = model.coordinates.clone();
    let momenta = coords
        .iter()
        .enumerate()
        .map(|(i, c)| {
            Data::map([
                ("coordinate", name(model, c.symbol).into()),
                ("symbol", name(model, h.momentum_symbols[i]).into()),
                ("expression", e(model, h.momenta[i])),
            ])
        })
        .collect();
    let inverted = h.inverted.as_ref().map(|inv| {
        Data::map([
            ("velocities", exprs(model, &inv.velocities)),
            ("hamiltonian", e(model, inv.hamiltonian)),
            ("dH_dp", exprs(model, &inv.dh_dp)),
            ("dH_dq", exprs(model, &inv.dh_dq)),
            ("generalized_forces", exprs(model, &inv.forces)),
            ("momentum_rates", exprs(model, &inv.momentum_rates)),
        ])
    });
    Data::map([
        ("momenta", Data::List(momenta)),
        ("mass_matrix", rows(model, &h.mass_matrix)),
        ("offset", exprs(model, &h.offset)),
        ("rest_lagrangian", e(model, h.rest_lagrangian)),
        (
            "momentum_rates_in_rates",
            exprs(model, &h.momentum_rates_in_rates),
        ),
        ("explicit_time", h.explicit_time.into()),
        ("inverted", inverted.into()),
    ])
}

fn plain(parts: &[Inline], model: &Model) -> String {
    parts
        .iter()
        .map(|p| match p {
            Inline::Text(t) | Inline::Name(t) | Inline::Code(t) => t.clone(),
            Inline::Math(x) | Inline::Plain(x) => model.cx.to_plain(*x),
            _ => String::new(),
        })
        .collect()
}

fn conserved_data(model: &mut Model, c: &Conserved) -> Data {
    let quantities = c
        .quantities
        .iter()
        .map(|q| {
            let (kind, coordinate) = match q.reason {
                Reason::Cyclic { coordinate } => (
                    "cyclic",
                    Data::from(name(model, model.coordinates[coordinate].symbol)),
                ),
                Reason::Jacobi { .. } => ("jacobi", Data::Null),
            };
            let reason = plain(&reason_text(model, &q.reason), model);
            Data::map([
                ("name", q.name.clone().into()),
                ("expression", e(model, q.expression)),
                ("kind", kind.into()),
                ("coordinate", coordinate),
                ("reason", reason.into()),
            ])
        })
        .collect();
    let not_cyclic = c
        .not_cyclic
        .iter()
        .enumerate()
        .filter_map(|(i, why)| {
            let why = why.as_ref()?;
            let q = name(model, model.coordinates[i].symbol);
            Some(Data::map([
                ("coordinate", q.into()),
                (
                    "reason",
                    plain(&not_cyclic_text(model, i, why), model).into(),
                ),
            ]))
        })
        .collect();
    let [t2, t1, t0] = c.jacobi.kinetic_parts;
    let obstruction = c
        .jacobi
        .obstruction
        .as_ref()
        .map(|w| plain(&obstruction_text(w), model));
    let energy = plain(&energy_text(model, &c.jacobi.energy), model);
    Data::map([
        ("quantities", Data::List(quantities)),
        ("not_cyclic", Data::List(not_cyclic)),
        (
            "jacobi",
            Data::map([
                ("expression", e(model, c.jacobi.expression)),
                ("conserved", c.jacobi.obstruction.is_none().into()),
                ("obstruction", obstruction.into()),
                ("equals_energy", (c.jacobi.energy == Energy::Equal).into()),
                ("energy", energy.into()),
                ("T2", e(model, t2)),
                ("T1", e(model, t1)),
                ("T0", e(model, t0)),
            ]),
        ),
    ])
}

fn routh_data(model: &mut Model, r: &Routhian) -> Data {
    let coords = model.coordinates.clone();
    let names = |idx: &[usize]| -> Data {
        Data::List(
            idx.iter()
                .map(|&i| Data::from(model.cx.symbol(coords[i].symbol).name.clone()))
                .collect(),
        )
    };
    let (cyclic, reduced) = (names(&r.cyclic), names(&r.reduced));
    let symbols = Data::List(
        r.momentum_symbols
            .iter()
            .map(|&s| Data::from(name(model, s)))
            .collect(),
    );
    let [r2, r1, r0] = r.parts;
    Data::map([
        ("cyclic", cyclic),
        ("reduced", reduced),
        ("momentum_symbols", symbols),
        ("cyclic_rates", exprs(model, &r.cyclic_rates)),
        ("routhian", e(model, r.routhian)),
        ("R2", e(model, r2)),
        ("R1", e(model, r1)),
        ("R0", e(model, r0)),
        ("effective_potential", e(model, r.effective_potential)),
        ("generalized_forces", exprs(model, &r.generalized_forces)),
        ("equations", exprs(model, &r.equations)),
        ("mass_matrix", rows(model, &r.mass_matrix)),
        ("forcing", exprs(model, &r.forcing)),
    ])
}
