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

/// Runs the comparison; exit 0 when everything agrees, 1 otherwise.
pub fn run(
    path: &str,
    samples: usize,
    perturb: &Perturb,
    budget: BudgetArgs,
) -> Result<ExitCode, Failure> {
    let (mut file, d) = derived(path, budget)?;
    let model = &mut file.model;
    let options = mech::CheckOptions {
        perturbation: perturbation(model, perturb)?,
    };
    let r = mech::check(model, &d, &options);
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
    let mut definite = true;
    if d.frictions.is_empty() {
        let pd =
            sim::definiteness(model, &d, samples).map_err(|e| Failure::Input(e.to_string()))?;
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
        definite = pd.positive == pd.checked;
    }
    let dimensions_hold = report_dimensions(&file, &d);
    if r.passed() && definite && dimensions_hold {
        println!("all checks passed");
        Ok(ExitCode::SUCCESS)
    } else {
        println!("check FAILED");
        Ok(ExitCode::from(1))
    }
}

/// Prints the dimension check of the model's statements and of the derivation;
/// true when nothing disagrees (unknown dimensions are listed, not failures).
fn report_dimensions(file: &model::ModelFile, d: &mech::Derivation) -> bool {
    let statements = &file.dimensions;
    let derived = mech::dimensions::derivation_dimensions(&file.model, d);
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
    for p in &derived {
        println!("  dimensions: {} is not consistent: {}", p.what, p.problem);
    }
    if !statements.unknown.is_empty() {
        println!(
            "  dimensions not known for: {} (no `unit`; what depends on them is not checked)",
            statements.unknown.join(", ")
        );
    }
    statements.problems.is_empty() && derived.is_empty()
}
