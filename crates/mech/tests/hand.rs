//! mech against hand derivations: the kinematics of each joint kind, T and V of a
//! cart–pendulum, a generalized force by virtual work, a reaction by Newton's
//! law, and the tree form read from the joints' laws without probing. Each
//! expected value is derived by hand in the comment above it and was checked a
//! second time with SymPy (the script is in each comment's last line); none comes
//! from the code under test.

use mech::geometry::{Axis, Frame};
use mech::{Attachment, Joint, JointKind, JointMotion, Model, Placement, Rotation};
use sym::Id;

fn parse(m: &mut Model, s: &str) -> Id {
    m.cx.parse(s).unwrap_or_else(|e| panic!("{s}: {e:?}"))
}

/// Asserts that `got` and the hand-derived `want` are the same function.
fn same(m: &mut Model, got: Id, want: &str, what: &str) {
    let w = parse(m, want);
    assert!(
        m.cx.equivalent(got, w),
        "{what}: got {}, by hand {want}",
        m.cx.to_plain(got)
    );
}

/// Places body `child` by a joint from `parent` (the ground or a body already
/// placed), as a model file's `joint … angle|distance|rotation …` does.
fn place(m: &mut Model, name: &str, parent: Attachment, child: usize, p: Placement) {
    let (r_p, rot_p) = match parent {
        Attachment::Ground => {
            let z = m.cx.zero();
            ([z, z, z], Rotation::identity(&mut m.cx))
        }
        Attachment::Body(b) => {
            let body = &m.bodies[b];
            let rot = body.placing_frame().cloned();
            let pos = body.position;
            (pos, rot.unwrap_or_else(|| Rotation::identity(&mut m.cx)))
        }
    };
    let placed = mech::joints::place(&mut m.cx, r_p, &rot_p, &p);
    m.bodies[child].position = placed.position;
    if m.bodies[child].is_particle() {
        m.bodies[child].frame = Some(placed.rotation);
    } else {
        m.bodies[child].rotation = Some(placed.rotation);
    }
    let kind = match &p.motion {
        JointMotion::Angle { .. } => JointKind::Pin { axis: placed.axis },
        JointMotion::Distance { .. } => JointKind::Slider { axis: placed.axis },
        JointMotion::Turn(_) => JointKind::Ball,
    };
    m.joints.push(Joint {
        name: name.into(),
        kind,
        parent,
        child,
        position: placed.point,
        closure: None,
        placement: Some(p),
        origin: None,
    });
}

fn vec3(m: &mut Model, v: [&str; 3]) -> [Id; 3] {
    v.map(|s| parse(m, s))
}

#[test]
fn a_pin_places_its_child_on_a_circle() {
    // By hand: the rod's centre is l below the pivot at θ = 0 (the pivot is at
    // `to` = (0, l) in the rod's axes): r = −R(θ)(0, l) = (l sin θ, −l cos θ),
    // ṙ = (l cos θ θ̇, l sin θ θ̇), ω = θ̇ about z.
    // SymPy: (-R*Matrix([0, l])).diff(t) with R = rot_axis3(-th(t))
    let mut m = Model::new("pin");
    let th = m.coordinate("th");
    let (mass, i) = (parse(&mut m, "m"), parse(&mut m, "I"));
    let zero = m.cx.zero();
    let rod = m.add_rigid_body("rod", mass, i, [zero, zero], zero);
    let z = vec3(&mut m, ["0", "0", "1"]);
    let (from, to) = (vec3(&mut m, ["0", "0", "0"]), vec3(&mut m, ["0", "l", "0"]));
    let motion = JointMotion::Angle { axis: z, angle: th };
    place(
        &mut m,
        "pivot",
        Attachment::Ground,
        rod,
        Placement { from, to, motion },
    );
    let kin = mech::body_kinematics(&mut m);
    let k = &kin[rod];
    let (p, v, w) = (k.position, k.velocity, k.angular_velocity);
    same(&mut m, p[0], "l*sin(th)", "x");
    same(&mut m, p[1], "-l*cos(th)", "y");
    same(&mut m, v[0], "l*cos(th)*th_dot", "ẋ");
    same(&mut m, v[1], "l*sin(th)*th_dot", "ẏ");
    same(&mut m, w[2], "th_dot", "ω");
}

#[test]
fn a_slider_places_its_child_along_its_direction() {
    // By hand: along (3, 4) (length 5) from (1, 0) by s, the child's centre 1/2
    // before the joint (`to` = (1/2, 0)): r = (1 + 3s/5 − 1/2, 4s/5),
    // ṙ = (3/5, 4/5) ṡ; it does not turn.
    // SymPy: Matrix([1, 0]) + s(t)*Matrix([3, 4])/5 - Matrix([Rational(1, 2), 0])
    let mut m = Model::new("slider");
    let s = m.coordinate("s");
    let (mass, i) = (parse(&mut m, "m"), parse(&mut m, "I"));
    let zero = m.cx.zero();
    let block = m.add_rigid_body("block", mass, i, [zero, zero], zero);
    let along = vec3(&mut m, ["3", "4", "0"]);
    let (from, to) = (
        vec3(&mut m, ["1", "0", "0"]),
        vec3(&mut m, ["1/2", "0", "0"]),
    );
    let motion = JointMotion::Distance { along, distance: s };
    place(
        &mut m,
        "track",
        Attachment::Ground,
        block,
        Placement { from, to, motion },
    );
    let kin = mech::body_kinematics(&mut m);
    let k = &kin[block];
    let (p, v, w) = (k.position, k.velocity, k.angular_velocity);
    same(&mut m, p[0], "1/2 + 3*s/5", "x");
    same(&mut m, p[1], "4*s/5", "y");
    same(&mut m, v[0], "3*s_dot/5", "ẋ");
    same(&mut m, v[1], "4*s_dot/5", "ẏ");
    same(&mut m, w[2], "0", "ω");
    // the joint's relative rate is the sliding speed (v_child − v_ground)·u = ṡ
    let mut scene = mech::Scene {
        cx: &mut m.cx,
        bodies: &m.bodies,
        kinematics: &kin,
        joints: &m.joints,
    };
    let rate = mech::joints::relative_rate(&mut scene, 0).unwrap();
    same(&mut m, rate, "s_dot", "relative rate");
}

#[test]
fn a_ball_joint_places_its_child_on_a_sphere() {
    // By hand: R = R_z(φ) R_y(θ) (body-fixed z then y), the bob l below the
    // pivot (`to` = (0, 0, l)): r = −l R e_z = −l (cos φ sin θ, sin φ sin θ, cos θ);
    // ṙ = l (sin φ sin θ φ̇ − cos φ cos θ θ̇, −sin φ cos θ θ̇ − cos φ sin θ φ̇, sin θ θ̇).
    // SymPy: (-(Rz*Ry)*Matrix([0, 0, l])).diff(t), Rz, Ry the simple rotations
    let mut m = Model::new("ball");
    let phi = m.coordinate("phi");
    let theta = m.coordinate("theta");
    let mass = parse(&mut m, "m");
    let zero = m.cx.zero();
    let bob = m.add_particle("bob", mass, [zero, zero]);
    let r = Rotation::sequence(&mut m.cx, Frame::Body, &[(Axis::Z, phi), (Axis::Y, theta)]);
    let (from, to) = (vec3(&mut m, ["0", "0", "0"]), vec3(&mut m, ["0", "0", "l"]));
    let motion = JointMotion::Turn(r);
    place(
        &mut m,
        "pivot",
        Attachment::Ground,
        bob,
        Placement { from, to, motion },
    );
    let kin = mech::body_kinematics(&mut m);
    let (p, v) = (kin[bob].position, kin[bob].velocity);
    same(&mut m, p[0], "-l*cos(phi)*sin(theta)", "x");
    same(&mut m, p[1], "-l*sin(phi)*sin(theta)", "y");
    same(&mut m, p[2], "-l*cos(theta)", "z");
    same(
        &mut m,
        v[0],
        "l*sin(phi)*sin(theta)*phi_dot - l*cos(phi)*cos(theta)*theta_dot",
        "ẋ",
    );
    same(
        &mut m,
        v[1],
        "-l*sin(phi)*cos(theta)*theta_dot - l*cos(phi)*sin(theta)*phi_dot",
        "ẏ",
    );
    same(&mut m, v[2], "l*sin(theta)*theta_dot", "ż");
}

/// A cart (mass M at (X, 0)) carrying a uniform rod (m, l, I = m l²/12) by a pin
/// at the cart, the pivot l/2 above the rod's centre; gravity g.
fn cart_pendulum() -> Model {
    let mut m = Model::new("cart-pendulum");
    let x = m.coordinate("X");
    let th = m.coordinate("th");
    let big = parse(&mut m, "M");
    let zero = m.cx.zero();
    let cart = m.add_particle("cart", big, [x, zero]);
    let (mass, i) = (parse(&mut m, "m"), parse(&mut m, "m*l^2/12"));
    let rod = m.add_rigid_body("rod", mass, i, [zero, zero], zero);
    let z = vec3(&mut m, ["0", "0", "1"]);
    let (from, to) = (
        vec3(&mut m, ["0", "0", "0"]),
        vec3(&mut m, ["0", "l/2", "0"]),
    );
    let motion = JointMotion::Angle { axis: z, angle: th };
    place(
        &mut m,
        "pivot",
        Attachment::Body(cart),
        rod,
        Placement { from, to, motion },
    );
    let g = parse(&mut m, "g");
    m.set_gravity(g);
    m
}

#[test]
fn kinetic_and_potential_energy_of_a_cart_pendulum() {
    // By hand: r_rod = (X + l/2 sin θ, −l/2 cos θ), so
    // T = ½ M Ẋ² + ½ m (Ẋ² + l cos θ Ẋ θ̇ + l²/4 θ̇²) + ½ (m l²/12) θ̇²
    //   = ½ (M + m) Ẋ² + ½ m l cos θ Ẋ θ̇ + m l² θ̇²/6,
    // V = m g y_rod = −m g l cos θ / 2.
    // Checked again with SymPy: simplify(T - T_hand) == 0 (T from the velocities).
    let mut m = cart_pendulum();
    let d = mech::derive(&mut m).unwrap();
    let t = "(M + m)*X_dot^2/2 + m*l*cos(th)*X_dot*th_dot/2 + m*l^2*th_dot^2/6";
    same(&mut m, d.kinetic_energy, t, "T");
    same(&mut m, d.potential_energy, "-m*g*l*cos(th)/2", "V");
    // and M from T: [[M + m, m l cos θ / 2], [m l cos θ / 2, m l²/3]]
    same(&mut m, d.mass_matrix[0][0], "M + m", "M₁₁");
    same(&mut m, d.mass_matrix[0][1], "m*l*cos(th)/2", "M₁₂");
    same(&mut m, d.mass_matrix[1][1], "m*l^2/3", "M₂₂");
}

#[test]
fn a_force_at_the_tip_by_virtual_work() {
    // By hand: the tip r = (X + l sin θ, −l cos θ) (the rod's point (0, −l/2));
    // (F, 0)·∂r/∂X = F, (F, 0)·∂r/∂θ = F l cos θ.
    // SymPy: [Matrix([F, 0]).dot(tip.diff(q)) for q in (X, th)]
    let mut m = cart_pendulum();
    let rod = 1;
    let kin = mech::body_kinematics(&mut m);
    let rot = kin[rod].rotation.unwrap();
    let off = vec3(&mut m, ["0", "-l/2", "0"]);
    let arm = mech::geometry::vector::apply(&mut m.cx, &rot, off);
    let tip = mech::geometry::vector::add(&mut m.cx, kin[rod].position, arm);
    let f = vec3(&mut m, ["F", "0", "0"]);
    m.elements.push(Box::new(mech::elements::AppliedForce {
        body: Some(Attachment::Body(rod)),
        position: tip,
        vector: f,
        origin: None,
    }));
    let d = mech::derive(&mut m).unwrap();
    same(&mut m, d.generalized_forces[0], "F", "Q_X");
    same(&mut m, d.generalized_forces[1], "F*l*cos(th)", "Q_θ");
    assert!(mech::check(&mut m, &d, &Default::default()).passed());
}

#[test]
fn the_reaction_at_a_pendulum_pivot_by_newtons_law() {
    // By hand: a bob m at r = (l sin θ, −l cos θ) on a pin at the origin, under
    // gravity: R = m r̈ − (0, −m g), r̈ = l (cos θ θ̈ − sin θ θ̇², sin θ θ̈ + cos θ θ̇²).
    // SymPy: m*b.diff(t, 2) - Matrix([0, -m*g])
    let mut m = Model::new("pendulum");
    let th = m.coordinate("th");
    let mass = parse(&mut m, "m");
    let zero = m.cx.zero();
    let bob = m.add_particle("bob", mass, [zero, zero]);
    let z = vec3(&mut m, ["0", "0", "1"]);
    let (from, to) = (vec3(&mut m, ["0", "0", "0"]), vec3(&mut m, ["0", "l", "0"]));
    let motion = JointMotion::Angle { axis: z, angle: th };
    place(
        &mut m,
        "pivot",
        Attachment::Ground,
        bob,
        Placement { from, to, motion },
    );
    let g = parse(&mut m, "g");
    m.set_gravity(g);
    let d = mech::derive(&mut m).unwrap();
    let r = d.reactions[0].force;
    same(
        &mut m,
        r[0],
        "m*l*(cos(th)*th_ddot - sin(th)*th_dot^2)",
        "R_x",
    );
    same(
        &mut m,
        r[1],
        "m*l*(sin(th)*th_ddot + cos(th)*th_dot^2) + m*g",
        "R_y",
    );
}

#[test]
fn tree_form_reads_a_joint_placed_chain_without_probing() {
    // Three rods hanging from the ground by pins with relative angles: each
    // node's law is its joint's — a = `from`, b = −`to`, R_rel = R(q) — and the
    // form probing the poses finds (the second method) is the same.
    let mut m = Model::new("chain");
    let zero = m.cx.zero();
    let mut parent = Attachment::Ground;
    for i in 1..=3 {
        let q = m.coordinate(&format!("q{i}"));
        let (mass, inertia) = (parse(&mut m, "m"), parse(&mut m, "m*l^2/12"));
        let rod = m.add_rigid_body(&format!("rod{i}"), mass, inertia, [zero, zero], zero);
        let z = vec3(&mut m, ["0", "0", "1"]);
        let from = match parent {
            Attachment::Ground => vec3(&mut m, ["0", "0", "0"]),
            Attachment::Body(_) => vec3(&mut m, ["0", "-l/2", "0"]),
        };
        let to = vec3(&mut m, ["0", "l/2", "0"]);
        let motion = JointMotion::Angle { axis: z, angle: q };
        place(
            &mut m,
            &format!("j{i}"),
            parent,
            rod,
            Placement { from, to, motion },
        );
        parent = Attachment::Body(rod);
    }
    let g = parse(&mut m, "g");
    m.set_gravity(g);
    let reading = mech::tree_reading(&mut m).unwrap();
    assert_eq!(reading.probes, 0, "the probe was called");
    assert!(reading.probed.is_empty());
    let nodes = &reading.form.nodes;
    assert_eq!(nodes.len(), 3);
    for (i, node) in nodes.iter().enumerate() {
        assert_eq!(node.own, vec![i]);
        assert_eq!(node.turn.relative, i > 0, "node {i}");
    }
    // node 2: a = (0, −l/2) in rod 1's axes, b = (0, −l/2) in its own, turned by q2
    let (a, b) = (nodes[1].to_joint.value, nodes[1].to_centre.value);
    same(&mut m, a[1], "-l/2", "a_y");
    same(&mut m, b[1], "-l/2", "b_y");
    let c = nodes[1].turn.matrix[0][0];
    same(&mut m, c, "cos(q2)", "R_rel");
    let probed = mech::tree_form_probed(&mut m).unwrap();
    assert_eq!(format!("{:?}", reading.form), format!("{probed:?}"));
}
