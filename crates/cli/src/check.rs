//! `lagrange check MODEL`: Lagrange against Newton–Euler, equation by equation.

use crate::load::{derived, Failure};
use std::process::ExitCode;

/// Runs the comparison; exit 0 when everything agrees, 1 otherwise.
pub fn run(path: &str, samples: usize, perturb_inertia: Option<&str>) -> Result<ExitCode, Failure> {
    let (mut file, d) = derived(path)?;
    let model = &mut file.model;
    let mut options = mech::CheckOptions {
        samples,
        ..Default::default()
    };
    if let Some(spec) = perturb_inertia {
        let (body, expr) = spec.split_once('=').ok_or_else(|| {
            Failure::Input(format!("--perturb-inertia expects BODY=EXPR, got `{spec}`"))
        })?;
        let b = model
            .bodies
            .iter()
            .position(|x| x.name == body)
            .ok_or_else(|| Failure::Input(format!("no body named `{body}`")))?;
        let e = model
            .cx
            .parse(expr)
            .map_err(|e| Failure::Input(format!("--perturb-inertia: {e}")))?;
        options.inertia_override.push((b, e));
    }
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
    if let Some((ok, n)) = r.positive_definite {
        let verdict = if ok == n {
            "positive definite"
        } else {
            "NOT positive definite"
        };
        println!("  mass matrix {verdict} at {ok} of {n} sampled states");
    }
    if r.passed() {
        println!("all checks passed");
        Ok(ExitCode::SUCCESS)
    } else {
        println!("check FAILED");
        Ok(ExitCode::from(1))
    }
}
