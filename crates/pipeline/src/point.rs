//! The operating point of an analysis (linearization, equilibria) from the
//! values a user gives — parameters (`--set`, `set=`), inputs held constant
//! (`--input`, `inputs=`), coordinates and rates (`--about`, `about=`) — each
//! checked as a simulation's are: known names, finite values in their declared
//! units, the model's value rules.

use crate::error::Error;
use std::collections::HashMap;
use sym::SymId;

/// The parameter values (SI) and the point at rest at q = 0 with the inputs
/// held at `inputs` (constant expressions) and time `t`.
///
/// ```
/// let mut f = pipeline::read("p.lag", "parameter m = 1\ncoordinate th\nparticle p mass m at (sin(th), -cos(th))\ngravity 9.81").unwrap();
/// let (values, point) = pipeline::operating_point(&mut f, &[("m".into(), 2.0)], &[], 0.0).unwrap();
/// assert_eq!(values[&f.model.cx.lookup("m").unwrap()], 2.0);
/// assert_eq!(point.q.len(), 1);
/// let e = pipeline::operating_point(&mut f, &[("m".into(), -1.0)], &[], 0.0).unwrap_err();
/// assert!(e.to_string().contains("the mass of `p` would be -1"), "{e}");
/// ```
pub fn operating_point(
    file: &mut model::ModelFile,
    set: &[(String, f64)],
    inputs: &[(String, String)],
    t: f64,
) -> Result<(HashMap<SymId, f64>, analysis::Point), Error> {
    let mut overrides = Vec::new();
    for (k, v) in set {
        let p = file
            .model
            .parameters
            .iter()
            .find(|p| file.model.cx.symbol(p.symbol).name == *k)
            .ok_or_else(|| {
                Error::invalid("set", format!("`{k}` is not a parameter of the model"))
            })?;
        if !v.is_finite() {
            return Err(Error::invalid(
                "set",
                format!("`{k}` = {v}: a parameter's value must be a finite number"),
            ));
        }
        // in the parameter's declared unit
        overrides.push((p.symbol, file.model.in_si(p.symbol, *v)));
    }
    let values = file.model.parameter_values(&overrides);
    if let Some(broken) = file.model.broken_rule(&values) {
        return Err(Error::Model(Box::new(
            file.rule_error(&broken, "given in set"),
        )));
    }
    let n = file.model.coordinates.len();
    let zero = file.model.cx.zero();
    let mut point = analysis::Point::at_rest(&mut file.model, vec![zero; n]);
    for (k, v) in inputs {
        let e = file
            .input_definition(k, v)
            .map_err(|m| Error::invalid(format!("input {k}"), m))?;
        let i = file
            .model
            .inputs
            .iter()
            .position(|i| file.model.cx.symbol(i.symbol).name == *k)
            .ok_or_else(|| Error::invalid("input", format!("`{k}` is not an input")))?;
        point.u[i] = e;
    }
    let t = sym::Rational::from_f64(t).unwrap_or(sym::Rational::ZERO);
    point.t = file.model.cx.num(t);
    Ok((values, point))
}

/// Places `point` at the coordinates and rates of `about` (`theta = pi`, in
/// their declared units).
pub fn place(
    file: &mut model::ModelFile,
    point: &mut analysis::Point,
    about: &[(String, String)],
) -> Result<(), Error> {
    for (k, v) in about {
        let (i, rate, e) = file
            .state_value(k, v)
            .map_err(|m| Error::invalid("about", m))?;
        if rate {
            point.qd[i] = e;
        } else {
            point.q[i] = e;
        }
    }
    Ok(())
}
