//! The analyses about an operating point — linearization with its modes, and
//! the search for equilibria — from the values a user gives, the same way for
//! the command line and Python: the point placed and checked by
//! [`crate::operating_point`], search ranges by coordinate name in their
//! declared units, and the derivation's fitness for linear analysis checked
//! first.

use crate::error::Error;
use crate::point::{operating_point, place};

/// Where an analysis is taken: parameter overrides, inputs held at constants,
/// and the time for time-dependent terms.
#[derive(Clone, Debug, Default)]
pub struct PointRequest {
    /// Parameter overrides, in the parameters' declared units.
    pub set: Vec<(String, f64)>,
    /// Inputs held at constant expressions.
    pub inputs: Vec<(String, String)>,
    /// The time at which time-dependent terms are taken.
    pub time: f64,
}

/// A linearization and its modes.
pub struct Linearized {
    /// The linearized equations and state space.
    pub linearization: analysis::Linearization,
    /// Its modes and stability.
    pub modes: analysis::Modes,
}

/// Linearizes `d` about `about` (coordinates and rates by name, in their
/// declared units), or, when `about` is `None`, about the equilibrium nearest
/// the initial configuration; `outputs` are y = h(q, q̇, u) by name.
///
/// ```
/// let mut f = pipeline::read("p.lag", "parameter g = 9.81\ncoordinate th = 0.1\nparticle p mass 1 at (sin(th), -cos(th))\ngravity g").unwrap();
/// let d = pipeline::derive(&mut f, &Default::default()).unwrap();
/// let lin = pipeline::linearization(&mut f, &d, &Default::default(), None, &[]).unwrap();
/// // about the bottom: ω² = g/L
/// let w = lin.modes.undamped[0].hertz() * 2.0 * std::f64::consts::PI;
/// assert!((w * w - 9.81).abs() < 1e-9);
/// ```
pub fn linearization(
    file: &mut model::ModelFile,
    d: &mech::Derivation,
    at: &PointRequest,
    about: Option<&[(String, String)]>,
    outputs: &[(String, String)],
) -> Result<Linearized, Error> {
    let fail = |file: &model::ModelFile, error| Error::Analysis {
        file: file.file.clone(),
        error,
    };
    analysis::linearizable(d).map_err(|e| fail(file, e))?;
    let (values, mut point) = operating_point(file, &at.set, &at.inputs, at.time)?;
    match about {
        Some(about) => place(file, &mut point, about)?,
        None => {
            let options = analysis::Options {
                ranges: Vec::new(),
                starts: 0,
            };
            let found = analysis::equilibria(&mut file.model, d, &point, &values, &options)
                .map_err(|e| fail(file, e))?;
            let nearest = found.first().ok_or_else(|| {
                Error::invalid(
                    "about",
                    "no equilibrium near the initial configuration; give the operating point",
                )
            })?;
            point.q = nearest.exact.clone();
        }
    }
    let mut outs = Vec::new();
    for (name, text) in outputs {
        let e = file
            .motion_expression(&format!("output {name}"), text)
            .map_err(|m| Error::invalid(format!("output {name}"), m))?;
        outs.push((name.clone(), e));
    }
    let linearization = analysis::linearize(&mut file.model, d, &point, &outs, &values)
        .map_err(|e| fail(file, e))?;
    let modes = analysis::modes(&linearization);
    Ok(Linearized {
        linearization,
        modes,
    })
}

/// The equilibria of `d` with the inputs and parameters of `at`, searched from
/// up to `starts` points over the default ranges, or over `ranges` (a
/// coordinate's name, low and high in its declared unit) where given.
///
/// ```
/// let mut f = pipeline::read("p.lag", "parameter g = 9.81\ncoordinate th = 0.1 unit rad\nparticle p mass 1 at (sin(th), -cos(th))\ngravity g").unwrap();
/// let d = pipeline::derive(&mut f, &Default::default()).unwrap();
/// let found = pipeline::equilibria(&mut f, &d, &Default::default(), &[], 64).unwrap();
/// assert_eq!(found.len(), 2); // hanging and inverted
/// let e = pipeline::equilibria(&mut f, &d, &Default::default(), &[("th".into(), 1.0, -1.0)], 64).unwrap_err();
/// assert!(e.to_string().contains("LOW must be below HIGH"), "{e}");
/// ```
pub fn equilibria(
    file: &mut model::ModelFile,
    d: &mech::Derivation,
    at: &PointRequest,
    ranges: &[(String, f64, f64)],
    starts: usize,
) -> Result<Vec<analysis::Equilibrium>, Error> {
    analysis::linearizable(d).map_err(|error| Error::Analysis {
        file: file.file.clone(),
        error,
    })?;
    let (values, point) = operating_point(file, &at.set, &at.inputs, at.time)?;
    let mut by_index = Vec::new();
    for (name, lo, hi) in ranges {
        let option = format!("range {name}");
        let named = |s: sym::SymId| file.model.cx.symbol(s).name == *name;
        let i = match file.model.coordinates.iter().position(|c| named(c.symbol)) {
            Some(i) => i,
            None if file.model.coordinates.iter().any(|c| named(c.velocity)) => {
                return Err(Error::invalid(
                    option,
                    format!("`{name}` is a rate; equilibria are at rest"),
                ))
            }
            None => {
                return Err(Error::invalid(
                    option,
                    format!("`{name}` is not a coordinate"),
                ))
            }
        };
        if !lo.is_finite() || !hi.is_finite() {
            return Err(Error::invalid(
                option,
                "LOW and HIGH must be finite numbers",
            ));
        }
        if lo >= hi {
            return Err(Error::invalid(option, "LOW must be below HIGH"));
        }
        // in the coordinate's declared unit
        let q = file.model.coordinates[i].symbol;
        by_index.push((i, file.model.in_si(q, *lo), file.model.in_si(q, *hi)));
    }
    let options = analysis::Options {
        ranges: by_index,
        starts,
    };
    analysis::equilibria(&mut file.model, d, &point, &values, &options).map_err(|error| {
        Error::Analysis {
            file: file.file.clone(),
            error,
        }
    })
}
