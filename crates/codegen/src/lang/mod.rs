//! The five target languages, one type each behind one trait, [`Target`] (after
//! the targets of Symbolics.jl's `build_function`): the language is chosen once,
//! in [`Language::target`], and never matched on again.
//!
//! What every language shares is written here once: the walk over a compiled
//! program's listing (one temporary per instruction, so common subexpressions
//! are computed once), number literals, the module's names, sizes and the
//! layout of the Jacobian program, and the order of the six functions. Each
//! language's file holds only what differs: the syntax of a binding, a call, a
//! power and an array element, its comments, the frame of each function and
//! file, and the usage example.

pub(crate) mod c;
mod julia;
mod matlab;
mod python;
mod rust;

use crate::{CodegenError, File, Slot, System};
use sim::{Function, Instruction, Operand, Program};
use std::fmt::Write;

/// A language code is generated in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Language {
    /// C99: a header, a source and an example program (link with `-lm`).
    C,
    /// Rust: a module with no dependencies and an example `main.rs`.
    Rust,
    /// Python 3 with NumPy: a module and an example script.
    Python,
    /// Julia: a module and an example script.
    Julia,
    /// MATLAB or GNU Octave: one function file per function and an example script.
    Matlab,
}

impl Language {
    /// Every language, in the order the CLI lists them.
    pub const ALL: [Language; 5] = [
        Language::C,
        Language::Rust,
        Language::Python,
        Language::Julia,
        Language::Matlab,
    ];

    /// The name the CLI takes (`c`, `rust`, `python`, `julia`, `matlab`).
    pub fn name(self) -> &'static str {
        self.target().syntax().names[0]
    }

    /// The language called `name` (see [`Language::name`]; `octave` is MATLAB).
    ///
    /// ```
    /// use codegen::Language;
    /// assert_eq!(Language::from_name("octave"), Some(Language::Matlab));
    /// assert_eq!(Language::from_name("c").map(Language::name), Some("c"));
    /// assert_eq!(Language::from_name("fortran"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<Language> {
        let name = name.to_ascii_lowercase();
        Language::ALL
            .into_iter()
            .find(|l| l.target().syntax().names.contains(&name.as_str()))
    }

    /// The printer of this language: the one place the language is matched on.
    pub(crate) fn target(self) -> &'static dyn Target {
        match self {
            Language::C => &c::C,
            Language::Rust => &rust::Rust,
            Language::Python => &python::Python,
            Language::Julia => &julia::Julia,
            Language::Matlab => &matlab::Matlab,
        }
    }
}

/// The literal pieces of a language's syntax, with the most common form as
/// the default.
pub(crate) struct Syntax {
    /// Every name the language is known by, in lower case; the first is the
    /// one the CLI takes.
    pub(crate) names: &'static [&'static str],
    /// What starts a line comment.
    pub(crate) comment: &'static str,
    /// The literals of NaN and +∞.
    pub(crate) non_finite: [&'static str; 2],
    /// What follows a number literal (Rust types it).
    pub(crate) literal_suffix: &'static str,
    /// What declares a temporary (`const double `, `let `) and what ends a statement.
    pub(crate) statement: [&'static str; 2],
    /// How an array element is written: the brackets and the first index.
    pub(crate) element: (char, char, usize),
}

impl Syntax {
    /// A language called `names`, with `comment` comments and the defaults.
    const fn new(names: &'static [&'static str], comment: &'static str) -> Syntax {
        Syntax {
            names,
            comment,
            non_finite: ["NaN", "Inf"],
            literal_suffix: "",
            statement: ["", ""],
            element: ('[', ']', 0),
        }
    }

    const fn non_finite(self, nan: &'static str, infinity: &'static str) -> Syntax {
        Syntax {
            non_finite: [nan, infinity],
            ..self
        }
    }

    const fn statements(self, declaration: &'static str, terminator: &'static str) -> Syntax {
        Syntax {
            statement: [declaration, terminator],
            ..self
        }
    }

    const fn elements(self, open: char, close: char, first: usize) -> Syntax {
        Syntax {
            element: (open, close, first),
            ..self
        }
    }

    const fn literal_suffix(self, suffix: &'static str) -> Syntax {
        Syntax {
            literal_suffix: suffix,
            ..self
        }
    }

    /// `array[i]`, `i` counted from 0.
    pub(crate) fn element(&self, array: &str, i: usize) -> String {
        let (open, close, first) = self.element;
        format!("{array}{open}{}{close}", i + first)
    }
}

/// How one language writes code: its syntax, the forms of the operations a
/// listing is made of that differ (with the most common as the default), and
/// the frame of each function and file.
pub(crate) trait Target: Sync {
    /// The literal pieces of its syntax.
    fn syntax(&self) -> &'static Syntax;
    /// aᵏ for an integer k.
    fn powi(&self, a: &str, k: i32) -> String {
        format!("{a}^{}", int_literal(k))
    }
    /// aᵏ for a fractional k (`k` already a literal).
    fn powf(&self, a: &str, k: &str) -> String {
        format!("{a}^{k}")
    }
    /// f(a).
    fn call(&self, f: Function, a: &str) -> String {
        format!("{}({a})", math_name(f))
    }
    /// The array a function's listing stores its outputs into.
    fn output_array(&self, kernel: Kernel) -> String {
        kernel.array().into()
    }
    /// The function computing `kernel` around its listing `body`.
    fn function(&self, m: &Module, kernel: Kernel, body: &str) -> String;
    /// Every file of the module, given each function's text (in the order of
    /// [`Kernel::ALL`]), and the usage example.
    fn files(&self, m: &Module, functions: &[String]) -> Vec<File>;
}

/// The conventional name of a function (C, Julia, MATLAB).
fn math_name(f: Function) -> &'static str {
    match f {
        Function::Sqrt => "sqrt",
        Function::Sin => "sin",
        Function::Cos => "cos",
        Function::Tan => "tan",
        Function::Exp => "exp",
        Function::Ln => "log",
        Function::Abs => "abs",
        Function::Sign => "sign",
    }
}

/// An integer exponent, parenthesized when negative.
fn int_literal(k: i32) -> String {
    if k < 0 {
        format!("({k})")
    } else {
        k.to_string()
    }
}

/// A number literal in `t` that reads back to exactly `v`.
fn number(t: &dyn Target, v: f64) -> String {
    let [nan, infinity] = t.syntax().non_finite;
    if v.is_nan() {
        return nan.into();
    }
    if v.is_infinite() {
        let s = infinity;
        return if v < 0.0 { format!("(-{s})") } else { s.into() };
    }
    // Rust's shortest round-trip form ("0.1", "2.0", "1e-5") reads the same in all five
    let s = format!("{v:?}{}", t.syntax().literal_suffix);
    if v.is_sign_negative() {
        format!("({s})")
    } else {
        s
    }
}

/// The right-hand side of one instruction.
fn instruction(t: &dyn Target, ins: &Instruction, o: &dyn Fn(&Operand) -> String) -> String {
    match ins {
        Instruction::Add(a, b) => format!("{} + {}", o(a), o(b)),
        Instruction::Sub(a, b) => format!("{} - {}", o(a), o(b)),
        Instruction::Mul(a, b) => format!("{} * {}", o(a), o(b)),
        Instruction::Div(a, b) => format!("{} / {}", o(a), o(b)),
        Instruction::Neg(a) => format!("-{}", o(a)),
        Instruction::Powi(a, k) => t.powi(&o(a), *k),
        Instruction::Powf(a, k) => t.powf(&o(a), &number(t, *k)),
        Instruction::Call(f, a) => t.call(*f, &o(a)),
    }
}

/// The statements of a listing: one binding of `v{i}` per instruction, then one
/// store per output into `out`; `input` writes an input slot.
fn statements(
    t: &dyn Target,
    code: &[Instruction],
    outputs: &[Operand],
    input: &dyn Fn(usize) -> String,
    out: &str,
) -> String {
    let operand = |o: &Operand| -> String {
        match *o {
            Operand::Input(s) => input(s),
            Operand::Constant(v) => number(t, v),
            Operand::Temp(i) => format!("v{i}"),
        }
    };
    let [decl, end] = t.syntax().statement;
    let mut text = String::new();
    for (i, ins) in code.iter().enumerate() {
        let _ = writeln!(
            text,
            "    {decl}v{i} = {}{end}",
            instruction(t, ins, &operand)
        );
    }
    for (i, o) in outputs.iter().enumerate() {
        let _ = writeln!(
            text,
            "    {} = {}{end}",
            t.syntax().element(out, i),
            operand(o)
        );
    }
    text
}

/// What a generated function computes: one compiled program each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kernel {
    /// `mass_matrix(t, q, u, p)`.
    Mass,
    /// `forcing(t, q, qd, u, p)`.
    Forcing,
    /// `rhs(t, y, u, p)`: M and f, then the solve.
    Rhs,
    /// `jacobian(t, y, u, p)`: M, f and their derivatives, then the assembly.
    Jacobian,
    /// `reactions(t, q, qd, qdd, u, p)`.
    Reactions,
    /// `energies(t, q, qd, u, p)`.
    Energies,
}

/// Where the arguments of one generated function live.
#[derive(Clone, Copy)]
enum Frame {
    /// `(t, q, [q̇, [q̈]], u, p)` as separate arrays: up to which derivative.
    Split(usize),
    /// `(t, y, u, p)` with y = (q, q̇).
    State,
}

impl Kernel {
    /// The six, in the order every module defines them.
    pub(crate) const ALL: [Kernel; 6] = [
        Kernel::Mass,
        Kernel::Forcing,
        Kernel::Rhs,
        Kernel::Jacobian,
        Kernel::Reactions,
        Kernel::Energies,
    ];

    fn program(self, sys: &System) -> &Program {
        match self {
            Kernel::Mass => &sys.mass,
            Kernel::Forcing => &sys.forcing,
            Kernel::Rhs => &sys.dynamics,
            Kernel::Jacobian => &sys.jacobian,
            Kernel::Reactions => &sys.reaction,
            Kernel::Energies => &sys.energies,
        }
    }

    fn frame(self) -> Frame {
        match self {
            Kernel::Mass => Frame::Split(0),
            Kernel::Forcing | Kernel::Energies => Frame::Split(1),
            Kernel::Reactions => Frame::Split(2),
            Kernel::Rhs | Kernel::Jacobian => Frame::State,
        }
    }

    /// Its name in every language (C and MATLAB prefix the module's).
    pub(crate) fn function_name(self) -> &'static str {
        match self {
            Kernel::Mass => "mass_matrix",
            Kernel::Forcing => "forcing",
            Kernel::Rhs => "rhs",
            Kernel::Jacobian => "jacobian",
            Kernel::Reactions => "reactions",
            Kernel::Energies => "energies",
        }
    }

    /// Its arguments, as docs/codegen.md gives them (C and Rust add the arrays
    /// they write).
    pub(crate) fn arguments(self) -> &'static [&'static str] {
        match self {
            Kernel::Mass => &["t", "q", "u", "p"],
            Kernel::Forcing | Kernel::Energies => &["t", "q", "qd", "u", "p"],
            Kernel::Rhs | Kernel::Jacobian => &["t", "y", "u", "p"],
            Kernel::Reactions => &["t", "q", "qd", "qdd", "u", "p"],
        }
    }

    /// What it computes, for messages.
    fn what(self) -> &'static str {
        match self {
            Kernel::Mass => "M",
            Kernel::Forcing => "f",
            Kernel::Rhs => "M and f",
            Kernel::Jacobian => "the Jacobian",
            Kernel::Reactions => "the reactions",
            Kernel::Energies => "the energies",
        }
    }

    /// The array its listing stores into.
    fn array(self) -> &'static str {
        match self {
            Kernel::Mass => "M",
            Kernel::Forcing => "f",
            Kernel::Rhs | Kernel::Jacobian => "w",
            Kernel::Reactions => "R",
            Kernel::Energies => "E",
        }
    }
}

/// The module being written: the compiled system with its sizes.
pub(crate) struct Module<'a> {
    pub(crate) sys: &'a System,
    /// The module's name.
    pub(crate) name: &'a str,
    /// Coordinates.
    pub(crate) n: usize,
    /// Inputs.
    pub(crate) m: usize,
    /// Parameters.
    pub(crate) np: usize,
    /// Reaction components.
    pub(crate) nr: usize,
    /// Where each block of the Jacobian program's outputs starts.
    pub(crate) jac: JacobianLayout,
}

/// The offsets (from 0) of f, ∂f/∂q, ∂f/∂q̇, ∂M/∂q and ∂f/∂u after M in the
/// Jacobian program's outputs (see `System::jacobian`), and their count.
pub(crate) struct JacobianLayout {
    pub(crate) f: usize,
    pub(crate) fq: usize,
    pub(crate) fqd: usize,
    pub(crate) mq: usize,
    pub(crate) fu: usize,
    pub(crate) len: usize,
}

impl<'a> Module<'a> {
    fn new(sys: &'a System) -> Module<'a> {
        let (n, m) = (sys.n(), sys.inputs.len());
        let nn = n * n;
        let fu = 3 * nn + n + nn * n;
        Module {
            sys,
            name: &sys.name,
            n,
            m,
            np: sys.parameters.len(),
            nr: sys.reactions.len() * sys.reaction_components,
            jac: JacobianLayout {
                f: nn,
                fq: nn + n,
                fqd: 2 * nn + n,
                mq: 3 * nn + n,
                fu,
                len: fu + n * m,
            },
        }
    }

    /// The module's name and sizes as template keys: `name`, `n`, `m`, `np`,
    /// `nr`, `nn` (n²), `n1` (n + 1), `n2` (2n), `n21` (2n + 1), `nn1` (n² + 1),
    /// `k` (2n + m), `nk` (n k), `w` (n² + n: M and f), `jw` (the Jacobian
    /// program's outputs), the 0-based starts `fq`, `fqd`, `mq`, `fu` of its
    /// blocks and the 1-based ones `f1`, `fq1`, `fqd1`, `mq1`, `fu1`.
    pub(crate) fn keys(&self) -> Vec<(&'static str, String)> {
        let (n, m, j) = (self.n, self.m, &self.jac);
        let nn = n * n;
        let numbers = [
            ("n", n),
            ("m", m),
            ("np", self.np),
            ("nr", self.nr),
            ("nn", nn),
            ("n1", n + 1),
            ("n2", 2 * n),
            ("n21", 2 * n + 1),
            ("nn1", nn + 1),
            ("k", 2 * n + m),
            ("nk", n * (2 * n + m)),
            ("w", nn + n),
            ("jw", j.len),
            ("fq", j.fq),
            ("fqd", j.fqd),
            ("mq", j.mq),
            ("fu", j.fu),
            ("f1", j.f + 1),
            ("fq1", j.fq + 1),
            ("fqd1", j.fqd + 1),
            ("mq1", j.mq + 1),
            ("fu1", j.fu + 1),
        ];
        let mut keys = vec![("name", self.name.to_string())];
        keys.extend(numbers.iter().map(|&(k, v)| (k, v.to_string())));
        keys
    }

    /// [`fill`] with [`Module::keys`] and `more`.
    pub(crate) fn fill(&self, template: &str, more: &[(&'static str, String)]) -> String {
        let mut keys = self.keys();
        keys.extend(more.iter().cloned());
        fill(template, &keys)
    }

    /// [`Module::fill`] for the text of `kernel`'s function: the keys
    /// `function` (its name), `arguments` (joined by commas) and `body` (its
    /// listing), after `more` (which may replace them).
    pub(crate) fn function_text(
        &self,
        template: &str,
        kernel: Kernel,
        body: &str,
        more: &[(&'static str, String)],
    ) -> String {
        let mut keys = more.to_vec();
        keys.push(("function", kernel.function_name().to_string()));
        keys.push(("arguments", kernel.arguments().join(", ")));
        keys.push(("body", body.to_string()));
        self.fill(template, &keys)
    }

    /// The listing of `kernel`'s program as statements in `t`.
    fn body(&self, t: &dyn Target, kernel: Kernel) -> Result<String, CodegenError> {
        let n = self.n;
        let (code, outputs) = kernel.program(self.sys).listing();
        let missing: std::cell::Cell<Option<&'static str>> = std::cell::Cell::new(None);
        let input = |slot: usize| -> String {
            match (self.sys.slot(slot), kernel.frame()) {
                (Slot::Time, _) => "t".into(),
                (Slot::Q(i), Frame::State) => t.syntax().element("y", i),
                (Slot::Qd(i), Frame::State) => t.syntax().element("y", n + i),
                (Slot::Q(i), Frame::Split(_)) => t.syntax().element("q", i),
                (Slot::Qd(i), Frame::Split(d)) if d >= 1 => t.syntax().element("qd", i),
                (Slot::Qdd(i), Frame::Split(d)) if d >= 2 => t.syntax().element("qdd", i),
                (Slot::U(k), _) => t.syntax().element("u", k),
                (Slot::P(j), _) => t.syntax().element("p", j),
                (Slot::Qd(_), _) => {
                    missing.set(Some("velocities"));
                    "0".into()
                }
                (Slot::Qdd(_), _) => {
                    missing.set(Some("accelerations"));
                    "0".into()
                }
            }
        };
        let text = statements(t, &code, &outputs, &input, &t.output_array(kernel));
        match missing.get() {
            Some(what) => Err(CodegenError::Compile(format!(
                "{} depends on the {what}, which its generated function does not take",
                kernel.what()
            ))),
            None => Ok(text),
        }
    }

    /// The comment every module starts with, each line after `comment`.
    pub(crate) fn preamble(&self, comment: &str) -> String {
        let sys = self.sys;
        let lines = [
            format!(
                "{}: equations of motion M(q, t) q'' = f(q, q', t, u)",
                sys.name
            ),
            "generated by lagrange; self-contained (it needs nothing of lagrange to run)".into(),
            format!("coordinates q = ({})", sys.coordinates.join(", ")),
            format!(
                "state y = (q, q'), {} values; inputs u = ({}); parameters p = ({})",
                2 * self.n,
                self.input_names().join(", "),
                self.parameter_names().join(", ")
            ),
            "matrices are stored row by row; reactions are forces on the child body".into(),
        ];
        let mut s = String::new();
        for l in lines {
            let _ = writeln!(s, "{comment} {l}");
        }
        s
    }

    pub(crate) fn input_names(&self) -> Vec<String> {
        self.sys.inputs.iter().map(|a| a.name.clone()).collect()
    }

    pub(crate) fn parameter_names(&self) -> Vec<String> {
        self.sys.parameters.iter().map(|a| a.name.clone()).collect()
    }

    /// The module's lists as template keys — `coordinates`, `inputs`,
    /// `parameters`, `reactions` (names quoted with `quote`), `values` (the
    /// model's parameter values) and `initial` (its initial state) — each
    /// written by `list` (which is told whether it holds numbers).
    pub(crate) fn list_keys(
        &self,
        t: &dyn Target,
        quote: char,
        list: &dyn Fn(Vec<String>, bool) -> String,
    ) -> Vec<(&'static str, String)> {
        let sys = self.sys;
        let quoted = |v: &mut dyn Iterator<Item = &String>| -> String {
            list(v.map(|s| format!("{quote}{s}{quote}")).collect(), false)
        };
        let numbers = |v: &mut dyn Iterator<Item = f64>| -> String {
            list(v.map(|x| number(t, x)).collect(), true)
        };
        vec![
            ("coordinates", quoted(&mut sys.coordinates.iter())),
            ("inputs", quoted(&mut sys.inputs.iter().map(|a| &a.name))),
            (
                "parameters",
                quoted(&mut sys.parameters.iter().map(|a| &a.name)),
            ),
            ("reactions", quoted(&mut reaction_names(sys).iter())),
            (
                "values",
                numbers(&mut sys.parameters.iter().map(|a| a.value)),
            ),
            ("initial", numbers(&mut sys.initial.iter().copied())),
        ]
    }
}

/// `template` with every `@key@` replaced by its value in `keys` (an `@` that
/// starts no known key stays as it is: MATLAB's `@(t, y)`).
pub(crate) fn fill(template: &str, keys: &[(&str, String)]) -> String {
    let mut out = String::with_capacity(template.len() + 256);
    let mut rest = template;
    while let Some(i) = rest.find('@') {
        out.push_str(&rest[..i]);
        let after = &rest[i + 1..];
        let known = after.find('@').and_then(|j| {
            keys.iter()
                .find(|(k, _)| *k == &after[..j])
                .map(|(_, v)| (j, v))
        });
        match known {
            Some((j, v)) => {
                out.push_str(v);
                rest = &after[j + 1..];
            }
            None => {
                out.push('@');
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// The names of the reaction components, `joint.x`, `joint.y`(, `joint.z`).
pub(crate) fn reaction_names(sys: &System) -> Vec<String> {
    let axes = ["x", "y", "z"];
    sys.reactions
        .iter()
        .flat_map(|j| {
            axes[..sys.reaction_components]
                .iter()
                .map(move |a| format!("{j}.{a}"))
        })
        .collect()
}

/// The files of `sys` in `lang`.
pub(crate) fn emit(sys: &System, lang: Language) -> Result<Vec<File>, CodegenError> {
    let t = lang.target();
    let module = Module::new(sys);
    let functions = Kernel::ALL
        .into_iter()
        .map(|k| Ok(t.function(&module, k, &module.body(t, k)?)))
        .collect::<Result<Vec<String>, CodegenError>>()?;
    let comment = t.syntax().comment;
    Ok(t.files(&module, &functions)
        .into_iter()
        .map(|f| File {
            text: crate::write::with_header(comment, &sys.model, &f.text),
            name: f.name,
        })
        .collect())
}
