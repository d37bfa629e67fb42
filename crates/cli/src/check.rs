//! `lagrange check MODEL`: Lagrange against Newton–Euler, equation by equation.

use crate::load::{derived, BudgetArgs, Failure};
use std::process::ExitCode;

/// The hidden options of `check` that perturb the Newton–Euler side, so that a
/// test can see the checker catch a wrong model.
#[derive(Clone, Debug, Default)]
pub struct Perturb {
    /// `BODY=EXPR`: replace a body's I_zz.
    pub inertia: Option<String>,
    /// `INDEX=FACTOR`: scale the loads of element number INDEX (from 0, in the
    /// order of the model file).
    pub element: Option<String>,
}

fn perturbation(
    model: &mut mech::Model,
    p: &Perturb,
) -> Result<Option<mech::Perturbation>, Failure> {
    if let Some(spec) = &p.inertia {
        let (body, expr) = spec.split_once('=').ok_or_else(|| {
            Failure::Input(format!("--perturb-inertia expects BODY=EXPR, got `{spec}`"))
        })?;
        let b = model
            .bodies
            .iter()
            .position(|x| x.name == body)
            .ok_or_else(|| Failure::Input(format!("no body named `{body}`")))?;
        let izz = model
            .cx
            .parse(expr)
            .map_err(|e| Failure::Input(format!("--perturb-inertia: {e}")))?;
        return Ok(Some(mech::Perturbation::Inertia { body: b, izz }));
    }
    if let Some(spec) = &p.element {
        let parsed = spec
            .split_once('=')
            .and_then(|(i, f)| Some((i.trim().parse::<usize>().ok()?, f)));
        let (index, factor) = parsed.ok_or_else(|| {
            Failure::Input(format!(
                "--perturb-element expects INDEX=FACTOR, got `{spec}`"
            ))
        })?;
        if index >= model.elements.len() {
            return Err(Failure::Input(format!(
                "--perturb-element: the model has {} elements",
                model.elements.len()
            )));
        }
        let factor = model
            .cx
            .parse(factor)
            .map_err(|e| Failure::Input(format!("--perturb-element: {e}")))?;
        return Ok(Some(mech::Perturbation::Element { index, factor }));
    }
    Ok(None)
}

/// What `check` was asked to do beyond comparing the two derivations.
pub struct CheckArgs<'a> {
    /// Random states for the positive-definiteness test of M.
    pub samples: usize,
    /// Perturbations of the Newton–Euler side (hidden options).
    pub perturb: &'a Perturb,
    /// A hand derivation to check step by step.
    pub given: Option<&'a str>,
    /// How to print the result.
    pub format: Format,
}

/// The output formats of `check`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// For the terminal.
    Text,
    /// For scripts.
    Json,
    /// A report in Markdown.
    Markdown,
    /// A report in LaTeX.
    Latex,
}

/// Runs the comparison; exit 0 when everything agrees (and every given step
/// holds), 1 otherwise.
pub fn run(path: &str, args: CheckArgs, budget: BudgetArgs) -> Result<ExitCode, Failure> {
    let (mut file, d) = derived(path, budget)?;
    let hand = match args.given {
        Some(g) => {
            let text = std::fs::read_to_string(g)
                .map_err(|e| Failure::Io(format!("cannot read `{g}`: {e}")))?;
            let hand = file.read_hand(g, &text).map_err(Failure::model)?;
            let results = mech::verify::verify(&mut file.model, &d, &hand.steps);
            Some((hand, results))
        }
        None => None,
    };
    let model = &mut file.model;
    let options = mech::CheckOptions {
        perturbation: perturbation(model, args.perturb)?,
    };
    let r = mech::check(model, &d, &options);
    let pd = if d.frictions.is_empty() {
        Some(
            sim::definiteness(model, &d, args.samples)
                .map_err(|e| Failure::Input(e.to_string()))?,
        )
    } else {
        None
    };
    let derived_dims = mech::dimensions::derivation_dimensions(&file.model, &d);
    let definite = pd.as_ref().map(|p| report::check::Definite {
        positive: p.positive,
        checked: p.checked,
        undefined: p.undefined,
    });
    let passed = report::check::all_hold(&file, &r, definite, &derived_dims, hand.as_ref());
    if matches!(args.format, Format::Markdown | Format::Latex) {
        let latex = args.format == Format::Latex;
        print!(
            "{}",
            crate::given::report(&mut file, &r, &derived_dims, hand.as_ref(), passed, latex)
        );
    } else if args.format == Format::Json {
        let v = report::check::json(&file, &r, definite, &derived_dims, hand.as_ref(), passed);
        let text = serde_json::to_string_pretty(&v).map_err(|e| Failure::Io(e.to_string()))?;
        println!("{text}");
    } else {
        print_text(&mut file, &r, pd.as_ref(), &derived_dims);
        if let Some((h, results)) = &hand {
            crate::given::print(&mut file, h, results);
        }
        println!(
            "{}",
            if passed {
                "all checks passed"
            } else {
                "check FAILED"
            }
        );
    }
    Ok(if passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn print_text(
    file: &mut model::ModelFile,
    r: &mech::CheckReport,
    pd: Option<&sim::Definiteness>,
    derived_dims: &[mech::dimensions::DerivedDimensionProblem],
) {
    let model = &mut file.model;
    println!(
        "Checking `{}`: Lagrange's equations against Newton–Euler (Kane's partial velocities)",
        model.name
    );
    for eq in &r.equations {
        if eq.agrees {
            println!("  equation of {:<10} agrees", eq.coordinate);
        } else {
            println!(
                "  equation of {:<10} DIFFERS by {}",
                eq.coordinate,
                model.cx.to_unicode(eq.difference)
            );
            println!("    as text: {}", model.cx.to_plain(eq.difference));
        }
    }
    match r.symmetric {
        Some(true) => println!("  mass matrix symmetric"),
        Some(false) => println!("  mass matrix NOT symmetric"),
        None => println!("  mass matrix symmetry not required (joint friction)"),
    }
    if let Some(pd) = pd {
        let around = format!("each coordinate within ±{} of its initial value", pd.radius);
        if pd.checked == 0 {
            println!(
                "  mass matrix not checked: it is undefined at every sampled state ({around})"
            );
        } else {
            let verdict = if pd.holds() {
                "positive definite"
            } else {
                "NOT positive definite"
            };
            println!(
                "  mass matrix {verdict} at {} of {} sampled states ({around})",
                pd.positive, pd.checked
            );
        }
        if pd.undefined > 0 {
            println!(
                "  mass matrix not checked at {} sampled states where it is undefined",
                pd.undefined
            );
        }
    }
    report_dimensions(file, derived_dims);
}

/// Prints the dimension check of the model's statements and of the derivation.
fn report_dimensions(
    file: &model::ModelFile,
    derived: &[mech::dimensions::DerivedDimensionProblem],
) {
    let statements = &file.dimensions;
    if statements.problems.is_empty() && derived.is_empty() {
        println!("  dimensions consistent");
    }
    for p in &statements.problems {
        let diagnostic = model::ModelError::new(
            &file.file,
            &file.text,
            p.span.clone(),
            format!("dimensions: {}", p.message),
            &p.label,
            None,
        );
        println!("{:?}", miette::Report::new(diagnostic));
    }
    for p in derived {
        println!("  dimensions: {} is not consistent: {}", p.what, p.problem);
    }
    if !statements.unknown.is_empty() {
        println!(
            "  dimensions not known for: {} (no `unit`; what depends on them is not checked)",
            statements.unknown.join(", ")
        );
    }
}
