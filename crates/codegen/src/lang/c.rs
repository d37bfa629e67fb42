//! C99: `NAME.h`, `NAME.c` (link with `-lm`) and `example.c`.

use super::{Kernel, Module, Syntax, Target};
use crate::File;
use sim::{Function, Program};

/// The C target.
pub(crate) struct C;

const SYNTAX: Syntax = Syntax::new(&["c"], "//")
    .non_finite("NAN", "INFINITY")
    .statements("const double ", ";");

impl Target for C {
    fn syntax(&self) -> &'static Syntax {
        &SYNTAX
    }

    fn powi(&self, a: &str, k: i32) -> String {
        format!("lg_powi({a}, {k})")
    }

    fn powf(&self, a: &str, k: &str) -> String {
        format!("pow({a}, {k})")
    }

    fn call(&self, f: Function, a: &str) -> String {
        match f {
            Function::Abs => format!("fabs({a})"),
            Function::Sign => format!("lg_sign({a})"),
            _ => format!("{}({a})", super::math_name(f)),
        }
    }

    fn function(&self, m: &Module, kernel: Kernel, body: &str) -> String {
        // outputs that may go unwritten (no inputs, no joints) are marked too
        let unwritten: &[&str] = match kernel {
            Kernel::Jacobian => &["B"],
            Kernel::Reactions => &["R"],
            _ => &[],
        };
        let unused: String = kernel
            .arguments()
            .iter()
            .chain(unwritten)
            .map(|a| format!("    (void){a};\n"))
            .collect();
        let (before, after) = match kernel {
            Kernel::Rhs => ("    double w[@w@];\n", RHS),
            Kernel::Jacobian => ("    double w[@jw@];\n", JACOBIAN),
            _ => ("", ""),
        };
        let template = format!("@signature@\n{{\n@unused@{before}@body@{after}}}\n");
        let more = [
            ("signature", prototype(m.name, kernel)),
            ("unused", unused),
            ("m1", m.m.max(1).to_string()),
        ];
        m.function_text(&template, kernel, body, &more)
    }

    fn files(&self, m: &Module, functions: &[String]) -> Vec<File> {
        let name = m.name;
        let comment = format!("/*\n{} */\n", m.preamble(" *"));
        let prototypes: String = Kernel::ALL
            .iter()
            .map(|&k| format!("/* {} */\n{};\n", signature(k).2, prototype(name, k)))
            .collect();
        // names end in NULL, numbers in a spare 0.0 (C has no empty arrays)
        let ended = |mut v: Vec<String>, numbers: bool| {
            v.push(if numbers { "0.0" } else { "NULL" }.into());
            v.join(", ")
        };
        let mut keys = m.list_keys(self, '"', &ended);
        keys.push(("up", name.to_ascii_uppercase()));
        keys.push(("helpers", HELPERS.to_string()));
        keys.push(("prototypes", prototypes));
        vec![
            File {
                name: format!("{name}.h"),
                text: comment.clone() + &m.fill(HEADER, &keys),
            },
            File {
                name: format!("{name}.c"),
                text: comment + &m.fill(SOURCE, &keys) + &functions.join("\n"),
            },
            File {
                name: "example.c".into(),
                text: m.fill(EXAMPLE, &keys),
            },
        ]
    }
}

/// The C source of `program` as `sim`'s native back end loads it
/// (`sim::NativeProgram::build_source`): `void lg_first(const double *in,
/// double *out)` computes the outputs of the program's first stage,
/// `void lg_all(…)` every output; `in` holds the input slots, `out` receives
/// the outputs in order. Each operation is the interpreter's (powers by the
/// same squarings as Rust's `powi`, sgn as `sym::sign`), so that compiled
/// without contraction of products into fused multiply–adds it gives the
/// interpreter's results to the bit.
///
/// ```
/// use sim::{Binding, Program};
/// let mut cx = sym::Context::new();
/// let e = cx.parse("x^3 + sin(x)").unwrap();
/// let x = cx.lookup("x").unwrap();
/// let p = Program::compile(&cx, &[e], &|s| (s == x).then_some(Binding::Input(0))).unwrap();
/// let c = codegen::native_source(&p);
/// assert!(c.contains("void lg_all(const double *restrict in, double *restrict out)"));
/// assert!(c.contains("lg_powi(in[0], 3)"));
/// ```
pub fn native_source(program: &Program) -> String {
    let (code, outputs) = program.listing();
    let input = |s: usize| format!("in[{s}]");
    let first = program.first_stage_operation_count();
    let first_outputs = program.first_stage_output_count();
    let stage = |name: &str, code: &[sim::Instruction], outputs: &[sim::Operand]| {
        format!(
            "void lg_{name}(const double *restrict in, double *restrict out)\n{{\n{}}}\n",
            super::statements(&C, code, outputs, &input, "out")
        )
    };
    format!(
        "/* A register program of lagrange, printed by its C target for the native back end. */\n\
         #include <math.h>\n\n{HELPERS}\n{}{}",
        stage("first", &code[..first], &outputs[..first_outputs]),
        stage("all", &code, &outputs),
    )
}

/// `static void NAME(const double *p, double *out)`: the outputs of
/// `program`, a program of the parameters alone (read from `p`), of `sys`.
pub(crate) fn parameter_function(
    sys: &crate::System,
    name: &str,
    program: &Program,
) -> Result<String, crate::CodegenError> {
    let (code, outputs) = program.listing();
    let other = std::cell::Cell::new(false);
    let input = |slot: usize| match sys.slot(slot) {
        crate::Slot::P(j) => format!("p[{j}]"),
        _ => {
            other.set(true);
            "0".into()
        }
    };
    let body = super::statements(&C, &code, &outputs, &input, "out");
    if other.get() {
        return Err(crate::CodegenError::Compile(format!(
            "`{name}` depends on more than the parameters"
        )));
    }
    Ok(format!(
        "static void {name}(const double *p, double *out)\n{{\n    (void)p;\n    (void)out;\n{body}}}\n"
    ))
}

/// The operations C lacks, as the simulator's interpreter computes them.
const HELPERS: &str = r#"/* sgn x as the simulator: 1, -1, 0 for ±0, NaN for NaN */
static inline double lg_sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : (x == x ? 0.0 : x)); }

/* x^k by the squarings of Rust's powi (compiler-builtins' __powidf2): |k|
 * first, then the reciprocal for k < 0 */
static inline double lg_powi(double x, int k)
{
    unsigned n = k < 0 ? 0u - (unsigned)k : (unsigned)k;
    double r = 1.0;
    for (;;) {
        if (n & 1u) r *= x;
        n >>= 1;
        if (n == 0) break;
        x *= x;
    }
    return k < 0 ? 1.0 / r : r;
}
"#;

/// A kernel's return type, the arrays it writes (beyond the common arguments)
/// and what it computes.
fn signature(kernel: Kernel) -> (&'static str, &'static [&'static str], &'static str) {
    match kernel {
        Kernel::Mass => ("void", &["M"], "M (n x n)."),
        Kernel::Forcing => ("void", &["f"], "f (n)."),
        Kernel::Rhs => (
            "int",
            &["ydot"],
            "ydot = (q', M^-1 f) (2n); 0, or -1 if M is singular.",
        ),
        Kernel::Jacobian => (
            "int",
            &["A", "B"],
            "A = d ydot / dy (2n x 2n) and B = d ydot / du (2n x nu); 0, or -1 if M is singular.",
        ),
        Kernel::Reactions => (
            "void",
            &["R"],
            "Joint reactions (nr) at the accelerations qdd.",
        ),
        Kernel::Energies => ("void", &["E"], "E = (T, V)."),
    }
}

/// `int NAME_rhs(double t, const double *y, …, double *ydot)`.
fn prototype(name: &str, kernel: Kernel) -> String {
    let (returns, outputs, _) = signature(kernel);
    let inputs = kernel.arguments().iter().map(|&a| match a {
        "t" => "double t".to_string(),
        a => format!("const double *{a}"),
    });
    let outputs = outputs.iter().map(|a| format!("double *{a}"));
    let arguments: Vec<String> = inputs.chain(outputs).collect();
    format!(
        "{returns} {name}_{}({})",
        kernel.function_name(),
        arguments.join(", ")
    )
}

const HEADER: &str = r#"#ifndef @up@_H
#define @up@_H

#define @up@_N @n@   /* coordinates */
#define @up@_NU @m@  /* inputs */
#define @up@_NP @np@ /* parameters */
#define @up@_NR @nr@ /* reaction components */

/* Names, each list ending in NULL. */
extern const char *const @name@_coordinate_names[];
extern const char *const @name@_input_names[];
extern const char *const @name@_parameter_names[];
extern const char *const @name@_reaction_names[];
/* The model's parameter values and initial state (one spare element each). */
extern const double @name@_default_parameters[];
extern const double @name@_initial_state[];

@prototypes@
#endif
"#;

const SOURCE: &str = r#"#include <math.h>
#include <stddef.h>
#include "@name@.h"

const char *const @name@_coordinate_names[] = {@coordinates@};
const char *const @name@_input_names[] = {@inputs@};
const char *const @name@_parameter_names[] = {@parameters@};
const char *const @name@_reaction_names[] = {@reactions@};
const double @name@_default_parameters[] = {@values@};
const double @name@_initial_state[] = {@initial@};

@helpers@
/* Solves A X = B for X by LU with partial pivoting: A (n x n) is overwritten
 * by its factors, B (n x k) by X. Returns 0, or -1 if A is singular. */
static int lg_solve(int n, double *a, int k, double *b)
{
    for (int c = 0; c < n; ++c) {
        int pivot = c;
        for (int r = c + 1; r < n; ++r)
            if (fabs(a[r * n + c]) > fabs(a[pivot * n + c])) pivot = r;
        if (!(fabs(a[pivot * n + c]) > 0.0)) return -1;
        if (pivot != c) {
            for (int j = 0; j < n; ++j) { double s = a[c * n + j]; a[c * n + j] = a[pivot * n + j]; a[pivot * n + j] = s; }
            for (int j = 0; j < k; ++j) { double s = b[c * k + j]; b[c * k + j] = b[pivot * k + j]; b[pivot * k + j] = s; }
        }
        for (int r = c + 1; r < n; ++r) {
            double f = a[r * n + c] / a[c * n + c];
            for (int j = c + 1; j < n; ++j) a[r * n + j] -= f * a[c * n + j];
            for (int j = 0; j < k; ++j) b[r * k + j] -= f * b[c * k + j];
        }
    }
    for (int c = n - 1; c >= 0; --c)
        for (int j = 0; j < k; ++j) {
            double s = b[c * k + j];
            for (int r = c + 1; r < n; ++r) s -= a[c * n + r] * b[r * k + j];
            b[c * k + j] = s / a[c * n + c];
        }
    return 0;
}

"#;

/// After the listing of M and f in `rhs`.
const RHS: &str = r#"    for (int i = 0; i < @n@; ++i) ydot[i] = y[@n@ + i];
    for (int i = 0; i < @n@; ++i) ydot[@n@ + i] = w[@nn@ + i];
    return lg_solve(@n@, w, 1, ydot + @n@);
"#;

/// After the listing of the Jacobian program in `jacobian`.
const JACOBIAN: &str = r#"    /* w = M, f, df/dq, df/dqd, dM/dq (by q_k), df/du */
    double lu[@nn@], qdd[@n@], x[@nk@];
    for (int i = 0; i < @nn@; ++i) lu[i] = w[i];
    for (int i = 0; i < @n@; ++i) qdd[i] = w[@nn@ + i];
    if (lg_solve(@n@, lu, 1, qdd) != 0) return -1;
    /* M dqdd/dx = df/dx - (dM/dx) qdd, for x = q, qd, u */
    for (int i = 0; i < @n@; ++i) {
        for (int c = 0; c < @n@; ++c) {
            double s = w[@fq@ + i * @n@ + c];
            for (int j = 0; j < @n@; ++j) s -= w[@mq@ + c * @nn@ + i * @n@ + j] * qdd[j];
            x[i * @k@ + c] = s;
            x[i * @k@ + @n@ + c] = w[@fqd@ + i * @n@ + c];
        }
        for (int c = 0; c < @m@; ++c) x[i * @k@ + @n2@ + c] = w[@fu@ + i * @m@ + c];
    }
    for (int i = 0; i < @nn@; ++i) lu[i] = w[i];
    if (lg_solve(@n@, lu, @k@, x) != 0) return -1;
    for (int i = 0; i < @n2@; ++i) {
        for (int j = 0; j < @n2@; ++j)
            A[i * @n2@ + j] = i < @n@ ? (j == @n@ + i ? 1.0 : 0.0) : x[(i - @n@) * @k@ + j];
        for (int j = 0; j < @m@; ++j) B[i * @m1@ + j] = i < @n@ ? 0.0 : x[(i - @n@) * @k@ + @n2@ + j];
    }
    return 0;
"#;

const EXAMPLE: &str = r#"/* Usage example, generated by lagrange.
 * Integrates @name@ from its initial state with explicit Euler steps and
 * prints the energies. Build: cc -O2 example.c @name@.c -lm -o example */
#include <stdio.h>
#include "@name@.h"

int main(void)
{
    double y[2 * @up@_N], ydot[2 * @up@_N], u[@up@_NU + 1] = {0}, E[2];
    const double h = 1e-4;
    for (int i = 0; i < 2 * @up@_N; ++i) y[i] = @name@_initial_state[i];
    for (int s = 0; s <= 10000; ++s) {
        if (s % 2000 == 0) {
            @name@_energies(s * h, y, y + @up@_N, u, @name@_default_parameters, E);
            printf("t = %.3f  T = %.6f  V = %.6f\n", s * h, E[0], E[1]);
        }
        if (@name@_rhs(s * h, y, u, @name@_default_parameters, ydot) != 0) {
            fprintf(stderr, "singular mass matrix at t = %g\n", s * h);
            return 1;
        }
        for (int i = 0; i < 2 * @up@_N; ++i) y[i] += h * ydot[i];
    }
    return 0;
}
"#;
