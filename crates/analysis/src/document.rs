//! The linearization and the equilibria as report documents: text, LaTeX,
//! Markdown, HTML and JSON (what `lagrange linearize` and `lagrange
//! equilibria` write, and the Python package returns) all come from them.

use crate::equilibria::Equilibrium;
use crate::linear::Linearization;
use crate::modes::{Eigenvalue, Modes};
use report::{number, Data, Document, Inline, Item, Label, Section};
use sym::Id;

/// A matrix as rows.
fn numbers(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn number_rows(m: &[Vec<f64>]) -> Data {
    Data::List(
        m.iter()
            .map(|r| Data::List(r.iter().map(|&x| Data::Number(x)).collect()))
            .collect(),
    )
}

/// A number, or nothing when it is not finite.
fn finite(x: f64) -> Data {
    if x.is_finite() {
        Data::Number(x)
    } else {
        Data::Null
    }
}

/// The modes and eigenvalues as data.
fn modes_data(modes: &Modes) -> Data {
    let undamped = modes
        .undamped
        .iter()
        .map(|m| {
            Data::map([
                ("omega_squared", Data::Number(m.omega_squared)),
                ("omega", finite(m.omega)),
                (
                    "frequency_hz",
                    if m.omega.is_finite() {
                        Data::Number(m.hertz())
                    } else {
                        Data::Null
                    },
                ),
                (
                    "shape",
                    Data::List(m.shape.iter().map(|&x| Data::Number(x)).collect()),
                ),
            ])
        })
        .collect();
    let eigenvalues = modes
        .eigenvalues
        .iter()
        .map(|e| {
            Data::map([
                ("re", Data::Number(e.re)),
                ("im", Data::Number(e.im)),
                ("natural_frequency", Data::Number(e.natural())),
                ("damping_ratio", finite(e.damping_ratio())),
            ])
        })
        .collect();
    Data::map([
        (
            "stability",
            format!("{:?}", modes.stability).to_lowercase().into(),
        ),
        ("undamped", Data::List(undamped)),
        ("eigenvalues", Data::List(eigenvalues)),
    ])
}

/// The linearization's data, as `lagrange linearize --format json` writes it.
fn linearization_data(model: &mech::Model, lin: &Linearization, modes: &Modes) -> Data {
    let n = lin.numeric.mass.len();
    let about = (0..n)
        .map(|i| (lin.states[i].clone(), Data::Expr(lin.point.q[i])))
        .chain((0..n).map(|i| (lin.states[n + i].clone(), Data::Expr(lin.point.qd[i]))))
        .collect();
    let symbolic = lin.symbolic.as_ref().map(|s| {
        Data::map([
            ("M0", Data::expr_rows(&s.mass)),
            ("C0", Data::expr_rows(&s.damping)),
            ("K0", Data::expr_rows(&s.stiffness)),
            ("B0", Data::expr_rows(&s.input)),
        ])
    });
    Data::map([
        ("model", model.name.clone().into()),
        ("about", Data::Map(about)),
        ("equilibrium", lin.equilibrium.into()),
        ("states", lin.states.clone().into()),
        ("inputs", lin.inputs.clone().into()),
        ("outputs", lin.outputs.clone().into()),
        ("symbolic", symbolic.into()),
        ("M0", number_rows(&lin.numeric.mass)),
        ("C0", number_rows(&lin.numeric.damping)),
        ("K0", number_rows(&lin.numeric.stiffness)),
        ("B0", number_rows(&lin.numeric.input)),
        ("A", number_rows(&numbers(&lin.a))),
        ("B", number_rows(&numbers(&lin.b))),
        ("C", number_rows(&numbers(&lin.c))),
        ("D", number_rows(&numbers(&lin.d))),
        ("modes", modes_data(modes)),
    ])
}

fn display(cx: &mut sym::Context, m: &[Vec<Id>]) -> Vec<Vec<Id>> {
    m.iter()
        .map(|r| r.iter().map(|&e| cx.display_form(e)).collect())
        .collect()
}

fn point_items(model: &mut mech::Model, lin: &Linearization) -> Vec<Item> {
    let mut items = Vec::new();
    let coords = model.coordinates.clone();
    for (i, c) in coords.iter().enumerate() {
        let q = model.cx.sym(c.symbol);
        items.push(Item::Relation(q, lin.point.q[i]));
    }
    for (i, c) in coords.iter().enumerate() {
        if !model.cx.is_zero(lin.point.qd[i]) {
            let v = model.cx.sym(c.velocity);
            items.push(Item::Relation(v, lin.point.qd[i]));
        }
    }
    for (k, i) in model.inputs.clone().iter().enumerate() {
        let u = model.cx.sym(i.symbol);
        items.push(Item::Relation(u, lin.point.u[k]));
    }
    items
}

/// An eigenvalue as `a ± b i (ζ = …, ωₙ = … rad/s)`.
fn eigenvalue(e: &Eigenvalue) -> String {
    // round-off in a real part beside a frequency is no damping
    let e = Eigenvalue {
        re: if e.re.abs() <= 1e-12 * e.natural() {
            0.0
        } else {
            e.re
        },
        im: e.im,
    };
    let z = if e.im == 0.0 {
        number(e.re)
    } else {
        format!(
            "{} {} {}i",
            number(e.re),
            if e.im < 0.0 { "−" } else { "+" },
            number(e.im.abs())
        )
    };
    if e.im > 0.0 && e.natural() > 0.0 {
        format!(
            "{z} (ζ = {}, ωₙ = {} rad/s)",
            number(e.damping_ratio()),
            number(e.natural())
        )
    } else {
        z
    }
}

fn mode_notes(lin: &Linearization, modes: &Modes) -> Vec<Item> {
    let n = lin.numeric.mass.len();
    let mut items = Vec::new();
    if modes.undamped.is_empty() {
        items.push(Item::Note(
            "No undamped modes: M₀ or K₀ is not symmetric.".into(),
        ));
    }
    for (k, m) in modes.undamped.iter().enumerate() {
        let shape: Vec<String> = (0..n)
            .map(|i| format!("{} {}", lin.states[i], number(m.shape[i])))
            .collect();
        let what = if m.omega_squared >= 0.0 {
            format!(
                "Mode {}: ω = {} rad/s ({} Hz); shape {}.",
                k + 1,
                number(m.omega),
                number(m.hertz()),
                shape.join(", ")
            )
        } else {
            format!(
                "Mode {}: ω² = {} < 0, a divergent motion (growth rate {} 1/s); shape {}.",
                k + 1,
                number(m.omega_squared),
                number((-m.omega_squared).sqrt()),
                shape.join(", ")
            )
        };
        items.push(Item::Note(what));
    }
    let eig: Vec<String> = modes.eigenvalues.iter().map(eigenvalue).collect();
    items.push(Item::Note(format!("Eigenvalues of A: {}.", eig.join("; "))));
    items.push(Item::Note(format!(
        "The operating point is {}.",
        modes.stability.describe()
    )));
    items
}

fn label(t: &str, l: &str) -> Label {
    Label::new(t.to_string(), l.to_string())
}

/// M₀, C₀, K₀, B₀: symbolic at an exact equilibrium, then with the values.
fn linearized_equations(model: &mut mech::Model, lin: &Linearization) -> Section {
    let n = lin.numeric.mass.len();
    let note = if n < model.coordinates.len() {
        format!(
            "M₀ δq̈ + C₀ δq̇ + K₀ δq = B₀ δu in the independent coordinates ({}; the others follow from the constraints), with M₀ = ∂E/∂q̈, C₀ = ∂E/∂q̇, K₀ = ∂E/∂q along the constraints, B₀ = −∂E/∂u at the point (E = 0 the minimal equations of motion), rows and columns in that order:",
            lin.states[..n].join(", ")
        )
    } else {
        "M₀ δq̈ + C₀ δq̇ + K₀ δq = B₀ δu, with M₀ = ∂E/∂q̈, C₀ = ∂E/∂q̇, K₀ = ∂E/∂q, B₀ = −∂E/∂u at the point (E = 0 the equations of motion), rows and columns in the order of the coordinates:".into()
    };
    let mut items = vec![Item::Note(note)];
    if let Some(s) = &lin.symbolic {
        let parts = [
            ("M₀", "M_0", &s.mass),
            ("C₀", "C_0", &s.damping),
            ("K₀", "K_0", &s.stiffness),
            ("B₀", "B_0", &s.input),
        ];
        for (t, l, m) in parts {
            if m.first().is_some_and(|r| !r.is_empty()) {
                let shown = display(&mut model.cx, m);
                items.push(Item::Table(label(t, l), shown));
            }
        }
        items.push(Item::Note("With the parameter values:".into()));
    }
    for (t, l, m) in [
        ("M₀", "M_0", &lin.numeric.mass),
        ("C₀", "C_0", &lin.numeric.damping),
        ("K₀", "K_0", &lin.numeric.stiffness),
        ("B₀", "B_0", &lin.numeric.input),
    ] {
        if m.first().is_some_and(|r| !r.is_empty()) {
            items.push(Item::Numbers(label(t, l), m.clone()));
        }
    }
    Section {
        title: "Linearized equations".into(),
        items,
    }
}

fn state_space(lin: &Linearization) -> Section {
    let mut items = vec![Item::Note(format!(
        "ẋ = A x + B u, y = C x + D u with x = ({}), u = ({}), y = ({}):",
        lin.states.join(", "),
        lin.inputs.join(", "),
        lin.outputs.join(", ")
    ))];
    items.push(Item::Numbers(label("A", "A"), numbers(&lin.a)));
    if lin.b.ncols() > 0 {
        items.push(Item::Numbers(label("B", "B"), numbers(&lin.b)));
    }
    items.push(Item::Numbers(label("C", "C"), numbers(&lin.c)));
    if lin.d.ncols() > 0 {
        items.push(Item::Numbers(label("D", "D"), numbers(&lin.d)));
    }
    Section {
        title: "State space".into(),
        items,
    }
}

/// The linearization as a document: the operating point, M₀ δq̈ + C₀ δq̇ +
/// K₀ δq = B₀ δu, the state space, the modes and the stability; its data is
/// what `lagrange linearize --format json` writes.
///
/// ```
/// let text = "parameter m = 1 unit kg\nparameter l = 1 unit m\nparameter g = 9.81 unit m/s^2\n\
///             coordinate th = 0.1 unit rad\nparticle bob mass m at (l*sin(th), -l*cos(th))\ngravity g\n";
/// let mut f = model::read_model("p.lag", text).unwrap();
/// let d = mech::derive(&mut f.model).unwrap();
/// let values = f.model.parameter_values(&[]);
/// let zero = f.model.cx.zero();
/// let point = analysis::Point::at_rest(&mut f.model, vec![zero]);
/// let lin = analysis::linearize(&mut f.model, &d, &point, &[], &values).unwrap();
/// let doc = analysis::linearization_document(&mut f.model, &lin, &analysis::modes(&lin));
/// let md = report::render_document(&mut f.model.cx, &doc, report::Format::Markdown);
/// assert!(md.starts_with("# Linearization of `p`"));
/// ```
pub fn linearization(model: &mut mech::Model, lin: &Linearization, modes: &Modes) -> Document {
    let mut items = vec![Item::Note(if lin.equilibrium {
        "An equilibrium (q̇ = 0, q̈ = 0):".into()
    } else {
        "An operating point that is not an equilibrium (the accelerations there enter K₀):".into()
    })];
    items.extend(point_items(model, lin));
    let sections = vec![
        Section {
            title: "Operating point".into(),
            items,
        },
        linearized_equations(model, lin),
        state_space(lin),
        Section {
            title: "Modes and stability".into(),
            items: mode_notes(lin, modes),
        },
    ];
    Document {
        title: model.name.clone(),
        subject: "Linearization".into(),
        method: None,
        sections,
        data: linearization_data(model, lin, modes),
    }
}

/// One equilibrium on a line: `θ₁ = π, θ₂ = 0: unstable (modes: 3.1 rad/s, …)`.
fn equilibrium_fact(model: &mut mech::Model, k: usize, e: &Equilibrium) -> Item {
    let mut text = vec![Inline::text(format!("{}. ", k + 1))];
    for (i, c) in model.coordinates.clone().iter().enumerate() {
        if i > 0 {
            text.push(Inline::text(", "));
        }
        let q = model.cx.sym(c.symbol);
        if e.free.contains(&i) {
            text.extend([Inline::Math(q), Inline::text(" any")]);
        } else {
            text.extend([
                Inline::Math(q),
                Inline::text(" = "),
                Inline::Math(e.exact[i]),
            ]);
        }
    }
    let across = if e.free.is_empty() {
        ""
    } else {
        " across the family"
    };
    text.push(Inline::text(format!(
        ": {}{across}",
        e.stability().describe()
    )));
    let w: Vec<String> = e
        .modes
        .undamped
        .iter()
        .map(|m| {
            if m.omega_squared >= 0.0 {
                format!("{} rad/s", number(m.omega))
            } else {
                format!("divergent, rate {} 1/s", number((-m.omega_squared).sqrt()))
            }
        })
        .collect();
    if !w.is_empty() {
        text.push(Inline::text(format!(" (modes: {})", w.join(", "))));
    }
    Item::Fact { level: 0, text }
}

/// The equilibria as a document, one line each with its stability and
/// frequencies; its data is what `lagrange equilibria --format json` writes.
///
/// ```
/// let text = "parameter m = 1 unit kg\nparameter l = 1 unit m\nparameter g = 9.81 unit m/s^2\n\
///             coordinate th = 0.1 unit rad\nparticle bob mass m at (l*sin(th), -l*cos(th))\ngravity g\n";
/// let mut f = model::read_model("p.lag", text).unwrap();
/// let d = mech::derive(&mut f.model).unwrap();
/// let values = f.model.parameter_values(&[]);
/// let zero = f.model.cx.zero();
/// let point = analysis::Point::at_rest(&mut f.model, vec![zero]);
/// let options = analysis::Options { ranges: Vec::new(), starts: 16 };
/// let found = analysis::equilibria(&mut f.model, &d, &point, &values, &options).unwrap();
/// let doc = analysis::equilibria_document(&mut f.model, &found);
/// let text = report::render_document(&mut f.model.cx, &doc, report::Format::Text);
/// assert!(text.contains("(q̇ = 0, q̈ = 0): 2 found"), "{text}");
/// assert!(text.contains("  1. th = 0: stable"), "{text}");
/// ```
pub fn equilibria(model: &mut mech::Model, found: &[Equilibrium]) -> Document {
    let names: Vec<String> = model
        .coordinates
        .iter()
        .map(|c| model.cx.symbol(c.symbol).name.clone())
        .collect();
    let named = |idx: &[usize]| -> Vec<String> { idx.iter().map(|&i| names[i].clone()).collect() };
    let cyclic = found.first().map(|e| named(&e.cyclic)).unwrap_or_default();
    let mut items: Vec<Item> = Vec::new();
    if !cyclic.is_empty() {
        let mut text = vec![Inline::text(
            "Cyclic (the equations do not depend on them): ",
        )];
        for (k, &i) in found[0].cyclic.iter().enumerate() {
            if k > 0 {
                text.push(Inline::text(", "));
            }
            text.push(Inline::Math(model.cx.sym(model.coordinates[i].symbol)));
        }
        items.push(Item::Fact { level: 0, text });
    }
    items.extend(
        found
            .iter()
            .enumerate()
            .map(|(k, e)| equilibrium_fact(model, k, e)),
    );
    let list = found
        .iter()
        .map(|e| {
            Data::map([
                (
                    "q",
                    Data::List(e.q.iter().map(|&x| Data::Number(x)).collect()),
                ),
                ("exact", Data::exprs(&e.exact)),
                ("free", named(&e.free).into()),
                (
                    "stability",
                    format!("{:?}", e.stability()).to_lowercase().into(),
                ),
                ("modes", modes_data(&e.modes)),
            ])
        })
        .collect();
    Document {
        title: model.name.clone(),
        subject: "Equilibria".into(),
        method: Some(format!(" (q̇ = 0, q̈ = 0): {} found", found.len())),
        sections: vec![Section {
            title: String::new(),
            items,
        }],
        data: Data::map([
            ("model", model.name.clone().into()),
            ("coordinates", names.clone().into()),
            ("cyclic", cyclic.into()),
            ("equilibria", Data::List(list)),
        ]),
    }
}
