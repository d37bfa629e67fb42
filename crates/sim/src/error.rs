//! Errors of compilation and simulation: what, when and where.

/// The model cannot be simulated as given (before any step is taken).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// A parameter (or other symbol) has no numeric value.
    #[error("`{name}` has no value: give one in the model (`parameter {name} = …`) or with `--set {name}=…`")]
    MissingValue {
        /// The symbol.
        name: String,
    },
    /// An input has no definition.
    #[error("input `{name}` has no definition: give one in the model (`input {name} = …`) or with `--input {name}=EXPR`")]
    MissingInput {
        /// The input.
        name: String,
    },
    /// A `--set`, `--init` or `--input` names nothing in the model.
    #[error("`{name}` is not {what} of the model{hint}")]
    UnknownName {
        /// The name given.
        name: String,
        /// What was expected (parameter, coordinate, input).
        what: &'static str,
        /// A suggestion, with leading punctuation, or empty.
        hint: String,
    },
    /// A value is not a finite number.
    #[error("{what} is not a finite number")]
    NotFinite {
        /// What it is.
        what: String,
    },
    /// The values given break one of the model's value rules (a mass ≤ 0, a
    /// negative stiffness, friction coefficient, radius, …).
    #[error("{0}")]
    BrokenRule(mech::BrokenRule),
    /// A constraint cannot be met (or repeats others) at the initial state.
    #[error("constraint `{name}`: {problem}")]
    Constraint {
        /// The constraint.
        name: String,
        /// Its statement.
        origin: Option<mech::Origin>,
        /// What is wrong.
        problem: String,
    },
    /// A contact cannot start as given (its gap is negative: penetrated).
    #[error("contact `{name}`: {problem}")]
    Contact {
        /// The contact.
        name: String,
        /// Its statement.
        origin: Option<mech::Origin>,
        /// What is wrong.
        problem: String,
    },
    /// The recursive right-hand side was asked for a model that is not a tree.
    #[error("the recursive right-hand side needs a tree of joints: {reason}; use `--rhs dense`")]
    NotATree {
        /// Why the model is not one.
        reason: String,
    },
    /// An expression could not be compiled.
    #[error("cannot compile {what}: {message}")]
    Compile {
        /// What was being compiled.
        what: String,
        /// Why not.
        message: String,
    },
}

fn advice(stiff_solver: bool) -> &'static str {
    if stiff_solver {
        "the equations may be singular or discontinuous here"
    } else {
        "the problem may be stiff (try --method radau5) or singular"
    }
}

fn budget_advice(stiff_solver: bool) -> &'static str {
    if stiff_solver {
        ""
    } else {
        "; if the problem is stiff, --method radau5 takes longer steps"
    }
}

fn stall_cause(switch: &Option<String>, stiff_solver: bool) -> String {
    match switch {
        Some(s) => format!(
            ": `{s}` switches back and forth. A force written with sign(…) or abs(…) chatters where its argument stays at zero: for Coulomb friction use a `friction` statement, which models sticking, or smooth the switch (e.g. v/sqrt(v^2 + v0^2) for sign(v))"
        ),
        None => format!("; {}", advice(stiff_solver)),
    }
}

/// The simulation stopped: why, at which time, in which state.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// M q̈ = f could not be solved.
    #[error("singular mass matrix at t = {t} (state {state})")]
    SingularMassMatrix {
        /// Time.
        t: f64,
        /// The state, printed as `name = value` pairs.
        state: String,
    },
    /// A NaN or infinity appeared.
    #[error("{what} is not finite at t = {t} (state {state})")]
    NotFinite {
        /// What became non-finite.
        what: String,
        /// Time.
        t: f64,
        /// The state.
        state: String,
    },
    /// M is not positive definite (a negative mass or inertia, or a model whose
    /// kinetic energy can be negative).
    #[error("the mass matrix is not positive definite at t = {t} (state {state}): the kinetic energy can be negative; check the signs of masses and inertias")]
    NotPositiveDefinite {
        /// Time.
        t: f64,
        /// The state.
        state: String,
    },
    /// The step size fell below its floor.
    #[error("step size {h:e} fell below its floor at t = {t} (state {state}): {}", advice(*.stiff_solver))]
    StepSizeTooSmall {
        /// Time.
        t: f64,
        /// The last step size tried.
        h: f64,
        /// The state.
        state: String,
        /// Was the method already the stiff solver (so that it is not advised)?
        stiff_solver: bool,
    },
    /// The integration stopped making progress: many steps, almost no time.
    #[error("the integration stalls at t = {t}: {steps} steps advanced t by only {advance:.3e}{}", stall_cause(.switch, *.stiff_solver))]
    Stalled {
        /// Time.
        t: f64,
        /// Steps taken in the window that showed it.
        steps: u64,
        /// How far those steps advanced t.
        advance: f64,
        /// The discontinuous term that switches back and forth, when one does.
        switch: Option<String>,
        /// Was the method already the stiff solver?
        stiff_solver: bool,
    },
    /// A smooth run whose steps, as long as they have been, would take it past
    /// its step budget before the end time.
    #[error("at t = {t} the steps average {mean_step:.3e}: reaching t_end = {t_end} would take about {needed:.2e} more steps, over the limit of {limit:.0e}; --max-steps raises the limit (or a shorter --t-end){}", budget_advice(*.stiff_solver))]
    StepBudget {
        /// Time.
        t: f64,
        /// The mean step of the last window.
        mean_step: f64,
        /// Steps still needed at that pace.
        needed: f64,
        /// The steps allowed.
        limit: f64,
        /// The end time asked for.
        t_end: f64,
        /// Was the method already the stiff solver?
        stiff_solver: bool,
    },
    /// A friction joint (or a contact) switches mode many times in a very short time.
    #[error("`{joint}` switched between its modes (sticking and sliding, or resting and open) {events} times within Δt = {window:.3e} before t = {t}: the motion chatters; a smaller friction coefficient or a stiffer model of the contact avoids it")]
    Chattering {
        /// The joint.
        joint: String,
        /// Time.
        t: f64,
        /// Events counted.
        events: usize,
        /// The time they spanned.
        window: f64,
    },
    /// The run reached its limit of steps.
    #[error("stopped after {limit} steps at t = {t}, the limit set for this run")]
    TooManySteps {
        /// Time.
        t: f64,
        /// The limit.
        limit: u64,
    },
    /// Too many mode switches in a short time (chattering).
    #[error("more than {limit} events (friction, contacts): stopped at t = {t} (chattering?)")]
    TooManyEvents {
        /// Time.
        t: f64,
        /// The limit.
        limit: usize,
    },
    /// Neither sign of the normal force gives a consistent sliding motion.
    #[error("no consistent sliding motion at joint `{joint}` at t = {t} (the friction is too large for this configuration)")]
    InconsistentFriction {
        /// The joint.
        joint: String,
        /// Time.
        t: f64,
    },
    /// More contacts touch at one instant than the mode search takes.
    #[error("{count} contacts touch at t = {t} (at `{contact}`): more than {limit} at one instant are not solved")]
    TooManyContacts {
        /// One of them.
        contact: String,
        /// How many.
        count: usize,
        /// The most taken.
        limit: usize,
        /// Time.
        t: f64,
    },
    /// No mode of the touching contacts is consistent (friction too large for
    /// the configuration, as in Painlevé's paradox).
    #[error("no consistent motion of the contacts touching at `{contact}` at t = {t}: none of their modes (open, resting, stuck, sliding) agrees with the signs it assumes")]
    InconsistentContact {
        /// The contact whose event it was.
        contact: String,
        /// Time.
        t: f64,
    },
    /// Writing output failed.
    #[error("cannot write output: {0}")]
    Output(String),
    /// Stopped on request ([`crate::Options::interrupt`]).
    #[error("interrupted at t = {t}")]
    Interrupted {
        /// Time reached.
        t: f64,
    },
}
