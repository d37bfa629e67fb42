//! # sim — compiled equations of motion, integrated
//!
//! [`System::compile`] turns a [`mech::Derivation`] into flat register
//! [`Program`]s for M, f and the outputs (energies, power of nonconservative
//! forces, reactions, friction normals); [`simulate`] integrates them with an
//! adaptive method, locating stick–slip events of joint friction, and streams
//! samples to a [`Sink`].

mod constraints;
mod definiteness;
mod error;
mod integrate;
mod jit;
mod linalg;
mod native;
mod program;
mod recursive;
mod simulate;
mod system;

pub use definiteness::{definiteness, Definiteness, Rng};
pub use error::{SetupError, SimError};
pub use integrate::{Method, OdeRhs, Stats, Stepper};
pub use jit::JitProgram;
pub use linalg::{cholesky_solve, lu_solve, Singular};
pub use native::NativeProgram;
pub use program::{Binding, CompileError, Function, Instruction, Operand, Program};
pub use recursive::{NotPositiveDefinite, Recursive};
pub use simulate::{simulate, Event, EventKind, Failure, Options, Sink, Summary, VecSink};
pub use system::{FrictionJoint, Mode, RhsChoice, Settings, System, TREE_PATH_MIN};
