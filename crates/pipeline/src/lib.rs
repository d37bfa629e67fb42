//! # pipeline — the one road from a model to a run
//!
//! read → derive (within a budget) → build the system (values bound and checked,
//! the right-hand side chosen once, with its reason) → run (options checked, a
//! sink for the rows). The command line, the Python package, sweeps, reports and
//! the benchmarks all go through it, so that the same model with the same
//! options gives the same right-hand side and the same numbers at every door.
//!
//! ```
//! let mut f = pipeline::read("spring.lag", "parameter k = 4\ncoordinate x = 1\nparticle p mass 1 at (x, 0)\nspring stiffness k on x").unwrap();
//! let request = pipeline::Request {
//!     values: pipeline::Values { set: vec![("k".into(), 9.0)], ..Default::default() },
//!     ..Default::default()
//! };
//! let mut built = pipeline::system(&mut f, &request).unwrap();
//! let options = pipeline::Integration { t_end: std::f64::consts::PI / 3.0, ..Default::default() }.options().unwrap();
//! let mut rows = sim::VecSink::default();
//! sim::simulate(&mut built.system, &options, &mut rows).unwrap();
//! // x = cos 3t: at t = π/3, x = −1
//! assert!((rows.column("x").unwrap().last().unwrap() + 1.0).abs() < 1e-7);
//! ```

mod analyses;
mod derive;
mod error;
mod options;
mod point;
mod system;
mod values;

pub use analyses::{equilibria, linearization, Linearized, PointRequest};
pub use derive::{derive, derive_as, load, read, Budget, Derivation};
pub use error::Error;
pub use options::{Integration, MANY_ROWS};
pub use point::{operating_point, place};
pub use system::{prefers_tree, system, use_backend, Backend, Built, Request};
pub use values::{constant, Values};
