//! Sweeps against runs made one at a time, and against physics.

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn damped_seed_case() -> String {
    std::fs::read_to_string(format!("{ROOT}/examples/cart_pendulum_damped.lag")).unwrap()
}

fn builder(text: &str) -> impl Fn() -> Result<(mech::Model, mech::Derivation), String> + Sync + '_ {
    move || {
        let mut f = model::read_model("case.lag", text).map_err(|e| e.to_string())?;
        let d = mech::derive(&mut f.model).map_err(|e| e.to_string())?;
        Ok((f.model, d))
    }
}

#[test]
fn a_parallel_sweep_equals_the_same_runs_made_one_by_one() {
    let text = damped_seed_case();
    let build = builder(&text);
    let axes = vec![
        sweep::Axis::parse("k=20:80:20").unwrap(),
        sweep::Axis::parse("c=0:1/3").unwrap(),
        sweep::Axis::parse("theta=0.2,0.6").unwrap(),
    ];
    let runs = sweep::grid(&axes);
    assert_eq!(runs.len(), 4 * 3 * 2);
    let opts = sim::Options {
        t_end: 3.0,
        dt_out: 0.05,
        ..Default::default()
    };
    let outcomes = sweep::run(&build, &runs, &opts, &|_| {}).unwrap();
    for (r, o) in runs.iter().zip(&outcomes) {
        assert_eq!(&o.assignments, r);
        assert!(o.error.is_none(), "{r:?}: {:?}", o.error);
        // the same run alone, through the simulator directly
        let (mut model, d) = build().unwrap();
        let mut settings = sim::Settings::default();
        for (name, v) in r {
            if name == "theta" {
                settings.initial.push((name.clone(), *v));
            } else {
                settings.parameters.push((name.clone(), *v));
            }
        }
        let mut sys = sim::System::compile(&mut model, &d, &settings).unwrap();
        let mut sink = sim::VecSink::default();
        let summary = sim::simulate(&mut sys, &opts, &mut sink).unwrap();
        let last = sink.rows.last().unwrap();
        assert_eq!(o.final_state, last[1..5].to_vec(), "{r:?}");
        for j in 0..4 {
            let max = sink
                .rows
                .iter()
                .map(|row| row[1 + j].abs())
                .fold(0.0, f64::max);
            assert_eq!(o.maxima[j], max);
        }
        assert_eq!(o.energy_error, summary.max_energy_balance_error);
        assert!(o.energy_error < 1e-6);
        assert_eq!(o.t_reached, 3.0);
    }
    // physics: with c = 0 the cart's largest excursion does not shrink with
    // time, with damping it does — compare the runs pairwise at k = 20, θ₀ = 0.6
    let pick = |c: f64| {
        outcomes
            .iter()
            .find(|o| {
                o.assignments == vec![("k".into(), 20.0), ("c".into(), c), ("theta".into(), 0.6)]
            })
            .unwrap()
    };
    assert!(pick(1.0).final_state[1].abs() < pick(0.0).maxima[1]);
}

#[test]
fn a_run_that_fails_is_a_row_with_its_error_and_the_others_go_on() {
    let text = damped_seed_case();
    let build = builder(&text);
    // m = 0 leaves the rod without mass: M is singular and nothing can move it
    let runs = sweep::grid(&[sweep::Axis::parse("m=1,0,2").unwrap()]);
    let opts = sim::Options {
        t_end: 1.0,
        ..Default::default()
    };
    let outcomes = sweep::run(&build, &runs, &opts, &|_| {}).unwrap();
    assert!(outcomes[0].error.is_none() && outcomes[2].error.is_none());
    let e = outcomes[1]
        .error
        .as_deref()
        .expect("the massless rod fails");
    assert!(e.contains("singular") || e.contains("mass matrix"), "{e}");
    let csv = sweep::to_csv(
        &outcomes,
        &["m".into()],
        &[
            "X".into(),
            "theta".into(),
            "X_dot".into(),
            "theta_dot".into(),
        ],
    );
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(lines[1].starts_with("1.0,ok,1.0,"), "{}", lines[1]);
    assert!(lines[2].starts_with("0.0,\""), "{}", lines[2]);
}

#[test]
fn names_the_model_does_not_have_are_refused_before_any_run() {
    let text = damped_seed_case();
    let build = builder(&text);
    let runs = sweep::grid(&[sweep::Axis::parse("kk=1,2").unwrap()]);
    let e = sweep::run(&build, &runs, &Default::default(), &|_| {}).unwrap_err();
    assert!(e.contains("`kk` is neither a parameter"), "{e}");
}
