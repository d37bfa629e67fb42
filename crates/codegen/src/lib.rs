//! # codegen — the equations of motion as code for other tools
//!
//! [`generate`] writes a self-contained module (no dependency on lagrange) in C,
//! Rust, Python (NumPy), Julia or MATLAB that evaluates M(q, t), f(q, q̇, t),
//! the explicit right-hand side ẏ = (q̇, M⁻¹f), its Jacobians with respect to
//! the state and the inputs, the joint reactions and the energies, with every
//! common subexpression computed once and the parameters as arguments; and a
//! small usage example per language.
//!
//! ```
//! let text = "parameter m = 1 unit kg\nparameter k = 4 unit N/m\ncoordinate x = 1 unit m\n\
//!             particle p mass m at (x, 0)\nspring stiffness k on x\n";
//! let mut f = model::read_model("spring.lag", text).unwrap();
//! let d = mech::derive(&mut f.model).unwrap();
//! let files = codegen::generate(&mut f.model, &d, codegen::Language::Python).unwrap();
//! assert_eq!(files[0].name, "spring.py");
//! assert!(files[0].text.contains("def rhs(t, y, u, p):"));
//! ```

mod fmu;
mod lang;
mod names;
mod outputs;
mod rules;
mod write;

use mech::{Derivation, Model};
use sim::{Binding, Program};
use sym::{Id, SymId};

pub use fmu::{build_fmu, fmu_files};
pub use lang::c::native_source;
pub use lang::Language;
pub use names::{module_name, ModuleName};
pub use outputs::{check_distinct, check_fmu_path, OutputError};
pub use rules::{parameter_rules, ParameterRule};
pub use write::{
    check_files, is_temporary, ownership, replace_file, write_files, Ownership, WriteError,
};

/// One generated file.
#[derive(Clone, Debug)]
pub struct File {
    /// Its name (no directory).
    pub name: String,
    /// Its text.
    pub text: String,
}

/// Why code could not be generated.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CodegenError {
    /// Joint friction needs the hybrid stick–slip logic of the simulator.
    #[error("the model has Coulomb friction in a joint: its sliding and sticking modes need the simulator's event handling, which generated code does not carry")]
    Friction,
    /// Constraints need the augmented solve and projection.
    #[error("the model has constraints: generated code is for models in independent coordinates")]
    Constraints,
    /// An expression could not be compiled.
    #[error("{0}")]
    Compile(String),
    /// The FMU's binary could not be built or packed.
    #[error("{0}")]
    Build(String),
    /// The build was interrupted (its compiler killed).
    #[error("interrupted")]
    Interrupted,
}

/// A named scalar the generated functions take.
#[derive(Clone, Debug)]
pub struct Argument {
    /// Its name in the model.
    pub name: String,
    /// Its value in the model (the default in the usage example).
    pub value: f64,
    /// Its dimension, when the model gives its unit.
    pub dimension: Option<sym::Dimension>,
}

/// Everything a generated module evaluates, as compiled programs over one slot
/// layout: `[t | q (n) | q̇ (n) | q̈ (n) | u (m) | p (P)]`.
#[derive(Clone, Debug)]
pub struct System {
    /// The module's name: the model's, or a safe identifier made from it (see
    /// [`module_name`]).
    pub name: String,
    /// The model's name, as the model gives it (its file's stem).
    pub model: String,
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// The names of their rates (`theta_dot`).
    pub velocities: Vec<String>,
    /// The coordinates' dimensions, where the model gives their units.
    pub coordinate_dimensions: Vec<Option<sym::Dimension>>,
    /// Inputs (and, after them, the rates of inputs the equations use).
    pub inputs: Vec<Argument>,
    /// Parameters, in declaration order, with their values.
    pub parameters: Vec<Argument>,
    /// Joint names with the number of reaction components each (2 or 3).
    pub reactions: Vec<String>,
    /// Components per reaction.
    pub reaction_components: usize,
    /// The initial state (q, q̇) of the model.
    pub initial: Vec<f64>,
    /// M row by row.
    pub mass: Program,
    /// f.
    pub forcing: Program,
    /// M row by row, then f: one program, so that what they share is computed once.
    pub dynamics: Program,
    /// M, f, ∂f/∂q (row i, column k: ∂f_i/∂q_k), ∂f/∂q̇, ∂M/∂q (for each q_k,
    /// then row by row) and ∂f/∂u (n × m), as one program.
    pub jacobian: Program,
    /// Reactions, per joint its components (in q, q̇, q̈).
    pub reaction: Program,
    /// T, V.
    pub energies: Program,
    /// The rules the parameters' values must keep (see [`parameter_rules`]).
    pub rules: Vec<ParameterRule>,
    /// The value of each rule's expression (in the parameters).
    pub rule_values: Program,
}

impl System {
    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.coordinates.len()
    }

    /// Where `slot` of the layout is: which argument and which index.
    pub fn slot(&self, slot: usize) -> Slot {
        let n = self.n();
        let m = self.inputs.len();
        match slot {
            0 => Slot::Time,
            s if s <= n => Slot::Q(s - 1),
            s if s <= 2 * n => Slot::Qd(s - 1 - n),
            s if s <= 3 * n => Slot::Qdd(s - 1 - 2 * n),
            s if s <= 3 * n + m => Slot::U(s - 1 - 3 * n),
            s => Slot::P(s - 1 - 3 * n - m),
        }
    }
}

/// An input slot of the layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slot {
    /// t.
    Time,
    /// q_i.
    Q(usize),
    /// q̇_i.
    Qd(usize),
    /// q̈_i.
    Qdd(usize),
    /// u_k.
    U(usize),
    /// p_j.
    P(usize),
}

/// Compiles the model's equations, their derivatives, reactions and energies.
///
/// ```
/// let text = "parameter k = 4\ncoordinate x = 1\nparticle p mass 1 at (x, 0)\nspring stiffness k on x\n";
/// let mut f = model::read_model("spring.lag", text).unwrap();
/// let d = mech::derive(&mut f.model).unwrap();
/// let sys = codegen::system(&mut f.model, &d).unwrap();
/// assert_eq!((sys.n(), sys.parameters[0].value), (1, 4.0));
/// assert_eq!(sys.slot(1), codegen::Slot::Q(0));
/// ```
pub fn system(model: &mut Model, d: &Derivation) -> Result<System, CodegenError> {
    if !d.frictions.is_empty() {
        return Err(CodegenError::Friction);
    }
    if !d.constraints.is_empty() {
        return Err(CodegenError::Constraints);
    }
    let n = model.coordinates.len();
    let coords = model.coordinates.clone();
    let values = model.parameter_values(&[]);
    let input_syms = input_symbols(model, d);
    let prepare = |model: &mut Model, e: Id| model.expand_definitions(e);
    let params: Vec<SymId> = model.parameters.iter().map(|p| p.symbol).collect();
    let m = input_syms.len();
    let mut slots: std::collections::HashMap<SymId, usize> = std::collections::HashMap::new();
    slots.insert(model.cx.time(), 0);
    for (i, c) in coords.iter().enumerate() {
        slots.insert(c.symbol, 1 + i);
        slots.insert(c.velocity, 1 + n + i);
        slots.insert(c.acceleration, 1 + 2 * n + i);
    }
    for (k, &u) in input_syms.iter().enumerate() {
        slots.insert(u, 1 + 3 * n + k);
    }
    for (j, &p) in params.iter().enumerate() {
        slots.insert(p, 1 + 3 * n + m + j);
    }
    let bind = |s: SymId| -> Option<Binding> { slots.get(&s).map(|&i| Binding::Input(i)) };
    let compile =
        |model: &mut Model, what: &str, exprs: Vec<Id>| -> Result<Program, CodegenError> {
            let exprs: Vec<Id> = exprs.into_iter().map(|e| prepare(model, e)).collect();
            Program::compile(&model.cx, &exprs, &bind)
                .map_err(|e| CodegenError::Compile(format!("{what}: {e}")))
        };
    let mass_entries: Vec<Id> = d.mass_matrix.iter().flatten().copied().collect();
    let mass = compile(model, "M", mass_entries.clone())?;
    let forcing = compile(model, "f", d.forcing.clone())?;
    let mut both = mass_entries.clone();
    both.extend(d.forcing.iter().copied());
    let dynamics = compile(model, "M and f", both.clone())?;
    let qs: Vec<SymId> = coords.iter().map(|c| c.symbol).collect();
    let qds: Vec<SymId> = coords.iter().map(|c| c.velocity).collect();
    // ∂(entries)/∂(symbols): for each entry, for each symbol
    let derivatives = |model: &mut Model, of: &[Id], by: &[SymId]| -> Vec<Id> {
        let mut out = Vec::with_capacity(of.len() * by.len());
        for &e in of {
            let e = model.expand_definitions(e);
            for &s in by {
                let x = model.cx.diff(e, s);
                out.push(model.cx.simplify(x));
            }
        }
        out
    };
    let mut linear = both;
    linear.extend(derivatives(model, &d.forcing, &qs));
    linear.extend(derivatives(model, &d.forcing, &qds));
    for &qk in &qs {
        linear.extend(derivatives(model, &mass_entries, &[qk]));
    }
    linear.extend(derivatives(model, &d.forcing, &input_syms));
    let jacobian = compile(model, "the Jacobian", linear)?;
    let components = if model.is_planar() { 2 } else { 3 };
    let reaction = compile(
        model,
        "the reactions",
        d.reactions
            .iter()
            .flat_map(|r| r.force[..components].to_vec())
            .collect(),
    )?;
    let energies = compile(
        model,
        "the energies",
        vec![d.kinetic_energy, d.potential_energy],
    )?;
    let rules = parameter_rules(model);
    let rule_values = compile(
        model,
        "the rules of the parameters' values",
        rules.iter().map(|r| r.expression).collect(),
    )?;
    let initial = initial_state(model);
    let name_of = |model: &Model, s: SymId| model.cx.symbol(s).name.clone();
    Ok(System {
        name: module_name(&model.name).name,
        model: model.name.clone(),
        coordinates: coords.iter().map(|c| name_of(model, c.symbol)).collect(),
        velocities: coords.iter().map(|c| name_of(model, c.velocity)).collect(),
        coordinate_dimensions: coords.iter().map(|c| c.dimension).collect(),
        inputs: input_syms
            .iter()
            .map(|&s| Argument {
                name: name_of(model, s),
                value: 0.0,
                dimension: model.symbol_dimension(s),
            })
            .collect(),
        parameters: params
            .iter()
            .map(|&s| Argument {
                name: name_of(model, s),
                value: values.get(&s).copied().unwrap_or(f64::NAN),
                dimension: model.symbol_dimension(s),
            })
            .collect(),
        reactions: d
            .reactions
            .iter()
            .map(|r| model.joints[r.joint].name.clone())
            .collect(),
        reaction_components: components,
        initial,
        mass,
        forcing,
        dynamics,
        jacobian,
        reaction,
        energies,
        rules,
        rule_values,
    })
}

/// The inputs of `model`, then the rates of inputs that its equations use.
fn input_symbols(model: &mut Model, d: &Derivation) -> Vec<SymId> {
    let mut symbols: Vec<SymId> = model.inputs.iter().map(|i| i.symbol).collect();
    let mut all: Vec<Id> = d.mass_matrix.iter().flatten().copied().collect();
    all.extend(d.forcing.iter().copied());
    let all: Vec<Id> = all
        .into_iter()
        .map(|e| model.expand_definitions(e))
        .collect();
    for i in model.inputs.clone() {
        let mut s = i.symbol;
        while let Some(ds) = model.cx.derivative_symbol_of(s) {
            if all.iter().any(|&e| model.cx.depends_on(e, ds)) {
                symbols.push(ds);
                s = ds;
            } else {
                break;
            }
        }
    }
    symbols
}

/// The model's initial state (q, q̇).
fn initial_state(model: &mut Model) -> Vec<f64> {
    let values = model.initial_values();
    let value = |s: SymId| values.get(&s).copied().unwrap_or(0.0);
    let mut initial: Vec<f64> = model.coordinates.iter().map(|c| value(c.symbol)).collect();
    initial.extend(model.coordinates.iter().map(|c| value(c.velocity)));
    initial
}

/// The files of the module and its usage example in `lang`.
pub fn generate(
    model: &mut Model,
    d: &Derivation,
    lang: Language,
) -> Result<Vec<File>, CodegenError> {
    let sys = system(model, d)?;
    emit(&sys, lang)
}

/// The files of an already compiled [`System`] in `lang`.
pub fn emit(sys: &System, lang: Language) -> Result<Vec<File>, CodegenError> {
    lang::emit(sys, lang)
}
