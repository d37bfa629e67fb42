//! # mech — planar mechanical models and their equations of motion
//!
//! A [`Model`] lists bodies, points, joints, potentials and loads as symbolic
//! expressions of the generalized coordinates. [`derive`] applies Lagrange's
//! equations step by step; [`check`] derives the same equations again by
//! Newton–Euler (Kane's partial velocities) and compares them symbolically.
//!
//! ```
//! let mut model = mech::Model::new("spring-mass");
//! let x = model.coordinate("x");
//! let m = model.cx.parse("m").unwrap();
//! let zero = model.cx.zero();
//! model.add_particle("mass", m, [x, zero]);
//! let k = model.cx.parse("k").unwrap();
//! let l0 = model.cx.zero();
//! model.springs.push(mech::Spring { stiffness: k, free_length: l0, kind: mech::SpringKind::On(x), origin: None });
//! let d = mech::derive(&mut model).unwrap();
//! assert_eq!(model.cx.to_plain(d.forcing[0]), "-k*x");
//! let report = mech::check(&mut model, &d, &Default::default());
//! assert!(report.passed());
//! ```

mod check;
mod derive;
mod error;
mod friction;
mod kinematics;
pub mod linsolve;
mod loads;
mod model;
mod newton_euler;
mod reactions;
mod validate;

pub use check::{check, CheckOptions, CheckReport, EquationCheck};
pub use derive::{derive, eliminate_accelerations, Derivation, LagrangeTerms, Reaction};
pub use error::DeriveError;
pub use friction::{FrictionMode, Holding};
pub use kinematics::BodyKinematics;
pub use model::{
    Attachment, Body, Coordinate, Damper, DamperKind, Definition, Force, Friction, Gravity, Input,
    Joint, JointKind, Model, Moment, NormalForce, Origin, Parameter, Point, Potential, Spring,
    SpringKind, Vec2,
};
pub use newton_euler::newton_euler_equations;
pub use validate::{
    coincident_points, friction_without_rotation, joint_problem, massless_body, unused_coordinate,
    CoincidentPoints, JointProblem,
};
