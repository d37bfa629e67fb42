//! A derivation compiled for numbers: the programs for M and f, the outputs along
//! the trajectory, and the hybrid (stick–slip) dynamics of joint friction.
//!
//! Input slots of every program: `[t, q…, q̇…, q̈…, s…, N…]`, with `s` the sliding
//! directions and `N` the journal-bearing normal magnitudes of the friction joints.
//! Parameters are folded in as constants.

use crate::error::{SetupError, SimError};
use crate::linalg::{cholesky_solve, lu_solve};
use crate::program::{Binding, Program};
use mech::{Derivation, Model, NormalForce};
use std::collections::HashMap;
use sym::{Id, SymId, SymbolKind};

/// Where the compiled programs read each symbol, and how their errors are told.
struct Binder<'a> {
    slots: &'a HashMap<SymId, usize>,
    values: &'a HashMap<SymId, f64>,
    inputs: &'a [SymId],
}

impl Binder<'_> {
    fn bind(&self, cx: &sym::Context, s: SymId) -> Option<Binding> {
        if let Some(&slot) = self.slots.get(&s) {
            return Some(Binding::Input(slot));
        }
        if let Some(&v) = self.values.get(&s) {
            return Some(Binding::Value(v));
        }
        match cx.symbol(s).kind {
            SymbolKind::Constant(c) => Some(Binding::Value(c)),
            _ => None,
        }
    }

    fn error(&self, cx: &sym::Context, what: &str, e: crate::program::CompileError) -> SetupError {
        match e {
            crate::program::CompileError::Unbound(name) => {
                if self.inputs.iter().any(|&s| cx.symbol(s).name == name) {
                    SetupError::MissingInput { name }
                } else {
                    SetupError::MissingValue { name }
                }
            }
            other => SetupError::Compile {
                what: what.to_string(),
                message: other.to_string(),
            },
        }
    }
}

/// Largest system whose LDLᵀ solve is unrolled into the compiled program.
pub const MAX_UNROLLED_SOLVE: usize = 12;

/// Values chosen at run time.
#[derive(Clone, Debug, Default)]
pub struct Settings {
    /// Parameter values replacing the model's (`--set k=60`).
    pub parameters: Vec<(String, f64)>,
    /// Input definitions replacing the model's, as expressions in the model's context.
    pub inputs: Vec<(String, Id)>,
    /// Initial values of coordinates (`theta`) or rates (`theta_dot`) (`--init`).
    pub initial: Vec<(String, f64)>,
    /// Leave the initial state as given even where it violates the constraints
    /// (for evaluating M and f at sampled states, not for simulating).
    pub unconstrained_start: bool,
    /// Which right-hand side computes q̈.
    pub rhs: RhsChoice,
}

/// How q̈ is computed from the state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RhsChoice {
    /// The cheaper of the two by the programs' measured sizes (the dense one
    /// wherever the model has no tree form).
    #[default]
    Auto,
    /// Dense M and f, then a factorization of M.
    Dense,
    /// The O(N) articulated-body sweeps over the kinematic tree (an error where
    /// the model has none).
    Recursive,
}

/// Coordinates from which `simulate` takes a tree-structured model straight to
/// the recursive right-hand side, without the dense derivation: from here on the
/// sweeps cost less per evaluation than M and f with their factorization (the
/// chain's benchmark), and the derivation they skip grows as N³ and more.
pub const TREE_PATH_MIN: usize = 9;

/// The per-node cost of the recursive sweeps, in register-program operations
/// (counted from the sweeps' floating-point operations, planar and spatial, and
/// checked against timings of the chain at N = 1…100).
const SWEEP_COST_PLANAR: usize = 130;
const SWEEP_COST_SPATIAL: usize = 700;

/// Friction mode of one joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Sliding with sgn ω_rel = +1 or −1.
    Slide(i8),
    /// Locked: ω_rel = 0.
    Stick,
}

impl Mode {
    /// +1, −1, or 0 when stuck (the CSV's `mode_<joint>` column).
    pub fn value(self) -> f64 {
        match self {
            Mode::Slide(s) => s as f64,
            Mode::Stick => 0.0,
        }
    }
}

/// One friction joint, compiled.
#[derive(Clone, Debug)]
pub struct FrictionJoint {
    /// Joint name.
    pub joint: String,
    /// μ e (μ for a slider): the effort per unit normal force while sliding.
    pub capacity: f64,
    /// μ_s e: the most effort per unit normal force the joint holds while stuck.
    pub static_capacity: f64,
    /// Journal-bearing model (N = |R|, solved by fixed point).
    pub resultant: bool,
    /// Current mode.
    pub mode: Mode,
    /// Assumed sign of N in the sliding equations (lecture model).
    pub sigma: f64,
    /// Latest normal magnitude (journal bearing) or value.
    pub normal: f64,
}

/// The compiled system.
pub struct System {
    /// Number of coordinates.
    pub n: usize,
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// Joint names (two reaction columns each).
    pub joints: Vec<String>,
    /// Components of each reaction: 2 (x, y) in a planar model, 3 otherwise.
    pub reaction_components: usize,
    /// Friction joints.
    pub frictions: Vec<FrictionJoint>,
    /// Initial state (q, q̇).
    pub initial: Vec<f64>,
    /// Is M symmetric positive definite when no friction slides or sticks?
    symmetric: bool,
    main: Program,
    normals: Program,
    power: Program,
    energy: Program,
    reactions: Program,
    locks: Program,
    /// The constraints, when the model has any.
    constraints: Option<crate::constraints::Constraints>,
    /// Mass-centre positions of the bodies (x, y, z each).
    positions: Program,
    positions_regs: Vec<f64>,
    /// The arguments of the sign(…) and abs(…) terms in M and f, for telling
    /// which one chatters when the integration stalls.
    switches: Program,
    switch_labels: Vec<String>,
    switch_regs: Vec<f64>,
    // scratch, sized once
    pub(crate) inputs: Vec<f64>,
    /// The power of the nonconservative forces is the last output of `main` when it
    /// does not depend on q̈ (no friction), saving a second program per call.
    power_in_main: bool,
    /// The M-and-f program with the solve unrolled into it (outputs [q̈, pivots,
    /// diag M, power]), for the native backend of small systems.
    solved: Option<Program>,
    /// The native code computes q̈ itself (from `solved`).
    solved_in_program: bool,
    /// Machine code for `main`, when [`System::use_native`] or
    /// [`System::use_jit`] succeeded.
    native: Option<crate::native::MachineCode>,
    /// The O(N) right-hand side, where the model is a tree.
    recursive: Option<crate::recursive::Recursive>,
    /// q̈ comes from `recursive`.
    recursive_active: bool,
    /// Compiled from [`mech::derive_energies`]: no M and f, no symbolic T or
    /// reactions; the recursive sweeps give them.
    tree_only: bool,
    /// The child body of each joint (for reactions from the sweeps).
    joint_children: Vec<usize>,
    /// Scratch: the force through each body's joint.
    body_forces: Vec<[f64; 3]>,
    main_regs: Vec<f64>,
    normals_regs: Vec<f64>,
    power_regs: Vec<f64>,
    energy_regs: Vec<f64>,
    reactions_regs: Vec<f64>,
    locks_regs: Vec<f64>,
    mf: Vec<f64>,
    aug: Vec<f64>,
    rhs: Vec<f64>,
    perm: Vec<usize>,
    lock_out: Vec<f64>,
    normal_out: Vec<f64>,
    /// q̈ of the last evaluation.
    pub qdd: Vec<f64>,
    /// Holding moments τ of stuck joints at the last evaluation.
    pub holding: Vec<f64>,
    /// Right-hand-side evaluations so far.
    pub evaluations: u64,
}

/// Every name given at run time must be one of `candidates`.
fn known_names<'a>(
    given: impl Iterator<Item = &'a String>,
    candidates: &[String],
    what: &'static str,
) -> Result<(), SetupError> {
    for name in given {
        if !candidates.contains(name) {
            return Err(unknown(name, what, candidates));
        }
    }
    Ok(())
}

fn unknown(name: &str, what: &'static str, candidates: &[String]) -> SetupError {
    let hint = sym::suggest(name, candidates.iter().map(String::as_str))
        .map(|c| format!("; did you mean `{c}`?"))
        .unwrap_or_default();
    SetupError::UnknownName {
        name: name.to_string(),
        what,
        hint,
    }
}

impl System {
    /// Compiles `d` (derived from `model`) with the given run-time settings.
    pub fn compile(
        model: &mut Model,
        d: &Derivation,
        settings: &Settings,
    ) -> Result<System, SetupError> {
        Self::compile_with(model, d, settings, false)
    }

    /// Compiles a tree-structured model for the recursive right-hand side from
    /// `d` = [`mech::derive_energies`] of it, with no Lagrange equations: what a
    /// long chain is simulated with (its dense equations take minutes to derive).
    /// T, q̈ and the reactions come from the recursive sweeps, V and the work of
    /// the nonconservative forces from `d`. An error where the model is no tree.
    ///
    /// ```
    /// let text = model::generate::chain(30);
    /// let mut f = model::read_model("chain30.lag", &text).unwrap();
    /// let d = mech::derive_energies(&mut f.model).unwrap();
    /// let mut sys = sim::System::compile_tree(&mut f.model, &d, &Default::default()).unwrap();
    /// assert_eq!(sys.rhs_kind(), "recursive");
    /// let mut y = sys.initial.clone();
    /// y.push(0.0);
    /// sys.accelerations(0.0, &y).unwrap();
    /// assert!(sys.qdd.iter().all(|a| a.is_finite()));
    /// ```
    pub fn compile_tree(
        model: &mut Model,
        d: &Derivation,
        settings: &Settings,
    ) -> Result<System, SetupError> {
        let settings = Settings {
            rhs: RhsChoice::Recursive,
            ..settings.clone()
        };
        Self::compile_with(model, d, &settings, true)
    }

    /// Should `simulate` skip the Lagrange derivation and take
    /// [`System::compile_tree`]? Whenever the recursive right-hand side is asked
    /// for; with `auto`, for a model of at least [`TREE_PATH_MIN`] coordinates
    /// (where the derivation is what costs) with no friction, constraints or
    /// loops — whether it is a tree [`System::compile_tree`] finds out.
    pub fn prefers_tree(model: &Model, rhs: RhsChoice) -> bool {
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

    fn compile_with(
        model: &mut Model,
        d: &Derivation,
        settings: &Settings,
        tree_only: bool,
    ) -> Result<System, SetupError> {
        let n = model.coordinates.len();
        let k = d.frictions.len();
        // parameter values, in declaration order (later ones may use earlier ones)
        let param_names: Vec<String> = model
            .parameters
            .iter()
            .map(|p| model.cx.symbol(p.symbol).name.clone())
            .collect();
        known_names(
            settings.parameters.iter().map(|(n, _)| n),
            &param_names,
            "a parameter",
        )?;
        // numeric values for evaluation, and the same values as exact numbers to
        // substitute before compiling: terms that differ only in parameters (Σ m_k)
        // then merge into one, which shrinks the programs of chains a lot
        for (name, v) in settings.parameters.iter().chain(&settings.initial) {
            if !v.is_finite() {
                return Err(SetupError::NotFinite {
                    what: format!("the value given for `{name}` ({v})"),
                });
            }
        }
        let overrides = model.parameter_overrides(&settings.parameters);
        let values = model.parameter_values(&overrides);
        if let Some(broken) = model.broken_rule(&values) {
            return Err(SetupError::BrokenRule(broken));
        }
        let mut exact: Vec<(SymId, Id)> = Vec::new();
        for p in model.parameters.clone() {
            if let Some(&(_, v)) = overrides.iter().find(|(s, _)| *s == p.symbol) {
                exact.push((p.symbol, exact_number(model, v)));
            } else if let Some(v) = p.value {
                let v = model.expand_definitions(v);
                if !values.contains_key(&p.symbol) {
                    let name = model.cx.symbol(p.symbol).name.clone();
                    return Err(SetupError::MissingValue {
                        name: first_unvalued(model, v, &values).unwrap_or(name),
                    });
                }
                let e = model.cx.substitute(v, &exact);
                exact.push((p.symbol, e));
            }
        }
        // inputs: their definitions, replaced where the settings say so
        let input_names: Vec<String> = model
            .inputs
            .iter()
            .map(|i| model.cx.symbol(i.symbol).name.clone())
            .collect();
        known_names(
            settings.inputs.iter().map(|(n, _)| n),
            &input_names,
            "an input",
        )?;
        let input_map = model.input_substitutions(&settings.inputs);
        let prepare = |model: &mut Model, e: Id| -> Id {
            let e = model.expand_definitions(e);
            let e = model.cx.substitute(e, &input_map);
            model.cx.substitute(e, &exact)
        };

        let mut slots: HashMap<SymId, usize> = HashMap::new();
        slots.insert(model.cx.time(), 0);
        for (i, c) in model.coordinates.iter().enumerate() {
            slots.insert(c.symbol, 1 + i);
            slots.insert(c.velocity, 1 + n + i);
            slots.insert(c.acceleration, 1 + 2 * n + i);
        }
        for (j, f) in d.frictions.iter().enumerate() {
            slots.insert(f.direction, 1 + 3 * n + j);
            if let Some(s) = f.normal_symbol {
                slots.insert(s, 1 + 3 * n + k + j);
            }
        }
        let mc = d.constraints.len();
        for (j, c) in d.constraints.iter().enumerate() {
            slots.insert(c.multiplier, 1 + 3 * n + 2 * k + j);
        }
        let input_syms: Vec<SymId> = model.inputs.iter().map(|i| i.symbol).collect();
        let binder = Binder {
            slots: &slots,
            values: &values,
            inputs: &input_syms,
        };
        let compile = |model: &mut Model,
                       what: &str,
                       exprs: Vec<Id>,
                       rest: Vec<Id>|
         -> Result<Program, SetupError> {
            let exprs: Vec<Id> = exprs.into_iter().map(|e| prepare(model, e)).collect();
            let rest: Vec<Id> = rest.into_iter().map(|e| prepare(model, e)).collect();
            let cx = &model.cx;
            Program::compile_staged(cx, &exprs, &rest, &|s| binder.bind(cx, s))
                .map_err(|e| binder.error(cx, what, e))
        };

        // friction whose normal force involves a constraint force makes f depend on
        // λ: f = f₀ − L λ, and the augmented matrix takes Aᵀ + L
        let (forcing, coupling) = split_multipliers(model, d);
        let mut mf: Vec<Id> = d.mass_matrix.iter().flatten().copied().collect();
        mf.extend(forcing.iter().copied());
        let mf_exprs = mf.clone();
        let power: Id = {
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
        };
        // with constraints the power of their forces, −λ·(A q̇), is added at run time
        let power_in_main = d.frictions.is_empty();
        // without friction M is symmetric positive definite: small systems get the
        // LDLᵀ solve unrolled into the program itself
        let solved_in_program =
            !tree_only && power_in_main && mc == 0 && d.symmetric && n <= MAX_UNROLLED_SOLVE;
        // the unrolled solve pays off in machine code, not in the interpreter
        // (whose loops cost more per operation than the Rust LDLᵀ): it is built
        // here and used by `use_native`
        let solved = if solved_in_program {
            let mass: Vec<Id> = d
                .mass_matrix
                .iter()
                .flatten()
                .map(|&e| prepare(model, e))
                .collect();
            let forcing: Vec<Id> = d.forcing.iter().map(|&e| prepare(model, e)).collect();
            let power = prepare(model, power);
            let cx = &model.cx;
            Program::compile_solved(cx, &mass, &forcing, &[power], &|s| binder.bind(cx, s)).ok()
        } else {
            None
        };
        let main = compile(
            model,
            "the mass matrix and forcing",
            mf,
            if power_in_main { vec![power] } else { vec![] },
        )?;
        let normals = compile(
            model,
            "the friction normal forces",
            d.frictions.iter().map(|f| f.normal).collect(),
            vec![],
        )?;
        let power = compile(
            model,
            "the power of nonconservative forces",
            vec![power],
            vec![],
        )?;
        let energy = compile(
            model,
            "the energies",
            vec![d.kinetic_energy, d.potential_energy],
            vec![],
        )?;
        // (x, y) per joint in a planar model, (x, y, z) otherwise
        let reaction_components = if model.is_planar() { 2 } else { 3 };
        let reactions = compile(
            model,
            "the joint reactions",
            d.reactions
                .iter()
                .flat_map(|r| r.force[..reaction_components].to_vec())
                .collect(),
            vec![],
        )?;
        // for each friction joint: J (∂φ_rel/∂q), φ̈_rel (affine in q̈), ω_rel
        let mut lock_exprs = Vec::new();
        for f in &d.frictions {
            for c in model.coordinates.clone() {
                let j = model.cx.diff(f.relative_rate, c.velocity);
                lock_exprs.push(model.cx.simplify(j));
            }
            let acc = model.cx.time_derivative(f.relative_rate);
            lock_exprs.push(model.cx.simplify(acc));
            lock_exprs.push(f.relative_rate);
        }
        let locks = compile(model, "the friction joints' kinematics", lock_exprs, vec![])?;
        let constraints = if mc == 0 {
            None
        } else {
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
            let coupled = !coupling.is_empty();
            exprs.extend(coupling.iter().flatten().copied());
            let program = compile(model, "the constraints", exprs, vec![])?;
            Some(crate::constraints::Constraints::new(
                d.constraints.iter().map(|c| c.name.clone()).collect(),
                d.constraints.iter().map(|c| c.origin).collect(),
                holonomic,
                program,
                n,
                coupled,
            ))
        };
        // the recursive right-hand side, where the model is a tree
        let recursive = if k == 0 && mc == 0 && settings.rhs != RhsChoice::Dense {
            match mech::tree_form(model) {
                Ok(tree) => {
                    let exprs = crate::recursive::outputs(&mut model.cx, &tree);
                    let program = compile(model, "the recursive right-hand side", exprs, vec![])?;
                    let r = crate::recursive::Recursive::new(&tree, program, n);
                    Ok(r)
                }
                Err(e) => Err(e.0),
            }
        } else if settings.rhs == RhsChoice::Recursive {
            Err(if k > 0 {
                "the model has joint friction".to_string()
            } else {
                "the model has constraints".to_string()
            })
        } else {
            Err(String::new())
        };
        let (recursive, recursive_active) = match (recursive, settings.rhs) {
            (Err(reason), RhsChoice::Recursive) => return Err(SetupError::NotATree { reason }),
            (Err(_), _) => (None, false),
            (Ok(r), RhsChoice::Recursive) => (Some(r), true),
            (Ok(r), _) if tree_only => (Some(r), true),
            (Ok(r), _) => {
                let per_node = if model.is_planar() {
                    SWEEP_COST_PLANAR
                } else {
                    SWEEP_COST_SPATIAL
                };
                let recursive_cost = r.program().operation_count() + per_node * r.node_count();
                let dense_cost = main.operation_count() + n * n * n / 3 + n * n;
                let cheaper = recursive_cost < dense_cost;
                (Some(r), cheaper)
            }
        };
        let placements: Vec<Id> = model.bodies.iter().flat_map(|b| b.position).collect();
        let positions = compile(model, "the body positions", placements, vec![])?;
        let switch_nodes = discontinuities(&model.cx, &mf_exprs);
        let switch_labels = switch_nodes
            .iter()
            .map(|&(node, _)| model.cx.to_plain(node))
            .collect();
        let switches = compile(
            model,
            "the discontinuous terms",
            switch_nodes.iter().map(|&(_, arg)| arg).collect(),
            vec![],
        )?;

        let frictions: Vec<FrictionJoint> = d
            .frictions
            .iter()
            .map(|f| {
                let fr = model.frictions[f.friction].clone();
                let lever = fr.lever(&mut model.cx);
                let cap = model.cx.mul2(fr.coefficient, lever);
                let cap = prepare(model, cap);
                let capacity = model.cx.eval(cap, &|s| values.get(&s).copied());
                let mu_s = fr.static_coefficient.unwrap_or(fr.coefficient);
                let cap = model.cx.mul2(mu_s, lever);
                let cap = prepare(model, cap);
                let static_capacity = model.cx.eval(cap, &|s| values.get(&s).copied());
                FrictionJoint {
                    joint: model.joints[f.joint].name.clone(),
                    capacity,
                    static_capacity,
                    resultant: matches!(fr.normal, NormalForce::Resultant),
                    mode: Mode::Stick,
                    sigma: 1.0,
                    normal: 0.0,
                }
            })
            .collect();
        if let Some(f) = frictions
            .iter()
            .find(|f| !(f.capacity.is_finite() && f.static_capacity.is_finite()))
        {
            return Err(SetupError::NotFinite {
                what: format!("the friction capacity μ·e at `{}`", f.joint),
            });
        }

        // initial state
        let coordinate_names: Vec<String> = model
            .coordinates
            .iter()
            .map(|c| model.cx.symbol(c.symbol).name.clone())
            .collect();
        let mut initial = vec![0.0; 2 * n];
        let mut given = vec![false; 2 * n];
        for (i, c) in model.coordinates.clone().iter().enumerate() {
            if let (None, Some(g)) = (c.initial, c.guess) {
                let g = prepare(model, g);
                initial[i] = model.cx.eval(g, &|s| values.get(&s).copied());
            }
            for (slot, e) in [(i, c.initial), (n + i, c.initial_rate)] {
                if let Some(e) = e {
                    given[slot] = true;
                    let e = prepare(model, e);
                    let v = model.cx.eval(e, &|s| values.get(&s).copied());
                    if !v.is_finite() {
                        return Err(SetupError::NotFinite {
                            what: format!("the initial value of `{}`", coordinate_names[i]),
                        });
                    }
                    initial[slot] = v;
                }
            }
        }
        let state_names: Vec<String> = coordinate_names
            .iter()
            .cloned()
            .chain(coordinate_names.iter().map(|c| format!("{c}_dot")))
            .collect();
        for (name, v) in &settings.initial {
            let i = state_names.iter().position(|s| s == name).ok_or_else(|| {
                if param_names.contains(name) {
                    SetupError::UnknownName {
                        name: name.clone(),
                        what: "a coordinate or rate",
                        hint: format!("; `{name}` is a parameter: set it with `--set {name}={v}`"),
                    }
                } else {
                    unknown(name, "a coordinate or rate", &state_names)
                }
            })?;
            // in the coordinate's declared unit (`--init th=30` with `unit deg`)
            initial[i] = model.in_si(model.coordinates[i % n].symbol, *v);
            given[i] = true;
        }

        // the augmented systems: friction locks and constraints add rows
        let m = n + k + mc;
        let symmetric = d.frictions.is_empty() && d.symmetric;
        let mut system = System {
            n,
            coordinates: coordinate_names,
            joints: d
                .reactions
                .iter()
                .map(|r| model.joints[r.joint].name.clone())
                .collect(),
            reaction_components,
            frictions,
            initial,
            symmetric,
            inputs: vec![0.0; 1 + 3 * n + 2 * k + mc],
            constraints,
            main_regs: main.registers(),
            normals_regs: normals.registers(),
            power_regs: power.registers(),
            energy_regs: energy.registers(),
            reactions_regs: reactions.registers(),
            locks_regs: locks.registers(),
            positions_regs: positions.registers(),
            positions,
            switch_regs: switches.registers(),
            switch_labels,
            switches,
            power_in_main,
            solved,
            solved_in_program: false,
            native: None,
            recursive,
            recursive_active,
            tree_only,
            joint_children: model.joints.iter().map(|j| j.child).collect(),
            body_forces: vec![[0.0; 3]; model.bodies.len()],
            mf: vec![0.0; (n * n + n).max(3 * n) + 1],
            aug: vec![0.0; m * m],
            rhs: vec![0.0; m],
            perm: vec![0; m],
            lock_out: vec![0.0; k * (n + 2)],
            normal_out: vec![0.0; k],
            qdd: vec![0.0; n],
            holding: vec![0.0; k],
            main,
            normals,
            power,
            energy,
            reactions,
            locks,
            evaluations: 0,
        };
        if system.constraints.is_some() && !settings.unconstrained_start {
            system.make_consistent(&given)?;
        }
        Ok(system)
    }

    /// Replaces the interpreter of the M-and-f program by machine code built with
    /// the system C compiler. Returns the compiler command and how long it took;
    /// on failure the interpreter stays in use and the error says why.
    pub fn use_native(&mut self) -> Result<(String, std::time::Duration), String> {
        if self.recursive_active {
            if let Some(r) = &mut self.recursive {
                return r.use_native();
            }
        }
        let native = crate::native::NativeProgram::build(self.machine_program())?;
        let built = (native.compiler.clone(), native.compile_time);
        self.run_machine_code(crate::native::MachineCode::C(native));
        Ok(built)
    }

    /// The program machine code runs: the one with the solve unrolled, where
    /// there is one.
    fn machine_program(&self) -> &Program {
        self.solved.as_ref().unwrap_or(&self.main)
    }

    fn run_machine_code(&mut self, code: crate::native::MachineCode) {
        self.solved_in_program = self.solved.is_some();
        self.native = Some(code);
    }

    /// Like [`System::use_native`] with the JIT in place of the C compiler:
    /// machine code in milliseconds, with no compiler installed. Returns how long
    /// it took; on failure the interpreter stays in use.
    ///
    /// ```
    /// let text = model::generate::chain(2);
    /// let mut f = model::read_model("chain2.lag", &text).unwrap();
    /// let d = mech::derive(&mut f.model).unwrap();
    /// let mut a = sim::System::compile(&mut f.model, &d, &Default::default()).unwrap();
    /// let mut b = sim::System::compile(&mut f.model, &d, &Default::default()).unwrap();
    /// b.use_jit().unwrap();
    /// let mut y = a.initial.clone();
    /// y.push(0.0);
    /// a.accelerations(0.3, &y).unwrap();
    /// b.accelerations(0.3, &y).unwrap();
    /// // the machine code runs the solve unrolled: equal to rounding
    /// assert!(a.qdd.iter().zip(&b.qdd).all(|(x, y)| (x - y).abs() < 1e-12));
    /// ```
    pub fn use_jit(&mut self) -> Result<std::time::Duration, String> {
        if self.recursive_active {
            if let Some(r) = &mut self.recursive {
                return r.use_jit();
            }
        }
        let jit = crate::jit::JitProgram::build(self.machine_program())?;
        let took = jit.compile_time;
        self.run_machine_code(crate::native::MachineCode::Jit(Box::new(jit)));
        Ok(took)
    }

    /// Is the M-and-f program (or the recursive one) running as machine code?
    pub fn is_native(&self) -> bool {
        self.native.is_some()
            || (self.recursive_active && self.recursive.as_ref().is_some_and(|r| r.is_native()))
    }

    /// Which right-hand side computes q̈: `"dense"` or `"recursive"`.
    pub fn rhs_kind(&self) -> &'static str {
        if self.recursive_active {
            "recursive"
        } else {
            "dense"
        }
    }

    /// Number of arithmetic operations of the M-and-f program.
    pub fn operation_count(&self) -> usize {
        self.main.operation_count()
    }

    /// Formats the state as `name = value` pairs, for error messages.
    pub fn describe_state(&self, y: &[f64]) -> String {
        let n = self.n;
        let mut parts = Vec::with_capacity(2 * n);
        for (c, v) in self.coordinates.iter().zip(&y[..n]) {
            parts.push(format!("{c} = {v}"));
        }
        for (c, v) in self.coordinates.iter().zip(&y[n..2 * n]) {
            parts.push(format!("{c}_dot = {v}"));
        }
        parts.join(", ")
    }

    /// Number of bodies (for [`System::body_positions`]: three values each).
    pub fn body_count(&self) -> usize {
        self.positions.output_count() / 3
    }

    /// x, y and z of every body's mass centre at configuration `q`, time `t`.
    pub fn body_positions(&mut self, t: f64, q: &[f64], out: &mut [f64]) {
        let n = self.n;
        self.inputs[0] = t;
        self.inputs[1..1 + n].copy_from_slice(&q[..n]);
        self.positions
            .eval(&self.inputs, &mut self.positions_regs, out);
    }

    /// M at configuration `q` and time `t` (row-major into `out`, n² values),
    /// with every friction joint sliding forward.
    pub fn mass_matrix(&mut self, t: f64, q: &[f64], out: &mut [f64]) {
        let n = self.n;
        self.inputs.iter_mut().for_each(|v| *v = 0.0);
        self.inputs[0] = t;
        self.inputs[1..1 + n].copy_from_slice(&q[..n]);
        for v in &mut self.inputs[1 + 3 * n..1 + 3 * n + self.frictions.len()] {
            *v = 1.0;
        }
        self.main
            .eval_first(&self.inputs, &mut self.main_regs, &mut self.mf);
        out[..n * n].copy_from_slice(&self.mf[..n * n]);
    }

    fn load_state(&mut self, t: f64, y: &[f64]) {
        let n = self.n;
        self.inputs[0] = t;
        self.inputs[1..1 + 2 * n].copy_from_slice(&y[..2 * n]);
    }

    /// Evaluates J, φ̈_rel(q̈ = 0) and ω_rel of every friction joint at the loaded state.
    fn eval_locks(&mut self) {
        let n = self.n;
        for v in &mut self.inputs[1 + 2 * n..1 + 3 * n] {
            *v = 0.0;
        }
        self.locks
            .eval(&self.inputs, &mut self.locks_regs, &mut self.lock_out);
    }

    /// ω_rel of friction joint `j` at (t, y).
    pub fn relative_rate(&mut self, t: f64, y: &[f64], j: usize) -> f64 {
        self.load_state(t, y);
        self.eval_locks();
        self.lock_out[j * (self.n + 2) + self.n + 1]
    }

    /// Sets ω_rel of friction joint `j` exactly to zero at a stick event, by
    /// correcting the rate of the coordinate that ω_rel depends on most.
    pub fn lock_relative_rate(&mut self, t: f64, y: &mut [f64], j: usize) {
        let n = self.n;
        self.load_state(t, y);
        self.eval_locks();
        let base = j * (n + 2);
        let w = self.lock_out[base + n + 1];
        let jac = &self.lock_out[base..base + n];
        if let Some((i, &ji)) = jac
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        {
            if ji != 0.0 {
                y[n + i] -= w / ji;
            }
        }
    }

    /// Solves for q̈ (and the holding moments of stuck joints) at the loaded state
    /// with the current modes and sign assumptions.
    fn solve_accelerations(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        let n = self.n;
        let k = self.frictions.len();
        if self.recursive_active {
            if let Some(r) = &mut self.recursive {
                self.inputs[0] = t;
                self.inputs[1..1 + 2 * n].copy_from_slice(&y[..2 * n]);
                return r.accelerations(&self.inputs, &mut self.qdd).map_err(|e| {
                    let state = self.describe_state(y);
                    if e.negative {
                        SimError::NotPositiveDefinite { t, state }
                    } else {
                        SimError::SingularMassMatrix { t, state }
                    }
                });
            }
        }
        for (j, f) in self.frictions.iter().enumerate() {
            self.inputs[1 + 3 * n + j] = match f.mode {
                Mode::Slide(s) => s as f64 * f.sigma,
                Mode::Stick => 0.0,
            };
            self.inputs[1 + 3 * n + k + j] = f.normal;
        }
        if let Some(native) = &self.native {
            if k == 0 {
                self.inputs[0] = t;
                self.inputs[1..1 + 2 * n].copy_from_slice(&y[..2 * n]);
            }
            // with the power too when it is a second stage: one call per evaluation
            native.eval_all(&self.inputs, &mut self.mf);
        } else if k == 0 {
            // the hot path: the state goes straight into the program's registers
            let n_in = self.main.input_count();
            if n_in > 0 {
                self.main_regs[0] = t;
            }
            let m = n_in.saturating_sub(1).min(2 * n);
            self.main_regs[1..1 + m].copy_from_slice(&y[..m]);
            self.main
                .eval_first_prefilled(&mut self.main_regs, &mut self.mf);
        } else {
            self.main
                .eval_first(&self.inputs, &mut self.main_regs, &mut self.mf);
        }
        let stuck: usize = self
            .frictions
            .iter()
            .filter(|f| f.mode == Mode::Stick)
            .count();
        let singular = |s: &Self, negative: bool| {
            let state = s.describe_state(y);
            if negative {
                SimError::NotPositiveDefinite { t, state }
            } else {
                SimError::SingularMassMatrix { t, state }
            }
        };
        if self.solved_in_program {
            // pivots of the unrolled LDLᵀ against the diagonal of M
            let scale = self.mf[2 * n..3 * n]
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let pivots = &self.mf[n..2 * n];
            if pivots.iter().any(|&d| d.is_nan() || d <= 1e-14 * scale) {
                let negative = pivots.iter().any(|&d| d < -1e-14 * scale);
                return Err(singular(self, negative));
            }
            self.qdd.copy_from_slice(&self.mf[..n]);
            return Ok(());
        }
        let mc = self.constraints.as_ref().map_or(0, |c| c.len());
        if stuck == 0 && mc == 0 {
            self.qdd.copy_from_slice(&self.mf[n * n..n * n + n]);
            let a = &mut self.mf[..n * n];
            let ok = if self.symmetric && k == 0 {
                cholesky_solve(a, n, &mut self.qdd)
            } else {
                lu_solve(a, n, &mut self.qdd, &mut self.perm)
            };
            return ok.map_err(|e| singular(self, e.negative));
        }
        // the augmented system, unknowns (q̈, λ, τ):
        // [M Aᵀ −Jᵀ; A 0 0; J 0 0] [q̈; λ; τ] = [f; −c; −c_lock]
        if stuck > 0 {
            self.eval_locks();
        }
        if let Some(cs) = &mut self.constraints {
            self.inputs[0] = t;
            self.inputs[1..1 + 2 * n].copy_from_slice(&y[..2 * n]);
            cs.eval(&self.inputs);
        }
        let m = n + mc + stuck;
        for v in self.aug[..m * m].iter_mut() {
            *v = 0.0;
        }
        for i in 0..n {
            for c in 0..n {
                self.aug[i * m + c] = self.mf[i * n + c];
            }
            self.rhs[i] = self.mf[n * n + i];
        }
        if let Some(cs) = &self.constraints {
            for kc in 0..mc {
                let row = n + kc;
                for i in 0..n {
                    let a = cs.a(kc, i);
                    self.aug[i * m + row] = a + cs.coupling(i, kc);
                    self.aug[row * m + i] = a;
                }
                self.rhs[row] = -cs.c(kc);
            }
        }
        let mut row = n + mc;
        for (j, f) in self.frictions.iter().enumerate() {
            if f.mode != Mode::Stick {
                continue;
            }
            let base = j * (n + 2);
            for i in 0..n {
                let jac = self.lock_out[base + i];
                self.aug[i * m + row] = -jac;
                self.aug[row * m + i] = jac;
            }
            self.rhs[row] = -self.lock_out[base + n];
            row += 1;
        }
        lu_solve(
            &mut self.aug[..m * m],
            m,
            &mut self.rhs[..m],
            &mut self.perm[..m],
        )
        .map_err(|_| singular(self, false))?;
        self.qdd.copy_from_slice(&self.rhs[..n]);
        if let Some(cs) = &mut self.constraints {
            cs.lambda.copy_from_slice(&self.rhs[n..n + mc]);
            // the normal forces, reactions and power that involve them read λ here
            let base = 1 + 3 * n + 2 * self.frictions.len();
            self.inputs[base..base + mc].copy_from_slice(&cs.lambda);
        }
        let mut row = n + mc;
        for (j, f) in self.frictions.iter().enumerate() {
            if f.mode == Mode::Stick {
                self.holding[j] = self.rhs[row];
                row += 1;
            }
        }
        Ok(())
    }

    /// Makes the initial state satisfy the constraints: the coordinates and rates
    /// not given (`given[i]` false) are solved for, from their default values, by
    /// the minimum-norm corrections of Gauss–Newton; given ones stay. An error
    /// says which constraint cannot be met, and how.
    fn make_consistent(&mut self, given: &[bool]) -> Result<(), SetupError> {
        let n = self.n;
        let mut y = self.initial.clone();
        let Some(mut cs) = self.constraints.take() else {
            return Ok(());
        };
        let fail = |cs: &crate::constraints::Constraints, k: usize, problem: String| {
            SetupError::Constraint {
                name: cs.names[k].clone(),
                origin: cs.origins[k],
                problem,
            }
        };
        let load = |inputs: &mut Vec<f64>, y: &[f64], cs: &mut crate::constraints::Constraints| {
            inputs.iter_mut().for_each(|v| *v = 0.0);
            inputs[1..1 + 2 * n].copy_from_slice(&y[..2 * n]);
            cs.eval(inputs);
        };
        let free_q: Vec<usize> = (0..n).filter(|&i| !given[i]).collect();
        let free_v: Vec<usize> = (0..n).filter(|&i| !given[n + i]).collect();
        let every: Vec<usize> = (0..n).collect();
        let holonomic = cs.holonomic.clone();
        let scale = 1.0 + y[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut settled = holonomic.is_empty();
        for _ in 0..60 {
            load(&mut self.inputs, &y, &mut cs);
            let r: Vec<f64> = (0..holonomic.len()).map(|h| cs.position(h)).collect();
            let worst = r.iter().enumerate().fold((0, 0.0f64), |acc, (h, v)| {
                if v.abs() > acc.1 || v.is_nan() {
                    (h, v.abs())
                } else {
                    acc
                }
            });
            if worst.1 <= 1e-12 * scale {
                settled = true;
                break;
            }
            if free_q.is_empty() {
                let k = holonomic[worst.0];
                return Err(fail(
                    &cs,
                    k,
                    format!(
                        "the initial state does not satisfy it (it is {:.3e}, not 0); leave out the initial values of the coordinates it should determine, and they are solved for",
                        r[worst.0]
                    ),
                ));
            }
            let stuck = (0..holonomic.len())
                .any(|h| r[h].abs() > 1e-12 * scale && cs.independent_of(holonomic[h], &every));
            if stuck || !cs.correct(&holonomic, &free_q, &r, &mut y[..n]) {
                // a stationary point of the constraints (the default 0 often is):
                // step off it and try again
                for &i in &free_q {
                    y[i] += 0.1 * (1.0 + y[i].abs());
                }
            }
        }
        if !settled {
            load(&mut self.inputs, &y, &mut cs);
            let h = (0..holonomic.len())
                .max_by(|&a, &b| cs.position(a).abs().total_cmp(&cs.position(b).abs()))
                .unwrap_or(0);
            let k = holonomic.get(h).copied().unwrap_or(0);
            let problem = if !cs.independent_of(k, &every) && cs.independent_of(k, &free_q) {
                format!(
                    "the initial state does not satisfy it (it is {:.3e}, not 0), and it involves none of the coordinates whose initial values are left out; leave out one it should determine",
                    cs.position(h)
                )
            } else {
                "no coordinates near the initial state satisfy it (is it possible at all?)".into()
            };
            return Err(fail(&cs, k, problem));
        }
        load(&mut self.inputs, &y, &mut cs);
        if let Some(k) = cs.redundant() {
            return Err(fail(
                &cs,
                k,
                "it repeats the constraints before it (its gradient is a combination of theirs): remove it".into(),
            ));
        }
        let all: Vec<usize> = (0..cs.len()).collect();
        let v: Vec<f64> = all.iter().map(|&k| cs.velocity(k)).collect();
        let vscale = 1.0 + y[n..2 * n].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if v.iter().any(|x| x.abs() > 1e-12 * vscale) {
            let worst = (0..v.len())
                .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
                .unwrap_or(0);
            if free_v.is_empty() || !cs.correct(&all, &free_v, &v, &mut y[n..2 * n]) {
                return Err(fail(
                    &cs,
                    worst,
                    format!(
                        "the initial rates do not satisfy it (A q̇ + b = {:.3e}); leave out the initial rates it should determine, and they are solved for",
                        v[worst]
                    ),
                ));
            }
            load(&mut self.inputs, &y, &mut cs);
            let left = (0..cs.len())
                .map(|k| cs.velocity(k).abs())
                .fold(0.0, f64::max);
            if left > 1e-9 * vscale {
                return Err(fail(
                    &cs,
                    worst,
                    "the rates it leaves free cannot satisfy it".into(),
                ));
            }
        }
        self.initial = y;
        self.constraints = Some(cs);
        Ok(())
    }

    /// Projects (t, y) back onto the constraints — positions, then rates — when it
    /// has drifted more than the tolerance; returns whether it moved the state.
    pub fn project(&mut self, t: f64, y: &mut [f64]) -> bool {
        let n = self.n;
        let Some(mut cs) = self.constraints.take() else {
            return false;
        };
        let tol = crate::constraints::PROJECTION_TOLERANCE;
        let mut moved = false;
        let holonomic = cs.holonomic.clone();
        let every: Vec<usize> = (0..n).collect();
        for _ in 0..4 {
            self.inputs[0] = t;
            self.inputs[1..1 + 2 * n].copy_from_slice(&y[..2 * n]);
            cs.eval(&self.inputs);
            let r: Vec<f64> = (0..holonomic.len()).map(|h| cs.position(h)).collect();
            let scale = 1.0 + y[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if r.iter().all(|v| v.abs() <= tol * scale)
                || !cs.correct(&holonomic, &every, &r, &mut y[..n])
            {
                break;
            }
            moved = true;
        }
        self.inputs[1..1 + 2 * n].copy_from_slice(&y[..2 * n]);
        cs.eval(&self.inputs);
        let all: Vec<usize> = (0..cs.len()).collect();
        let v: Vec<f64> = all.iter().map(|&k| cs.velocity(k)).collect();
        let scale = 1.0 + y[n..2 * n].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if v.iter().any(|x| x.abs() > tol * scale) && cs.correct(&all, &every, &v, &mut y[n..2 * n])
        {
            moved = true;
        }
        self.constraints = Some(cs);
        moved
    }

    /// The constraints' names, in the order of their CSV columns.
    pub fn constraint_names(&self) -> Vec<String> {
        self.constraints
            .as_ref()
            .map_or_else(Vec::new, |c| c.names.clone())
    }

    /// λ of the last evaluation and the residuals at (t, y), per constraint:
    /// `out` gets λ₁, g₁, λ₂, g₂, …
    pub fn constraint_values(&mut self, t: f64, y: &[f64], out: &mut Vec<f64>) {
        let n = self.n;
        if let Some(cs) = &mut self.constraints {
            self.inputs[0] = t;
            self.inputs[1..1 + 2 * n].copy_from_slice(&y[..2 * n]);
            cs.eval(&self.inputs);
            for k in 0..cs.len() {
                out.push(cs.lambda[k]);
                out.push(cs.residual(k));
            }
        }
    }

    /// The normal forces N of the friction joints for the q̈ just solved.
    fn eval_normals(&mut self) {
        let n = self.n;
        self.inputs[1 + 2 * n..1 + 3 * n].copy_from_slice(&self.qdd);
        self.normals
            .eval(&self.inputs, &mut self.normals_regs, &mut self.normal_out);
    }

    /// Solves the dynamics at (t, y): q̈ consistent with the friction modes (the
    /// sign of N for the lecture's model, |R| for the journal bearing).
    pub fn accelerations(&mut self, t: f64, y: &[f64]) -> Result<(), SimError> {
        self.evaluations += 1;
        if self.frictions.is_empty() {
            return self.solve_accelerations(t, y);
        }
        self.load_state(t, y);
        let k = self.frictions.len();
        // the joint whose normal force (or its sign) was still changing
        let mut unsettled = 0;
        for _ in 0..60 {
            self.solve_accelerations(t, y)?;
            self.eval_normals();
            let mut consistent = true;
            for j in 0..k {
                let nval = self.normal_out[j];
                let f = &mut self.frictions[j];
                if f.resultant {
                    let new = nval.abs();
                    if (new - f.normal).abs() > 1e-12 * (1.0 + new.abs()) {
                        consistent = false;
                        unsettled = j;
                    }
                    f.normal = new;
                } else {
                    f.normal = nval;
                    if matches!(f.mode, Mode::Slide(_)) && nval * f.sigma < 0.0 {
                        f.sigma = -f.sigma;
                        consistent = false;
                        unsettled = j;
                    }
                }
            }
            if consistent {
                return Ok(());
            }
        }
        let joint = self.frictions[unsettled].joint.clone();
        Err(SimError::InconsistentFriction { joint, t })
    }

    /// The ODE right-hand side: y = [q, q̇, W_nc], ẏ = [q̇, q̈, P_nc].
    pub fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError> {
        let n = self.n;
        self.accelerations(t, y)?;
        dy[..n].copy_from_slice(&y[n..2 * n]);
        dy[n..2 * n].copy_from_slice(&self.qdd);
        dy[2 * n] = if self.recursive_active {
            // the state is in `inputs` already; no friction, so no q̈ in the power
            let mut p = [0.0];
            self.power.eval(&self.inputs, &mut self.power_regs, &mut p);
            p[0]
        } else if self.power_in_main && self.native.is_some() {
            self.mf[if self.solved_in_program {
                3 * n
            } else {
                n * n + n
            }]
        } else if self.power_in_main {
            let mut p = [0.0];
            self.main.eval_rest(&mut self.main_regs, &mut p);
            p[0]
        } else {
            let mut p = [0.0];
            self.inputs[1 + 2 * n..1 + 3 * n].copy_from_slice(&self.qdd);
            self.power.eval(&self.inputs, &mut self.power_regs, &mut p);
            p[0]
        };
        if let Some(cs) = &self.constraints {
            // the constraint forces −Aᵀ λ work at the rate −λ·(A q̇) (zero unless
            // a constraint changes with time)
            let mut p = 0.0;
            for k in 0..cs.len() {
                let aq: f64 = (0..n).map(|i| cs.a(k, i) * y[n + i]).sum();
                p -= cs.lambda[k] * aq;
            }
            dy[2 * n] += p;
        }
        if let Some(bad) = dy.iter().position(|v| !v.is_finite()) {
            let what = if bad < n {
                format!("the rate of `{}`", self.coordinates[bad])
            } else if bad < 2 * n {
                format!("the acceleration of `{}`", self.coordinates[bad - n])
            } else {
                "the power of the nonconservative forces".to_string()
            };
            return Err(SimError::NotFinite {
                what,
                t,
                state: self.describe_state(y),
            });
        }
        Ok(())
    }

    /// T and V at (t, y).
    pub fn energies(&mut self, t: f64, y: &[f64]) -> (f64, f64) {
        self.load_state(t, y);
        let mut out = [0.0; 2];
        self.energy
            .eval(&self.inputs, &mut self.energy_regs, &mut out);
        if self.tree_only {
            if let Some(r) = &mut self.recursive {
                out[0] = r
                    .kinetic_energy(&self.inputs, &mut self.qdd)
                    .unwrap_or(f64::NAN);
            }
        }
        (out[0], out[1])
    }

    /// Joint reactions ([`System::reaction_components`] per joint) for the last
    /// solved q̈ at (t, y).
    pub fn reaction_forces(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        let n = self.n;
        self.load_state(t, y);
        if self.tree_only {
            let c = self.reaction_components;
            if let Some(r) = &mut self.recursive {
                let ok = r
                    .joint_forces(&self.inputs, &mut self.qdd, &mut self.body_forces)
                    .is_ok();
                for (j, &body) in self.joint_children.iter().enumerate() {
                    let f = if ok {
                        self.body_forces[body]
                    } else {
                        [f64::NAN; 3]
                    };
                    out[j * c..(j + 1) * c].copy_from_slice(&f[..c]);
                }
            }
            return;
        }
        self.inputs[1 + 2 * n..1 + 3 * n].copy_from_slice(&self.qdd);
        self.reactions
            .eval(&self.inputs, &mut self.reactions_regs, out);
    }

    /// Can friction joint `j` hold at (t, y) if locked? Returns (τ, μ e |N|).
    pub fn holding_check(&mut self, t: f64, y: &[f64], j: usize) -> Result<(f64, f64), SimError> {
        let saved = self.frictions[j].mode;
        self.frictions[j].mode = Mode::Stick;
        let r = self.accelerations(t, y);
        self.frictions[j].mode = saved;
        r?;
        let f = &self.frictions[j];
        let cap = f.static_capacity * self.normal_out[j].abs();
        Ok((self.holding[j], cap))
    }

    /// Does the system have constraints?
    pub fn is_constrained(&self) -> bool {
        self.constraints.is_some()
    }

    /// Would locking friction joint `j` at (t, y) repeat the constraints — is its
    /// relative rate's gradient J (nearly) a combination of the rows of A?
    pub fn lock_repeats_constraints(&mut self, t: f64, y: &[f64], j: usize) -> bool {
        let n = self.n;
        let Some(mut cs) = self.constraints.take() else {
            return false;
        };
        self.load_state(t, y);
        self.eval_locks();
        cs.eval(&self.inputs);
        let jac: Vec<f64> = self.lock_out[j * (n + 2)..j * (n + 2) + n].to_vec();
        let rest = cs.off_rows(&jac);
        self.constraints = Some(cs);
        let size = jac.iter().map(|v| v * v).sum::<f64>().sqrt();
        rest <= 1e-7 * size
    }

    /// The direction (±1) in which friction joint `j`, at rest at (t, y) but
    /// unable to lock, slides on: the sign s for which its relative acceleration
    /// with friction opposing s has the sign of s (the first consistent one, or
    /// the sign of the acceleration when neither is).
    pub fn passing_direction(&mut self, t: f64, y: &[f64], j: usize) -> Result<i8, SimError> {
        let saved = self.frictions[j].mode;
        let mut first = None;
        for s in [1i8, -1] {
            self.frictions[j].mode = Mode::Slide(s);
            let r = self.accelerations(t, y);
            if let Err(e) = r {
                self.frictions[j].mode = saved;
                return Err(e);
            }
            let a = self.relative_acceleration(j);
            if a * f64::from(s) > 0.0 {
                self.frictions[j].mode = saved;
                return Ok(s);
            }
            first.get_or_insert(if a < 0.0 { -1 } else { 1 });
        }
        self.frictions[j].mode = saved;
        Ok(first.unwrap_or(1))
    }

    /// The relative acceleration ω̇_rel = J q̈ + φ̈_rel(q̈ = 0) of friction joint
    /// `j` for the q̈ last solved (at the loaded state).
    fn relative_acceleration(&mut self, j: usize) -> f64 {
        let n = self.n;
        self.eval_locks();
        let base = j * (n + 2);
        let jq: f64 = (0..n).map(|i| self.lock_out[base + i] * self.qdd[i]).sum();
        jq + self.lock_out[base + n]
    }

    /// The sign(…) and abs(…) terms of M and f, as text.
    pub fn switch_labels(&self) -> &[String] {
        &self.switch_labels
    }

    /// The signs (−1, 0, 1) of the arguments of [`System::switch_labels`] at (t, y).
    pub fn switch_signs(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        self.load_state(t, y);
        self.switches.eval(&self.inputs, &mut self.switch_regs, out);
        for v in out.iter_mut() {
            *v = sym::sign(*v);
        }
    }

    /// The effort a stuck friction joint `j` holds (moment in a pin, force in a
    /// slider) at the last evaluation; 0 while it slides.
    pub fn holding_effort(&self, j: usize) -> f64 {
        match self.frictions.get(j) {
            Some(f) if f.mode == Mode::Stick => self.holding[j],
            _ => 0.0,
        }
    }

    /// The normal force of friction joint `j` at the last evaluation.
    pub fn normal_force(&self, j: usize) -> f64 {
        self.normal_out.get(j).copied().unwrap_or(0.0)
    }
}

/// The sign(…) and abs(…) nodes of `exprs` with their arguments, each once, in a
/// deterministic order.
fn discontinuities(cx: &sym::Context, exprs: &[Id]) -> Vec<(Id, Id)> {
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    let mut stack: Vec<Id> = exprs.iter().rev().copied().collect();
    while let Some(e) = stack.pop() {
        if !seen.insert(e) {
            continue;
        }
        if let sym::Node::Fun(sym::Func::Sign | sym::Func::Abs, arg) = cx.node(e) {
            out.push((e, *arg));
        }
        stack.extend(cx.children(e).iter().rev());
    }
    out
}

fn first_unvalued(model: &Model, e: Id, values: &HashMap<SymId, f64>) -> Option<String> {
    model
        .cx
        .free_symbols(e)
        .into_iter()
        .find(|s| {
            !values.contains_key(s) && !matches!(model.cx.symbol(*s).kind, SymbolKind::Constant(_))
        })
        .map(|s| model.cx.symbol(s).name.clone())
}

/// `v` as an exact number (its shortest decimal representation, read exactly).
fn exact_number(model: &mut Model, v: f64) -> Id {
    let text = format!("{:?}", v.abs());
    match sym::Rational::parse_decimal(&text) {
        Some(q) => {
            let q = if v < 0.0 { q.neg() } else { q };
            model.cx.num(q)
        }
        // not representable as a decimal (never for finite values): keep the float's
        // value through a fraction of big integers
        None => model.cx.num(sym::Rational::ZERO),
    }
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
