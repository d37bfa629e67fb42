//! # analysis — after the equations: equilibria, linearization, modes
//!
//! [`linearize`] gives M₀ δq̈ + C₀ δq̇ + K₀ δq = B₀ δu about an operating point
//! (symbolic in the parameters where the point is an exact equilibrium) and the
//! state-space A, B, C, D; [`modes`] the natural frequencies, mode shapes,
//! eigenvalues with damping ratios and the stability they imply; [`equilibria`]
//! every rest configuration found from many starting points, each classified;
//! [`linearization_document`] and [`equilibria_document`] show them in every
//! format (`report`).
//!
//! ```
//! let text = "parameter m = 1 unit kg\nparameter l = 1 unit m\nparameter g = 9.81 unit m/s^2\n\
//!             coordinate th = 0.1 unit rad\nparticle bob mass m at (l*sin(th), -l*cos(th))\ngravity g\n";
//! let mut f = model::read_model("p.lag", text).unwrap();
//! let d = mech::derive(&mut f.model).unwrap();
//! let values = f.model.parameter_values(&[]);
//! let zero = f.model.cx.zero();
//! let point = analysis::Point::at_rest(&mut f.model, vec![zero]);
//! let lin = analysis::linearize(&mut f.model, &d, &point, &[], &values).unwrap();
//! let modes = analysis::modes(&lin);
//! assert!((modes.undamped[0].omega - 9.81f64.sqrt()).abs() < 1e-12);
//! ```

mod constrained;
mod document;
mod equilibria;
mod error;
mod linear;
mod linearize;
mod modes;

pub use document::{equilibria as equilibria_document, linearization as linearization_document};
pub use equilibria::{equilibria, Equilibrium, Options};
pub use error::AnalysisError;
pub use linear::{Linearization, Matrices, Point};
pub use linearize::{linearizable, linearize};
pub use modes::{modes, Eigenvalue, Mode, Modes, Stability};
