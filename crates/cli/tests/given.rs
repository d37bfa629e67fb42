//! `check --given`: the lecture's printed steps (examples/lecture_as_printed/,
//! typed from the lecture exactly as printed) checked against the models of the
//! four seed cases. ERRATA.md lists the lecture's slips E1–E7, each checked
//! there against an independent derivation; here each must be found at the step
//! where it occurs, classified, and nothing else reported. Its notation-only
//! remarks (cancelling terms, the order of the unknowns) must come out equal.

mod common;
use common::*;
use serde_json::Value;

fn check_given(model: &str, hand: &str) -> (Option<i32>, Value) {
    let o = lagrange(&[
        "check",
        &format!("examples/{model}.lag"),
        "--given",
        &format!("examples/lecture_as_printed/{hand}.hand"),
        "--format",
        "json",
    ]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "{e}: {}\n{}",
            String::from_utf8_lossy(&o.stdout),
            stderr(&o)
        )
    });
    (o.status.code(), v)
}

/// Steps that are not equal, as (line, step, status, follows_from).
fn not_equal(v: &Value) -> Vec<(u64, String, String, Option<u64>)> {
    v["given"]["steps"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["status"] != "equal")
        .map(|s| {
            (
                s["line"].as_u64().unwrap(),
                s["step"].as_str().unwrap().to_string(),
                s["status"].as_str().unwrap().to_string(),
                s["follows_from"].as_u64(),
            )
        })
        .collect()
}

fn step(v: &Value, line: u64) -> &Value {
    v["given"]["steps"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["line"] == line)
        .unwrap_or_else(|| panic!("no step on line {line}"))
}

/// The kinds of the findings of a step, with the text each points at.
fn findings(v: &Value, line: u64) -> Vec<(String, Option<String>)> {
    step(v, line)["findings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["kind"].as_str().unwrap().to_string(),
                f["text"].as_str().map(str::to_string),
            )
        })
        .collect()
}

fn s(x: &str) -> String {
    x.to_string()
}

#[test]
fn case_a_finds_e1_to_e4_where_they_occur_and_nothing_else() {
    let (code, v) = check_given("cart_pendulum", "case_a");
    assert_eq!(code, Some(1));
    assert_eq!(
        not_equal(&v),
        vec![
            (11, s("position rod"), s("differs"), None),     // E1
            (12, s("velocity rod"), s("follows"), Some(11)), // E1, carried
            (19, s("T"), s("differs"), None),                // E2
            (21, s("V gravity"), s("differs"), None),        // E3
            (44, s("f (theta, X)"), s("differs"), None),     // E4
        ]
    );
    assert_eq!(step(&v, 11)["first_departure"], true);
    assert_eq!(
        findings(&v, 11),
        vec![(s("sign"), Some(s("l/2*cos(theta)")))]
    );
    assert_eq!(
        findings(&v, 19),
        vec![(s("factor"), Some(s("m*l/2*X_dot*theta_dot")))]
    );
    assert!(step(&v, 19)["findings"][0]["note"]
        .as_str()
        .unwrap()
        .contains("lacks a factor cos θ"));
    assert_eq!(
        findings(&v, 21),
        vec![(s("sin for cos"), Some(s("-w*l/2*sin(theta)")))]
    );
    // the moment added to a force: a factor l too many, of the wrong dimension
    let e4 = Some(s("m*L^2/2*theta_dot^2*sin(theta)"));
    assert_eq!(
        findings(&v, 44),
        vec![(s("factor"), e4.clone()), (s("dimension"), e4)]
    );
    // notation only: the θ equation's cancelling terms, the order {θ̈, Ẍ}
    assert_eq!(step(&v, 39)["status"], "equal");
    assert_eq!(step(&v, 43)["status"], "equal");
    assert_eq!(step(&v, 43)["rearranged"], "in the order (theta, X)");
}

#[test]
fn cases_b_and_c_as_printed_are_right() {
    for (model, hand) in [
        ("cart_pendulum_forced", "case_b"),
        ("cart_pendulum_damped", "case_c"),
    ] {
        let (code, v) = check_given(model, hand);
        assert_eq!(not_equal(&v), vec![], "{hand}");
        assert_eq!(code, Some(0), "{hand}");
        assert_eq!(v["given"]["steps"].as_array().unwrap().len(), 4);
    }
}

#[test]
fn case_d_finds_e5_and_carries_it_to_e6_and_e7() {
    let (code, v) = check_given("cart_pendulum_coulomb", "case_d");
    assert_eq!(code, Some(1));
    assert_eq!(
        not_equal(&v),
        vec![
            (14, s("N pivot"), s("differs"), None),            // E5
            (16, s("Q theta"), s("follows"), Some(14)),        // E6
            (20, s("equation theta"), s("follows"), Some(14)), // E7
        ]
    );
    assert_eq!(
        findings(&v, 14),
        vec![
            (s("sin for cos"), Some(s("W*sin(theta)"))),
            (s("factor"), Some(s("M*l/2*theta_dot^2"))),
            (s("factor"), Some(s("M*X_ddot*sin(theta)"))),
        ]
    );
    let notes: Vec<&str> = step(&v, 14)["findings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["note"].as_str().unwrap())
        .collect();
    assert!(notes[1].contains("has M where m is right"), "{notes:?}");
}

#[test]
fn the_text_report_shows_the_slip_in_the_users_line() {
    let o = lagrange(&[
        "check",
        "examples/cart_pendulum.lag",
        "--given",
        "examples/lecture_as_printed/case_a.hand",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains(
            "line 11   position rod             DIFFERS: the first step where it leaves ours"
        ),
        "{out}"
    );
    assert!(
        out.contains("line 12   velocity rod             wrong, but it follows from line 11"),
        "{out}"
    );
    // the user's line, with the term underlined
    assert!(
        out.contains(
            "44 │ f (theta, X) = [-w*L/2*sin(theta), -k*X + m*L^2/2*theta_dot^2*sin(theta)]"
        ),
        "{out}"
    );
    assert!(
        out.contains("correct:  [−g·l·m·sin θ/2, −k·X + l·m·sin θ·θ̇²/2]"),
        "{out}"
    );
}

/// Runs `check --given` on a hand derivation written here, against a model.
fn check_text(model: &str, hand: &str) -> (Option<i32>, Value) {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("hand.hand");
    std::fs::write(&path, hand).expect("writes");
    let o = lagrange(&[
        "check",
        &format!("examples/{model}.lag"),
        "--given",
        path.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "{e}: {}\n{}",
            String::from_utf8_lossy(&o.stdout),
            stderr(&o)
        )
    });
    (o.status.code(), v)
}

#[test]
fn legitimate_rearrangements_are_equal_and_named() {
    // the seed case (a) equations, by hand (ERRATA.md's reduced θ equation):
    //   E_X = (m + M) Ẍ + (ml/2) cos θ θ̈ − (ml/2) sin θ θ̇² + k X
    //   E_θ = (ml²/3) θ̈ + (ml/2) cos θ Ẍ + (wl/2) sin θ
    let ex = "(m + M)*X_ddot + m*l/2*cos(theta)*theta_ddot - m*l/2*sin(theta)*theta_dot^2 + k*X";
    let et = "m*l^2/3*theta_ddot + m*l/2*cos(theta)*X_ddot + w*l/2*sin(theta)";
    let cases = [
        (format!("equation X: {ex} = 0"), None),
        (
            format!("equation X: 2*({ex}) = 0"),
            Some("multiplied through by 2"),
        ),
        (
            "equation X: (m + M)*X_ddot + m*l/2*cos(theta)*theta_ddot = m*l/2*sin(theta)*theta_dot^2 - k*X".into(),
            Some("terms moved across"),
        ),
        (
            format!("equation X: 0 = -({ex})"),
            Some("terms moved across"),
        ),
        (
            format!("equation theta: {ex} = 0"),
            Some("this is the equation of X (rows swapped)"),
        ),
        (
            format!("equation theta: 3*({ex}) = 0"),
            Some("this is the equation of X (rows swapped), multiplied through by 3"),
        ),
        (
            format!("equation X: {ex} + 2/l*({et}) = 0"),
            Some("a combination of the equations: (1)·E_X + (2/l)·E_theta"),
        ),
        (
            format!("equation theta: l*cos(theta)*({ex}) + {et} = 0"),
            Some("a combination of the equations: (l·cos θ)·E_X + (1)·E_theta"),
        ),
    ];
    for (hand, how) in cases {
        let (code, v) = check_text("cart_pendulum", &hand);
        assert_eq!(code, Some(0), "{hand}: {v}");
        let st = &v["given"]["steps"][0];
        assert_eq!(st["status"], "equal", "{hand}");
        assert_eq!(st["rearranged"].as_str(), how, "{hand}");
    }
    // M and f in either order, a row multiplied through
    let hand = "M (theta, X) = [[m*l^2/3, m*l/2*cos(theta)], [m*l/2*cos(theta), M + m]]\n\
                f (theta, X) = [-w*l/2*sin(theta), -k*X + m*l/2*theta_dot^2*sin(theta)]\n\
                f (X, theta) = [-k*X + m*l/2*theta_dot^2*sin(theta), -w*l/2*sin(theta)]\n\
                M = [[2*(M + m), m*l*cos(theta)], [m*l/2*cos(theta), m*l^2/3]]\n";
    let (code, v) = check_text("cart_pendulum", hand);
    assert_eq!(code, Some(0), "{v}");
    let how: Vec<&str> = (0..4)
        .map(|i| {
            v["given"]["steps"][i]["rearranged"]
                .as_str()
                .unwrap_or("as derived")
        })
        .collect();
    assert_eq!(
        how,
        vec![
            "in the order (theta, X)",
            "in the order (theta, X)",
            "as derived", // (X, theta) is the model's order
            "row X multiplied through by 2"
        ]
    );
}

#[test]
fn a_wrong_equation_is_not_mistaken_for_a_rearrangement() {
    // a sign slip inside: not proportional to either equation or a combination
    let hand = "equation X: (m + M)*X_ddot + m*l/2*cos(theta)*theta_ddot + m*l/2*sin(theta)*theta_dot^2 + k*X = 0\n";
    let (code, v) = check_text("cart_pendulum", hand);
    assert_eq!(code, Some(1));
    let st = &v["given"]["steps"][0];
    assert_eq!(st["status"], "differs");
    assert_eq!(st["findings"][0]["kind"], "sign");
    assert_eq!(st["findings"][0]["text"], "m*l/2*sin(theta)*theta_dot^2");
}

#[test]
fn the_report_formats_show_the_users_line_marked() {
    let run = |format: &str, case: &str, model: &str| {
        let o = lagrange(&[
            "check",
            &format!("examples/{model}.lag"),
            "--given",
            &format!("examples/lecture_as_printed/{case}.hand"),
            "--format",
            format,
        ]);
        assert_eq!(o.status.code(), Some(1));
        String::from_utf8(o.stdout).unwrap()
    };
    let md = run("markdown", "case_d", "cart_pendulum_coulomb");
    assert!(md.starts_with("# Check of `cart_pendulum_coulomb`"), "{md}");
    assert!(
        md.contains("- line 14 `N pivot` DIFFERS: the first step where it leaves ours"),
        "{md}"
    );
    // each slipped term in bold in the user's own line, markdown's marks escaped
    for marked in [
        "N pivot = **W\\*sin(theta)** + M\\*l/2\\*theta\\_dot\\^2 - M\\*X\\_ddot\\*sin(theta)",
        "N pivot = W\\*sin(theta) + **M\\*l/2\\*theta\\_dot\\^2** - M\\*X\\_ddot\\*sin(theta)",
        "N pivot = W\\*sin(theta) + M\\*l/2\\*theta\\_dot\\^2 - **M\\*X\\_ddot\\*sin(theta)**",
    ] {
        assert!(md.contains(marked), "{marked}\n{md}");
    }
    for (case, model) in [
        ("case_a", "cart_pendulum"),
        ("case_d", "cart_pendulum_coulomb"),
    ] {
        let tex = run("latex", case, model);
        assert!(tex.contains("\\underline{"), "{tex}");
        assert!(
            !tex.contains('θ') && !tex.contains('·'),
            "Unicode math leaked into LaTeX:\n{tex}"
        );
        if std::process::Command::new("pdflatex")
            .arg("--version")
            .output()
            .is_err()
        {
            assert!(
                std::env::var_os("CI").is_none(),
                "pdflatex is missing under CI: .ci/run installs texlive-latex-base"
            );
            eprintln!("SKIPPED: pdflatex is not installed, so the check report was not compiled");
            continue;
        }
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("check.tex"), &tex).unwrap();
        let out = std::process::Command::new("pdflatex")
            .args(["-interaction=nonstopmode", "-halt-on-error", "check.tex"])
            .current_dir(dir.path())
            .output()
            .unwrap();
        let log = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{case}: {log}");
        assert!(!log.contains("Overfull"), "{case}: {log}");
    }
}
