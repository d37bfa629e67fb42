//! Rust: `NAME.rs`, a module with no dependencies, and `main.rs`.

use super::{Kernel, Module, Syntax, Target};
use crate::File;
use sim::Function;

/// The Rust target.
pub(crate) struct Rust;

// literals are typed, so that methods may be called on them
const SYNTAX: Syntax = Syntax::new(&["rust", "rs"], "//")
    .non_finite("f64::NAN", "f64::INFINITY")
    .literal_suffix("_f64")
    .statements("let ", ";");

impl Target for Rust {
    fn syntax(&self) -> &'static Syntax {
        &SYNTAX
    }

    fn powi(&self, a: &str, k: i32) -> String {
        format!("{a}.powi({k})")
    }

    fn powf(&self, a: &str, k: &str) -> String {
        format!("{a}.powf({k})")
    }

    fn call(&self, f: Function, a: &str) -> String {
        match f {
            Function::Sign => format!("sign({a})"),
            Function::Ln => format!("{a}.ln()"),
            _ => format!("{a}.{}()", super::math_name(f)),
        }
    }

    fn output_array(&self, kernel: Kernel) -> String {
        kernel.array().to_ascii_lowercase()
    }

    fn function(&self, m: &Module, kernel: Kernel, body: &str) -> String {
        let (doc, outputs, returns, before, after) = match kernel {
            Kernel::Mass => ("M (n x n, row by row).", ", m: &mut [f64]", "", "", ""),
            Kernel::Forcing => ("f (n).", ", f: &mut [f64]", "", "", ""),
            Kernel::Rhs => (
                "ydot = (q', M^-1 f) (2n).",
                ", ydot: &mut [f64]",
                " -> Result<(), Singular>",
                "    let mut w = [0.0f64; @w@];\n",
                RHS,
            ),
            Kernel::Jacobian => (
                "A = d ydot / dy (2n x 2n) and B = d ydot / du (2n x nu), row by row.",
                ", a: &mut [f64], b: &mut [f64]",
                " -> Result<(), Singular>",
                "    let mut w = [0.0f64; @jw@];\n",
                JACOBIAN,
            ),
            Kernel::Reactions => (
                "Joint reactions (NR) at the accelerations `qdd`.",
                ", r: &mut [f64]",
                "",
                "",
                "",
            ),
            Kernel::Energies => (
                "(T, V).",
                "",
                " -> [f64; 2]",
                "    let mut e = [0.0f64; 2];\n",
                "    e\n",
            ),
        };
        let arguments: Vec<String> = kernel
            .arguments()
            .iter()
            .map(|&a| match a {
                "t" => "t: f64".to_string(),
                a => format!("{a}: &[f64]"),
            })
            .collect();
        let template =
            format!("/// {doc}\npub fn @function@(@arguments@{outputs}){returns} {{\n{before}@body@{after}}}\n");
        m.function_text(
            &template,
            kernel,
            body,
            &[("arguments", arguments.join(", "))],
        )
    }

    fn files(&self, m: &Module, functions: &[String]) -> Vec<File> {
        let mut keys = m.list_keys(self, '"', &|v, _| v.join(", "));
        keys.push(("preamble", m.preamble("//!")));
        vec![
            File {
                name: format!("{}.rs", m.name),
                text: m.fill(MODULE, &keys) + &functions.join("\n"),
            },
            File {
                name: "main.rs".into(),
                text: m.fill(EXAMPLE, &keys),
            },
        ]
    }
}

const MODULE: &str = r#"@preamble@#![allow(dead_code, unused_variables, clippy::all)]

/// Coordinates.
pub const N: usize = @n@;
/// Inputs.
pub const NU: usize = @m@;
/// Parameters.
pub const NP: usize = @np@;
/// Reaction components.
pub const NR: usize = @nr@;
/// Coordinate names.
pub const COORDINATES: [&str; N] = [@coordinates@];
/// Input names.
pub const INPUTS: [&str; NU] = [@inputs@];
/// Parameter names.
pub const PARAMETERS: [&str; NP] = [@parameters@];
/// Reaction component names.
pub const REACTIONS: [&str; NR] = [@reactions@];
/// The model's parameter values.
pub const DEFAULT_PARAMETERS: [f64; NP] = [@values@];
/// The model's initial state (q, q').
pub const INITIAL_STATE: [f64; 2 * N] = [@initial@];

/// The mass matrix is singular.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Singular;

fn sign(x: f64) -> f64 {
    if x > 0.0 { 1.0 } else if x < 0.0 { -1.0 } else { 0.0 }
}

/// Solves A X = B by LU with partial pivoting: `a` (n x n) is overwritten by
/// its factors, `b` (n x k) by X.
fn solve(n: usize, a: &mut [f64], k: usize, b: &mut [f64]) -> Result<(), Singular> {
    for c in 0..n {
        let mut pivot = c;
        for r in c + 1..n {
            if a[r * n + c].abs() > a[pivot * n + c].abs() {
                pivot = r;
            }
        }
        if !(a[pivot * n + c].abs() > 0.0) {
            return Err(Singular);
        }
        if pivot != c {
            for j in 0..n {
                a.swap(c * n + j, pivot * n + j);
            }
            for j in 0..k {
                b.swap(c * k + j, pivot * k + j);
            }
        }
        for r in c + 1..n {
            let f = a[r * n + c] / a[c * n + c];
            for j in c + 1..n {
                a[r * n + j] -= f * a[c * n + j];
            }
            for j in 0..k {
                b[r * k + j] -= f * b[c * k + j];
            }
        }
    }
    for c in (0..n).rev() {
        for j in 0..k {
            let mut s = b[c * k + j];
            for r in c + 1..n {
                s -= a[c * n + r] * b[r * k + j];
            }
            b[c * k + j] = s / a[c * n + c];
        }
    }
    Ok(())
}

"#;

/// After the listing of M and f in `rhs`.
const RHS: &str = r#"    ydot[..@n@].copy_from_slice(&y[@n@..@n2@]);
    ydot[@n@..@n2@].copy_from_slice(&w[@nn@..@w@]);
    solve(@n@, &mut w[..@nn@], 1, &mut ydot[@n@..@n2@])
"#;

/// After the listing of the Jacobian program in `jacobian`.
const JACOBIAN: &str = r#"    // w = M, f, df/dq, df/dqd, dM/dq (by q_k), df/du
    let mut lu = [0.0f64; @nn@];
    lu.copy_from_slice(&w[..@nn@]);
    let mut qdd = [0.0f64; @n@];
    qdd.copy_from_slice(&w[@nn@..@nn@ + @n@]);
    solve(@n@, &mut lu, 1, &mut qdd)?;
    // M dqdd/dx = df/dx - (dM/dx) qdd, for x = q, qd, u
    let mut x = [0.0f64; @nk@];
    for i in 0..@n@ {
        for c in 0..@n@ {
            let mut s = w[@fq@ + i * @n@ + c];
            for j in 0..@n@ {
                s -= w[@mq@ + c * @nn@ + i * @n@ + j] * qdd[j];
            }
            x[i * @k@ + c] = s;
            x[i * @k@ + @n@ + c] = w[@fqd@ + i * @n@ + c];
        }
        for c in 0..@m@ {
            x[i * @k@ + @n2@ + c] = w[@fu@ + i * @m@ + c];
        }
    }
    lu.copy_from_slice(&w[..@nn@]);
    solve(@n@, &mut lu, @k@, &mut x)?;
    for i in 0..@n2@ {
        for j in 0..@n2@ {
            a[i * @n2@ + j] = if i < @n@ { if j == @n@ + i { 1.0 } else { 0.0 } } else { x[(i - @n@) * @k@ + j] };
        }
        for j in 0..@m@ {
            b[i * @m@ + j] = if i < @n@ { 0.0 } else { x[(i - @n@) * @k@ + @n2@ + j] };
        }
    }
    Ok(())
"#;

const EXAMPLE: &str = r#"//! Usage example, generated by lagrange.
//! Integrates @name@ from its initial state with explicit Euler steps and
//! prints the energies. Build: rustc -O main.rs && ./main

#[allow(non_snake_case)] // the module is named after the model file
mod @name@;

fn main() {
    use @name@::*;
    let mut y = INITIAL_STATE;
    let mut ydot = [0.0; 2 * N];
    let u = [0.0; NU];
    let h = 1e-4;
    for s in 0..=10000 {
        let t = s as f64 * h;
        if s % 2000 == 0 {
            let [kinetic, potential] = energies(t, &y[..N], &y[N..], &u, &DEFAULT_PARAMETERS);
            println!("t = {t:.3}  T = {kinetic:.6}  V = {potential:.6}");
        }
        rhs(t, &y, &u, &DEFAULT_PARAMETERS, &mut ydot).expect("the mass matrix is regular");
        for i in 0..2 * N {
            y[i] += h * ydot[i];
        }
    }
}
"#;
