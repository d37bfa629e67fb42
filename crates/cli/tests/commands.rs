//! `lagrange check`, the output formats, determinism and exit codes.

mod common;
use common::*;

use std::process::Command;

fn examples() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(format!("{ROOT}/examples"))
        .expect("examples/ exists")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "lag"))
        .map(|p| format!("examples/{}", p.file_name().unwrap().to_string_lossy()))
        .collect();
    v.sort();
    assert!(v.len() >= 7, "the seed cases and three more");
    v
}

#[test]
fn check_passes_on_every_example() {
    for ex in examples() {
        let out = lagrange(&["check", &ex]);
        let text = String::from_utf8_lossy(&out.stdout);
        assert_eq!(out.status.code(), Some(0), "{ex}:\n{text}");
        assert!(text.contains("all checks passed"), "{ex}:\n{text}");
        assert!(!text.contains("DIFFERS"), "{ex}:\n{text}");
    }
}

#[test]
fn check_reports_a_wrong_inertia_and_exits_1() {
    // Newton–Euler given I = m l²/3 instead of m l²/12: its θ equation gains
    // (m l²/3 − m l²/12) θ̈ = (m l²/4) θ̈, so Lagrange − Newton–Euler = −(m l²/4) θ̈.
    let out = lagrange(&[
        "check",
        "examples/cart_pendulum",
        "--perturb-inertia",
        "rod=m*l^2/3",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("equation of X          agrees"), "{text}");
    assert!(text.contains("equation of theta      DIFFERS"), "{text}");
    assert!(text.contains("as text: -l^2*m*theta_ddot/4"), "{text}");
    assert!(text.contains("check FAILED"), "{text}");
}

#[test]
fn check_reports_a_perturbed_element_and_exits_1() {
    // the spring on X (element 1 of cart_pendulum, after gravity) doubled in the
    // Newton–Euler path only: the X equation has +k X from ∂V/∂X on the Lagrange
    // side and +2 k X from the doubled effort on the other, so Lagrange −
    // Newton–Euler = −k X there (by hand), and the θ equation is untouched
    let out = lagrange(&[
        "check",
        "examples/cart_pendulum",
        "--perturb-element",
        "1=2",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("equation of X          DIFFERS"), "{text}");
    assert!(text.contains("as text: -k*X"), "{text}");
    assert!(text.contains("equation of theta      agrees"), "{text}");
}

fn balanced(s: &str, open: &str, close: &str) -> bool {
    s.matches(open).count() == s.matches(close).count()
}

fn braces_balance(s: &str) -> bool {
    let mut depth = 0i64;
    let mut prev = ' ';
    for c in s.chars() {
        if prev != '\\' {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                _ => {}
            }
        }
        if depth < 0 {
            return false;
        }
        prev = if prev == '\\' && c == '\\' { ' ' } else { c };
    }
    depth == 0
}

#[test]
fn latex_is_a_complete_balanced_document() {
    for ex in examples() {
        let out = lagrange(&["derive", &ex, "--format", "latex"]);
        assert!(out.status.success());
        let tex = String::from_utf8(out.stdout).unwrap();
        assert!(tex.starts_with("\\documentclass"), "{ex}");
        assert!(tex.trim_end().ends_with("\\end{document}"), "{ex}");
        assert!(tex.contains("\\usepackage{amsmath}"));
        for env in ["align*", "bmatrix", "equation*", "pmatrix", "document"] {
            assert!(
                balanced(
                    &tex,
                    &format!("\\begin{{{env}}}"),
                    &format!("\\end{{{env}}}")
                ),
                "{ex}: unbalanced {env}"
            );
        }
        assert!(balanced(&tex, "\\left", "\\right"), "{ex}: \\left/\\right");
        assert!(braces_balance(&tex), "{ex}: braces");
        assert!(tex.contains("\\dot{"), "{ex}: rates typeset with \\dot");
        assert!(
            !tex.contains('θ') && !tex.contains('·'),
            "{ex}: Unicode math leaked into LaTeX"
        );
    }
}

/// The widest overfull line `pdflatex` reports in a log, in pt (0 when none).
fn widest_overfull_box(log: &str) -> f64 {
    log.lines()
        .filter_map(|l| l.strip_prefix("Overfull \\hbox ("))
        .filter_map(|l| l.split("pt too wide").next()?.parse::<f64>().ok())
        .fold(0.0, f64::max)
}

/// Compiles the LaTeX of every example (and the minimal equations of every
/// constrained one) with `pdflatex` (`.ci/run` installs it; without it the test
/// says so loudly, and fails under CI): no error, no line wider than the page
/// by more than 1 pt, no character the fonts lack, Greek coordinates as math.
#[test]
fn latex_compiles_with_pdflatex_when_available() {
    let sample = "Overfull \\hbox (12.35843pt too wide) detected at line 84";
    assert_eq!(widest_overfull_box(sample), 12.35843, "the log is read");
    if Command::new("pdflatex").arg("--version").output().is_err() {
        assert!(
            std::env::var_os("CI").is_none(),
            "pdflatex is missing under CI: .ci/run installs texlive-latex-base"
        );
        eprintln!("SKIPPED: pdflatex is not installed, so the LaTeX reports were not compiled");
        return;
    }
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let mut compiled = 0;
    for ex in examples() {
        let name = std::path::Path::new(&ex)
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .to_string();
        let full = lagrange(&["derive", &ex, "--format", "latex"]);
        assert!(full.status.success(), "{ex}: {}", stderr(&full));
        let minimal = lagrange(&["derive", &ex, "--eliminate", "--format", "latex"]);
        let mut documents = vec![(name.clone(), full.stdout)];
        if minimal.status.success() {
            documents.push((format!("{name}_minimal"), minimal.stdout));
        }
        for (name, tex) in documents {
            let text = String::from_utf8(tex.clone()).unwrap();
            let coordinates = text
                .lines()
                .find(|l| l.starts_with("Generalized coordinates:"))
                .unwrap_or_else(|| panic!("{name}: no coordinate list"));
            assert!(!coordinates.contains('?'), "{name}: {coordinates}");
            for greek in ["theta", "phi", "psi"] {
                if text.contains(&format!("\\section*{{Lagrange terms for ${greek}")) {
                    assert!(
                        coordinates.contains(&format!("$\\{greek}")),
                        "{name}: the coordinate list lost a Greek letter: {coordinates}"
                    );
                }
            }
            std::fs::write(dir.join(format!("{name}.tex")), &tex).unwrap();
            let run = Command::new("pdflatex")
                .args([
                    "-interaction=nonstopmode",
                    "-halt-on-error",
                    &format!("{name}.tex"),
                ])
                .current_dir(dir)
                .output()
                .unwrap();
            assert!(
                run.status.success(),
                "{name} does not compile:\n{}",
                String::from_utf8_lossy(&run.stdout)
            );
            assert!(dir.join(format!("{name}.pdf")).exists());
            let log = std::fs::read_to_string(dir.join(format!("{name}.log"))).unwrap();
            let widest = widest_overfull_box(&log);
            assert!(
                widest <= 1.0,
                "{name}: a line {widest} pt wider than the page"
            );
            assert!(!log.contains("Missing character"), "{name}: {log}");
            compiled += 1;
        }
    }
    assert!(
        compiled > examples().len(),
        "the minimal equations were compiled too"
    );
}

#[test]
fn markdown_and_text_formats() {
    let out = lagrange(&["derive", "examples/cart_pendulum", "--format", "markdown"]);
    let md = String::from_utf8(out.stdout).unwrap();
    assert!(md.starts_with("# Equations of motion of `cart_pendulum`"));
    assert_eq!(md.matches("$$").count() % 2, 0);
    assert!(md.contains("## Mass-matrix form"));
    let out = lagrange(&["derive", "examples/cart_pendulum"]);
    let text = String::from_utf8(out.stdout).unwrap();
    // the steps in the lecture's order
    let order = [
        "Positions",
        "Velocities",
        "Kinetic energy",
        "Potential energy and Lagrangian",
        "Lagrange terms for X",
        "Lagrange terms for θ",
        "Generalized forces",
        "Equations of motion",
        "Mass-matrix form",
        "Reactions",
    ];
    let mut at = 0;
    for o in order {
        let i = text[at..]
            .find(o)
            .unwrap_or_else(|| panic!("`{o}` missing or out of order"));
        at += i;
    }
    assert!(text.contains("  T = l²·m·θ\u{307}²/6"), "{text}");
}

#[test]
fn output_is_byte_identical_across_runs() {
    for ex in examples() {
        for format in ["text", "latex", "markdown", "json"] {
            let a = lagrange(&["derive", &ex, "--format", format]).stdout;
            let b = lagrange(&["derive", &ex, "--format", format]).stdout;
            assert_eq!(a, b, "{ex} --format {format}");
        }
    }
}

#[test]
fn model_errors_exit_2_with_file_line_and_column() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let path = dir.join("typo.lag");
    std::fs::write(
        &path,
        "parameter m = 1\ncoordinate theta = 0.1\nparticle bob mass m at (sin(thta), -cos(theta))\n",
    )
    .unwrap();
    let out = lagrange(&["derive", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown symbol `thta`"), "{err}");
    assert!(err.contains("typo.lag:3:29"), "{err}");
    assert!(err.contains("did you mean `theta`?"), "{err}");
    let out = lagrange(&["check", dir.join("missing.lag").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read"));
}
