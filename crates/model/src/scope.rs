//! What each name of a model stands for, what kind of quantity it is, and the
//! building of expressions that may only depend on some kinds: a potential on the
//! coordinates, a mass on nothing that changes, a force on anything but the
//! accelerations. `let` definitions and parameter values are resolved here, in
//! dependency order, with cycles reported.

use crate::clauses::Expr;
use crate::error::ModelError;
use crate::source::{Source, R};
use std::collections::HashMap;
use std::ops::Range;
use sym::{suggest, Context, Id};

/// Kinds of quantity, as bits: the class of an expression is the union of the
/// classes of its names.
pub(crate) mod class {
    /// Numbers, parameters, constants.
    pub const CONST: u8 = 1;
    /// Time `t`.
    pub const TIME: u8 = 2;
    /// Generalized coordinates q.
    pub const COORD: u8 = 4;
    /// Rates q̇.
    pub const RATE: u8 = 8;
    /// Accelerations q̈.
    pub const ACCEL: u8 = 16;
    /// Inputs f(t) and their rates.
    pub const INPUT: u8 = 32;
    /// Everything.
    pub const ANY: u8 = CONST | TIME | COORD | RATE | ACCEL | INPUT;
    /// What changes with time.
    pub const VARYING: u8 = TIME | COORD | RATE | ACCEL | INPUT;

    /// The words for the classes in `bits`, for messages.
    pub fn describe(bits: u8) -> String {
        let words: Vec<&str> = [
            (TIME, "time"),
            (COORD, "coordinates"),
            (RATE, "rates"),
            (ACCEL, "accelerations"),
            (INPUT, "inputs"),
        ]
        .iter()
        .filter(|(b, _)| bits & b != 0)
        .map(|&(_, w)| w)
        .collect();
        words.join(" or ")
    }
}

/// Where an expression is used: what it may depend on, and how to say so.
pub(crate) struct Role {
    /// "a potential", "a mass", …
    pub what: &'static str,
    /// Classes it may depend on.
    pub allowed: u8,
    /// What to do instead.
    pub hint: &'static str,
}

use class::{CONST, COORD, INPUT, RATE, TIME};

const CONSTANTS_ONLY: &str = "it is a constant: write it with numbers and parameters";
const MOTION: &str = "positions, angles and directions depend on the coordinates, time and inputs, not on rates or accelerations";

pub(crate) const PARAMETER_VALUE: Role = Role {
    what: "a parameter's value",
    allowed: CONST,
    hint: CONSTANTS_ONLY,
};
pub(crate) const INITIAL_VALUE: Role = Role {
    what: "an initial value",
    allowed: CONST,
    hint: CONSTANTS_ONLY,
};
pub(crate) const INPUT_DEFINITION: Role = Role {
    what: "an input's definition",
    allowed: CONST | TIME,
    hint: "an input is a function of time `t` and the parameters",
};
pub(crate) const MASS: Role = Role {
    what: "a mass",
    allowed: CONST,
    hint: "masses and moments of inertia are constants: numbers and parameters",
};
pub(crate) const INERTIA: Role = Role {
    what: "a moment of inertia",
    allowed: CONST,
    hint: "masses and moments of inertia are constants: numbers and parameters",
};
pub(crate) const POSITION: Role = Role {
    what: "a position",
    allowed: CONST | TIME | COORD | INPUT,
    hint: MOTION,
};
pub(crate) const ANGLE: Role = Role {
    what: "an angle",
    allowed: CONST | TIME | COORD | INPUT,
    hint: MOTION,
};
pub(crate) const DIRECTION: Role = Role {
    what: "a direction",
    allowed: CONST | TIME | COORD | INPUT,
    hint: MOTION,
};
pub(crate) const GRAVITY: Role = Role {
    what: "gravity",
    allowed: CONST,
    hint:
        "gravity is a uniform, constant field: give g and its direction with numbers and parameters",
};
pub(crate) const STIFFNESS: Role = Role {
    what: "a stiffness",
    allowed: CONST,
    hint: CONSTANTS_ONLY,
};
pub(crate) const FREE_LENGTH: Role = Role {
    what: "a free length",
    allowed: CONST,
    hint: CONSTANTS_ONLY,
};
pub(crate) const DAMPING: Role = Role {
    what: "a damping coefficient",
    allowed: CONST,
    hint: CONSTANTS_ONLY,
};
pub(crate) const FRICTION_COEFFICIENT: Role = Role {
    what: "a friction coefficient",
    allowed: CONST,
    hint: CONSTANTS_ONLY,
};
pub(crate) const RADIUS: Role = Role {
    what: "a pin radius",
    allowed: CONST,
    hint: CONSTANTS_ONLY,
};
pub(crate) const SPRING_MEASURE: Role = Role {
    what: "what a spring stretches",
    allowed: CONST | COORD,
    hint: "a spring's energy k(s - L0)^2/2 depends on the coordinates only; for an anchor that moves, use `between` two points",
};
pub(crate) const POTENTIAL: Role = Role {
    what: "a potential",
    allowed: CONST | COORD,
    hint: "a potential energy V(q) depends only on the coordinates and parameters; write a force that depends on rates or time with `force`",
};
pub(crate) const DAMPER_MEASURE: Role = Role {
    what: "what a damper acts on",
    allowed: CONST | TIME | COORD | INPUT,
    hint: "a damper resists the rate of a measure s(q, t): write the measure, not its rate",
};
pub(crate) const CONSTRAINT: Role = Role {
    what: "a constraint on positions",
    allowed: CONST | TIME | COORD | INPUT,
    hint: "a constraint g(q, t) = 0 holds positions; one on rates is written `constraint NAME: rate …`",
};
pub(crate) const RATE_CONSTRAINT: Role = Role {
    what: "a constraint on rates",
    allowed: CONST | TIME | COORD | RATE | INPUT,
    hint: "a constraint on rates is linear in them; accelerations follow from the equations",
};
pub(crate) const CONTACT_GAP: Role = Role {
    what: "a contact's gap",
    allowed: CONST | TIME | COORD | INPUT,
    hint: "a gap is a distance of the configuration, g(q, t) ≥ 0: it may not depend on rates or accelerations",
};
pub(crate) const RESTITUTION: Role = Role {
    what: "a coefficient of restitution",
    allowed: CONST,
    hint: CONSTANTS_ONLY,
};
pub(crate) const POINT_VALUE: Role = Role {
    what: "a value of the operating point",
    allowed: CONST,
    hint: "give numbers, parameters or pi: `--about theta=pi`",
};
pub(crate) const OUTPUT: Role = Role {
    what: "an output",
    allowed: CONST | TIME | COORD | RATE | INPUT,
    hint:
        "outputs may depend on the coordinates, their rates, inputs and time, not on accelerations",
};
pub(crate) const FORCE: Role = Role {
    what: "a force",
    allowed: CONST | TIME | COORD | RATE | INPUT,
    hint: "applied forces may depend on coordinates, rates, time and inputs, not on accelerations",
};
pub(crate) const MOMENT: Role = Role {
    what: "a moment",
    allowed: CONST | TIME | COORD | RATE | INPUT,
    hint: "applied moments may depend on coordinates, rates, time and inputs, not on accelerations",
};

/// What one name stands for.
#[derive(Clone, Debug)]
pub(crate) struct Entry {
    /// What the name builds to: its symbol, or for a `let` that changes with time
    /// its definition (so that derivatives see through it).
    pub id: Id,
    /// The classes it depends on.
    pub class: u8,
    /// How to name it in a message: "a parameter", "the rate of `x`", …
    pub what: String,
    /// For a `let`, the line of its definition.
    pub let_line: Option<usize>,
}

/// The names of a model's symbols.
#[derive(Clone, Debug, Default)]
pub(crate) struct Scope {
    pub entries: HashMap<String, Entry>,
}

impl Scope {
    /// Adds a name.
    pub fn insert(&mut self, name: &str, id: Id, class: u8, what: impl Into<String>) {
        self.entries.insert(
            name.to_string(),
            Entry {
                id,
                class,
                what: what.into(),
                let_line: None,
            },
        );
    }

    /// The class of an expression from the classes of its names (unknown names
    /// are reported when it is built).
    pub fn class_of(&self, e: &Expr) -> u8 {
        e.names()
            .iter()
            .filter_map(|(n, _)| self.entries.get(*n))
            .fold(0, |c, x| c | x.class)
    }

    fn unknown_symbol(&self, src: &Source, name: &str, span: Range<usize>) -> ModelError {
        let hint = if crate::clauses::CLAUSES.contains(&name) {
            format!("`{name}` is a keyword; a clause cannot be inside parentheses")
        } else {
            match suggest(name, self.entries.keys().map(String::as_str)) {
                Some(s) => format!("did you mean `{s}`?"),
                None => format!("declare it, e.g. `parameter {name} = 1`"),
            }
        };
        src.err(
            span,
            format!("unknown symbol `{name}`"),
            "not declared",
            Some(hint),
        )
    }

    /// Checks the names and calls of `e` against `role`, then builds it.
    pub fn build(&self, src: &Source, cx: &mut Context, e: &Expr, role: &Role) -> R<Id> {
        for (name, span) in e.ast.calls() {
            let span = span.start + e.offset..span.end + e.offset;
            if sym::is_function_name(name) {
                continue;
            }
            return Err(match self.entries.get(name) {
                Some(x) => src.err(
                    span,
                    format!("`{name}` is {}, not a function", x.what),
                    "not a function",
                    Some(format!(
                        "for a product write `{name}*(…)`; if a clause keyword such as `at` is missing before `(`, add it"
                    )),
                ),
                None => {
                    let hint = match suggest(name, sym::FUNCTION_NAMES.split(", ")) {
                        Some(s) => format!("did you mean `{s}`?"),
                        None => format!("known functions: {}", sym::FUNCTION_NAMES),
                    };
                    src.err(
                        span,
                        format!("unknown function `{name}`"),
                        "not a function",
                        Some(hint),
                    )
                }
            });
        }
        for (name, span) in e.names() {
            let Some(x) = self.entries.get(name) else {
                return Err(self.unknown_symbol(src, name, span));
            };
            let bad = x.class & !role.allowed;
            if bad != 0 {
                let message = match x.let_line {
                    Some(line) => format!(
                        "{} may not depend on {}: `{name}` does, through its definition on line {line}",
                        role.what,
                        class::describe(bad)
                    ),
                    None => format!(
                        "{} may not depend on {}: `{name}` is {}",
                        role.what,
                        class::describe(bad),
                        x.what
                    ),
                };
                return Err(src.err(
                    span,
                    message,
                    "not allowed here",
                    Some(role.hint.to_string()),
                ));
            }
        }
        cx.build(&e.ast, &mut |cx, name, _| match self.entries.get(name) {
            Some(x) => Ok(x.id),
            // checked above; a name can only be missing here if the tree changed
            None => Ok(cx.undefined()),
        })
        .map_err(|err| {
            let sp = err.span.start + e.offset..err.span.end + e.offset;
            src.err(sp, err.message.clone(), "here", err.hint.clone())
        })
    }
}

/// A name defined by an expression: a `let`, or a parameter with a value.
pub(crate) struct Definition<'d> {
    pub name: &'d str,
    /// The defining expression (a parameter may have none).
    pub value: Option<&'d Expr>,
    pub is_let: bool,
}

/// The definitions in dependency order (each after every definition it uses),
/// declaration order otherwise; a cycle is an error at the reference that closes it.
pub(crate) fn dependency_order(src: &Source, defs: &[Definition]) -> R<Vec<usize>> {
    let index: HashMap<&str, usize> = defs.iter().enumerate().map(|(i, d)| (d.name, i)).collect();
    let deps: Vec<Vec<(usize, Range<usize>)>> = defs
        .iter()
        .map(|d| {
            d.value.map_or_else(Vec::new, |v| {
                v.names()
                    .into_iter()
                    .filter_map(|(n, sp)| index.get(n).map(|&j| (j, sp)))
                    .collect()
            })
        })
        .collect();
    // 0 unvisited, 1 on the stack, 2 done; an explicit stack, so that a long chain
    // of definitions cannot exhaust the call stack
    let mut state = vec![0u8; defs.len()];
    let mut order = Vec::with_capacity(defs.len());
    for root in 0..defs.len() {
        if state[root] != 0 {
            continue;
        }
        let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
        state[root] = 1;
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            if let Some((dep, span)) = deps[node].get(*next).cloned() {
                *next += 1;
                match state[dep] {
                    0 => {
                        state[dep] = 1;
                        stack.push((dep, 0));
                    }
                    1 => {
                        let from = stack.iter().position(|&(n, _)| n == dep).unwrap_or(0);
                        let mut path: Vec<&str> =
                            stack[from..].iter().map(|&(n, _)| defs[n].name).collect();
                        path.push(defs[dep].name);
                        let what = if defs[dep].is_let { "let" } else { "parameter" };
                        return Err(src.err(
                            span,
                            format!(
                                "`{}` is defined in terms of itself: {}",
                                defs[dep].name,
                                path.join(" → ")
                            ),
                            "circular",
                            Some(format!(
                                "a {what} may use only names whose definitions do not come back to it"
                            )),
                        ));
                    }
                    _ => {}
                }
            } else {
                state[node] = 2;
                order.push(node);
                stack.pop();
            }
        }
    }
    Ok(order)
}
