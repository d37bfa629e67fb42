//! The compiled system: every program a run evaluates, over one slot layout, and
//! nothing that changes while it runs — so one compiled system is shared by all
//! the threads of a sweep (Pinocchio's `Model`; the per-thread numbers are a
//! [`crate::Workspace`], its `Data`).

use crate::bind::{Binder, Settings};
use crate::canonical::Canonical;
use crate::constraints::ConstraintSet;
use crate::contacts::CompiledContacts;
use crate::dynamics::dense::{Dense, MAX_UNROLLED_SOLVE};
use crate::dynamics::{
    Choice, Dynamics, Recursive, RhsChoice, RhsKind, SWEEP_COST_PLANAR, SWEEP_COST_SPATIAL,
};
use crate::error::SetupError;
use crate::friction::JointFriction;
use crate::outputs::Outputs;
use crate::program::Program;
use crate::prologue::Prologue;
use crate::slots::Slots;
use mech::{Derivation, Model};
use std::sync::atomic::{AtomicUsize, Ordering};
use sym::{Id, SymId};

static COMPILATIONS: AtomicUsize = AtomicUsize::new(0);

/// How many systems this process has compiled so far (a sweep compiles once,
/// whatever its number of runs and threads: tests count on it).
pub fn compilations() -> usize {
    COMPILATIONS.load(Ordering::Relaxed)
}

/// Names of what a run's columns and messages speak of.
#[derive(Clone, Debug)]
pub(crate) struct Names {
    /// Coordinates, in order.
    pub coordinates: Vec<String>,
    /// Factor from each coordinate's declared unit to SI (its rate's too).
    pub coordinate_to_si: Vec<f64>,
    /// Every parameter (for messages).
    pub parameters: Vec<String>,
    /// The free parameters, in slot order, with their factors to SI and their
    /// values when a run does not give them (SI).
    pub free: Vec<String>,
    pub free_to_si: Vec<f64>,
    pub free_defaults: Vec<f64>,
}

/// A model compiled for numbers: `Send + Sync`, evaluated through a
/// [`crate::Workspace`] per thread.
pub struct CompiledSystem {
    pub(crate) names: Names,
    pub(crate) slots: Slots,
    pub(crate) dynamics: Dynamics,
    pub(crate) choice: Choice,
    pub(crate) friction: Option<JointFriction>,
    pub(crate) constraints: Option<ConstraintSet>,
    pub(crate) contacts: Option<CompiledContacts>,
    pub(crate) outputs: Outputs,
    /// Hamilton's form, for the methods symplectic in (q, p).
    pub(crate) canonical: Option<Canonical>,
    pub(crate) prologue: Prologue,
    /// Leave the initial state off the constraints (sampling M, not simulating).
    pub(crate) unconstrained_start: bool,
}

impl CompiledSystem {
    /// Compiles `d` (derived from `model`) with the run-time settings; with
    /// `tree_only`, `d` is [`mech::derive_energies`] of a tree-structured model
    /// and q̈, T and the reactions come from the recursive sweeps.
    pub fn compile(
        model: &mut Model,
        d: &Derivation,
        settings: &Settings,
        tree_only: bool,
    ) -> Result<CompiledSystem, SetupError> {
        COMPILATIONS.fetch_add(1, Ordering::Relaxed);
        if tree_only && !model.contacts.is_empty() {
            return Err(SetupError::NotATree {
                reason: "the model has contacts".into(),
            });
        }
        let binder = Binder::new(model, d, settings)?;
        let slots = binder.layout;
        let (forcing, coupling) = split_multipliers(model, d);
        let power = nonconservative_power(model, d);
        let mut mf: Vec<Id> = d.mass_matrix.iter().flatten().copied().collect();
        mf.extend(forcing.iter().copied());
        // M and f first: their errors (a parameter without a value) are the ones to tell
        let dense = compile_dense(model, d, &binder, mf.clone(), power, tree_only)?;
        let outputs = Outputs::compile(model, d, &binder, power, tree_only, &mf)?;
        let canonical = Canonical::compile(model, d, &binder, power, tree_only)?;
        let friction = JointFriction::compile(model, d, &binder)?;
        let constraints = compile_constraints(model, d, &binder, &coupling, &slots)?;
        let contacts = CompiledContacts::compile(model, d, &binder)?;
        let (dynamics, choice) = choose(model, d, &binder, settings.rhs, tree_only, dense)?;
        let prologue = Prologue::compile(model, d, &binder, settings)?;
        let names = Names {
            coordinates: model
                .coordinates
                .iter()
                .map(|c| model.cx.symbol(c.symbol).name.clone())
                .collect(),
            coordinate_to_si: model.coordinates.iter().map(|c| c.to_si.to_f64()).collect(),
            parameters: model
                .parameters
                .iter()
                .map(|p| model.cx.symbol(p.symbol).name.clone())
                .collect(),
            free: binder
                .free
                .iter()
                .map(|&s| model.cx.symbol(s).name.clone())
                .collect(),
            free_to_si: binder
                .free
                .iter()
                .map(|&s| model.to_si(s).to_f64())
                .collect(),
            free_defaults: binder.free_defaults.clone(),
        };
        Ok(CompiledSystem {
            names,
            slots,
            dynamics,
            choice,
            friction,
            constraints,
            contacts,
            outputs,
            canonical,
            prologue,
            unconstrained_start: settings.unconstrained_start,
        })
    }

    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.slots.coordinates
    }

    /// The right-hand side that runs, and why it was chosen.
    pub fn choice(&self) -> &Choice {
        &self.choice
    }

    /// The program slots.
    pub fn slots(&self) -> &Slots {
        &self.slots
    }

    /// Coordinate names.
    pub fn coordinates(&self) -> &[String] {
        &self.names.coordinates
    }

    /// The parameters that each run sets (a sweep's), in slot order.
    pub fn free_parameters(&self) -> &[String] {
        &self.names.free
    }

    /// The names of the state entries a run may start from (`x`, …, `x_dot`, …).
    pub fn state_names(&self) -> &[String] {
        self.prologue.state_names()
    }

    /// What a run may assign: the free parameters, the coordinates and the rates.
    pub fn assignable(&self, name: &str) -> bool {
        self.names.free.iter().any(|f| f == name) || self.state_names().iter().any(|s| s == name)
    }
}

/// The power of the generalized forces, Σ Q_i q̇_i.
fn nonconservative_power(model: &mut Model, d: &Derivation) -> Id {
    let terms: Vec<Id> = d
        .generalized_forces
        .iter()
        .zip(&model.coordinates)
        .map(|(&q, c)| {
            let v = model.cx.sym(c.velocity);
            model.cx.mul2(q, v)
        })
        .collect();
    model.cx.add(&terms)
}

/// M and f; for small systems without friction or constraints, also with the
/// LDLᵀ solve unrolled (which pays off in machine code, not in the interpreter).
fn compile_dense(
    model: &mut Model,
    d: &Derivation,
    binder: &Binder,
    mf: Vec<Id>,
    power: Id,
    tree_only: bool,
) -> Result<Dense, SetupError> {
    let n = model.coordinates.len();
    // with constraints the power of their forces, −λ·(A q̇), is added at run time
    let power_in_main = d.frictions.is_empty();
    let unrolled = !tree_only
        && power_in_main
        && d.constraints.is_empty()
        && d.contacts.is_empty()
        && d.symmetric
        && n <= MAX_UNROLLED_SOLVE;
    let solved = if unrolled {
        let mass: Vec<Id> = d
            .mass_matrix
            .iter()
            .flatten()
            .map(|&e| binder.prepare(model, e))
            .collect();
        let forcing: Vec<Id> = d
            .forcing
            .iter()
            .map(|&e| binder.prepare(model, e))
            .collect();
        let power = binder.prepare(model, power);
        let cx = &model.cx;
        Program::compile_solved(cx, &mass, &forcing, &[power], &|s| binder.bind(cx, s)).ok()
    } else {
        None
    };
    let main = binder.compile(
        model,
        "the mass matrix and forcing",
        mf,
        if power_in_main { vec![power] } else { vec![] },
    )?;
    // without friction M is symmetric positive definite
    let symmetric = d.frictions.is_empty() && d.symmetric;
    Ok(Dense::new(main, solved, power_in_main, symmetric, n))
}

/// The constraints' A, c, velocity forms, residuals (and L when friction couples
/// to λ), as one program.
fn compile_constraints(
    model: &mut Model,
    d: &Derivation,
    binder: &Binder,
    coupling: &[Vec<Id>],
    slots: &Slots,
) -> Result<Option<ConstraintSet>, SetupError> {
    if d.constraints.is_empty() {
        return Ok(None);
    }
    let mut exprs: Vec<Id> = d
        .constraints
        .iter()
        .flat_map(|c| c.jacobian.clone())
        .collect();
    exprs.extend(d.constraints.iter().map(|c| c.acceleration_rest));
    exprs.extend(d.constraints.iter().map(|c| c.velocity));
    let holonomic: Vec<usize> = d
        .constraints
        .iter()
        .enumerate()
        .filter(|(_, c)| c.kind == mech::ConstraintKind::Holonomic)
        .map(|(i, _)| i)
        .collect();
    exprs.extend(holonomic.iter().map(|&i| d.constraints[i].expression));
    let zero = model.cx.zero();
    let working: Vec<usize> = d
        .constraints
        .iter()
        .enumerate()
        .filter(|(_, c)| c.velocity_rest != zero)
        .map(|(i, _)| i)
        .collect();
    let coupled = !coupling.is_empty();
    exprs.extend(coupling.iter().flatten().copied());
    let program = binder.compile(model, "the constraints", exprs, vec![])?;
    Ok(Some(ConstraintSet::new(
        d.constraints.iter().map(|c| c.name.clone()).collect(),
        d.constraints.iter().map(|c| c.origin).collect(),
        holonomic,
        working,
        program,
        slots,
        coupled,
    )))
}

/// Which right-hand side runs, and why: the recursive sweeps where the model is a
/// tree and they are asked for or cheaper, else the dense equations.
fn choose(
    model: &mut Model,
    d: &Derivation,
    binder: &Binder,
    rhs: RhsChoice,
    tree_only: bool,
    dense: Dense,
) -> Result<(Dynamics, Choice), SetupError> {
    let dense_kind = if d.constraints.is_empty() {
        RhsKind::Dense
    } else {
        RhsKind::Constrained
    };
    let choice = |kind: RhsKind, reason: String| Choice { kind, reason };
    let blocked = if !d.frictions.is_empty() {
        Some("the model has joint friction")
    } else if !d.constraints.is_empty() {
        Some("the model has constraints")
    } else if !d.contacts.is_empty() {
        Some("the model has contacts")
    } else {
        None
    };
    if rhs == RhsChoice::Dense || blocked.is_some() {
        if rhs == RhsChoice::Recursive {
            let reason = blocked.unwrap_or_default().to_string();
            return Err(SetupError::NotATree { reason });
        }
        let reason = match (rhs, blocked) {
            (RhsChoice::Dense, _) => "asked for (--rhs dense)".to_string(),
            (_, Some(b)) => format!("{b}: the sweeps need a tree of joints alone"),
            _ => String::new(),
        };
        return Ok((Dynamics::Dense(dense), choice(dense_kind, reason)));
    }
    let tree = match mech::tree_form(model) {
        Ok(tree) => tree,
        Err(e) if rhs == RhsChoice::Recursive || tree_only => {
            return Err(SetupError::NotATree { reason: e.0 })
        }
        Err(e) => {
            let reason = format!("no tree of joints ({})", e.0);
            return Ok((Dynamics::Dense(dense), choice(RhsKind::Dense, reason)));
        }
    };
    let exprs = crate::dynamics::recursive::outputs(&mut model.cx, &tree);
    let program = binder.compile(model, "the recursive right-hand side", exprs, vec![])?;
    let sweeps = Recursive::new(&tree, program, model.coordinates.len());
    let per_node = if model.is_planar() {
        SWEEP_COST_PLANAR
    } else {
        SWEEP_COST_SPATIAL
    };
    let n = model.coordinates.len();
    let recursive_cost = sweeps.program().operation_count() + per_node * sweeps.node_count();
    let dense_cost = dense.main.operation_count() + n * n * n / 3 + n * n;
    let reason = if rhs == RhsChoice::Recursive {
        "asked for (--rhs recursive)".to_string()
    } else if tree_only {
        format!(
            "a tree of {n} coordinates: the sweeps need no Lagrange derivation (from {} coordinates on)",
            crate::dynamics::TREE_PATH_MIN
        )
    } else if recursive_cost < dense_cost {
        format!("cheaper: about {recursive_cost} operations per evaluation against {dense_cost} for M, f and the solve")
    } else {
        let reason = format!("cheaper: about {dense_cost} operations per evaluation against {recursive_cost} for the sweeps");
        return Ok((Dynamics::Dense(dense), choice(RhsKind::Dense, reason)));
    };
    let dense = (!tree_only).then_some(dense);
    Ok((
        Dynamics::Recursive {
            sweeps: Box::new(sweeps),
            dense,
        },
        choice(RhsKind::Recursive, reason),
    ))
}

/// Splits the forcing into its part free of the multipliers, f₀ = f(λ = 0), and
/// the coefficients L (n × m) of f = f₀ − L λ; L is empty when f does not
/// depend on λ (no friction takes its normal force from a constraint force).
fn split_multipliers(model: &mut Model, d: &Derivation) -> (Vec<Id>, Vec<Vec<Id>>) {
    let lambdas: Vec<SymId> = d.constraints.iter().map(|c| c.multiplier).collect();
    let zero = model.cx.zero();
    let at_zero: Vec<(SymId, Id)> = lambdas.iter().map(|&l| (l, zero)).collect();
    let mut coupled = false;
    let mut coupling = Vec::with_capacity(d.forcing.len());
    let mut forcing = Vec::with_capacity(d.forcing.len());
    for &f in &d.forcing {
        let row: Vec<Id> = lambdas
            .iter()
            .map(|&l| {
                let df = model.cx.diff(f, l);
                let minus = model.cx.neg(df);
                model.cx.simplify(minus)
            })
            .collect();
        coupled |= row.iter().any(|&x| !model.cx.is_zero(x));
        coupling.push(row);
        let f0 = model.cx.substitute(f, &at_zero);
        forcing.push(model.cx.simplify(f0));
    }
    if !coupled {
        return (d.forcing.clone(), Vec::new());
    }
    (forcing, coupling)
}
