//! Every class of model-file error: its message, the line:column it reports, the
//! offending text and the hint. None of them panics.

use model::read_model;

/// Reads `text` and returns the error (panics if the model is accepted).
fn error(text: &str) -> model::ModelError {
    match read_model("test.lag", text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

const HEAD: &str = "parameter m = 1\nparameter l = 2\nparameter g = 9.81\ncoordinate theta = 0.2\n";

#[test]
fn unknown_symbol_with_a_suggestion() {
    let e = error(&format!(
        "{HEAD}particle bob mass m at (l*sin(thetta), -l*cos(theta))\ngravity g\n"
    ));
    assert_eq!(e.message, "unknown symbol `thetta`");
    assert_eq!((e.line, e.column), (5, 31));
    assert_eq!(e.snippet, "thetta");
    assert_eq!(e.hint.as_deref(), Some("did you mean `theta`?"));
    // no close name: the hint says how to declare it
    let e = error(&format!(
        "{HEAD}particle bob mass kappa at (l*sin(theta), 0)\n"
    ));
    assert_eq!(e.message, "unknown symbol `kappa`");
    assert_eq!((e.line, e.column), (5, 19));
    assert_eq!(
        e.hint.as_deref(),
        Some("declare it, e.g. `parameter kappa = 1`")
    );
}

#[test]
fn coordinate_that_no_body_depends_on() {
    let e = error(&format!(
        "{HEAD}coordinate phi\nparticle bob mass m at (l*sin(theta), -l*cos(theta))\n"
    ));
    assert_eq!(e.message, "no body depends on coordinate `phi`");
    assert_eq!((e.line, e.column), (5, 12));
    assert_eq!(e.snippet, "phi");
}

#[test]
fn body_without_mass() {
    let e = error(&format!(
        "{HEAD}particle bob at (l*sin(theta), -l*cos(theta))\n"
    ));
    assert_eq!(e.message, "`particle` needs `mass`");
    assert_eq!((e.line, e.column), (5, 1));
    assert_eq!(e.hint.as_deref(), Some("add e.g. `mass m`"));
    let e = error(&format!(
        "{HEAD}particle bob mass m - m at (l*sin(theta), -l*cos(theta))\n"
    ));
    assert_eq!(e.message, "body `bob` has zero mass");
    assert_eq!((e.line, e.column), (5, 19));
    assert_eq!(e.snippet, "m - m");
}

#[test]
fn position_that_is_not_a_vector() {
    let e = error(&format!("{HEAD}particle bob mass m at l*sin(theta)\n"));
    assert_eq!(e.message, "expected a vector `(x, y)` or `(x, y, z)`");
    assert_eq!((e.line, e.column), (5, 24));
    assert_eq!(e.snippet, "l*sin(theta)");
    let e = error(&format!(
        "{HEAD}body rod mass m inertia m*l^2/12 angle theta at (l*sin(theta), -l*cos(theta), 0, 1)\n"
    ));
    assert_eq!(
        e.message,
        "expected a vector `(x, y)` or `(x, y, z)`: found 4 components"
    );
    assert_eq!((e.line, e.column), (5, 49));
}

#[test]
fn malformed_expression() {
    let e = error(&format!(
        "{HEAD}particle bob mass m at (l*sin(theta), -l*cos(theta)))\n"
    ));
    assert_eq!(e.message, "unmatched `)`");
    assert_eq!((e.line, e.column), (5, 53));
    let e = error(&format!(
        "{HEAD}particle bob mass 2m at (l*sin(theta), -l*cos(theta))\n"
    ));
    assert_eq!(e.message, "expected an operator before `m`");
    assert_eq!((e.line, e.column), (5, 20));
    assert!(e.hint.unwrap().contains("`*`"));
    let e = error(&format!(
        "{HEAD}particle bob mass m at (l*sin(theta), -l*cos(theta) +)\n"
    ));
    assert!(
        e.message.starts_with("expected a number, a name or `(`"),
        "{}",
        e.message
    );
    assert_eq!((e.line, e.column), (5, 54)); // the end of the unfinished component
    let e = error(&format!(
        "{HEAD}particle bob mass m at (l*sinh(theta), 0)\n"
    ));
    assert_eq!(e.message, "unknown function `sinh`");
    assert_eq!((e.line, e.column), (5, 27));
    let e = error(&format!(
        "{HEAD}particle bob mass m/0 at (l*sin(theta), 0)\n"
    ));
    assert_eq!(e.message, "division by zero");
    assert_eq!((e.line, e.column), (5, 21));
    let e = error(&format!("{HEAD}particle bob mass m at (l*sin(θ), 0)\n"));
    assert_eq!(e.message, "unexpected character `θ` (U+03B8)");
    assert_eq!((e.line, e.column), (5, 31));
    assert!(e.hint.unwrap().contains("theta"));
    let e = error("coordinate x\nparticle p mass (1 at (x, 0)\n");
    assert_eq!(e.message, "this `(` is never closed");
    assert_eq!((e.line, e.column), (2, 17));
}

#[test]
fn statement_level_mistakes() {
    let e = error(&format!("{HEAD}partcle bob mass m at (l*sin(theta), 0)\n"));
    assert_eq!(e.message, "unknown statement `partcle`");
    assert_eq!(e.hint.as_deref(), Some("did you mean `particle`?"));
    let e = error(&format!("{HEAD}parameter m = 2\n"));
    assert_eq!(e.message, "`m` is already declared on line 1");
    assert_eq!((e.line, e.column), (5, 11));
    let e = error(&format!(
        "{HEAD}particle bob mass m inertia 1 at (l*sin(theta), 0)\n"
    ));
    assert_eq!(
        e.message,
        "`inertia` does not belong in a `particle` statement"
    );
    let e = error(&format!(
        "{HEAD}particle bob mass m at (l*sin(theta), 0)\njoint j pin ground bobb at (0, 0)\n"
    ));
    assert_eq!(e.message, "unknown body `bobb`");
    assert_eq!(e.hint.as_deref(), Some("did you mean `bob`?"));
    let e = error(&format!("{HEAD}parameter t = 3\n"));
    assert_eq!(e.message, "`t` is predefined (time) and cannot be declared");
}

#[test]
fn a_valid_model_reads() {
    let f = read_model(
        "ok.lag",
        &format!(
            "{HEAD}particle bob mass m at (l*sin(theta), -l*cos(theta)) # the bob\ngravity g\n"
        ),
    )
    .expect("valid");
    assert_eq!(f.model.bodies.len(), 1);
    assert_eq!(f.model.coordinates.len(), 1);
}

const BALL: &str =
    "parameter m = 1\nparameter g = 9.81\ncoordinate y = 1\nparticle ball mass m at (0, y)\n";

#[test]
fn contact_whose_gap_does_not_depend_on_the_coordinates() {
    let e = error(&format!("{BALL}contact floor: m >= 0 restitution 0.5\n"));
    assert_eq!(
        e.message,
        "the gap of `floor` does not depend on the coordinates: nothing can close it"
    );
    assert_eq!((e.line, e.column), (5, 16));
    assert_eq!(e.snippet, "m >= 0");
    assert_eq!(e.label, "constant gap");
    assert!(e.hint.is_some_and(|h| h.contains("`y >= 0`")));
}

#[test]
fn restitution_outside_the_unit_interval() {
    for (value, column) in [("1.5", 35), ("-0.1", 35)] {
        let e = error(&format!(
            "{BALL}contact floor: y >= 0 restitution {value}\n"
        ));
        assert_eq!(
            e.message,
            format!("the coefficient of restitution is {value}: it must be between 0 and 1")
        );
        assert_eq!((e.line, e.column), (5, column));
        assert_eq!(e.snippet, value);
        assert_eq!(e.label, "outside [0, 1]");
    }
    // a limit's too
    let e = error(&format!("{BALL}limit stop: 0 <= y <= 2 restitution 2\n"));
    assert_eq!(
        e.message,
        "the coefficient of restitution is 2: it must be between 0 and 1"
    );
}

#[test]
fn contact_that_starts_penetrated() {
    let e = error(&format!("{BALL}contact floor: y >= 2 restitution 0.5\n"));
    assert_eq!(
        e.message,
        "contact `floor` starts penetrated: its gap is -1 at the initial state"
    );
    assert_eq!((e.line, e.column), (5, 16));
    assert_eq!(e.snippet, "y >= 2");
    assert_eq!(e.label, "negative gap");
    // a limit names the bound broken
    let e = error(&format!(
        "{BALL}limit stop: -2 <= y <= 0.5 restitution 0.5\n"
    ));
    assert_eq!(
        e.message,
        "contact `stop_upper` starts penetrated: its gap is -0.5 at the initial state"
    );
    assert_eq!(e.snippet, "-2 <= y <= 0.5");
    // a point below a line through (0, 3)
    let e = error(&format!(
        "{BALL}point p on ball at (0, y)\ncontact floor: p on ground line (1, 0) through (0, 3) restitution 0.5\n"
    ));
    assert_eq!(
        e.message,
        "contact `floor` starts penetrated: its gap is -2 at the initial state"
    );
    assert_eq!((e.line, e.column), (6, 16));
}
