//! The O(N) recursive right-hand side against the dense one (M and f from
//! Lagrange's equations, solved by Cholesky): the two share no code past the
//! model — the recursive one never forms M — so agreement at random states to
//! 1e-12 checks both.

use sim::{RhsChoice, Settings, System};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// Reproducible numbers in [-1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        2.0 * (((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }
}

fn derived(name: &str, text: &str) -> (model::ModelFile, mech::Derivation) {
    let mut f = model::read_model(name, text).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    (f, d)
}

fn compiled(
    f: &mut model::ModelFile,
    d: &mech::Derivation,
    rhs: RhsChoice,
) -> Result<System, sim::SetupError> {
    System::compile(
        &mut f.model,
        d,
        &Settings {
            rhs,
            ..Settings::default()
        },
    )
}

/// Largest difference of q̈ between the two right-hand sides at `points` random
/// states near the initial one, relative to the size of q̈.
fn disagreement(name: &str, text: &str, points: usize) -> f64 {
    let (mut f, d) = derived(name, text);
    let mut dense = compiled(&mut f, &d, RhsChoice::Dense).expect("compiles dense");
    let mut recursive = compiled(&mut f, &d, RhsChoice::Recursive).expect("compiles recursive");
    assert_eq!(dense.rhs_kind(), sim::RhsKind::Dense);
    assert_eq!(recursive.rhs_kind(), sim::RhsKind::Recursive);
    let n = dense.n();
    let mut rng = Rng(n as u64 * 7919 + name.len() as u64);
    let mut worst = 0.0f64;
    for _ in 0..points {
        let t = 2.0 * rng.next().abs();
        let y: Vec<f64> = dense
            .initial()
            .iter()
            .map(|&v| v + 1.5 * rng.next())
            .chain([0.0])
            .collect();
        dense.accelerations(t, &y).expect("dense evaluates");
        recursive.accelerations(t, &y).expect("recursive evaluates");
        let scale = dense.qdd().iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (a, b) in dense.qdd().iter().zip(recursive.qdd()) {
            worst = worst.max((a - b).abs() / scale);
        }
    }
    worst
}

#[test]
fn recursive_and_dense_agree_on_every_shipped_tree_model() {
    let mut trees = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir(format!("{ROOT}/examples"))
        .expect("examples")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "lag"))
        .collect();
    entries.sort();
    for path in entries {
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        let text = std::fs::read_to_string(&path).expect("reads");
        let (mut f, d) = derived(&name, &text);
        match compiled(&mut f, &d, RhsChoice::Recursive) {
            Ok(_) => {
                let worst = disagreement(&name, &text, 20);
                assert!(worst < 1e-12, "{name}: q̈ differ by {worst:e}");
                trees.push(name);
            }
            Err(sim::SetupError::NotATree { reason }) => {
                eprintln!("{name}: dense only ({reason})");
            }
            Err(e) => panic!("{name}: {e}"),
        }
    }
    // every example that is a tree of joints without constraints or friction
    let expected = [
        "cart_pendulum",
        "cart_pendulum_damped",
        "cart_pendulum_forced",
        "double_pendulum",
        "elastic_pendulum",
        "heavy_top",
        "pendulum_moving_support",
        "spherical_double_pendulum",
        "spherical_pendulum",
    ];
    for e in expected {
        assert!(
            trees.iter().any(|t| t == e),
            "{e} has no tree form; trees: {trees:?}"
        );
    }
}

#[test]
fn recursive_and_dense_agree_on_chains_of_up_to_fifty_links_derived_both_ways() {
    for links in [1, 2, 3, 5, 8, 13, 20, 35, 50] {
        let text = model::generate::chain(links);
        let worst = disagreement(
            &format!("chain{links}.lag"),
            &text,
            if links > 20 { 3 } else { 10 },
        );
        assert!(worst < 1e-12, "chain of {links}: q̈ differ by {worst:e}");
    }
}

#[test]
fn the_recursive_rhs_is_refused_with_the_reason_where_there_is_no_tree() {
    let text = std::fs::read_to_string(format!("{ROOT}/examples/four_bar.lag")).unwrap();
    let (mut f, d) = derived("four_bar", &text);
    match compiled(&mut f, &d, RhsChoice::Recursive) {
        Err(e @ sim::SetupError::NotATree { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("loop") || msg.contains("constraints"), "{msg}");
            assert!(msg.contains("--rhs dense"), "{msg}");
        }
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("four_bar is not a tree"),
    }
}

/// The chain's q̈ from `bench/peer/chain_rhs.c`'s dense closed form (M and f
/// written out by hand from the chain's formulas, checked against SymPy by
/// `bench/peer/check_c_rhs.py`), at each `(t, y, parameters)` line.
fn hand_written_dense(links: usize, lines: &[String]) -> Vec<Vec<f64>> {
    let dir = tempfile::tempdir().expect("temporary directory");
    let exe = dir.path().join("chain_rhs");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let built = std::process::Command::new(&cc)
        .args(["-O2", "-std=c99", "-o"])
        .arg(&exe)
        .arg(format!("{ROOT}/bench/peer/chain_rhs.c"))
        .arg("-lm")
        .status()
        .unwrap_or_else(|e| panic!("this test needs a C compiler (`{cc}`, or $CC): {e}"));
    assert!(built.success(), "chain_rhs.c does not compile");
    let mut child = std::process::Command::new(&exe)
        .args(["eval", &links.to_string()])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("runs");
    {
        use std::io::Write;
        let mut stdin = child.stdin.take().expect("stdin");
        for l in lines {
            writeln!(stdin, "{l}").expect("writes");
        }
    }
    let out = child.wait_with_output().expect("finishes");
    assert!(out.status.success());
    let n = links + 1;
    String::from_utf8(out.stdout)
        .expect("text")
        .lines()
        .map(|l| {
            l.split_whitespace()
                .take(n)
                .map(|v| v.parse().expect("number"))
                .collect()
        })
        .collect()
}

#[test]
fn recursive_agrees_with_a_hand_written_dense_chain_up_to_a_hundred_links() {
    // the dense symbolic derivation of 50 or 100 links takes minutes; the
    // recursive right-hand side needs none, and the closed form is independent
    for links in [20, 35, 50, 100] {
        let text = model::generate::chain(links);
        let mut f = model::read_model("chain.lag", &text).expect("reads");
        let n = links + 1;
        let mut rng = Rng(links as u64);
        let mut lines = Vec::new();
        let mut ours = Vec::new();
        for _ in 0..4 {
            // random positive parameters, random state
            let mut names = vec!["M", "k", "c", "g", "C_d", "F0", "omega"]
                .into_iter()
                .map(String::from)
                .collect::<Vec<_>>();
            names.extend((1..=links).map(|i| format!("m{i}")));
            names.extend((1..=links).map(|i| format!("l{i}")));
            let params: Vec<(String, f64)> = names
                .into_iter()
                .map(|name| (name, 0.5 + rng.next().abs()))
                .collect();
            let t = rng.next().abs();
            let y: Vec<f64> = (0..2 * n).map(|_| 1.5 * rng.next()).collect();
            let rhs = sim::Recursive::from_model(&mut f.model, &params).expect("a tree");
            let inputs: Vec<f64> = std::iter::once(t).chain(y.iter().copied()).collect();
            let mut qdd = vec![0.0; n];
            rhs.accelerations(&mut rhs.scratch(), &inputs, &mut qdd)
                .expect("evaluates");
            ours.push(qdd);
            let numbers: Vec<String> = std::iter::once(t)
                .chain(y)
                .chain(params.iter().map(|p| p.1))
                .map(|v| format!("{v:e}"))
                .collect();
            lines.push(numbers.join(" "));
        }
        let theirs = hand_written_dense(links, &lines);
        for (a, b) in ours.iter().zip(&theirs) {
            let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            let worst = a
                .iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
                / scale;
            eprintln!("{links} links: {worst:e}");
            assert!(worst < 1e-12, "chain of {links}: q̈ differ by {worst:e}");
        }
    }
}

#[test]
fn without_the_derivation_energies_reactions_and_power_match_the_dense_system() {
    // System::compile_tree takes T, q̈ and the reactions from the sweeps; the
    // dense system has them from Lagrange's equations and Newton–Euler on subtrees
    for name in [
        "cart_pendulum_forced",
        "double_pendulum",
        "elastic_pendulum",
        "heavy_top",
        "pendulum_moving_support",
        "spherical_double_pendulum",
    ] {
        let text = std::fs::read_to_string(format!("{ROOT}/examples/{name}.lag")).unwrap();
        let (mut f, d) = derived(name, &text);
        let mut dense = compiled(&mut f, &d, RhsChoice::Dense).expect("compiles dense");
        let mut g = model::read_model(name, &text).expect("reads");
        let light = mech::derive_energies(&mut g.model).expect("energies");
        let mut tree = System::compile_tree(&mut g.model, &light, &Settings::default())
            .expect("compiles without the derivation");
        let n = dense.n();
        let joints = dense.joints().len() * dense.reaction_components();
        let mut rng = Rng(name.len() as u64 + 11);
        for _ in 0..10 {
            let t = rng.next().abs();
            let mut y: Vec<f64> = dense.initial().iter().map(|&v| v + rng.next()).collect();
            y.push(0.0);
            let (mut da, mut ta) = (vec![0.0; 2 * n + 1], vec![0.0; 2 * n + 1]);
            dense.rhs(t, &y, &mut da).expect("dense");
            tree.rhs(t, &y, &mut ta).expect("tree");
            let (de, te) = (dense.energies(t, &y), tree.energies(t, &y));
            let (mut dr, mut tr) = (vec![0.0; joints], vec![0.0; joints]);
            dense.reaction_forces(t, &y, &mut dr);
            tree.reaction_forces(t, &y, &mut tr);
            let pairs = da
                .iter()
                .zip(&ta)
                .chain([(&de.0, &te.0), (&de.1, &te.1)])
                .chain(dr.iter().zip(&tr));
            for (a, b) in pairs {
                assert!(
                    (a - b).abs() <= 1e-10 * (1.0 + a.abs()),
                    "{name}: {a} against {b} (rates, power, T, V, reactions: {da:?} / {ta:?}, {de:?} / {te:?}, {dr:?} / {tr:?})"
                );
            }
        }
    }
}

/// Relative angles (bodies placed by pins turning with their parents), a bead
/// sliding along a turning rod (a slider whose joint point moves with its own
/// coordinate), a moment on a body and a spring between points: local laws the
/// shipped examples do not have.
const PLACED: &str = "\
parameter m1 = 1.3
parameter m2 = 0.7
parameter m3 = 0.4
parameter l1 = 0.9
parameter l2 = 0.6
parameter k = 12
parameter g = 9.81
coordinate q1 = 0.4 rate 0.3
coordinate q2 = -0.7 rate 1.1
coordinate q3 = 0.5 rate -0.6
coordinate s = 0.2 rate 0.4
body upper mass m1 inertia m1*l1^2/12
body lower mass m2 inertia m2*l2^2/12
body arm mass m3 inertia m3*l2^2/12
particle bead mass m3
joint shoulder pin ground upper angle q1 to (0, l1/2)
joint elbow pin upper lower angle q2 from (0, -l1/2) to (0, l2/2)
joint wrist pin lower arm angle q3 from (0, -l2/2) to (0, l2/2)
joint rail slider arm bead along (0, 1) distance s
gravity g
point top on upper offset (0, 0.2, 0)
point eye on bead offset (0, 0, 0)
spring stiffness k between top eye length 0.3
moment 0.3*sin(t) on lower
damper coefficient 0.05 at elbow
";

#[test]
fn relative_angles_sliders_moments_and_springs_agree_with_the_dense_side() {
    let mut m = model::read_model("placed.lag", PLACED).expect("reads");
    let tree = mech::tree_form(&mut m.model).expect("a tree");
    let relative = tree.nodes.iter().filter(|n| n.turn.relative).count();
    assert_eq!(
        relative, 3,
        "lower, arm and the bead turn with their parents"
    );
    let worst = disagreement("placed.lag", PLACED, 30);
    assert!(worst < 1e-12, "q̈ differ by {worst:e}");
    // and without the derivation, the energies and reactions too
    let (mut f, d) = derived("placed.lag", PLACED);
    let mut dense = compiled(&mut f, &d, RhsChoice::Dense).expect("compiles dense");
    let mut g = model::read_model("placed.lag", PLACED).expect("reads");
    let light = mech::derive_energies(&mut g.model).expect("energies");
    let mut tree =
        System::compile_tree(&mut g.model, &light, &Settings::default()).expect("a tree");
    let mut y = dense.initial().to_vec();
    y.push(0.0);
    let joints = dense.joints().len() * dense.reaction_components();
    let (mut dr, mut tr) = (vec![0.0; joints], vec![0.0; joints]);
    dense.accelerations(0.7, &y).expect("dense");
    tree.accelerations(0.7, &y).expect("tree");
    dense.reaction_forces(0.7, &y, &mut dr);
    tree.reaction_forces(0.7, &y, &mut tr);
    let (de, te) = (dense.energies(0.7, &y), tree.energies(0.7, &y));
    for (a, b) in dr.iter().zip(&tr).chain([(&de.0, &te.0), (&de.1, &te.1)]) {
        assert!(
            (a - b).abs() <= 1e-10 * (1.0 + a.abs()),
            "{a} against {b}: {dr:?} / {tr:?}"
        );
    }
}
