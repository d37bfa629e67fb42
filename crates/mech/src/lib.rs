//! # mech — mechanical models and their equations of motion
//!
//! A [`Model`] lists bodies, points, joints and [`Element`]s (gravity, springs,
//! dampers, forces, moments, potentials) as symbolic expressions of the
//! generalized coordinates, in three dimensions (a planar model is the case
//! z = 0, rotation about z). [`derive`] applies Lagrange's equations step by step;
//! [`check`] derives the same equations again by Newton–Euler (Kane's partial
//! velocities) and compares them symbolically.
//!
//! ```
//! let mut model = mech::Model::new("spring-mass");
//! let x = model.coordinate("x");
//! let m = model.cx.parse("m").unwrap();
//! let zero = model.cx.zero();
//! model.add_particle("mass", m, [x, zero]);
//! let k = model.cx.parse("k").unwrap();
//! model.elements.push(Box::new(mech::elements::Spring {
//!     stiffness: k,
//!     free_length: zero,
//!     target: mech::elements::SpringTarget::Measure(x),
//!     origin: None,
//! }));
//! let d = mech::derive(&mut model).unwrap();
//! assert_eq!(model.cx.to_plain(d.forcing[0]), "-k*x");
//! let report = mech::check(&mut model, &d, &Default::default());
//! assert!(report.passed());
//! ```
//!
//! Layers, each file using only the layers below it (`.ci/import_layers.py`
//! fails CI on an import circle):
//!
//! 1. `geometry` (vectors, rotations), `linsolve`;
//! 2. `parts` (what a model is made of, as data), `rules` (the bounds values keep);
//! 3. `motion` (the bodies' kinematics as data, and the [`Scene`] elements read);
//! 4. `joints` (one file per kind: axis, relative rate, the law placing the child);
//! 5. `element` (the one load interface) and `elements` (one file per kind);
//! 6. `model` (the lists and builders);
//! 7. `error`, `derivation` (what a derivation produces: data only);
//! 8. the algorithms: `kinematics`, `validate`, `constraints`, `lagrange`,
//!    `reactions`, `mass_matrix`, `friction`, `contacts` (unilateral contacts and
//!    the impact law), `newton_euler` (with its options, and its impulsive form),
//!    `dimensions`;
//! 9. `tree` (the tree the joints make, for the recursive right-hand side);
//! 10. the pipelines: `derive`, `check`, `verify`;
//! 11. Hamilton's side on a derivation: `hamilton` (momenta, H, Hamilton's
//!     equations), `conserved` (cyclic momenta, the Jacobi integral), `routh`
//!     (the Routhian, the reduced equations, the effective potential).

mod check;
mod conserved;
pub mod constraints;
pub mod contacts;
mod derivation;
mod derive;
pub mod dimensions;
mod element;
pub mod elements;
mod error;
mod friction;
pub mod geometry;
mod hamilton;
pub mod joints;
mod kinematics;
mod lagrange;
pub mod linsolve;
mod mass_matrix;
mod model;
mod motion;
mod newton_euler;
mod parts;
mod reactions;
mod routh;
mod rules;
mod tree;
mod validate;
pub mod verify;

pub use check::{check, rate_jumps, CheckOptions, CheckReport, EquationCheck, Perturbation};
pub use conserved::{
    conserved, Conserved, ConservedQuantity, Energy, Jacobi, NotConserved, NotCyclic, Reason,
};
pub use constraints::{
    Constraint, ConstraintForce, ConstraintForm, ConstraintKind, MinimalForm, Rolling,
};
pub use derivation::{
    ContactForm, Derivation, FrictionMode, Holding, ImpactLaw, LagrangeTerms, Reaction,
    RollingNormal, TangentForm,
};
pub use derive::{derive, derive_energies, eliminate_accelerations};
pub use element::{Anchor, Element, Load};
pub use error::DeriveError;
pub use geometry::{Mat3, Rotation, Vec3};
pub use hamilton::{
    hamiltonian, hamiltonian_form_blocked, momentum_form, momentum_symbol, Hamiltonian, Inverted,
    MAX_INVERTED_SIZE,
};
pub use kinematics::{body_kinematics, BodyKinematics};
pub use model::Model;
pub use motion::Scene;
pub use newton_euler::{impulsive_equations, newton_euler_equations};
pub use parts::{
    Attachment, Body, Closure, Contact, ContactPoint, Coordinate, Definition, Friction, Inertia,
    Input, Joint, JointKind, JointMotion, NormalForce, Origin, Parameter, Placement, Point,
};
pub use routh::{routhian, Routhian};
pub use rules::{Bound, BrokenRule, ValueRule};
pub use tree::{
    tree_form, tree_form_probed, tree_reading, LocalTurn, LocalVector, NodeForce, NodeMoment,
    NotATree, TreeForm, TreeNode, TreeReading,
};
pub use validate::{
    friction_without_motion, joint_problem, massless_body, point_drift, unused_coordinate,
    JointProblem,
};
