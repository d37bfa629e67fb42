//! Every kind of element goes through both derivations: a model holding one of
//! each passes `check`, and fails it when any one element is perturbed on the
//! Newton–Euler side only.

const EVERY_KIND: &str = "
parameter m = 1
parameter M = 2
parameter l = 0.7
parameter k = 5
parameter c = 0.3
parameter g = 9.81
input u = sin(t)
coordinate X = 0.1 rate 0.2
coordinate theta = 0.4 rate -0.3
particle cart mass M at (X, 0)
body rod mass m inertia m*l^2/12 angle theta at (X + l/2*sin(theta), -l/2*cos(theta))
point tip on rod at (X + l*sin(theta), -l*cos(theta))
point anchor on ground at (-1, 0.5)
point hub on cart at (X, 0)
joint pivot pin cart rod at (X, 0)
gravity g
spring stiffness k on X length 0.05
spring stiffness k/3 between anchor tip length 0.2
damper coefficient c on X
damper coefficient c/2 between anchor hub
damper coefficient c/10 at pivot
force u*(1, 0.5) at tip
moment 0.2*theta_dot on rod reaction cart
potential k/7*X^4
moment -c*X_dot on X
torsion stiffness k/4 between cart rod angle 0.1
";

#[test]
fn every_element_kind_is_checked_both_ways() {
    let mut f = model::read_model("every.lag", EVERY_KIND).expect("reads");
    let d = mech::derive(&mut f.model).expect("derives");
    let mut kinds: Vec<&str> = f.model.elements.iter().map(|e| e.kind()).collect();
    kinds.sort();
    kinds.dedup();
    let mut all = mech::elements::KINDS.to_vec();
    all.sort();
    assert_eq!(kinds, all, "the model holds one element of every kind");
    let r = mech::check(&mut f.model, &d, &Default::default());
    assert!(r.passed(), "{:?}", r.equations);
    for index in 0..f.model.elements.len() {
        let factor = f.model.cx.int(2);
        let options = mech::CheckOptions {
            perturbation: Some(mech::Perturbation::Element { index, factor }),
        };
        let r = mech::check(&mut f.model, &d, &options);
        let kind = f.model.elements[index].kind();
        assert!(
            !r.passed(),
            "element {index} ({kind}) doubled on one side only, and check still passed"
        );
        assert!(r
            .equations
            .iter()
            .any(|e| !f.model.cx.is_zero(e.difference)));
    }
}

const EVERY_KIND_IN_SPACE: &str = "
parameter m = 1
parameter g = 9.81
parameter k = 3
parameter c = 0.2
coordinate a = 0.3 rate 0.1
coordinate p = 0.2 rate 0.5
coordinate q = 0.4 rate -0.2
coordinate r = 0.1 rate 2
body arm mass 2 inertia (0.1, 0.12, 0.05)
body disk mass m inertia (0.02, 0.02, 0.03) products (0.001, 0, 0.002)
joint hinge pin ground arm axis (1, 0, 0) angle a to (0, 0, 0.5)
joint wrist ball arm disk rotation zxz (p, q, r) from (0, 0, -0.5) to (0, 0, 0.2)
point anchor on ground at (0.3, -0.2, 0.1)
point rim on disk offset (0.1, 0, 0)
point elbow on arm offset (0, 0.05, 0.2)
gravity g along (0, 0, -1)
spring stiffness k on a
spring stiffness k between anchor rim length 0.3
damper coefficient c on p
damper coefficient c between anchor elbow
damper coefficient c at hinge
force (0.1, 0.2*cos(t), -0.3) at rim
moment (0.01*q_dot, 0, 0.02) on disk reaction arm
potential k/10*q^2
moment -c*r_dot on r
";

#[test]
fn every_element_kind_is_checked_both_ways_in_space() {
    let mut f = model::read_model("space.lag", EVERY_KIND_IN_SPACE).expect("reads");
    assert!(!f.model.is_planar());
    let d = mech::derive(&mut f.model).expect("derives");
    let r = mech::check(&mut f.model, &d, &Default::default());
    assert!(r.passed(), "{:?}", r.equations);
    assert_eq!(r.symmetric, Some(true));
    for index in 0..f.model.elements.len() {
        let factor = f.model.cx.frac(3, 2);
        let options = mech::CheckOptions {
            perturbation: Some(mech::Perturbation::Element { index, factor }),
        };
        let r = mech::check(&mut f.model, &d, &options);
        assert!(
            !r.passed(),
            "element {index} perturbed and check still passed"
        );
    }
}
