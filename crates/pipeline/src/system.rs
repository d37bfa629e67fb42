//! From a read model to a system ready to run, the same way for every client:
//! the right-hand side chosen once (a long tree goes straight to the recursive
//! sweeps without deriving Lagrange's equations, whose dense form grows as N³),
//! the values bound and checked, the initial state made consistent.

use crate::derive::{derive, derive_as, Budget, Derivation};
use crate::error::Error;
use crate::values::Values;
use sim::{RhsChoice, System, TREE_PATH_MIN};

/// What to build.
#[derive(Clone, Debug, Default)]
pub struct Request {
    /// The run's values.
    pub values: Values,
    /// How q̈ is to be computed.
    pub rhs: RhsChoice,
    /// Parameters kept free (each run of a sweep sets them).
    pub free: Vec<String>,
    /// Limits of the symbolic work.
    pub budget: Budget,
}

/// A system ready to run, with the derivation it came from when Lagrange's
/// equations were derived (a long tree is run without them).
pub struct Built {
    /// The system.
    pub system: System,
    /// Lagrange's equations, when they were derived.
    pub derivation: Option<mech::Derivation>,
}

/// Should the system be built from the energies alone, for the recursive
/// right-hand side? Whenever it is asked for; with `auto`, for a model of at
/// least [`TREE_PATH_MIN`] coordinates (where the derivation is what costs) with
/// no friction, constraints or loops — whether it is a tree, compiling finds out.
pub fn prefers_tree(model: &mech::Model, rhs: RhsChoice) -> bool {
    match rhs {
        RhsChoice::Dense => false,
        RhsChoice::Recursive => true,
        RhsChoice::Auto => {
            model.coordinates.len() >= TREE_PATH_MIN
                && model.frictions.is_empty()
                && model.constraints.is_empty()
                && model.rolling.is_empty()
                && model.joints.iter().all(|j| j.closure.is_none())
        }
    }
}

/// Builds the system of `file` as `request` says.
///
/// ```
/// let mut f = pipeline::read("chain.lag", &model::generate::chain(30)).unwrap();
/// let built = pipeline::system(&mut f, &Default::default()).unwrap();
/// // a long chain: straight to the sweeps, Lagrange's equations never derived
/// assert_eq!(built.system.rhs_kind(), sim::RhsKind::Recursive);
/// assert!(built.derivation.is_none());
/// let mut f = pipeline::read("chain.lag", &model::generate::chain(2)).unwrap();
/// let built = pipeline::system(&mut f, &Default::default()).unwrap();
/// assert_eq!(built.system.rhs_kind(), sim::RhsKind::Dense);
/// ```
pub fn system(file: &mut model::ModelFile, request: &Request) -> Result<Built, Error> {
    let mut settings = request.values.settings(file)?;
    settings.rhs = request.rhs;
    settings.free = request.free.clone();
    if prefers_tree(&file.model, request.rhs) {
        let d = derive_as(file, &request.budget, Derivation::Energies)?;
        match System::compile_tree(&mut file.model, &d, &settings) {
            // not a tree after all: the dense side, from the full derivation
            Err(sim::SetupError::NotATree { .. }) if request.rhs == RhsChoice::Auto => {}
            other => {
                let system = other.map_err(|e| Error::setup(file, e))?;
                return Ok(Built {
                    system,
                    derivation: None,
                });
            }
        }
    }
    let d = derive(file, &request.budget)?;
    let system =
        System::compile(&mut file.model, &d, &settings).map_err(|e| Error::setup(file, e))?;
    Ok(Built {
        system,
        derivation: Some(d),
    })
}

/// Machine code for the hot program of a built system.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// The register-program interpreter (no build).
    Interpreter,
    /// Cranelift, in-process.
    Jit,
    /// The system C compiler, falling back to the JIT without one.
    Native,
}

/// Puts `system` on `backend`; returns what happened, for the user (`compiled
/// with cc in 0.21 s`, or why it fell back). `interrupt`, once set, stops a C
/// compile (and nothing is left of it).
pub fn use_backend(
    system: &mut System,
    backend: Backend,
    interrupt: Option<&std::sync::atomic::AtomicBool>,
) -> String {
    match backend {
        Backend::Interpreter => "interpreted".into(),
        Backend::Jit => match system.use_jit() {
            Ok(took) => format!(
                "compiled the {} right-hand side with the JIT in {:.3} s",
                system.rhs_kind(),
                took.as_secs_f64()
            ),
            Err(e) => format!("note: {e}; using the interpreter"),
        },
        Backend::Native => match system.use_native(&codegen::native_source, interrupt) {
            Ok((cc, took)) => format!("compiled with `{cc}` in {:.2} s", took.as_secs_f64()),
            Err(e) => match system.use_jit() {
                Ok(took) => format!(
                    "note: {e}; compiled with the JIT instead in {:.3} s",
                    took.as_secs_f64()
                ),
                Err(j) => format!("note: {e}; the JIT failed too ({j}); using the interpreter"),
            },
        },
    }
}
