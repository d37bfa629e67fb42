//! The recursive right-hand side's local laws read from the joints that place
//! the bodies are the very laws probing the poses recovers (the second method):
//! on every shipped example and on joint-placed chains, node for node, the same
//! expressions.

use std::path::Path;

fn examples() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
        .expect("examples/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "lag"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).expect("readable example");
            (p.display().to_string(), text)
        })
        .collect();
    out.sort();
    out
}

/// A planar chain placed link by link by pins with relative angles, the first
/// from a slider on the ground.
fn joint_placed_chain(links: usize) -> String {
    let mut s = String::from("parameter g = 9.81\nparameter M = 1\ncoordinate X\n");
    for i in 1..=links {
        s += &format!("parameter m{i} = 0.5\nparameter l{i} = 0.4\ncoordinate q{i}\n");
    }
    s += "particle cart mass M\njoint track slider ground cart along (1, 0) distance X\n";
    for i in 1..=links {
        s += &format!("body rod{i} mass m{i} inertia m{i}*l{i}^2/12\n");
        let parent = if i == 1 {
            "cart".to_string()
        } else {
            format!("rod{}", i - 1)
        };
        let from = if i == 1 {
            "(0, 0)".to_string()
        } else {
            format!("(0, -l{}/2)", i - 1)
        };
        s += &format!("joint j{i} pin {parent} rod{i} angle q{i} from {from} to (0, l{i}/2)\n");
    }
    s + "gravity g\n"
}

fn same_laws(name: &str, text: &str) -> bool {
    let mut file = model::read_model(name, text).expect("the model reads");
    let m = &mut file.model;
    let read = mech::tree_form(m);
    let probed = mech::tree_form_probed(m);
    match (read, probed) {
        (Ok(a), Ok(b)) => {
            assert_eq!(
                format!("{a:?}"),
                format!("{b:?}"),
                "{name}: the laws differ"
            );
            true
        }
        (Err(a), Err(b)) => {
            assert_eq!(a, b, "{name}");
            false
        }
        (a, b) => panic!("{name}: read {:?}, probed {:?}", a.err(), b.err()),
    }
}

#[test]
fn the_joints_laws_are_the_probed_laws_on_every_example() {
    let mut trees = 0;
    for (name, text) in examples() {
        if same_laws(&name, &text) {
            trees += 1;
        }
    }
    // the shipped tree models (cart-pendulums, pendulums, tops, sliders)
    assert!(trees >= 9, "{trees} tree models");
}

#[test]
fn a_joint_placed_chain_is_read_without_probing() {
    for links in [1, 2, 5] {
        let text = joint_placed_chain(links);
        assert!(same_laws("chain.lag", &text));
        let mut file = model::read_model("chain.lag", &text).expect("reads");
        let reading = mech::tree_reading(&mut file.model).expect("a tree");
        assert_eq!(reading.form.nodes.len(), links + 1);
        assert!(reading.probed.is_empty(), "{:?}", reading.probed);
        assert_eq!(reading.probes, 0);
        // every link below the first turns relative to its parent link
        for node in &reading.form.nodes[2..] {
            assert!(node.turn.relative);
        }
    }
}

#[test]
fn a_pose_written_by_hand_is_probed() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/double_pendulum.lag"),
    )
    .expect("example");
    let mut file = model::read_model("double_pendulum.lag", &text).expect("reads");
    let reading = mech::tree_reading(&mut file.model).expect("a tree");
    // the upper arm hangs from the ground (its pose is its law); the lower is probed
    assert_eq!(reading.probed, vec![1]);
    assert!(reading.probes > 0);
}
