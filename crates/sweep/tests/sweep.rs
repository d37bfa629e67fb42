//! Sweeps against runs made one at a time, and against physics.

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn damped_seed_case() -> model::ModelFile {
    pipeline::load(&format!("{ROOT}/examples/cart_pendulum_damped.lag")).unwrap()
}

/// The compiled system of a sweep over `grid`, as `lagrange sweep` builds it.
fn compiled(grid: &sweep::Grid) -> std::sync::Arc<sim::CompiledSystem> {
    let mut f = damped_seed_case();
    let request = pipeline::Request {
        free: grid.parameters(&f.model),
        ..Default::default()
    };
    pipeline::system(&mut f, &request)
        .unwrap()
        .system
        .compiled()
        .clone()
}

#[test]
fn a_parallel_sweep_equals_the_same_runs_made_one_by_one() {
    let grid = sweep::Grid::new(vec![
        sweep::Axis::parse("k=20:80:20").unwrap(),
        sweep::Axis::parse("c=0:1/3").unwrap(),
        sweep::Axis::parse("theta=0.2,0.6").unwrap(),
    ])
    .unwrap();
    assert_eq!(grid.len(), 4 * 3 * 2);
    let opts = sim::Options {
        t_end: 3.0,
        dt_out: 0.05,
        ..Default::default()
    };
    let outcomes = sweep::run(&compiled(&grid), &grid, &opts, &|_| {});
    assert_eq!(outcomes.len(), grid.len());
    for (k, o) in outcomes.iter().enumerate() {
        let r = grid.assignments(k);
        assert_eq!(o.assignments, r);
        assert!(o.error.is_none(), "{r:?}: {:?}", o.error);
        // the same run alone, as `lagrange simulate --set … --init …` makes it
        let mut f = damped_seed_case();
        let mut values = pipeline::Values::default();
        for (name, v) in &r {
            if name == "theta" {
                values.init.push((name.clone(), *v));
            } else {
                values.set.push((name.clone(), *v));
            }
        }
        let request = pipeline::Request {
            values,
            ..Default::default()
        };
        let mut sys = pipeline::system(&mut f, &request).unwrap().system;
        let mut sink = sim::VecSink::default();
        let summary = sim::simulate(&mut sys, &opts, &mut sink).unwrap();
        let last = sink.rows.last().unwrap();
        // bit for bit: one compiled system for the sweep, the same numbers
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
    // m = 0 leaves the rod without mass: the reader would refuse it, so the run does
    let grid = sweep::Grid::new(vec![sweep::Axis::parse("m=1,0,2").unwrap()]).unwrap();
    let opts = sim::Options {
        t_end: 1.0,
        ..Default::default()
    };
    let outcomes = sweep::run(&compiled(&grid), &grid, &opts, &|_| {});
    assert!(outcomes[0].error.is_none() && outcomes[2].error.is_none());
    let e = outcomes[1]
        .error
        .as_deref()
        .expect("the massless rod fails");
    assert!(e.contains("the mass of `rod` would be 0"), "{e}");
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
    let grid = sweep::Grid::new(vec![sweep::Axis::parse("kk=1,2").unwrap()]).unwrap();
    let e = sweep::unknown_name(&compiled(&grid), &grid).unwrap();
    assert!(e.contains("`kk` is neither a parameter"), "{e}");
}

#[test]
fn streamed_outcomes_come_in_the_grids_order_and_stop_when_told() {
    let grid = sweep::Grid::new(vec![sweep::Axis::parse("k=10:100/40").unwrap()]).unwrap();
    let opts = sim::Options {
        t_end: 0.2,
        ..Default::default()
    };
    let compiled = compiled(&grid);
    let mut seen = Vec::new();
    let r = sweep::stream(&compiled, &grid, &opts, &|_| {}, &mut |o| {
        seen.push(o.assignments[0].1);
        if seen.len() == 7 {
            Err("full")
        } else {
            Ok(())
        }
    });
    assert_eq!(r, Err("full"));
    let want: Vec<f64> = (0..7).map(|k| grid.assignments(k)[0].1).collect();
    assert_eq!(seen, want);
}
