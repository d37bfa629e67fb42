//! The generated modules, compiled and run, against the simulator.
//!
//! For each model the generated C (cc), Rust (rustc) and Python (NumPy) code
//! evaluates the right-hand side, its Jacobians, the reactions and the energies
//! at random states; the right-hand side, reactions and energies must agree
//! with `sim::System` (what `lagrange simulate` integrates) to 1e-12, and the
//! Jacobians with central differences of the simulator's right-hand side — an
//! independent computation — to 1e-6. Julia and MATLAB output is checked for
//! structure, and run by Julia and Octave. A test whose tool is missing says
//! `SKIPPED <test>: <tool> not found` and fails under CI.

mod tools;

use std::io::Write as _;
use std::path::Path;
use std::process::{Command, Stdio};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// Models without friction or constraints: planar and spatial, with inputs,
/// moving supports, dampers and a generated chain.
fn models() -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = [
        "cart_pendulum",
        "cart_pendulum_damped",
        "cart_pendulum_forced",
        "double_pendulum",
        "elastic_pendulum",
        "pendulum_moving_support",
        "spherical_pendulum",
        "spherical_double_pendulum",
        "heavy_top",
    ]
    .iter()
    .map(|n| {
        let text = std::fs::read_to_string(format!("{ROOT}/examples/{n}.lag")).unwrap();
        (n.to_string(), text)
    })
    .collect();
    v.push(("chain4".into(), model::generate::chain(4)));
    v
}

/// One sample: time, state and input values.
struct Sample {
    t: f64,
    y: Vec<f64>,
    u: Vec<f64>,
}

/// What the simulator says at a sample.
struct Expected {
    ydot: Vec<f64>,
    jac_a: Vec<f64>,
    reactions: Vec<f64>,
    energies: [f64; 2],
}

/// A small deterministic generator (the test must not depend on a seed file).
struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

struct Case {
    name: String,
    sys: codegen::System,
    samples: Vec<Sample>,
    expected: Vec<Expected>,
}

fn case(name: &str, text: &str) -> Case {
    let mut f = model::read_model(&format!("{name}.lag"), text).unwrap();
    let d = mech::derive(&mut f.model).unwrap();
    let sys = codegen::system(&mut f.model, &d).unwrap();
    let mut sim = sim::System::compile(&mut f.model, &d, &Default::default()).unwrap();
    let n = sys.n();
    let values = f.model.parameter_values(&[]);
    let time = f.model.cx.time();
    // the inputs' values and rates from their definitions, as the simulator takes them
    let mut definitions = Vec::new();
    for input in f.model.inputs.clone() {
        let mut e = input.definition.expect("examples define their inputs");
        e = f.model.expand_definitions(e);
        definitions.push(e);
    }
    while definitions.len() < sys.inputs.len() {
        let last = definitions[definitions.len() - f.model.inputs.len()];
        let rate = f.model.cx.diff(last, time);
        definitions.push(rate);
    }
    let mut rng = Lcg(0x5eed ^ name.len() as u64);
    let mut samples = Vec::new();
    let mut expected = Vec::new();
    for _ in 0..6 {
        let t = rng.uniform(0.0, 2.0);
        let mut y: Vec<f64> = (0..n).map(|_| rng.uniform(-1.2, 1.2)).collect();
        y.extend((0..n).map(|_| rng.uniform(-2.0, 2.0)));
        let u: Vec<f64> = definitions
            .iter()
            .map(|&e| {
                f.model.cx.eval(e, &|s| {
                    if s == time {
                        Some(t)
                    } else {
                        values.get(&s).copied()
                    }
                })
            })
            .collect();
        let mut state = y.clone();
        state.push(0.0);
        let mut ydot = vec![0.0; 2 * n + 1];
        sim.rhs(t, &state, &mut ydot).unwrap();
        ydot.truncate(2 * n);
        let mut reactions = vec![0.0; sys.reactions.len() * sys.reaction_components];
        sim.reaction_forces(t, &state, &mut reactions);
        let (kinetic, potential) = sim.energies(t, &state);
        // ∂ẏ/∂y by central differences of the simulator's right-hand side
        let h = 1e-6;
        let mut jac_a = vec![0.0; 4 * n * n];
        for j in 0..2 * n {
            let mut plus = vec![0.0; 2 * n + 1];
            let mut minus = vec![0.0; 2 * n + 1];
            let mut s = state.clone();
            s[j] += h;
            sim.rhs(t, &s, &mut plus).unwrap();
            s[j] -= 2.0 * h;
            sim.rhs(t, &s, &mut minus).unwrap();
            for i in 0..2 * n {
                jac_a[i * 2 * n + j] = (plus[i] - minus[i]) / (2.0 * h);
            }
        }
        samples.push(Sample { t, y, u });
        expected.push(Expected {
            ydot,
            jac_a,
            reactions,
            energies: [kinetic, potential],
        });
    }
    Case {
        name: name.into(),
        sys,
        samples,
        expected,
    }
}

fn input_text(case: &Case) -> String {
    let mut s = String::new();
    for x in &case.samples {
        let mut row = vec![x.t];
        row.extend(&x.y);
        row.extend(&x.u);
        let row: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
        s.push_str(&row.join(" "));
        s.push('\n');
    }
    s
}

fn run(cmd: &mut Command, input: &str) -> String {
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{cmd:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// Each output line: ẏ (2n), A (4n²), B (2n·m), reactions, T, V.
fn compare(case: &Case, lang: &str, output: &str) {
    let n = case.sys.n();
    let m = case.sys.inputs.len();
    let lines: Vec<&str> = output.lines().collect();
    assert_eq!(lines.len(), case.samples.len(), "{lang} {}", case.name);
    for (k, line) in lines.iter().enumerate() {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        let e = &case.expected[k];
        let (ydot, rest) = v.split_at(2 * n);
        let (a, rest) = rest.split_at(4 * n * n);
        let (b, rest) = rest.split_at(2 * n * m);
        let (r, en) = rest.split_at(e.reactions.len());
        let what = format!("{lang} {} sample {k}", case.name);
        for (i, (x, y)) in ydot.iter().zip(&e.ydot).enumerate() {
            assert!(close(*x, *y, 1e-12), "{what}: ydot[{i}] {x} vs {y}");
        }
        for (i, (x, y)) in r.iter().zip(&e.reactions).enumerate() {
            assert!(close(*x, *y, 1e-12), "{what}: R[{i}] {x} vs {y}");
        }
        assert!(close(en[0], e.energies[0], 1e-12), "{what}: T");
        assert!(close(en[1], e.energies[1], 1e-12), "{what}: V");
        for (i, (x, y)) in a.iter().zip(&e.jac_a).enumerate() {
            assert!(close(*x, *y, 1e-6), "{what}: A[{i}] {x} vs {y}");
        }
        // B is checked against differences of the generated forcing in its own test
        assert_eq!(b.len(), 2 * n * m);
    }
}

fn write_files(dir: &Path, files: &[codegen::File]) {
    for f in files {
        std::fs::write(dir.join(&f.name), &f.text).unwrap();
    }
}

#[test]
fn generated_c_agrees_with_the_simulator() {
    let Some(cc) = tools::cc("generated_c_agrees_with_the_simulator") else {
        return;
    };
    for (name, text) in models() {
        let c = case(&name, &text);
        let dir = tempfile::tempdir().unwrap();
        let files = codegen::emit(&c.sys, codegen::Language::C).unwrap();
        write_files(dir.path(), &files);
        let s = &c.sys.name;
        let harness = format!(
            "#include <stdio.h>\n#include \"{s}.h\"\n\
             #define N {up}_N\n#define NU {up}_NU\n#define NR {up}_NR\n\
             int main(void) {{\n\
             double t, y[2 * N], u[NU + 1], ydot[2 * N], A[4 * N * N], B[2 * N * NU + 1], R[NR + 1], E[2];\n\
             while (scanf(\"%lf\", &t) == 1) {{\n\
             for (int i = 0; i < 2 * N; ++i) if (scanf(\"%lf\", &y[i]) != 1) return 2;\n\
             for (int i = 0; i < NU; ++i) if (scanf(\"%lf\", &u[i]) != 1) return 2;\n\
             if ({s}_rhs(t, y, u, {s}_default_parameters, ydot)) return 3;\n\
             if ({s}_jacobian(t, y, u, {s}_default_parameters, A, B)) return 3;\n\
             {s}_reactions(t, y, y + N, ydot + N, u, {s}_default_parameters, R);\n\
             {s}_energies(t, y, y + N, u, {s}_default_parameters, E);\n\
             for (int i = 0; i < 2 * N; ++i) printf(\"%.17g \", ydot[i]);\n\
             for (int i = 0; i < 4 * N * N; ++i) printf(\"%.17g \", A[i]);\n\
             for (int i = 0; i < 2 * N * NU; ++i) printf(\"%.17g \", B[i]);\n\
             for (int i = 0; i < NR; ++i) printf(\"%.17g \", R[i]);\n\
             printf(\"%.17g %.17g\\n\", E[0], E[1]);\n}}\nreturn 0;\n}}\n",
            up = s.to_ascii_uppercase()
        );
        std::fs::write(dir.path().join("harness.c"), harness).unwrap();
        let exe = dir.path().join("harness");
        let status = Command::new(&cc)
            .args(["-std=c99", "-O1", "-Wall", "-Wextra", "-Werror"])
            .arg(dir.path().join("harness.c"))
            .arg(dir.path().join(format!("{s}.c")))
            .arg("-lm")
            .arg("-o")
            .arg(&exe)
            .status()
            .expect("cc runs");
        assert!(status.success(), "{name}: the generated C compiles cleanly");
        let out = run(&mut Command::new(&exe), &input_text(&c));
        compare(&c, "C", &out);
        // and the usage example builds and runs
        let status = Command::new(&cc)
            .args(["-std=c99", "-O1", "-Wall", "-Werror"])
            .arg(dir.path().join("example.c"))
            .arg(dir.path().join(format!("{s}.c")))
            .arg("-lm")
            .arg("-o")
            .arg(dir.path().join("example"))
            .status()
            .unwrap();
        assert!(status.success());
        let out = run(&mut Command::new(dir.path().join("example")), "");
        assert_eq!(out.lines().count(), 6, "{out}");
    }
}

#[test]
fn generated_rust_agrees_with_the_simulator() {
    let Some(rustc) = tools::rustc("generated_rust_agrees_with_the_simulator") else {
        return;
    };
    // one crate holding every model's module: one rustc run
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<Case> = models().iter().map(|(n, t)| case(n, t)).collect();
    let mut main = String::from("#![deny(warnings)]\nuse std::io::Read;\n");
    let mut dispatch = String::new();
    for c in &cases {
        let files = codegen::emit(&c.sys, codegen::Language::Rust).unwrap();
        write_files(dir.path(), &files[..1]);
        let s = &c.sys.name;
        main.push_str(&format!("mod {s};\n"));
        dispatch.push_str(&format!(
            "        \"{s}\" => {{\n\
             \x20           use {s} as m;\n\
             \x20           let (t, y, u) = (v[0], &v[1..1 + 2 * m::N], &v[1 + 2 * m::N..]);\n\
             \x20           let p = &m::DEFAULT_PARAMETERS;\n\
             \x20           let mut ydot = vec![0.0; 2 * m::N];\n\
             \x20           m::rhs(t, y, u, p, &mut ydot).unwrap();\n\
             \x20           let mut a = vec![0.0; 4 * m::N * m::N];\n\
             \x20           let mut b = vec![0.0; 2 * m::N * m::NU];\n\
             \x20           m::jacobian(t, y, u, p, &mut a, &mut b).unwrap();\n\
             \x20           let mut r = vec![0.0; m::NR];\n\
             \x20           m::reactions(t, &y[..m::N], &y[m::N..], &ydot[m::N..], u, p, &mut r);\n\
             \x20           let e = m::energies(t, &y[..m::N], &y[m::N..], u, p);\n\
             \x20           [ydot, a, b, r, e.to_vec()].concat()\n\
             \x20       }}\n"
        ));
    }
    main.push_str(&format!(
        "fn main() {{\n\
         \x20   let which = std::env::args().nth(1).unwrap();\n\
         \x20   let mut text = String::new();\n\
         \x20   std::io::stdin().read_to_string(&mut text).unwrap();\n\
         \x20   for line in text.lines() {{\n\
         \x20       let v: Vec<f64> = line.split_whitespace().map(|x| x.parse().unwrap()).collect();\n\
         \x20       let out: Vec<f64> = match which.as_str() {{\n{dispatch}\
         \x20           _ => panic!(\"unknown model\"),\n\
         \x20       }};\n\
         \x20       let out: Vec<String> = out.iter().map(|x| format!(\"{{x:e}}\")).collect();\n\
         \x20       println!(\"{{}}\", out.join(\" \"));\n\
         \x20   }}\n}}\n"
    ));
    std::fs::write(dir.path().join("main.rs"), main).unwrap();
    let exe = dir.path().join("harness");
    let out = Command::new(rustc)
        .args(["--edition", "2021", "-O"])
        .arg(dir.path().join("main.rs"))
        .arg("-o")
        .arg(&exe)
        .output()
        .expect("rustc runs");
    assert!(
        out.status.success(),
        "the generated Rust compiles without warnings:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for c in &cases {
        let out = run(Command::new(&exe).arg(&c.sys.name), &input_text(c));
        compare(c, "Rust", &out);
    }
}

mod python;

/// A Python with NumPy, or `None` after saying that `test` is skipped.
fn python(test: &str) -> Option<String> {
    python::with(test, &["numpy"])
}

#[test]
fn generated_python_agrees_with_the_simulator() {
    let Some(py) = python("generated_python_agrees_with_the_simulator") else {
        return;
    };
    for (name, text) in models() {
        let c = case(&name, &text);
        let dir = tempfile::tempdir().unwrap();
        let files = codegen::emit(&c.sys, codegen::Language::Python).unwrap();
        write_files(dir.path(), &files);
        let harness = format!(
            "import sys\nimport numpy as np\nimport {s} as m\n\
             for line in sys.stdin:\n\
             \x20   v = [float(x) for x in line.split()]\n\
             \x20   t, y, u = v[0], np.array(v[1:1 + 2 * m.N]), np.array(v[1 + 2 * m.N:])\n\
             \x20   p = m.DEFAULT_PARAMETERS\n\
             \x20   ydot = m.rhs(t, y, u, p)\n\
             \x20   A, B = m.jacobian(t, y, u, p)\n\
             \x20   R = m.reactions(t, y[:m.N], y[m.N:], ydot[m.N:], u, p)\n\
             \x20   T, V = m.energies(t, y[:m.N], y[m.N:], u, p)\n\
             \x20   out = list(ydot) + list(A.ravel()) + list(B.ravel()) + list(R) + [T, V]\n\
             \x20   print(' '.join(repr(float(x)) for x in out))\n",
            s = c.sys.name
        );
        std::fs::write(dir.path().join("harness.py"), harness).unwrap();
        let out = run(
            Command::new(&py).arg("harness.py").current_dir(dir.path()),
            &input_text(&c),
        );
        compare(&c, "Python", &out);
        let out = run(
            Command::new(&py).arg("example.py").current_dir(dir.path()),
            "",
        );
        assert_eq!(out.lines().count(), 6, "{out}");
    }
}

#[test]
fn the_input_jacobian_is_the_inverse_mass_matrix_times_the_input_derivative() {
    let test = "the_input_jacobian_is_the_inverse_mass_matrix_times_the_input_derivative";
    let Some(py) = python(test) else {
        return;
    };
    // B = [0; M⁻¹ ∂f/∂u], with ∂f/∂u here by central differences of the
    // generated f (itself checked against the simulator through ẏ)
    let text =
        std::fs::read_to_string(format!("{ROOT}/examples/cart_pendulum_forced.lag")).unwrap();
    let c = case("cart_pendulum_forced", &text);
    let n = c.sys.n();
    assert_eq!(c.sys.inputs.len(), 2);
    let dir = tempfile::tempdir().unwrap();
    let files = codegen::emit(&c.sys, codegen::Language::Python).unwrap();
    write_files(dir.path(), &files);
    let script = format!(
        "import numpy as np\nimport {s} as m\n\
         y = np.array([0.3, -0.4, 0.5, 0.2]); u = np.array([1.0, -2.0]); p = m.DEFAULT_PARAMETERS\n\
         A, B = m.jacobian(0.0, y, u, p)\n\
         M = m.mass_matrix(0.0, y[:2], u, p)\n\
         h = 1e-6\n\
         fu = np.column_stack([(m.forcing(0.0, y[:2], y[2:], u + h * e, p) - m.forcing(0.0, y[:2], y[2:], u - h * e, p)) / (2 * h) for e in np.eye(2)])\n\
         print(np.max(np.abs(B[:{n}] )), np.max(np.abs(B[{n}:] - np.linalg.solve(M, fu))))\n",
        s = c.sys.name
    );
    std::fs::write(dir.path().join("b.py"), script).unwrap();
    let out = run(Command::new(&py).arg("b.py").current_dir(dir.path()), "");
    let v: Vec<f64> = out.split_whitespace().map(|x| x.parse().unwrap()).collect();
    assert_eq!(v[0], 0.0);
    assert!(v[1] < 1e-8, "{out}");
}

#[test]
fn julia_and_matlab_output_has_every_function() {
    for (name, text) in models() {
        let c = case(&name, &text);
        let s = &c.sys.name;
        let julia = codegen::emit(&c.sys, codegen::Language::Julia).unwrap();
        let module = &julia[0].text;
        for f in [
            "function mass_matrix(t, q, u, p)",
            "function forcing(t, q, qd, u, p)",
            "function rhs(t, y, u, p)",
            "function jacobian(t, y, u, p)",
            "function reactions(t, q, qd, qdd, u, p)",
            "function energies(t, q, qd, u, p)",
        ] {
            assert!(module.contains(f), "{name}: Julia lacks {f}");
        }
        // 1-based: no element 0, and every block closed
        assert!(!module.contains("[0]"), "{name}");
        let opens = module
            .lines()
            .filter(|l| {
                let l = l.trim_start();
                l.starts_with("function ")
                    || l.starts_with("for ")
                    || l.starts_with("module ")
                    || l.starts_with("if ")
                    || l.starts_with("let ")
            })
            .count();
        let ends = module
            .lines()
            .filter(|l| l.trim_start().starts_with("end"))
            .count();
        assert_eq!(opens, ends, "{name}: Julia blocks balance");
        let matlab = codegen::emit(&c.sys, codegen::Language::Matlab).unwrap();
        for f in [
            "mass_matrix",
            "forcing",
            "rhs",
            "jacobian",
            "reactions",
            "energies",
            "info",
        ] {
            let file = matlab
                .iter()
                .find(|x| x.name == format!("{s}_{f}.m"))
                .unwrap_or_else(|| panic!("{name}: no {s}_{f}.m"));
            let code = file.text.lines().find(|l| !l.starts_with('%')).unwrap();
            assert!(code.starts_with("function "), "{name}: {f}");
            assert!(file.text.contains(&format!("= {s}_{f}(")), "{name}: {f}");
            assert!(!file.text.contains("(0)"), "{name}: {f} is 1-based");
        }
    }
}

/// `v` as a column literal of MATLAB or Julia (`[1.0, 2.0]'` / `[1.0, 2.0]`).
fn column(v: &[f64], transpose: &str) -> String {
    let v: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
    format!("[{}]{transpose}", v.join(", "))
}

/// Compares a line of ẏ printed by another tool with the simulator's.
fn compare_ydot(tool: &str, c: &Case, k: usize, out: &str) {
    let v: Vec<f64> = out.split_whitespace().map(|x| x.parse().unwrap()).collect();
    assert_eq!(
        v.len(),
        c.expected[k].ydot.len(),
        "{tool} {}: {out}",
        c.name
    );
    for (a, b) in v.iter().zip(&c.expected[k].ydot) {
        assert!(close(*a, *b, 1e-12), "{tool} {}: {a} vs {b}", c.name);
    }
}

#[test]
fn generated_matlab_runs_under_octave_and_agrees_with_the_simulator() {
    let test = "generated_matlab_runs_under_octave_and_agrees_with_the_simulator";
    let Some(octave) = tools::octave(test) else {
        return;
    };
    for (name, text) in models().iter().take(3) {
        let c = case(name, text);
        let dir = tempfile::tempdir().unwrap();
        write_files(
            dir.path(),
            &codegen::emit(&c.sys, codegen::Language::Matlab).unwrap(),
        );
        let s = &c.sys.name;
        let x = &c.samples[0];
        let script = format!(
            "info = {s}_info(); ydot = {s}_rhs({t:e}, {y}, {u}, info.default_parameters); printf('%.17g ', ydot); printf('\\n');\n",
            t = x.t,
            y = column(&x.y, "'"),
            u = column(&x.u, "'"),
        );
        std::fs::write(dir.path().join("check.m"), script).unwrap();
        let out = run(
            Command::new(&octave)
                .args(["--no-gui", "--quiet", "check.m"])
                .current_dir(dir.path()),
            "",
        );
        compare_ydot("Octave", &c, 0, &out);
        let out = run(
            Command::new(&octave)
                .args(["--no-gui", "--quiet", "example.m"])
                .current_dir(dir.path()),
            "",
        );
        assert_eq!(out.lines().count(), 6, "{out}");
    }
}

#[test]
fn generated_julia_runs_and_agrees_with_the_simulator() {
    let test = "generated_julia_runs_and_agrees_with_the_simulator";
    let Some(julia) = tools::julia(test) else {
        return;
    };
    for (name, text) in models().iter().take(3) {
        let c = case(name, text);
        let dir = tempfile::tempdir().unwrap();
        let files = codegen::emit(&c.sys, codegen::Language::Julia).unwrap();
        write_files(dir.path(), &files);
        let s = &c.sys.name;
        let module = files[1]
            .text
            .lines()
            .find_map(|l| l.strip_prefix("using ."))
            .unwrap()
            .to_string();
        let x = &c.samples[0];
        let script = format!(
            "include(\"{s}.jl\")\nusing .{module}\n\
             ydot = rhs({t:e}, {y}, {u}, {module}.DEFAULT_PARAMETERS)\n\
             println(join([repr(v) for v in ydot], \" \"))\n",
            t = x.t,
            y = column(&x.y, ""),
            u = if x.u.is_empty() {
                "Float64[]".into()
            } else {
                column(&x.u, "")
            },
        );
        std::fs::write(dir.path().join("check.jl"), script).unwrap();
        let out = run(
            Command::new(&julia).arg("check.jl").current_dir(dir.path()),
            "",
        );
        compare_ydot("Julia", &c, 0, &out);
        let out = run(
            Command::new(&julia)
                .arg("example.jl")
                .current_dir(dir.path()),
            "",
        );
        assert_eq!(out.lines().count(), 6, "{out}");
    }
}
