//! A sweep compiles its model once, and every thread runs that one compiled
//! system (alone in its test binary: the count is per process).

#[test]
fn a_sweep_compiles_its_model_once_whatever_its_runs_and_threads() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/cart_pendulum_damped.lag"
    );
    let mut f = pipeline::load(path).unwrap();
    let grid = sweep::Grid::new(vec![
        sweep::Axis::parse("k=20:80:20").unwrap(),
        sweep::Axis::parse("c=0:1/5").unwrap(),
    ])
    .unwrap();
    let before = sim::compilations();
    let request = pipeline::Request {
        free: grid.parameters(&f.model),
        ..Default::default()
    };
    let built = pipeline::system(&mut f, &request).unwrap();
    let opts = sim::Options {
        t_end: 0.5,
        ..Default::default()
    };
    let threads = std::sync::Mutex::new(std::collections::HashSet::new());
    let outcomes = sweep::run(built.system.compiled(), &grid, &opts, &|_| {
        threads.lock().unwrap().insert(std::thread::current().id());
    });
    assert_eq!(outcomes.len(), 20);
    assert!(outcomes.iter().all(|o| o.error.is_none()));
    assert_eq!(sim::compilations() - before, 1, "one compile for 20 runs");
    assert!(!threads.lock().unwrap().is_empty());
    // every run shared the one compiled system: nothing but the workspaces was made
    assert_eq!(std::sync::Arc::strong_count(built.system.compiled()), 1);
}
