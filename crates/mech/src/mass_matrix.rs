//! The mass-matrix form M q̈ = f of the equations, by exact linear extraction of
//! the accelerations.

use crate::error::DeriveError;
use crate::model::Model;
use sym::Id;

/// Splits equations Eᵢ = 0 into M q̈ = f (f simplified).
pub fn mass_matrix_form(
    model: &mut Model,
    equations: &[Id],
) -> Result<(Vec<Vec<Id>>, Vec<Id>), DeriveError> {
    let acc = model.accelerations();
    let mut mass = Vec::with_capacity(equations.len());
    let mut forcing = Vec::with_capacity(equations.len());
    for (i, &e) in equations.iter().enumerate() {
        let lf = model.cx.linear_coefficients(e, &acc).map_err(|err| {
            DeriveError::NotLinearInAccelerations {
                coordinate: model.cx.symbol(model.coordinates[i].symbol).name.clone(),
                detail: err.to_string(),
            }
        })?;
        mass.push(lf.coefficients);
        let f = model.cx.neg(lf.rest);
        forcing.push(model.cx.simplify(f));
    }
    Ok((mass, forcing))
}
