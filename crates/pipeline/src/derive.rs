//! Reading a model and deriving its equations within a budget of symbolic work;
//! an error that concerns one statement is given at that statement.

use crate::error::Error;
use std::time::Duration;

/// Limits of the symbolic work (`--max-nodes`, `--max-seconds`), and the flag
/// that stops it when the user asks (Ctrl-C).
#[derive(Clone, Debug)]
pub struct Budget {
    /// Most expression nodes the derivation may build (about 100 bytes each).
    pub max_nodes: usize,
    /// Longest the derivation may take, in seconds.
    pub max_seconds: f64,
    /// Set from another thread to stop the derivation ([`Error::Interrupted`]).
    pub interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            max_nodes: sym::Budget::default().max_nodes,
            max_seconds: 300.0,
            interrupt: None,
        }
    }
}

impl Budget {
    fn to_sym(&self) -> Result<sym::Budget, Error> {
        if !(self.max_seconds.is_finite() && self.max_seconds > 0.0) {
            return Err(Error::invalid(
                "--max-seconds",
                format!(
                    "must be a positive number of seconds, got {}",
                    self.max_seconds
                ),
            ));
        }
        Ok(sym::Budget {
            max_nodes: self.max_nodes,
            max_time: Some(Duration::from_secs_f64(self.max_seconds)),
        })
    }
}

/// Reads a model file (`.lag` may be left out of `path`).
///
/// ```
/// let f = pipeline::load("../../examples/cart_pendulum").unwrap();
/// assert_eq!(f.model.coordinates.len(), 2);
/// assert!(matches!(pipeline::load("no/such/model.lag"), Err(pipeline::Error::Io { .. })));
/// ```
pub fn load(path: &str) -> Result<model::ModelFile, Error> {
    Ok(model::load(path)?)
}

/// Reads a model from its text; `file` names it in diagnostics.
pub fn read(file: &str, text: &str) -> Result<model::ModelFile, Error> {
    Ok(model::read_model(file, text)?)
}

/// Which derivation to make.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Derivation {
    /// Lagrange's equations, every step.
    Full,
    /// V and the work of the nonconservative loads only: what the recursive
    /// right-hand side of a tree needs.
    Energies,
}

/// Derives the equations of `file` within `budget`.
///
/// ```
/// let mut f = pipeline::read("spring.lag", "coordinate x = 1\nparticle p mass 2 at (x, 0)\nspring stiffness 8 on x").unwrap();
/// let d = pipeline::derive(&mut f, &Default::default()).unwrap();
/// assert_eq!(f.model.cx.to_plain(d.forcing[0]), "-8*x");
/// ```
pub fn derive(file: &mut model::ModelFile, budget: &Budget) -> Result<mech::Derivation, Error> {
    derive_as(file, budget, Derivation::Full)
}

/// Like [`derive`], making the derivation `which` asks for.
pub fn derive_as(
    file: &mut model::ModelFile,
    budget: &Budget,
    which: Derivation,
) -> Result<mech::Derivation, Error> {
    file.model.cx.set_budget(budget.to_sym()?);
    file.model.cx.set_interrupt(budget.interrupt.clone());
    let how = match which {
        Derivation::Full => mech::derive,
        Derivation::Energies => mech::derive_energies,
    };
    let d = how(&mut file.model).map_err(|e| {
        if file.model.cx.stop_reason() == Some(sym::StopReason::Interrupted) {
            return Error::Interrupted;
        }
        match file.locate(&e) {
            Some(diagnostic) => Error::Model(Box::new(diagnostic)),
            None => Error::Derive {
                file: file.file.clone(),
                error: e,
            },
        }
    });
    // what follows (reports, compilation) is bounded by the derivation's size
    file.model.cx.set_budget(sym::Budget {
        max_nodes: usize::MAX,
        max_time: None,
    });
    file.model.cx.set_interrupt(None);
    d
}
