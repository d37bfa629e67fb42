//! # sim — compiled equations of motion, integrated
//!
//! [`CompiledSystem::compile`] turns a [`mech::Derivation`] into flat register
//! [`Program`]s for M and f (or the O(N) recursive sweeps), the constraints, the
//! friction joints and the outputs (energies, power of nonconservative forces,
//! reactions, positions): immutable, `Send + Sync`, shared by every thread of a
//! sweep. A [`Workspace`] holds one thread's numbers; a [`System`] is the two
//! together, what [`simulate`] integrates — with an adaptive method, locating
//! the events of the hybrid parts (stick–slip of joint friction; impacts,
//! resting contact and lift-off of unilateral contacts) — streaming samples to
//! a [`Sink`].
//!
//! ```
//! let text = "parameter k = 4\ncoordinate x = 1\nparticle p mass 1 at (x, 0)\nspring stiffness k on x\n";
//! let mut f = model::read_model("spring.lag", text).unwrap();
//! let d = mech::derive(&mut f.model).unwrap();
//! let mut sys = sim::System::compile(&mut f.model, &d, &Default::default()).unwrap();
//! let opts = sim::Options { t_end: std::f64::consts::PI / 2.0, ..Default::default() };
//! let mut rows = sim::VecSink::default();
//! sim::simulate(&mut sys, &opts, &mut rows).unwrap();
//! // x = cos 2t: at t = π/2, x = −1
//! let x = rows.column("x").unwrap();
//! assert!((x.last().unwrap() + 1.0).abs() < 1e-7);
//! ```

mod backend;
mod bind;
mod canonical;
mod compiled;
mod complementarity;
mod constraints;
mod contact_modes;
mod contacts;
mod definiteness;
mod dynamics;
mod error;
mod events;
mod friction;
mod hybrid;
mod integrate;
mod linalg;
mod outputs;
mod program;
mod prologue;
mod simulate;
mod slots;
mod system;
mod workspace;

#[cfg(feature = "native")]
pub use backend::c::NativeProgram;
pub use backend::compiler::{run_compiler, CompilerRunError};
#[cfg(feature = "jit")]
pub use backend::jit::JitProgram;
pub use bind::Settings;
pub use compiled::{compilations, CompiledSystem};
pub use contacts::ContactMode;
pub use definiteness::{definiteness, Definiteness, Rng};
pub use dynamics::dense::MAX_UNROLLED_SOLVE;
pub use dynamics::recursive::SweepScratch;
pub use dynamics::{Choice, NotPositiveDefinite, Recursive, RhsChoice, RhsKind, TREE_PATH_MIN};
pub use error::{SetupError, SimError};
pub use events::{Event, EventKind, Hybrid};
pub use friction::Mode;
pub use integrate::{CanonicalRhs, Method, OdeRhs, Stats, Stepper, StopReason};
pub use linalg::{cholesky_solve, lu_solve, Singular};
pub use program::{Binding, CompileError, Function, Instruction, Operand, Program};
pub use simulate::{simulate, Failure, Options, Sink, Summary, VecSink};
pub use slots::Slots;
pub use system::System;
pub use workspace::Workspace;
