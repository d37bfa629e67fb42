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

impl From<Format> for report::Format {
    fn from(f: Format) -> Self {
        match f {
            Format::Text => report::Format::Text,
            Format::Json => report::Format::Json,
            Format::Markdown => report::Format::Markdown,
            Format::Latex => report::Format::Latex,
        }
    }
}

/// Runs the comparison; exit 0 when everything agrees (and every given step
/// holds), 1 otherwise.
pub fn run(path: &str, args: CheckArgs, budget: BudgetArgs) -> Result<ExitCode, Failure> {
    let (mut file, d) = derived(path, budget)?;
    let hand = match args.given {
        Some(g) => Some(crate::given::verify(&mut file, &d, g)?),
        None => None,
    };
    let model = &mut file.model;
    let options = mech::CheckOptions {
        perturbation: perturbation(model, args.perturb)?,
    };
    let r = mech::check(model, &d, &options);
    let definite = if d.frictions.is_empty() {
        let p = sim::definiteness(model, &d, args.samples)
            .map_err(|e| Failure::Input(e.to_string()))?;
        Some(report::check::Definite {
            positive: p.positive,
            checked: p.checked,
            undefined: p.undefined,
            radius: p.radius,
        })
    } else {
        None
    };
    let derived_dimensions = mech::dimensions::derivation_dimensions(&file.model, &d);
    let checked = report::check::Checked {
        file: &file,
        report: &r,
        definite,
        derived_dimensions: &derived_dimensions,
        hand: hand.as_ref(),
    };
    let passed = checked.passed();
    let doc = report::check::document(&checked);
    print!(
        "{}",
        report::render_document(&mut file.model.cx, &doc, args.format.into())
    );
    Ok(if passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
