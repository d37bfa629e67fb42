//! Dimensions: every shipped example is consistent, and a unit broken anywhere
//! in one is flagged; the lecture's slip that adds a moment to a force is found
//! by the dimension check alone, at the offending term.

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn examples() -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = std::fs::read_dir(format!("{ROOT}/examples"))
        .expect("examples/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "lag"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

/// The dimension problems of a model: its statements' and its derivation's.
fn problems(name: &str, text: &str) -> Vec<String> {
    let mut f = model::read_model(name, text).unwrap_or_else(|e| panic!("{name}: {e:?}"));
    let mut out: Vec<String> = f
        .dimensions
        .problems
        .iter()
        .map(|p| p.message.clone())
        .collect();
    if let Ok(d) = mech::derive(&mut f.model) {
        out.extend(
            mech::dimensions::derivation_dimensions(&f.model, &d)
                .into_iter()
                .map(|p| format!("{}: {}", p.what, p.problem)),
        );
    }
    out
}

#[test]
fn every_example_is_dimensionally_consistent() {
    for (name, text) in examples() {
        let f = model::read_model(&name, &text).unwrap();
        assert_eq!(problems(&name, &text), Vec::<String>::new(), "{name}");
        assert_eq!(
            f.dimensions.unknown,
            Vec::<String>::new(),
            "{name}: names without a unit"
        );
    }
}

#[test]
fn a_unit_broken_anywhere_in_an_example_is_flagged() {
    let mut broken = 0;
    for (name, text) in examples() {
        // every `unit U` of the file in turn becomes `unit U*s`
        let mut from = 0;
        while let Some(k) = text[from..].find(" unit ") {
            let start = from + k + " unit ".len();
            let end = start
                + text[start..]
                    .find(|c: char| c.is_whitespace())
                    .unwrap_or(text.len() - start);
            let unit = &text[start..end];
            let changed = format!("{}({unit})*s{}", &text[..start], &text[end..]);
            let found = problems(&name, &changed);
            let line = text[..start].matches('\n').count() + 1;
            assert!(
                !found.is_empty(),
                "{name}:{line}: `unit {unit}` made `unit ({unit})*s`, and nothing was flagged"
            );
            broken += 1;
            from = end;
        }
    }
    assert!(broken > 100, "{broken} units broken");
}

#[test]
fn the_moment_added_to_a_force_is_flagged_by_dimensions_alone() {
    let text = std::fs::read_to_string(format!("{ROOT}/examples/cart_pendulum.lag")).unwrap();
    let mut f = model::read_model("cart_pendulum.lag", &text).unwrap();
    // Eq. 6.30 as printed: no comparison is made, only the dimension check
    let hand = "let L = l\n\
                f (theta, X) = [-w*L/2*sin(theta), -k*X + m*L^2/2*theta_dot^2*sin(theta)]\n";
    let h = f.read_hand("printed.hand", hand).unwrap();
    let flagged: Vec<&str> = h
        .dimensions
        .problems
        .iter()
        .map(|p| &hand[p.span.clone()])
        .collect();
    assert_eq!(flagged, vec!["m*L^2/2*theta_dot^2*sin(theta)"]);
    assert!(h.dimensions.problems[0]
        .message
        .contains("J (or N·m), the others N"));
    // written correctly, nothing is flagged
    let right = "f (theta, X) = [-w*l/2*sin(theta), -k*X + m*l/2*theta_dot^2*sin(theta)]\n";
    assert_eq!(
        f.read_hand("right.hand", right)
            .unwrap()
            .dimensions
            .problems,
        vec![]
    );
}

#[test]
fn units_that_cannot_be_read_are_shown_where_they_are() {
    let e = model::read_model(
        "m.lag",
        "parameter k = 1 unit N/furlong\ncoordinate x\nparticle p mass 1 at (x, 0)\n",
    )
    .unwrap_err();
    let e = format!("{e:?}");
    assert!(e.contains("unknown unit `furlong`"), "{e}");
    assert!(e.contains("column: 24"), "{e}");
}
