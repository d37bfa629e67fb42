//! The five target languages: how a compiled program is written in each, and
//! the files of a module around it.
//!
//! Every function body is a straight-line listing of the program (one
//! temporary per instruction, so common subexpressions are computed once);
//! only the dense solve of M q̈ = f and the assembly of the Jacobians are
//! written per language.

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
        match self {
            Language::C => "c",
            Language::Rust => "rust",
            Language::Python => "python",
            Language::Julia => "julia",
            Language::Matlab => "matlab",
        }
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
        match name.to_ascii_lowercase().as_str() {
            "c" => Some(Language::C),
            "rust" | "rs" => Some(Language::Rust),
            "python" | "py" | "numpy" => Some(Language::Python),
            "julia" | "jl" => Some(Language::Julia),
            "matlab" | "octave" | "m" => Some(Language::Matlab),
            _ => None,
        }
    }

    /// `array[i]` (0-based `i`) in this language.
    fn element(self, array: &str, i: usize) -> String {
        match self {
            Language::Matlab => format!("{array}({})", i + 1),
            Language::Julia => format!("{array}[{}]", i + 1),
            _ => format!("{array}[{i}]"),
        }
    }

    /// A number literal that reads back to exactly `v`.
    fn number(self, v: f64) -> String {
        if v.is_nan() {
            return match self {
                Language::C => "NAN".into(),
                Language::Rust => "f64::NAN".into(),
                Language::Python => "math.nan".into(),
                Language::Julia | Language::Matlab => "NaN".into(),
            };
        }
        if v.is_infinite() {
            let s = match self {
                Language::C => "INFINITY",
                Language::Rust => "f64::INFINITY",
                Language::Python => "math.inf",
                Language::Julia | Language::Matlab => "Inf",
            };
            return if v < 0.0 { format!("(-{s})") } else { s.into() };
        }
        // Rust's shortest round-trip form ("0.1", "2.0", "1e-5") reads the same in all five
        let mut s = format!("{v:?}");
        if self == Language::Rust {
            // typed, so that methods may be called on it
            s.push_str("_f64");
        }
        if v.is_sign_negative() {
            format!("({s})")
        } else {
            s
        }
    }

    /// The right-hand side of one instruction.
    fn instruction(self, ins: &Instruction, operand: &dyn Fn(&Operand) -> String) -> String {
        use Language::*;
        let o = operand;
        match ins {
            Instruction::Add(a, b) => format!("{} + {}", o(a), o(b)),
            Instruction::Sub(a, b) => format!("{} - {}", o(a), o(b)),
            Instruction::Mul(a, b) => format!("{} * {}", o(a), o(b)),
            Instruction::Div(a, b) => format!("{} / {}", o(a), o(b)),
            Instruction::Neg(a) => format!("-{}", o(a)),
            Instruction::Powi(a, k) => match self {
                C => format!("pow({}, {k})", o(a)),
                Rust => format!("{}.powi({k})", o(a)),
                Python => format!("{} ** {}", o(a), int_literal(*k)),
                Julia | Matlab => format!("{}^{}", o(a), int_literal(*k)),
            },
            Instruction::Powf(a, k) => {
                let k = self.number(*k);
                match self {
                    C => format!("pow({}, {k})", o(a)),
                    Rust => format!("{}.powf({k})", o(a)),
                    Python => format!("_powf({}, {k})", o(a)),
                    Julia | Matlab => format!("{}^{k}", o(a)),
                }
            }
            Instruction::Call(f, a) => {
                let a = o(a);
                match self {
                    Rust => {
                        let m = match f {
                            Function::Sqrt => "sqrt",
                            Function::Sin => "sin",
                            Function::Cos => "cos",
                            Function::Tan => "tan",
                            Function::Exp => "exp",
                            Function::Ln => "ln",
                            Function::Abs => "abs",
                            Function::Sign => return format!("sign({a})"),
                        };
                        format!("{a}.{m}()")
                    }
                    _ => {
                        let name = match (self, f) {
                            (_, Function::Sin) => "sin",
                            (_, Function::Cos) => "cos",
                            (_, Function::Tan) => "tan",
                            (_, Function::Exp) => "exp",
                            (_, Function::Ln) => "log",
                            (C, Function::Sqrt) => "sqrt",
                            (C, Function::Abs) => "fabs",
                            (C, Function::Sign) => "lg_sign",
                            (Python, Function::Sqrt) => "_sqrt",
                            (Python, Function::Abs) => "abs",
                            (Python, Function::Sign) => "_sign",
                            (_, Function::Sqrt) => "sqrt",
                            (_, Function::Abs) => "abs",
                            (_, Function::Sign) => "sign",
                        };
                        let prefix = if self == Python && !name.starts_with('_') && name != "abs" {
                            "math."
                        } else {
                            ""
                        };
                        format!("{prefix}{name}({a})")
                    }
                }
            }
        }
    }

    /// A statement binding temporary `v{i}`.
    fn bind(self, i: usize, expr: &str) -> String {
        match self {
            Language::C => format!("const double v{i} = {expr};"),
            Language::Rust => format!("let v{i} = {expr};"),
            Language::Python | Language::Julia => format!("v{i} = {expr}"),
            Language::Matlab => format!("v{i} = {expr};"),
        }
    }

    /// A statement storing into `array[i]` (0-based `i`).
    fn store(self, array: &str, i: usize, expr: &str) -> String {
        let target = self.element(array, i);
        match self {
            Language::C | Language::Rust | Language::Matlab => format!("{target} = {expr};"),
            Language::Python | Language::Julia => format!("{target} = {expr}"),
        }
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

/// Where the arguments of one generated function live.
#[derive(Clone, Copy)]
enum Frame {
    /// `(t, q, [q̇, [q̈]], u, p)` as separate arrays; the flags say which are there.
    Split {
        velocities: bool,
        accelerations: bool,
    },
    /// `(t, y, u, p)` with y = (q, q̇).
    State,
}

/// The listing of `program` as statements in `lang` storing its outputs into
/// `out`, indented by `indent`.
fn body(
    sys: &System,
    lang: Language,
    program: &Program,
    frame: Frame,
    out: &str,
    indent: &str,
    what: &str,
) -> Result<String, CodegenError> {
    let n = sys.n();
    let (code, outputs) = program.listing();
    let missing: std::cell::Cell<Option<&'static str>> = std::cell::Cell::new(None);
    let slot_text = |slot: usize| -> String {
        match (sys.slot(slot), frame) {
            (Slot::Time, _) => "t".into(),
            (Slot::Q(i), Frame::State) => lang.element("y", i),
            (Slot::Qd(i), Frame::State) => lang.element("y", n + i),
            (Slot::Q(i), Frame::Split { .. }) => lang.element("q", i),
            (
                Slot::Qd(i),
                Frame::Split {
                    velocities: true, ..
                },
            ) => lang.element("qd", i),
            (
                Slot::Qdd(i),
                Frame::Split {
                    accelerations: true,
                    ..
                },
            ) => lang.element("qdd", i),
            (Slot::U(k), _) => lang.element("u", k),
            (Slot::P(j), _) => lang.element("p", j),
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
    let operand = |o: &Operand| -> String {
        match *o {
            Operand::Input(s) => slot_text(s),
            Operand::Constant(v) => lang.number(v),
            Operand::Temp(i) => format!("v{i}"),
        }
    };
    let mut text = String::new();
    for (i, ins) in code.iter().enumerate() {
        let _ = writeln!(
            text,
            "{indent}{}",
            lang.bind(i, &lang.instruction(ins, &operand))
        );
    }
    for (i, o) in outputs.iter().enumerate() {
        let _ = writeln!(text, "{indent}{}", lang.store(out, i, &operand(o)));
    }
    match missing.get() {
        Some(m) => Err(CodegenError::Compile(format!(
            "{what} depends on the {m}, which its generated function does not take"
        ))),
        None => Ok(text),
    }
}

/// Sizes shared by every language's assembly code.
struct Sizes {
    n: usize,
    m: usize,
    np: usize,
    nr: usize,
}

impl Sizes {
    fn of(sys: &System) -> Sizes {
        Sizes {
            n: sys.n(),
            m: sys.inputs.len(),
            np: sys.parameters.len(),
            nr: sys.reactions.len() * sys.reaction_components,
        }
    }

    /// Outputs of the Jacobian program: M, f, ∂f/∂q, ∂f/∂q̇, ∂M/∂q, ∂f/∂u.
    fn jacobian_outputs(&self) -> usize {
        self.jacobian_layout().fu + self.n * self.m
    }

    /// Where each block of the Jacobian program's outputs starts (0-based).
    fn jacobian_layout(&self) -> JacobianLayout {
        let (n, nn) = (self.n, self.n * self.n);
        JacobianLayout {
            f: nn,
            fq: nn + n,
            fqd: 2 * nn + n,
            mq: 3 * nn + n,
            fu: 3 * nn + n + nn * n,
        }
    }
}

/// The offsets of f, ∂f/∂q, ∂f/∂q̇, ∂M/∂q and ∂f/∂u after M in the Jacobian
/// program's outputs (see `System::jacobian`).
struct JacobianLayout {
    f: usize,
    fq: usize,
    fqd: usize,
    mq: usize,
    fu: usize,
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

fn quoted(names: &[String]) -> Vec<String> {
    names.iter().map(|s| format!("\"{s}\"")).collect()
}

fn names_of(args: &[crate::Argument]) -> Vec<String> {
    args.iter().map(|a| a.name.clone()).collect()
}

/// The header comment every module starts with.
fn preamble(sys: &System, comment: &str) -> String {
    let n = sys.n();
    let mut s = String::new();
    let lines = [
        format!(
            "{}: equations of motion M(q, t) q'' = f(q, q', t, u)",
            sys.name
        ),
        "generated by lagrange; self-contained (it needs nothing of lagrange to run)".into(),
        format!("coordinates q = ({})", sys.coordinates.join(", ")),
        format!(
            "state y = (q, q'), {} values; inputs u = ({}); parameters p = ({})",
            2 * n,
            names_of(&sys.inputs).join(", "),
            names_of(&sys.parameters).join(", ")
        ),
        "matrices are stored row by row; reactions are forces on the child body".into(),
    ];
    for l in lines {
        let _ = writeln!(s, "{comment} {l}");
    }
    s
}

/// The files of `sys` in `lang`.
pub(crate) fn emit(sys: &System, lang: Language) -> Result<Vec<File>, CodegenError> {
    match lang {
        Language::C => emit_c(sys),
        Language::Rust => emit_rust(sys),
        Language::Python => emit_python(sys),
        Language::Julia => emit_julia(sys),
        Language::Matlab => emit_matlab(sys),
    }
}

const SPLIT_Q: Frame = Frame::Split {
    velocities: false,
    accelerations: false,
};
const SPLIT_QD: Frame = Frame::Split {
    velocities: true,
    accelerations: false,
};
const SPLIT_QDD: Frame = Frame::Split {
    velocities: true,
    accelerations: true,
};

fn c_list(values: &[String]) -> String {
    values.join(", ")
}

fn numbers(lang: Language, values: impl IntoIterator<Item = f64>) -> Vec<String> {
    values.into_iter().map(|v| lang.number(v)).collect()
}

fn emit_c(sys: &System) -> Result<Vec<File>, CodegenError> {
    let l = Language::C;
    let z = Sizes::of(sys);
    let o = z.jacobian_layout();
    let (n, m) = (z.n, z.m);
    let name = &sys.name;
    let up = name.to_ascii_uppercase();
    let ind = "    ";
    let mut h = String::new();
    h.push_str("/*\n");
    h.push_str(&preamble(sys, " *"));
    h.push_str(" */\n");
    let _ = write!(
        h,
        "#ifndef {up}_H\n#define {up}_H\n\n\
         #define {up}_N {n}   /* coordinates */\n\
         #define {up}_NU {m}  /* inputs */\n\
         #define {up}_NP {np} /* parameters */\n\
         #define {up}_NR {nr} /* reaction components */\n\n\
         /* Names, each list ending in NULL. */\n\
         extern const char *const {name}_coordinate_names[];\n\
         extern const char *const {name}_input_names[];\n\
         extern const char *const {name}_parameter_names[];\n\
         extern const char *const {name}_reaction_names[];\n\
         /* The model's parameter values and initial state (one spare element each). */\n\
         extern const double {name}_default_parameters[];\n\
         extern const double {name}_initial_state[];\n\n\
         /* M (n x n). */\n\
         void {name}_mass_matrix(double t, const double *q, const double *u, const double *p, double *M);\n\
         /* f (n). */\n\
         void {name}_forcing(double t, const double *q, const double *qd, const double *u, const double *p, double *f);\n\
         /* ydot = (q', M^-1 f) (2n); 0, or -1 if M is singular. */\n\
         int {name}_rhs(double t, const double *y, const double *u, const double *p, double *ydot);\n\
         /* A = d ydot / dy (2n x 2n) and B = d ydot / du (2n x nu); 0, or -1 if M is singular. */\n\
         int {name}_jacobian(double t, const double *y, const double *u, const double *p, double *A, double *B);\n\
         /* Joint reactions (nr) at the accelerations qdd. */\n\
         void {name}_reactions(double t, const double *q, const double *qd, const double *qdd, const double *u, const double *p, double *R);\n\
         /* E = (T, V). */\n\
         void {name}_energies(double t, const double *q, const double *qd, const double *u, const double *p, double *E);\n\n\
         #endif\n",
        np = z.np,
        nr = z.nr,
    );
    let mut c = String::new();
    c.push_str("/*\n");
    c.push_str(&preamble(sys, " *"));
    c.push_str(" */\n");
    let list = |v: Vec<String>| {
        let mut v = v;
        v.push("NULL".into());
        c_list(&v)
    };
    let padded = |v: Vec<String>| {
        let mut v = v;
        v.push("0.0".into());
        c_list(&v)
    };
    let _ = write!(
        c,
        "#include <math.h>\n#include <stddef.h>\n#include \"{name}.h\"\n\n\
         const char *const {name}_coordinate_names[] = {{{}}};\n\
         const char *const {name}_input_names[] = {{{}}};\n\
         const char *const {name}_parameter_names[] = {{{}}};\n\
         const char *const {name}_reaction_names[] = {{{}}};\n\
         const double {name}_default_parameters[] = {{{}}};\n\
         const double {name}_initial_state[] = {{{}}};\n\n\
         static inline double lg_sign(double x) {{ return (double)((x > 0.0) - (x < 0.0)); }}\n\n\
         /* Solves A X = B for X by LU with partial pivoting: A (n x n) is overwritten\n\
         \x20* by its factors, B (n x k) by X. Returns 0, or -1 if A is singular. */\n\
         static int lg_solve(int n, double *a, int k, double *b)\n{{\n\
         \x20   for (int c = 0; c < n; ++c) {{\n\
         \x20       int pivot = c;\n\
         \x20       for (int r = c + 1; r < n; ++r)\n\
         \x20           if (fabs(a[r * n + c]) > fabs(a[pivot * n + c])) pivot = r;\n\
         \x20       if (!(fabs(a[pivot * n + c]) > 0.0)) return -1;\n\
         \x20       if (pivot != c) {{\n\
         \x20           for (int j = 0; j < n; ++j) {{ double s = a[c * n + j]; a[c * n + j] = a[pivot * n + j]; a[pivot * n + j] = s; }}\n\
         \x20           for (int j = 0; j < k; ++j) {{ double s = b[c * k + j]; b[c * k + j] = b[pivot * k + j]; b[pivot * k + j] = s; }}\n\
         \x20       }}\n\
         \x20       for (int r = c + 1; r < n; ++r) {{\n\
         \x20           double f = a[r * n + c] / a[c * n + c];\n\
         \x20           for (int j = c + 1; j < n; ++j) a[r * n + j] -= f * a[c * n + j];\n\
         \x20           for (int j = 0; j < k; ++j) b[r * k + j] -= f * b[c * k + j];\n\
         \x20       }}\n\
         \x20   }}\n\
         \x20   for (int c = n - 1; c >= 0; --c)\n\
         \x20       for (int j = 0; j < k; ++j) {{\n\
         \x20           double s = b[c * k + j];\n\
         \x20           for (int r = c + 1; r < n; ++r) s -= a[c * n + r] * b[r * k + j];\n\
         \x20           b[c * k + j] = s / a[c * n + c];\n\
         \x20       }}\n\
         \x20   return 0;\n}}\n\n",
        list(quoted(&sys.coordinates)),
        list(quoted(&names_of(&sys.inputs))),
        list(quoted(&names_of(&sys.parameters))),
        list(quoted(&reaction_names(sys))),
        padded(numbers(l, sys.parameters.iter().map(|a| a.value))),
        padded(numbers(l, sys.initial.iter().copied())),
    );
    let unused = |args: &[&str]| -> String {
        args.iter()
            .map(|a| format!("{ind}(void){a};\n"))
            .collect::<String>()
    };
    let _ = write!(
        c,
        "void {name}_mass_matrix(double t, const double *q, const double *u, const double *p, double *M)\n{{\n{}{}}}\n\n",
        unused(&["t", "q", "u", "p"]),
        body(sys, l, &sys.mass, SPLIT_Q, "M", ind, "M")?
    );
    let _ = write!(
        c,
        "void {name}_forcing(double t, const double *q, const double *qd, const double *u, const double *p, double *f)\n{{\n{}{}}}\n\n",
        unused(&["t", "q", "qd", "u", "p"]),
        body(sys, l, &sys.forcing, SPLIT_QD, "f", ind, "f")?
    );
    let _ = write!(
        c,
        "int {name}_rhs(double t, const double *y, const double *u, const double *p, double *ydot)\n{{\n{}\
         {ind}double w[{w}];\n{}\
         {ind}for (int i = 0; i < {n}; ++i) ydot[i] = y[{n} + i];\n\
         {ind}for (int i = 0; i < {n}; ++i) ydot[{n} + i] = w[{nn} + i];\n\
         {ind}return lg_solve({n}, w, 1, ydot + {n});\n}}\n\n",
        unused(&["t", "y", "u", "p"]),
        body(sys, l, &sys.dynamics, Frame::State, "w", ind, "M and f")?,
        w = n * n + n,
        nn = n * n,
    );
    let k = 2 * n + m;
    let _ = write!(
        c,
        "int {name}_jacobian(double t, const double *y, const double *u, const double *p, double *A, double *B)\n{{\n{}\
         {ind}double w[{w}];\n{}\
         {ind}/* w = M, f, df/dq, df/dqd, dM/dq (by q_k), df/du */\n\
         {ind}double lu[{nn}], qdd[{n}], x[{nk}];\n\
         {ind}for (int i = 0; i < {nn}; ++i) lu[i] = w[i];\n\
         {ind}for (int i = 0; i < {n}; ++i) qdd[i] = w[{nn} + i];\n\
         {ind}if (lg_solve({n}, lu, 1, qdd) != 0) return -1;\n\
         {ind}/* M dqdd/dx = df/dx - (dM/dx) qdd, for x = q, qd, u */\n\
         {ind}for (int i = 0; i < {n}; ++i) {{\n\
         {ind}    for (int c = 0; c < {n}; ++c) {{\n\
         {ind}        double s = w[{fq} + i * {n} + c];\n\
         {ind}        for (int j = 0; j < {n}; ++j) s -= w[{mq} + c * {nn} + i * {n} + j] * qdd[j];\n\
         {ind}        x[i * {k} + c] = s;\n\
         {ind}        x[i * {k} + {n} + c] = w[{fqd} + i * {n} + c];\n\
         {ind}    }}\n\
         {ind}    for (int c = 0; c < {m}; ++c) x[i * {k} + {n2} + c] = w[{fu} + i * {m} + c];\n\
         {ind}}}\n\
         {ind}for (int i = 0; i < {nn}; ++i) lu[i] = w[i];\n\
         {ind}if (lg_solve({n}, lu, {k}, x) != 0) return -1;\n\
         {ind}for (int i = 0; i < {n2}; ++i) {{\n\
         {ind}    for (int j = 0; j < {n2}; ++j)\n\
         {ind}        A[i * {n2} + j] = i < {n} ? (j == {n} + i ? 1.0 : 0.0) : x[(i - {n}) * {k} + j];\n\
         {ind}    for (int j = 0; j < {m}; ++j) B[i * {m1} + j] = i < {n} ? 0.0 : x[(i - {n}) * {k} + {n2} + j];\n\
         {ind}}}\n\
         {ind}return 0;\n}}\n\n",
        unused(&["t", "y", "u", "p", "B"]),
        body(sys, l, &sys.jacobian, Frame::State, "w", ind, "the Jacobian")?,
        w = z.jacobian_outputs(),
        nn = n * n,
        nk = n * k,
        n2 = 2 * n,
        m1 = m.max(1),
        fq = o.fq,
        fqd = o.fqd,
        mq = o.mq,
        fu = o.fu,
    );
    let _ = write!(
        c,
        "void {name}_reactions(double t, const double *q, const double *qd, const double *qdd, const double *u, const double *p, double *R)\n{{\n{}{}}}\n\n",
        unused(&["t", "q", "qd", "qdd", "u", "p", "R"]),
        body(sys, l, &sys.reaction, SPLIT_QDD, "R", ind, "the reactions")?
    );
    let _ = write!(
        c,
        "void {name}_energies(double t, const double *q, const double *qd, const double *u, const double *p, double *E)\n{{\n{}{}}}\n",
        unused(&["t", "q", "qd", "u", "p"]),
        body(sys, l, &sys.energies, SPLIT_QD, "E", ind, "the energies")?
    );
    let example = format!(
        "/* Usage example, generated by lagrange.\n\
         \x20* Integrates {name} from its initial state with explicit Euler steps and\n\
         \x20* prints the energies. Build: cc -O2 example.c {name}.c -lm -o example */\n\
         #include <stdio.h>\n#include \"{name}.h\"\n\n\
         int main(void)\n{{\n\
         \x20   double y[2 * {up}_N], ydot[2 * {up}_N], u[{up}_NU + 1] = {{0}}, E[2];\n\
         \x20   const double h = 1e-4;\n\
         \x20   for (int i = 0; i < 2 * {up}_N; ++i) y[i] = {name}_initial_state[i];\n\
         \x20   for (int s = 0; s <= 10000; ++s) {{\n\
         \x20       if (s % 2000 == 0) {{\n\
         \x20           {name}_energies(s * h, y, y + {up}_N, u, {name}_default_parameters, E);\n\
         \x20           printf(\"t = %.3f  T = %.6f  V = %.6f\\n\", s * h, E[0], E[1]);\n\
         \x20       }}\n\
         \x20       if ({name}_rhs(s * h, y, u, {name}_default_parameters, ydot) != 0) {{\n\
         \x20           fprintf(stderr, \"singular mass matrix at t = %g\\n\", s * h);\n\
         \x20           return 1;\n\
         \x20       }}\n\
         \x20       for (int i = 0; i < 2 * {up}_N; ++i) y[i] += h * ydot[i];\n\
         \x20   }}\n\
         \x20   return 0;\n}}\n"
    );
    Ok(vec![
        File {
            name: format!("{name}.h"),
            text: h,
        },
        File {
            name: format!("{name}.c"),
            text: c,
        },
        File {
            name: "example.c".into(),
            text: example,
        },
    ])
}

fn emit_rust(sys: &System) -> Result<Vec<File>, CodegenError> {
    let l = Language::Rust;
    let z = Sizes::of(sys);
    let o = z.jacobian_layout();
    let (n, m) = (z.n, z.m);
    let name = &sys.name;
    let ind = "    ";
    let mut s = String::new();
    s.push_str(&preamble(sys, "//!"));
    let _ = write!(
        s,
        "#![allow(dead_code, unused_variables, clippy::all)]\n\n\
         /// Coordinates.\npub const N: usize = {n};\n\
         /// Inputs.\npub const NU: usize = {m};\n\
         /// Parameters.\npub const NP: usize = {np};\n\
         /// Reaction components.\npub const NR: usize = {nr};\n\
         /// Coordinate names.\npub const COORDINATES: [&str; N] = [{}];\n\
         /// Input names.\npub const INPUTS: [&str; NU] = [{}];\n\
         /// Parameter names.\npub const PARAMETERS: [&str; NP] = [{}];\n\
         /// Reaction component names.\npub const REACTIONS: [&str; NR] = [{}];\n\
         /// The model's parameter values.\npub const DEFAULT_PARAMETERS: [f64; NP] = [{}];\n\
         /// The model's initial state (q, q').\npub const INITIAL_STATE: [f64; 2 * N] = [{}];\n\n\
         /// The mass matrix is singular.\n#[derive(Clone, Copy, Debug, PartialEq, Eq)]\npub struct Singular;\n\n\
         fn sign(x: f64) -> f64 {{\n    if x > 0.0 {{ 1.0 }} else if x < 0.0 {{ -1.0 }} else {{ 0.0 }}\n}}\n\n\
         /// Solves A X = B by LU with partial pivoting: `a` (n x n) is overwritten by\n\
         /// its factors, `b` (n x k) by X.\n\
         fn solve(n: usize, a: &mut [f64], k: usize, b: &mut [f64]) -> Result<(), Singular> {{\n\
         \x20   for c in 0..n {{\n\
         \x20       let mut pivot = c;\n\
         \x20       for r in c + 1..n {{\n\
         \x20           if a[r * n + c].abs() > a[pivot * n + c].abs() {{\n\
         \x20               pivot = r;\n\
         \x20           }}\n\
         \x20       }}\n\
         \x20       if !(a[pivot * n + c].abs() > 0.0) {{\n\
         \x20           return Err(Singular);\n\
         \x20       }}\n\
         \x20       if pivot != c {{\n\
         \x20           for j in 0..n {{\n\
         \x20               a.swap(c * n + j, pivot * n + j);\n\
         \x20           }}\n\
         \x20           for j in 0..k {{\n\
         \x20               b.swap(c * k + j, pivot * k + j);\n\
         \x20           }}\n\
         \x20       }}\n\
         \x20       for r in c + 1..n {{\n\
         \x20           let f = a[r * n + c] / a[c * n + c];\n\
         \x20           for j in c + 1..n {{\n\
         \x20               a[r * n + j] -= f * a[c * n + j];\n\
         \x20           }}\n\
         \x20           for j in 0..k {{\n\
         \x20               b[r * k + j] -= f * b[c * k + j];\n\
         \x20           }}\n\
         \x20       }}\n\
         \x20   }}\n\
         \x20   for c in (0..n).rev() {{\n\
         \x20       for j in 0..k {{\n\
         \x20           let mut s = b[c * k + j];\n\
         \x20           for r in c + 1..n {{\n\
         \x20               s -= a[c * n + r] * b[r * k + j];\n\
         \x20           }}\n\
         \x20           b[c * k + j] = s / a[c * n + c];\n\
         \x20       }}\n\
         \x20   }}\n\
         \x20   Ok(())\n}}\n\n",
        c_list(&quoted(&sys.coordinates)),
        c_list(&quoted(&names_of(&sys.inputs))),
        c_list(&quoted(&names_of(&sys.parameters))),
        c_list(&quoted(&reaction_names(sys))),
        c_list(&numbers(l, sys.parameters.iter().map(|a| a.value))),
        c_list(&numbers(l, sys.initial.iter().copied())),
        np = z.np,
        nr = z.nr,
    );
    let _ = write!(
        s,
        "/// M (n x n, row by row).\npub fn mass_matrix(t: f64, q: &[f64], u: &[f64], p: &[f64], m: &mut [f64]) {{\n{}}}\n\n",
        body(sys, l, &sys.mass, SPLIT_Q, "m", ind, "M")?
    );
    let _ = write!(
        s,
        "/// f (n).\npub fn forcing(t: f64, q: &[f64], qd: &[f64], u: &[f64], p: &[f64], f: &mut [f64]) {{\n{}}}\n\n",
        body(sys, l, &sys.forcing, SPLIT_QD, "f", ind, "f")?
    );
    let _ = write!(
        s,
        "/// ydot = (q', M^-1 f) (2n).\n\
         pub fn rhs(t: f64, y: &[f64], u: &[f64], p: &[f64], ydot: &mut [f64]) -> Result<(), Singular> {{\n\
         {ind}let mut w = [0.0f64; {w}];\n{}\
         {ind}ydot[..{n}].copy_from_slice(&y[{n}..{n2}]);\n\
         {ind}ydot[{n}..{n2}].copy_from_slice(&w[{nn}..{w}]);\n\
         {ind}solve({n}, &mut w[..{nn}], 1, &mut ydot[{n}..{n2}])\n}}\n\n",
        body(sys, l, &sys.dynamics, Frame::State, "w", ind, "M and f")?,
        w = n * n + n,
        nn = n * n,
        n2 = 2 * n,
    );
    let k = 2 * n + m;
    let _ = write!(
        s,
        "/// A = d ydot / dy (2n x 2n) and B = d ydot / du (2n x nu), row by row.\n\
         pub fn jacobian(t: f64, y: &[f64], u: &[f64], p: &[f64], a: &mut [f64], b: &mut [f64]) -> Result<(), Singular> {{\n\
         {ind}let mut w = [0.0f64; {w}];\n{}\
         {ind}// w = M, f, df/dq, df/dqd, dM/dq (by q_k), df/du\n\
         {ind}let mut lu = [0.0f64; {nn}];\n\
         {ind}lu.copy_from_slice(&w[..{nn}]);\n\
         {ind}let mut qdd = [0.0f64; {n}];\n\
         {ind}qdd.copy_from_slice(&w[{nn}..{nn} + {n}]);\n\
         {ind}solve({n}, &mut lu, 1, &mut qdd)?;\n\
         {ind}// M dqdd/dx = df/dx - (dM/dx) qdd, for x = q, qd, u\n\
         {ind}let mut x = [0.0f64; {nk}];\n\
         {ind}for i in 0..{n} {{\n\
         {ind}    for c in 0..{n} {{\n\
         {ind}        let mut s = w[{fq} + i * {n} + c];\n\
         {ind}        for j in 0..{n} {{\n\
         {ind}            s -= w[{mq} + c * {nn} + i * {n} + j] * qdd[j];\n\
         {ind}        }}\n\
         {ind}        x[i * {k} + c] = s;\n\
         {ind}        x[i * {k} + {n} + c] = w[{fqd} + i * {n} + c];\n\
         {ind}    }}\n\
         {ind}    for c in 0..{m} {{\n\
         {ind}        x[i * {k} + {n2} + c] = w[{fu} + i * {m} + c];\n\
         {ind}    }}\n\
         {ind}}}\n\
         {ind}lu.copy_from_slice(&w[..{nn}]);\n\
         {ind}solve({n}, &mut lu, {k}, &mut x)?;\n\
         {ind}for i in 0..{n2} {{\n\
         {ind}    for j in 0..{n2} {{\n\
         {ind}        a[i * {n2} + j] = if i < {n} {{ if j == {n} + i {{ 1.0 }} else {{ 0.0 }} }} else {{ x[(i - {n}) * {k} + j] }};\n\
         {ind}    }}\n\
         {ind}    for j in 0..{m} {{\n\
         {ind}        b[i * {m} + j] = if i < {n} {{ 0.0 }} else {{ x[(i - {n}) * {k} + {n2} + j] }};\n\
         {ind}    }}\n\
         {ind}}}\n\
         {ind}Ok(())\n}}\n\n",
        body(sys, l, &sys.jacobian, Frame::State, "w", ind, "the Jacobian")?,
        w = z.jacobian_outputs(),
        nn = n * n,
        nk = n * k,
        n2 = 2 * n,
        fq = o.fq,
        fqd = o.fqd,
        mq = o.mq,
        fu = o.fu,
    );
    let _ = write!(
        s,
        "/// Joint reactions (NR) at the accelerations `qdd`.\n\
         pub fn reactions(t: f64, q: &[f64], qd: &[f64], qdd: &[f64], u: &[f64], p: &[f64], r: &mut [f64]) {{\n{}}}\n\n",
        body(sys, l, &sys.reaction, SPLIT_QDD, "r", ind, "the reactions")?
    );
    let _ = write!(
        s,
        "/// (T, V).\npub fn energies(t: f64, q: &[f64], qd: &[f64], u: &[f64], p: &[f64]) -> [f64; 2] {{\n\
         {ind}let mut e = [0.0f64; 2];\n{}{ind}e\n}}\n",
        body(sys, l, &sys.energies, SPLIT_QD, "e", ind, "the energies")?
    );
    let example = format!(
        "//! Usage example, generated by lagrange.\n\
         //! Integrates {name} from its initial state with explicit Euler steps and\n\
         //! prints the energies. Build: rustc -O main.rs && ./main\n\n\
         mod {name};\n\n\
         fn main() {{\n\
         \x20   use {name}::*;\n\
         \x20   let mut y = INITIAL_STATE;\n\
         \x20   let mut ydot = [0.0; 2 * N];\n\
         \x20   let u = [0.0; NU];\n\
         \x20   let h = 1e-4;\n\
         \x20   for s in 0..=10000 {{\n\
         \x20       let t = s as f64 * h;\n\
         \x20       if s % 2000 == 0 {{\n\
         \x20           let [kinetic, potential] = energies(t, &y[..N], &y[N..], &u, &DEFAULT_PARAMETERS);\n\
         \x20           println!(\"t = {{t:.3}}  T = {{kinetic:.6}}  V = {{potential:.6}}\");\n\
         \x20       }}\n\
         \x20       rhs(t, &y, &u, &DEFAULT_PARAMETERS, &mut ydot).expect(\"the mass matrix is regular\");\n\
         \x20       for i in 0..2 * N {{\n\
         \x20           y[i] += h * ydot[i];\n\
         \x20       }}\n\
         \x20   }}\n}}\n"
    );
    Ok(vec![
        File {
            name: format!("{name}.rs"),
            text: s,
        },
        File {
            name: "main.rs".into(),
            text: example,
        },
    ])
}

/// A Python or Julia list literal.
fn list_literal(items: &[String], empty: &str) -> String {
    if items.is_empty() {
        empty.into()
    } else {
        format!("[{}]", items.join(", "))
    }
}

fn emit_python(sys: &System) -> Result<Vec<File>, CodegenError> {
    let l = Language::Python;
    let z = Sizes::of(sys);
    let o = z.jacobian_layout();
    let (n, m) = (z.n, z.m);
    let name = &sys.name;
    let ind = "    ";
    let mut s = String::from("\"\"\"\n");
    s.push_str(&preamble(sys, ""));
    let _ = write!(
        s,
        "\"\"\"\n\nimport math\n\nimport numpy as np\n\n\
         N = {n}\nNU = {m}\nNP = {np}\nNR = {nr}\n\
         COORDINATES = {}\nINPUTS = {}\nPARAMETERS = {}\nREACTIONS = {}\n\
         DEFAULT_PARAMETERS = np.array({}, dtype=float)\n\
         INITIAL_STATE = np.array({}, dtype=float)\n\n\n\
         def _sqrt(x):\n    return math.sqrt(x) if x >= 0 else math.nan\n\n\n\
         def _sign(x):\n    return 1.0 if x > 0 else (-1.0 if x < 0 else 0.0)\n\n\n\
         def _powf(a, k):\n    return a ** k if a >= 0 else math.nan\n\n\n",
        list_literal(&quoted(&sys.coordinates), "[]"),
        list_literal(&quoted(&names_of(&sys.inputs)), "[]"),
        list_literal(&quoted(&names_of(&sys.parameters)), "[]"),
        list_literal(&quoted(&reaction_names(sys)), "[]"),
        list_literal(&numbers(l, sys.parameters.iter().map(|a| a.value)), "[]"),
        list_literal(&numbers(l, sys.initial.iter().copied()), "[]"),
        np = z.np,
        nr = z.nr,
    );
    let _ = write!(
        s,
        "def mass_matrix(t, q, u, p):\n    \"\"\"M, an n x n array.\"\"\"\n    M = np.empty({nn})\n{}    return M.reshape({n}, {n})\n\n\n",
        body(sys, l, &sys.mass, SPLIT_Q, "M", ind, "M")?,
        nn = n * n
    );
    let _ = write!(
        s,
        "def forcing(t, q, qd, u, p):\n    \"\"\"f, an array of n.\"\"\"\n    f = np.empty({n})\n{}    return f\n\n\n",
        body(sys, l, &sys.forcing, SPLIT_QD, "f", ind, "f")?
    );
    let _ = write!(
        s,
        "def _mass_and_forcing(t, y, u, p):\n    w = np.empty({w})\n{}    return w[:{nn}].reshape({n}, {n}), w[{nn}:]\n\n\n\
         def rhs(t, y, u, p):\n    \"\"\"ydot = (q', M^-1 f); numpy.linalg.LinAlgError if M is singular.\"\"\"\n\
         \x20   M, f = _mass_and_forcing(t, y, u, p)\n\
         \x20   return np.concatenate((np.asarray(y, dtype=float)[{n}:{n2}], np.linalg.solve(M, f)))\n\n\n",
        body(sys, l, &sys.dynamics, Frame::State, "w", ind, "M and f")?,
        w = n * n + n,
        nn = n * n,
        n2 = 2 * n,
    );
    let nn = n * n;
    let _ = write!(
        s,
        "def jacobian(t, y, u, p):\n    \"\"\"(A, B): A = d ydot / dy (2n x 2n), B = d ydot / du (2n x nu).\"\"\"\n\
         \x20   w = np.empty({w})\n{}\
         \x20   M = w[:{nn}].reshape({n}, {n})\n\
         \x20   f = w[{nn}:{e1}]\n\
         \x20   fq = w[{e1}:{e2}].reshape({n}, {n})\n\
         \x20   fqd = w[{e2}:{e3}].reshape({n}, {n})\n\
         \x20   Mq = w[{e3}:{e4}].reshape({n}, {n}, {n})\n\
         \x20   fu = w[{e4}:].reshape({n}, {m})\n\
         \x20   qdd = np.linalg.solve(M, f)\n\
         \x20   # M dqdd/dx = df/dx - (dM/dx) qdd, for x = q, qd, u\n\
         \x20   X = np.linalg.solve(M, np.hstack((fq - np.einsum(\"kij,j->ik\", Mq, qdd), fqd, fu)))\n\
         \x20   A = np.zeros(({n2}, {n2}))\n\
         \x20   A[:{n}, {n}:] = np.eye({n})\n\
         \x20   A[{n}:, :] = X[:, :{n2}]\n\
         \x20   B = np.zeros(({n2}, {m}))\n\
         \x20   B[{n}:, :] = X[:, {n2}:]\n\
         \x20   return A, B\n\n\n",
        body(sys, l, &sys.jacobian, Frame::State, "w", ind, "the Jacobian")?,
        w = z.jacobian_outputs(),
        e1 = o.fq,
        e2 = o.fqd,
        e3 = o.mq,
        e4 = o.fu,
        n2 = 2 * n,
    );
    let _ = write!(
        s,
        "def reactions(t, q, qd, qdd, u, p):\n    \"\"\"The joint reactions (NR) at the accelerations qdd.\"\"\"\n    R = np.empty({nr})\n{}    return R\n\n\n",
        body(sys, l, &sys.reaction, SPLIT_QDD, "R", ind, "the reactions")?,
        nr = z.nr
    );
    let _ = write!(
        s,
        "def energies(t, q, qd, u, p):\n    \"\"\"(T, V).\"\"\"\n    E = [0.0, 0.0]\n{}    return E[0], E[1]\n",
        body(sys, l, &sys.energies, SPLIT_QD, "E", ind, "the energies")?
    );
    let example = format!(
        "\"\"\"Usage example, generated by lagrange.\n\n\
         Integrates {name} from its initial state with SciPy if it is there (else\n\
         explicit Euler steps) and prints the energies. Run: python3 example.py\"\"\"\n\n\
         import numpy as np\n\nimport {name} as model\n\n\
         p = model.DEFAULT_PARAMETERS\nu = np.zeros(model.NU)\ny0 = model.INITIAL_STATE\n\
         times = np.linspace(0.0, 1.0, 6)\n\
         try:\n\
         \x20   from scipy.integrate import solve_ivp\n\n\
         \x20   sol = solve_ivp(lambda t, y: model.rhs(t, y, u, p), (0.0, 1.0), y0, t_eval=times,\n\
         \x20                   jac=lambda t, y: model.jacobian(t, y, u, p)[0], method=\"Radau\", rtol=1e-9, atol=1e-12)\n\
         \x20   states = sol.y.T\n\
         except ImportError:\n\
         \x20   states, y, h = [], y0.copy(), 1e-4\n\
         \x20   for s in range(10001):\n\
         \x20       if s % 2000 == 0:\n\
         \x20           states.append(y.copy())\n\
         \x20       y = y + h * model.rhs(s * h, y, u, p)\n\
         for t, y in zip(times, states):\n\
         \x20   T, V = model.energies(t, y[:model.N], y[model.N:], u, p)\n\
         \x20   print(f\"t = {{t:.3f}}  T = {{T:.6f}}  V = {{V:.6f}}\")\n"
    );
    Ok(vec![
        File {
            name: format!("{name}.py"),
            text: s,
        },
        File {
            name: "example.py".into(),
            text: example,
        },
    ])
}

fn emit_julia(sys: &System) -> Result<Vec<File>, CodegenError> {
    let l = Language::Julia;
    let z = Sizes::of(sys);
    let o = z.jacobian_layout();
    let (n, m) = (z.n, z.m);
    let name = &sys.name;
    let module = module_name(name);
    let ind = "    ";
    let mut s = preamble(sys, "#");
    let _ = write!(
        s,
        "module {module}\n\n\
         export mass_matrix, forcing, rhs, jacobian, reactions, energies\n\n\
         const N = {n}\nconst NU = {m}\nconst NP = {np}\nconst NR = {nr}\n\
         const COORDINATES = {}\nconst INPUTS = {}\nconst PARAMETERS = {}\nconst REACTIONS = {}\n\
         const DEFAULT_PARAMETERS = {}\nconst INITIAL_STATE = {}\n\n",
        list_literal(&quoted(&sys.coordinates), "String[]"),
        list_literal(&quoted(&names_of(&sys.inputs)), "String[]"),
        list_literal(&quoted(&names_of(&sys.parameters)), "String[]"),
        list_literal(&quoted(&reaction_names(sys)), "String[]"),
        list_literal(
            &numbers(l, sys.parameters.iter().map(|a| a.value)),
            "Float64[]"
        ),
        list_literal(&numbers(l, sys.initial.iter().copied()), "Float64[]"),
        np = z.np,
        nr = z.nr,
    );
    let nn = n * n;
    let _ = write!(
        s,
        "\"M, an n × n matrix.\"\nfunction mass_matrix(t, q, u, p)\n    M = zeros({nn})\n{}    return permutedims(reshape(M, {n}, {n}))\nend\n\n",
        body(sys, l, &sys.mass, SPLIT_Q, "M", ind, "M")?
    );
    let _ = write!(
        s,
        "\"f, a vector of n.\"\nfunction forcing(t, q, qd, u, p)\n    f = zeros({n})\n{}    return f\nend\n\n",
        body(sys, l, &sys.forcing, SPLIT_QD, "f", ind, "f")?
    );
    let _ = write!(
        s,
        "\"ẏ = (q̇, M⁻¹f).\"\nfunction rhs(t, y, u, p)\n    w = zeros({w})\n{}\
         \x20   M = permutedims(reshape(w[1:{nn}], {n}, {n}))\n\
         \x20   return vcat(y[{n1}:{n2}], M \\ w[{nn1}:end])\nend\n\n",
        body(sys, l, &sys.dynamics, Frame::State, "w", ind, "M and f")?,
        w = nn + n,
        n1 = n + 1,
        n2 = 2 * n,
        nn1 = nn + 1,
    );
    let _ = write!(
        s,
        "\"(A, B): A = ∂ẏ/∂y (2n × 2n), B = ∂ẏ/∂u (2n × nu).\"\nfunction jacobian(t, y, u, p)\n    w = zeros({w})\n{}\
         \x20   M = permutedims(reshape(w[1:{nn}], {n}, {n}))\n\
         \x20   f = w[{a}:{b}]\n\
         \x20   fq = permutedims(reshape(w[{b1}:{c}], {n}, {n}))\n\
         \x20   fqd = permutedims(reshape(w[{c1}:{d}], {n}, {n}))\n\
         \x20   Mq = w[{d1}:{e}]  # by q_k, then row by row\n\
         \x20   fu = permutedims(reshape(w[{e1}:end], {m}, {n}))\n\
         \x20   qdd = M \\ f\n\
         \x20   # M ∂q̈/∂x = ∂f/∂x − (∂M/∂x) q̈, for x = q, q̇, u\n\
         \x20   G = copy(fq)\n\
         \x20   for k in 1:{n}\n\
         \x20       G[:, k] -= permutedims(reshape(Mq[(k - 1) * {nn} + 1:k * {nn}], {n}, {n})) * qdd\n\
         \x20   end\n\
         \x20   X = M \\ hcat(G, fqd, fu)\n\
         \x20   A = zeros({n2}, {n2})\n\
         \x20   for i in 1:{n}\n\
         \x20       A[i, {n} + i] = 1.0\n\
         \x20   end\n\
         \x20   A[{n1}:end, :] = X[:, 1:{n2}]\n\
         \x20   B = zeros({n2}, {m})\n\
         \x20   B[{n1}:end, :] = X[:, {n21}:end]\n\
         \x20   return A, B\nend\n\n",
        body(sys, l, &sys.jacobian, Frame::State, "w", ind, "the Jacobian")?,
        w = z.jacobian_outputs(),
        a = o.f + 1,
        b = o.fq,
        b1 = o.fq + 1,
        c = o.fqd,
        c1 = o.fqd + 1,
        d = o.mq,
        d1 = o.mq + 1,
        e = o.fu,
        e1 = o.fu + 1,
        n1 = n + 1,
        n2 = 2 * n,
        n21 = 2 * n + 1,
    );
    let _ = write!(
        s,
        "\"The joint reactions (NR) at the accelerations qdd.\"\nfunction reactions(t, q, qd, qdd, u, p)\n    R = zeros({nr})\n{}    return R\nend\n\n",
        body(sys, l, &sys.reaction, SPLIT_QDD, "R", ind, "the reactions")?,
        nr = z.nr
    );
    let _ = write!(
        s,
        "\"(T, V).\"\nfunction energies(t, q, qd, u, p)\n    E = zeros(2)\n{}    return E[1], E[2]\nend\n\nend # module\n",
        body(sys, l, &sys.energies, SPLIT_QD, "E", ind, "the energies")?
    );
    let example = format!(
        "# Usage example, generated by lagrange.\n\
         # Integrates {name} from its initial state with explicit Euler steps and\n\
         # prints the energies. Run: julia example.jl\n\n\
         include(\"{name}.jl\")\nusing .{module}\n\n\
         let p = {module}.DEFAULT_PARAMETERS, u = zeros({module}.NU), y = copy({module}.INITIAL_STATE), h = 1e-4, n = {module}.N\n\
         \x20   for s in 0:10000\n\
         \x20       if s % 2000 == 0\n\
         \x20           T, V = energies(s * h, y[1:n], y[n+1:end], u, p)\n\
         \x20           println(\"t = \", round(s * h, digits=3), \"  T = \", T, \"  V = \", V)\n\
         \x20       end\n\
         \x20       y .+= h .* rhs(s * h, y, u, p)\n\
         \x20   end\nend\n"
    );
    Ok(vec![
        File {
            name: format!("{name}.jl"),
            text: s,
        },
        File {
            name: "example.jl".into(),
            text: example,
        },
    ])
}

/// A Julia module name: the model's name, capitalized.
fn module_name(name: &str) -> String {
    let mut c = name.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => "Model".into(),
    }
}

fn emit_matlab(sys: &System) -> Result<Vec<File>, CodegenError> {
    let l = Language::Matlab;
    let z = Sizes::of(sys);
    let o = z.jacobian_layout();
    let (n, m) = (z.n, z.m);
    let name = &sys.name;
    let ind = "    ";
    let nn = n * n;
    let head = |what: &str| format!("{}% {what}\n", preamble(sys, "%"));
    let mut files = Vec::new();
    let mut file = |fname: String, text: String| files.push(File { name: fname, text });
    let cell = |v: Vec<String>| format!("{{{}}}", v.join(", "));
    let row = |v: Vec<String>| format!("[{}]", v.join(", "));
    let quoted_m = |v: &[String]| v.iter().map(|s| format!("'{s}'")).collect::<Vec<_>>();
    file(
        format!("{name}_info.m"),
        format!(
            "function info = {name}_info()\n{}\
             \x20   info.n = {n};\n    info.nu = {m};\n    info.np = {np};\n    info.nr = {nr};\n\
             \x20   info.coordinates = {};\n    info.inputs = {};\n    info.parameters = {};\n    info.reactions = {};\n\
             \x20   info.default_parameters = {}';\n    info.initial_state = {}';\nend\n",
            head("Sizes, names, the model's parameter values and its initial state."),
            cell(quoted_m(&sys.coordinates)),
            cell(quoted_m(&names_of(&sys.inputs))),
            cell(quoted_m(&names_of(&sys.parameters))),
            cell(quoted_m(&reaction_names(sys))),
            row(numbers(l, sys.parameters.iter().map(|a| a.value))),
            row(numbers(l, sys.initial.iter().copied())),
            np = z.np,
            nr = z.nr,
        ),
    );
    file(
        format!("{name}_mass_matrix.m"),
        format!(
            "function M = {name}_mass_matrix(t, q, u, p)\n{}    M = zeros({nn}, 1);\n{}    M = reshape(M, {n}, {n}).';\nend\n",
            head("M, an n x n matrix."),
            body(sys, l, &sys.mass, SPLIT_Q, "M", ind, "M")?
        ),
    );
    file(
        format!("{name}_forcing.m"),
        format!(
            "function f = {name}_forcing(t, q, qd, u, p)\n{}    f = zeros({n}, 1);\n{}end\n",
            head("f, a column of n."),
            body(sys, l, &sys.forcing, SPLIT_QD, "f", ind, "f")?
        ),
    );
    file(
        format!("{name}_rhs.m"),
        format!(
            "function ydot = {name}_rhs(t, y, u, p)\n{}    w = zeros({w}, 1);\n{}\
             \x20   M = reshape(w(1:{nn}), {n}, {n}).';\n\
             \x20   ydot = [y({n1}:{n2}); M \\ w({nn1}:end)];\nend\n",
            head("ydot = (q', M^-1 f); use it with ode45 as @(t, y) name_rhs(t, y, u, p)."),
            body(sys, l, &sys.dynamics, Frame::State, "w", ind, "M and f")?,
            w = nn + n,
            n1 = n + 1,
            n2 = 2 * n,
            nn1 = nn + 1,
        ),
    );
    file(
        format!("{name}_jacobian.m"),
        format!(
            "function [A, B] = {name}_jacobian(t, y, u, p)\n{}    w = zeros({w}, 1);\n{}\
             \x20   M = reshape(w(1:{nn}), {n}, {n}).';\n\
             \x20   f = w({a}:{b});\n\
             \x20   fq = reshape(w({b1}:{c}), {n}, {n}).';\n\
             \x20   fqd = reshape(w({c1}:{d}), {n}, {n}).';\n\
             \x20   Mq = w({d1}:{e});\n\
             \x20   fu = reshape(w({e1}:end), {m}, {n}).';\n\
             \x20   qdd = M \\ f;\n\
             \x20   % M dqdd/dx = df/dx - (dM/dx) qdd, for x = q, qd, u\n\
             \x20   G = fq;\n\
             \x20   for k = 1:{n}\n\
             \x20       G(:, k) = G(:, k) - reshape(Mq((k - 1) * {nn} + 1:k * {nn}), {n}, {n}).' * qdd;\n\
             \x20   end\n\
             \x20   X = M \\ [G, fqd, fu];\n\
             \x20   A = [zeros({n}), eye({n}); X(:, 1:{n2})];\n\
             \x20   B = [zeros({n}, {m}); X(:, {n21}:end)];\nend\n",
            head("A = d ydot / dy (2n x 2n), B = d ydot / du (2n x nu)."),
            body(sys, l, &sys.jacobian, Frame::State, "w", ind, "the Jacobian")?,
            w = z.jacobian_outputs(),
            a = o.f + 1,
            b = o.fq,
            b1 = o.fq + 1,
            c = o.fqd,
            c1 = o.fqd + 1,
            d = o.mq,
            d1 = o.mq + 1,
            e = o.fu,
            e1 = o.fu + 1,
            n2 = 2 * n,
            n21 = 2 * n + 1,
        ),
    );
    file(
        format!("{name}_reactions.m"),
        format!(
            "function R = {name}_reactions(t, q, qd, qdd, u, p)\n{}    R = zeros({nr}, 1);\n{}end\n",
            head("The joint reactions (nr) at the accelerations qdd."),
            body(sys, l, &sys.reaction, SPLIT_QDD, "R", ind, "the reactions")?,
            nr = z.nr
        ),
    );
    file(
        format!("{name}_energies.m"),
        format!(
            "function E = {name}_energies(t, q, qd, u, p)\n{}    E = zeros(2, 1);\n{}end\n",
            head("E = [T; V]."),
            body(sys, l, &sys.energies, SPLIT_QD, "E", ind, "the energies")?
        ),
    );
    file(
        "example.m".into(),
        format!(
            "% Usage example, generated by lagrange.\n\
             % Integrates {name} from its initial state with ode45 and prints the energies.\n\
             % Run: octave example.m (or example in MATLAB)\n\
             info = {name}_info();\n\
             p = info.default_parameters;\nu = zeros(info.nu, 1);\n\
             [times, states] = ode45(@(t, y) {name}_rhs(t, y, u, p), linspace(0, 1, 6), info.initial_state);\n\
             for i = 1:numel(times)\n\
             \x20   y = states(i, :).';\n\
             \x20   E = {name}_energies(times(i), y(1:info.n), y(info.n + 1:end), u, p);\n\
             \x20   fprintf('t = %.3f  T = %.6f  V = %.6f\\n', times(i), E(1), E(2));\n\
             end\n"
        ),
    );
    Ok(files)
}
