//! Checks a model before deriving: every coordinate moves some body, every body
//! has mass.

use crate::error::DeriveError;
use crate::model::Model;

/// Index of the first coordinate that no body's position or angle depends on.
pub fn unused_coordinate(model: &Model) -> Option<usize> {
    (0..model.coordinates.len()).find(|&i| {
        let q = model.coordinates[i].symbol;
        !model.bodies.iter().any(|b| {
            b.position
                .iter()
                .chain(std::iter::once(&b.angle))
                .any(|&e| model.cx.depends_on(e, q))
        })
    })
}

/// Index of the first body whose mass is identically zero.
pub fn massless_body(model: &mut Model) -> Option<usize> {
    (0..model.bodies.len()).find(|&b| {
        let m = model.bodies[b].mass;
        model.cx.is_zero(m)
    })
}

/// Runs every check.
pub fn validate(model: &mut Model) -> Result<(), DeriveError> {
    if model.coordinates.is_empty() {
        return Err(DeriveError::NoCoordinates);
    }
    if let Some(i) = unused_coordinate(model) {
        return Err(DeriveError::UnusedCoordinate {
            coordinate: model.cx.symbol(model.coordinates[i].symbol).name.clone(),
        });
    }
    if let Some(b) = massless_body(model) {
        return Err(DeriveError::MasslessBody {
            body: model.bodies[b].name.clone(),
        });
    }
    Ok(())
}
