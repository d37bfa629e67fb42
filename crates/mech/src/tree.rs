//! The kinematic tree behind a model, for the simulator's O(N) recursive
//! right-hand side.
//!
//! A model writes each body's pose as expressions of all the coordinates it
//! depends on (a chain's last link names every angle above it). Where the joints
//! form a tree, each body's pose also follows from its parent's by a *local* law
//! that involves only the body's own coordinates:
//!
//! r = r_p + R_p a + R b,   R = R_p R_rel (a relative orientation) or R = R_abs,
//!
//! with `a` (parent's centre to the joint, parent axes), `b` (joint to the body's
//! centre, body axes) and `R_rel` / `R_abs` functions of the body's own coordinates
//! (and time) only. [`tree_form`] finds the tree from the joints, the own
//! coordinates of each body, and these local laws: each is the model's own
//! expression with the other coordinates set to zero, accepted only after the
//! reduced and the full expression agree at random points (so no identity needs to
//! be proved symbolically). Roots hang from the ground with `a = r`, `b = 0`.
//! The loads are kept as what they are — forces at points of bodies, moments on
//! bodies — so that gravity on a 100-link chain costs 100 forces, not 100
//! generalized forces of 100 terms each; efforts on measures and user potentials
//! become sparse generalized forces.

use crate::element::Load;
use crate::geometry::{vector, Axis, Mat3, Rotation, Vec3};
use crate::kinematics::body_kinematics;
use crate::model::Model;
use crate::newton_euler::CheckOptions;
use crate::parts::Attachment;
use sym::{Context, Id, SymId, SymbolKind};

/// A vector of the local law (`a` or `b`) with what the recursion needs of it.
#[derive(Clone, Debug)]
pub struct LocalVector {
    /// Its value.
    pub value: Vec3,
    /// Its time derivative (linear in the own rates, plus ∂/∂t).
    pub rate: Vec3,
    /// ∂(rate)/∂q̇ₖ for each own coordinate k.
    pub jacobian: Vec<Vec3>,
    /// The second time derivative with the own accelerations set to zero.
    pub bias: Vec3,
}

/// The orientation law of a node.
#[derive(Clone, Debug)]
pub struct LocalTurn {
    /// R = R_parent · matrix (true) or R = matrix (false).
    pub relative: bool,
    /// R_rel or R_abs (body frame to parent or ground frame).
    pub matrix: Mat3,
    /// Its angular velocity, in the parent's (relative) or the ground's frame.
    pub rate: Vec3,
    /// ∂(rate)/∂q̇ₖ for each own coordinate k.
    pub jacobian: Vec<Vec3>,
    /// The angular acceleration with the own accelerations set to zero.
    pub bias: Vec3,
}

/// One body of the tree.
#[derive(Clone, Debug)]
pub struct TreeNode {
    /// Index into [`Model::bodies`].
    pub body: usize,
    /// The parent node (an index into [`TreeForm::nodes`], always smaller), or
    /// `None` for a body hanging from the ground.
    pub parent: Option<usize>,
    /// Its own coordinates (indices into [`Model::coordinates`]).
    pub own: Vec<usize>,
    /// Mass.
    pub mass: Id,
    /// Inertia about the mass centre, body axes (zero for a particle).
    pub inertia: Mat3,
    /// `a`: from the parent's mass centre to the joint, in the parent's axes
    /// (for a root: the body's position in the ground frame).
    pub to_joint: LocalVector,
    /// `b`: from the joint to the body's mass centre, in the body's axes.
    pub to_centre: LocalVector,
    /// The orientation.
    pub turn: LocalTurn,
}

/// A force on a node's body.
#[derive(Clone, Debug)]
pub struct NodeForce {
    /// The node.
    pub node: usize,
    /// Where it acts, from the mass centre in body axes (`None`: at the centre).
    pub arm: Option<Vec3>,
    /// The force, ground frame.
    pub force: Vec3,
}

/// A moment on a node's body, ground frame.
#[derive(Clone, Debug)]
pub struct NodeMoment {
    /// The node.
    pub node: usize,
    /// The moment.
    pub moment: Vec3,
}

/// A model as a tree of local laws, with its loads.
#[derive(Clone, Debug)]
pub struct TreeForm {
    /// Planar (3 velocity components per body) or spatial (6).
    pub planar: bool,
    /// Nodes, parents before children.
    pub nodes: Vec<TreeNode>,
    /// Forces on bodies.
    pub forces: Vec<NodeForce>,
    /// Moments on bodies.
    pub moments: Vec<NodeMoment>,
    /// Generalized forces (coordinate index, value) of efforts on measures,
    /// forces at points of no body, and potentials without a force form.
    pub generalized: Vec<(usize, Id)>,
}

/// Why a model has no tree form (it then keeps the dense right-hand side).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NotATree(pub String);

impl std::fmt::Display for NotATree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The tree form of `model`, or why it has none: constraints, friction, loops,
/// inputs in the geometry, coordinates shared by bodies of different branches,
/// or local laws that involve more than a body's own coordinates.
///
/// ```
/// // a pendulum bob: one body hanging from the ground, owning θ
/// let mut model = mech::Model::new("pendulum");
/// let theta = model.coordinate("theta");
/// let x = model.cx.parse("l*sin(theta)").unwrap();
/// let y = model.cx.parse("-l*cos(theta)").unwrap();
/// let m = model.cx.parse("m").unwrap();
/// model.add_particle("bob", m, [x, y]);
/// let tree = mech::tree_form(&mut model).unwrap();
/// assert_eq!(tree.nodes.len(), 1);
/// assert_eq!(tree.nodes[0].own, vec![0]);
/// # let _ = theta;
/// ```
pub fn tree_form(model: &mut Model) -> Result<TreeForm, NotATree> {
    read_tree(model, Laws::Joints).map(|r| r.form)
}

/// The tree form with how each body's local law was found: read from the joint
/// that places it ([`Joint::placement`](crate::Joint::placement)), taken from the
/// pose itself for a body hanging from the ground, or — for a pose written out by
/// hand — recovered by probing at random points.
///
/// ```
/// // a rod placed by a pin from the ground: its law is the joint's, nothing is probed
/// let text = "coordinate th\nbody rod mass m inertia I\njoint pin1 pin ground rod angle th to (0, l/2)\ngravity g";
/// # let _ = text;
/// let mut model = mech::Model::new("rod");
/// let th = model.coordinate("th");
/// let (z, o) = (model.cx.zero(), model.cx.one());
/// let l2 = model.cx.parse("l/2").unwrap();
/// let p = mech::Placement { from: [z, z, z], to: [z, l2, z], motion: mech::JointMotion::Angle { axis: [z, z, o], angle: th } };
/// let ground = mech::Rotation::identity(&mut model.cx);
/// let placed = mech::joints::place(&mut model.cx, [z, z, z], &ground, &p);
/// let (m, i) = (model.cx.parse("m").unwrap(), model.cx.parse("I").unwrap());
/// let b = model.add_rigid_body("rod", m, i, [z, z], th);
/// model.bodies[b].position = placed.position;
/// model.bodies[b].rotation = Some(placed.rotation);
/// let reading = mech::tree_reading(&mut model).unwrap();
/// assert_eq!(reading.form.nodes.len(), 1);
/// assert!(reading.probed.is_empty());
/// assert_eq!(reading.probes, 0);
/// ```
pub fn tree_reading(model: &mut Model) -> Result<TreeReading, NotATree> {
    read_tree(model, Laws::Joints)
}

/// The tree form found by probing every body's pose, as poses written out by
/// hand are read, even where a joint holds the law: a second way to the same
/// form, to hold [`tree_form`] against.
pub fn tree_form_probed(model: &mut Model) -> Result<TreeForm, NotATree> {
    read_tree(model, Laws::Probe).map(|r| r.form)
}

/// A tree form and how its local laws were found.
#[derive(Clone, Debug)]
pub struct TreeReading {
    /// The tree form.
    pub form: TreeForm,
    /// The bodies whose local law was recovered by probing (poses written out by
    /// hand below another body), in node order.
    pub probed: Vec<usize>,
    /// How many expressions were reduced by probing (local laws and the arms of
    /// forces at points of bodies).
    pub probes: usize,
}

/// Where the local laws come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Laws {
    /// From the placing joints where there are some, from the pose for a root.
    Joints,
    /// By probing every pose.
    Probe,
}

/// A body's place in the tree: its node, its parent body and joint.
struct Shape {
    /// Bodies, parents before children.
    order: Vec<usize>,
    /// The node of each body.
    node_of: Vec<usize>,
    /// The parent body of each body with the joint it hangs from.
    parent: Vec<Option<(usize, usize)>>,
}

/// The refusals that need no expression, then the tree the joints make.
fn shape(model: &Model) -> Result<Shape, NotATree> {
    if !model.constraints.is_empty() || !model.rolling.is_empty() {
        return Err(NotATree("the model has constraints".into()));
    }
    if !model.frictions.is_empty() {
        return Err(NotATree("the model has joint friction".into()));
    }
    if model.joints.iter().any(|j| j.closure.is_some()) {
        return Err(NotATree("a joint closes a loop".into()));
    }
    let nb = model.bodies.len();
    // the parent of each body, from the joints (a body without one hangs from the ground)
    let mut parent: Vec<Option<(usize, usize)>> = vec![None; nb];
    for (k, j) in model.joints.iter().enumerate() {
        if let Attachment::Body(p) = j.parent {
            if parent[j.child].is_some() {
                return Err(NotATree(format!("body {} hangs from two joints", j.child)));
            }
            parent[j.child] = Some((p, k));
        }
    }
    // parents before children
    let mut order: Vec<usize> = Vec::with_capacity(nb);
    let mut placed = vec![false; nb];
    while order.len() < nb {
        let before = order.len();
        for b in 0..nb {
            if !placed[b] && parent[b].is_none_or(|(p, _)| placed[p]) {
                placed[b] = true;
                order.push(b);
            }
        }
        if order.len() == before {
            return Err(NotATree("the joints form a loop".into()));
        }
    }
    let mut node_of = vec![0; nb];
    for (i, &b) in order.iter().enumerate() {
        node_of[b] = i;
    }
    Ok(Shape {
        order,
        node_of,
        parent,
    })
}

/// Every body's pose with the definitions expanded: positions (simplified) and
/// placing frames.
fn expanded_poses(model: &mut Model) -> (Vec<Vec3>, Vec<Option<Mat3>>) {
    let nb = model.bodies.len();
    let mut positions = Vec::with_capacity(nb);
    let mut rotations: Vec<Option<Mat3>> = Vec::with_capacity(nb);
    for b in 0..nb {
        let body = model.bodies[b].clone();
        let p = body.position.map(|e| model.expand_definitions(e));
        positions.push(vector::simplified(&mut model.cx, p));
        rotations.push(
            body.placing_frame()
                .map(|r| r.matrix.map(|row| row.map(|e| model.expand_definitions(e)))),
        );
    }
    (positions, rotations)
}

/// What the reading of the laws works from.
struct Reader {
    laws: Laws,
    shape: Shape,
    positions: Vec<Vec3>,
    rotations: Vec<Option<Mat3>>,
    probe: Probe,
    probed: Vec<usize>,
    /// The coordinates above and in each node.
    ancestry: Vec<Vec<bool>>,
    /// The node owning each coordinate.
    owner: Vec<Option<usize>>,
    /// Each coordinate's index by its symbol.
    coord_index: rustc_hash::FxHashMap<SymId, usize>,
    /// The inputs' symbols.
    inputs: Vec<SymId>,
}

fn read_tree(model: &mut Model, laws: Laws) -> Result<TreeReading, NotATree> {
    let shape = shape(model)?;
    let planar = model.is_planar();
    let (positions, rotations) = expanded_poses(model);
    let probe = Probe::new(model);
    let n = model.coordinates.len();
    let mut r = Reader {
        laws,
        shape,
        positions,
        rotations,
        probe,
        probed: Vec::new(),
        ancestry: Vec::new(),
        owner: vec![None; n],
        coord_index: model
            .coordinates
            .iter()
            .enumerate()
            .map(|(k, c)| (c.symbol, k))
            .collect(),
        inputs: model.inputs.iter().map(|i| i.symbol).collect(),
    };
    let mut nodes: Vec<TreeNode> = Vec::with_capacity(model.bodies.len());
    for i in 0..r.shape.order.len() {
        let b = r.shape.order[i];
        let own = r.own_coordinates(model, i, b)?;
        let law = r.local_law(model, b, &own)?;
        nodes.push(tree_node(model, b, &r, own, law));
    }
    if let Some(k) = (0..n).find(|&k| r.owner[k].is_none()) {
        return Err(NotATree(format!(
            "coordinate {} moves no body",
            model.cx.symbol(model.coordinates[k].symbol).name
        )));
    }
    let (forces, moments, generalized) = loads(model, &r.shape.node_of, &mut r.probe, &r.ancestry)?;
    Ok(TreeReading {
        form: TreeForm {
            planar,
            nodes,
            forces,
            moments,
            generalized,
        },
        probed: r.probed,
        probes: r.probe.calls,
    })
}

/// A body's local law: `a`, `b`, and its orientation (relative or absolute).
struct Law {
    to_joint: Vec3,
    to_centre: Vec3,
    relative: bool,
    rotation: Rotation,
}

impl Reader {
    /// The coordinates body `b` (node `i`) moves with that no body above it
    /// does; refuses inputs in its pose and coordinates shared across branches.
    fn own_coordinates(
        &mut self,
        model: &Model,
        i: usize,
        b: usize,
    ) -> Result<Vec<usize>, NotATree> {
        let n = model.coordinates.len();
        let cx = &model.cx;
        let mut pose: Vec<Id> = self.positions[b].to_vec();
        if let Some(r) = &self.rotations[b] {
            pose.extend(r.iter().flatten().copied());
        }
        let mut used = vec![false; n];
        for &e in &pose {
            for s in cx.free_symbols(e) {
                if self.inputs.contains(&s) {
                    return Err(NotATree(format!(
                        "the geometry of {} depends on an input",
                        model.bodies[b].name
                    )));
                }
                if let Some(&k) = self.coord_index.get(&s) {
                    used[k] = true;
                }
            }
        }
        let above = match self.shape.parent[b] {
            Some((p, _)) => self.ancestry[self.shape.node_of[p]].clone(),
            None => vec![false; n],
        };
        let own: Vec<usize> = (0..n).filter(|&k| used[k] && !above[k]).collect();
        for &k in &own {
            if let Some(other) = self.owner[k] {
                return Err(NotATree(format!(
                    "coordinate {} moves both {} and {}, which are not one above the other",
                    cx.symbol(model.coordinates[k].symbol).name,
                    model.bodies[self.shape.order[other]].name,
                    model.bodies[b].name
                )));
            }
            self.owner[k] = Some(i);
        }
        let mut mine = above;
        for &k in &own {
            mine[k] = true;
        }
        self.ancestry.push(mine);
        Ok(own)
    }

    /// Body `b`'s local law: its pose for a root, its joint's law when a joint
    /// places it with its own coordinates, else probed from the pose.
    fn local_law(&mut self, model: &mut Model, b: usize, own: &[usize]) -> Result<Law, NotATree> {
        let own_syms: Vec<SymId> = own.iter().map(|&k| model.coordinates[k].symbol).collect();
        if self.laws == Laws::Joints {
            let law = match self.shape.parent[b] {
                None => Some(root_law(model, b, &self.positions)),
                Some((p, j)) => joint_law(model, b, p, j, &own_syms),
            };
            if let Some(law) = law {
                return Ok(law);
            }
        }
        self.probed.push(b);
        self.probed_law(model, b, &own_syms)
    }

    /// The local law of a pose written out by hand: a = R_pᵀ (r_J − r_p),
    /// b = Rᵀ (r − r_J), each reduced to the own coordinates by probing.
    fn probed_law(&mut self, model: &mut Model, b: usize, own: &[SymId]) -> Result<Law, NotATree> {
        let positions = &self.positions;
        let rotations = &self.rotations;
        let cx = &mut model.cx;
        let identity = vector::identity(cx);
        let rot_b = rotations[b].unwrap_or(identity);
        let parent = self.shape.parent[b];
        let (a, bvec) = match parent {
            None => (positions[b], vector::zero(cx)),
            Some((p, j)) => {
                let at = model.joints[j].position;
                let at = at.map(|e| model.expand_definitions(e));
                let cx = &mut model.cx;
                let rot_p = rotations[p].unwrap_or(identity);
                let from_parent = vector::sub(cx, at, positions[p]);
                let a = vector::apply(cx, &vector::transpose(&rot_p), from_parent);
                let to_centre = vector::sub(cx, positions[b], at);
                let bv = vector::apply(cx, &vector::transpose(&rot_b), to_centre);
                (a, bv)
            }
        };
        let name = model.bodies[b].name.clone();
        let cx = &mut model.cx;
        let to_joint = self.probe.local(cx, &a, own).ok_or_else(|| {
            NotATree(format!(
                "the joint above {name} moves with more than its coordinates"
            ))
        })?;
        let to_centre = self
            .probe
            .local(cx, &bvec, own)
            .ok_or_else(|| NotATree(format!("{name} is not rigidly held by its joint")))?;
        // orientation: absolute (depends on its own coordinates alone) or relative
        let parent_body = parent.map(|(p, _)| p);
        let (relative, rotation) =
            orientation(model, &mut self.probe, b, parent_body, rotations, own).ok_or_else(
                || {
                    NotATree(format!(
                        "the orientation of {name} depends on more than its coordinates"
                    ))
                },
            )?;
        Ok(Law {
            to_joint,
            to_centre,
            relative,
            rotation,
        })
    }
}

/// The law of a body hanging from the ground: a = r, b = 0, its orientation
/// absolute — every coordinate of its pose is its own, so nothing is reduced.
fn root_law(model: &mut Model, b: usize, positions: &[Vec3]) -> Law {
    let cx = &mut model.cx;
    let to_joint = vector::simplified(cx, positions[b]);
    let to_centre = vector::zero(cx);
    let rotation = absolute_orientation(model, b);
    Law {
        to_joint,
        to_centre,
        relative: false,
        rotation,
    }
}

/// A body's orientation as it is, simplified: its angle in a planar model, else
/// its placing frame's matrix (identity for a particle without one).
fn absolute_orientation(model: &mut Model, b: usize) -> Rotation {
    let body = &model.bodies[b];
    let Some(frame) = body.placing_frame().cloned() else {
        return Rotation::identity(&mut model.cx);
    };
    if model.is_planar() {
        if let Some(theta) = frame.planar_angle() {
            let theta = model.expand_definitions(theta);
            let theta = model.cx.simplify(theta);
            return Rotation::about(&mut model.cx, Axis::Z, theta);
        }
    }
    Rotation::from_matrix(simplified_matrix(model, &frame.matrix))
}

/// Each entry with the definitions expanded, simplified.
fn simplified_matrix(model: &mut Model, m: &Mat3) -> Mat3 {
    m.map(|row| {
        row.map(|e| {
            let e = model.expand_definitions(e);
            model.cx.simplify(e)
        })
    })
}

/// The law of body `b` placed by joint `j` from body `p`, read from the joint
/// ([`joints::local_law`](crate::joints::local_law)); `None` when the joint does
/// not place it or its law involves more than the body's own coordinates (a
/// relative angle written with the parent's: it is then probed). The
/// orientation is absolute where the parent's frame turns with no coordinate.
fn joint_law(model: &mut Model, b: usize, p: usize, j: usize, own: &[SymId]) -> Option<Law> {
    let placement = model.joints[j].placement.clone()?;
    let law = crate::joints::local_law(&mut model.cx, &placement);
    let expanded = |model: &mut Model, v: Vec3| {
        let v = v.map(|e| model.expand_definitions(e));
        vector::simplified(&mut model.cx, v)
    };
    let to_joint = expanded(model, law.to_joint);
    let to_centre = expanded(model, law.to_centre);
    let turn = simplified_matrix(model, &law.turn.matrix);
    let coordinates: rustc_hash::FxHashSet<SymId> =
        model.coordinates.iter().map(|c| c.symbol).collect();
    let foreign = |cx: &Context, e: Id| {
        cx.free_symbols(e)
            .into_iter()
            .any(|s| coordinates.contains(&s) && !own.contains(&s))
    };
    let parts = to_joint
        .iter()
        .chain(&to_centre)
        .chain(turn.iter().flatten());
    if parts.copied().any(|e| foreign(&model.cx, e)) {
        return None;
    }
    let parent_frame: Vec<Id> = match model.bodies[p].placing_frame() {
        Some(r) => r.matrix.iter().flatten().copied().collect(),
        None => Vec::new(),
    };
    let turning_parent = parent_frame.into_iter().any(|e| {
        let e = model.expand_definitions(e);
        model
            .cx
            .free_symbols(e)
            .iter()
            .any(|s| coordinates.contains(s))
    });
    let (relative, rotation) = if !turning_parent {
        (false, absolute_orientation(model, b))
    } else {
        let angle = match (model.is_planar(), law.turn.planar_angle()) {
            (true, Some(a)) => Some(a),
            (true, None) => return None,
            (false, _) => None,
        };
        let rotation = match angle {
            Some(a) => {
                let a = model.expand_definitions(a);
                let a = model.cx.simplify(a);
                Rotation::about(&mut model.cx, Axis::Z, a)
            }
            None => Rotation::from_matrix(turn),
        };
        (true, rotation)
    };
    Some(Law {
        to_joint,
        to_centre,
        relative,
        rotation,
    })
}

/// The node of body `b` with the rates, Jacobians and biases of its law.
fn tree_node(model: &mut Model, b: usize, r: &Reader, own: Vec<usize>, law: Law) -> TreeNode {
    let cx = &mut model.cx;
    let coordinates = &model.coordinates;
    let velocities: Vec<SymId> = own.iter().map(|&k| coordinates[k].velocity).collect();
    let zero_accelerations: Vec<(SymId, Id)> = {
        let z = cx.zero();
        coordinates.iter().map(|c| (c.acceleration, z)).collect()
    };
    let motion = |cx: &mut Context, v: Vec3| local_vector(cx, v, &velocities, &zero_accelerations);
    let to_joint = motion(cx, law.to_joint);
    let to_centre = motion(cx, law.to_centre);
    let matrix = law.rotation.matrix;
    let rate = law.rotation.angular_velocity(cx);
    let w = rate_law(cx, rate, &velocities, &zero_accelerations);
    let body = &model.bodies[b];
    TreeNode {
        body: b,
        parent: r.shape.parent[b].map(|(p, _)| r.shape.node_of[p]),
        own,
        mass: body.mass,
        inertia: body.inertia.matrix(),
        to_joint,
        to_centre,
        turn: LocalTurn {
            relative: law.relative,
            matrix,
            rate,
            jacobian: w.jacobian,
            bias: w.bias,
        },
    }
}

/// The loads of every element, sorted into forces and moments on bodies and
/// sparse generalized forces.
#[allow(clippy::type_complexity)]
fn loads(
    model: &mut Model,
    node_of: &[usize],
    probe: &mut Probe,
    ancestry: &[Vec<bool>],
) -> Result<(Vec<NodeForce>, Vec<NodeMoment>, Vec<(usize, Id)>), NotATree> {
    let kin = body_kinematics(model);
    let (applied, potentials) = crate::newton_euler::applied(model, &kin, &CheckOptions::default());
    let coords: Vec<(SymId, SymId)> = model
        .coordinates
        .iter()
        .map(|c| (c.symbol, c.velocity))
        .collect();
    let mut forces = Vec::new();
    let mut moments = Vec::new();
    let mut generalized = Vec::new();
    let mut sparse = |cx: &mut Context, per_rate: &dyn Fn(&mut Context, SymId) -> Id| {
        for (k, &(_, v)) in coords.iter().enumerate() {
            let g = per_rate(cx, v);
            let g = cx.simplify(g);
            if !cx.is_zero(g) {
                generalized.push((k, g));
            }
        }
    };
    for load in applied {
        match load {
            Load::Force {
                body: Some(Attachment::Ground),
                ..
            } => {}
            Load::Force {
                body: Some(Attachment::Body(b)),
                point,
                force,
            } => {
                let node = node_of[b];
                let point = point.map(|e| model.expand_definitions(e));
                let cx = &mut model.cx;
                let off = vector::sub(cx, point, kin[b].position);
                let off = vector::simplified(cx, off);
                let arm = if vector::is_zero(cx, off) {
                    None
                } else {
                    let rot = model.bodies[b].rotation.as_ref().map(|r| r.matrix);
                    let body_axes = match rot {
                        Some(r) => vector::apply(cx, &vector::transpose(&r), off),
                        None => off,
                    };
                    // a material point: constant in body axes
                    let own: Vec<SymId> = (0..coords.len())
                        .filter(|&k| ancestry[node][k])
                        .map(|k| coords[k].0)
                        .collect();
                    Some(probe.local(cx, &body_axes, &own).unwrap_or(body_axes))
                };
                forces.push(NodeForce { node, arm, force });
            }
            Load::Force {
                body: None,
                point,
                force,
            } => {
                let cx = &mut model.cx;
                let v = vector::rate(cx, point);
                sparse(cx, &|cx, rate| {
                    let partial = vector::partial(cx, v, rate);
                    vector::dot(cx, force, partial)
                });
            }
            Load::Moment {
                body: Attachment::Ground,
                ..
            } => {}
            Load::Moment {
                body: Attachment::Body(b),
                moment,
            } => moments.push(NodeMoment {
                node: node_of[b],
                moment,
            }),
            Load::Effort { rate, value, .. } => {
                let cx = &mut model.cx;
                sparse(cx, &|cx, v| {
                    let d = cx.diff(rate, v);
                    cx.mul2(d, value)
                });
            }
        }
    }
    let cx = &mut model.cx;
    let v = cx.add(&potentials);
    sparse(cx, &|cx, rate| {
        let q = coords.iter().find(|c| c.1 == rate).map(|c| c.0);
        match q {
            Some(q) => {
                let d = cx.diff(v, q);
                cx.neg(d)
            }
            None => cx.zero(),
        }
    });
    Ok((forces, moments, generalized))
}

/// Rate, Jacobian in the own rates and bias acceleration of a local vector.
fn local_vector(
    cx: &mut Context,
    value: Vec3,
    velocities: &[SymId],
    zero_acc: &[(SymId, Id)],
) -> LocalVector {
    let rate = vector::rate(cx, value);
    rate_law(cx, rate, velocities, zero_acc).with_value(value)
}

/// The Jacobian in the own rates and the bias (q̈ = 0) of the rate of a
/// vector whose rate is `rate`.
fn rate_law(
    cx: &mut Context,
    rate: Vec3,
    velocities: &[SymId],
    zero_acc: &[(SymId, Id)],
) -> LocalVector {
    let value = rate;
    let jacobian = velocities
        .iter()
        .map(|&v| {
            let j = vector::partial(cx, rate, v);
            vector::simplified(cx, j)
        })
        .collect();
    let acc = vector::rate(cx, rate);
    let _ = value;
    let bias = acc.map(|e| {
        let e = cx.substitute(e, zero_acc);
        cx.simplify(e)
    });
    LocalVector {
        value,
        rate,
        jacobian,
        bias,
    }
}

impl LocalVector {
    fn with_value(self, value: Vec3) -> LocalVector {
        LocalVector { value, ..self }
    }
}

/// Numeric probes: is an expression of all the coordinates really a function of a
/// few of them?
struct Probe {
    /// The coordinates.
    coordinates: Vec<SymId>,
    /// Values of every symbol at each probe point.
    points: Vec<rustc_hash::FxHashMap<SymId, f64>>,
    /// How many expressions it has reduced.
    calls: usize,
}

impl Probe {
    fn new(model: &Model) -> Probe {
        let coordinates: Vec<SymId> = model.coordinates.iter().map(|c| c.symbol).collect();
        let symbols: Vec<(SymId, SymbolKind)> = model
            .cx
            .symbols()
            .map(|(s, sym)| (s, sym.kind.clone()))
            .collect();
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            // splitmix64: reproducible points
            seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = seed;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let points = (0..3)
            .map(|_| {
                symbols
                    .iter()
                    .filter(|(_, k)| !matches!(k, SymbolKind::Constant(_)))
                    .map(|(s, k)| {
                        let u = next();
                        // parameters positive (masses, lengths under roots), the rest of both signs
                        let v = match k {
                            SymbolKind::Parameter => 0.5 + u,
                            _ => 2.0 * u - 1.0,
                        };
                        (*s, v)
                    })
                    .collect()
            })
            .collect();
        Probe {
            coordinates,
            points,
            calls: 0,
        }
    }

    fn agree(&self, cx: &Context, full: Id, reduced: Id) -> bool {
        self.points.iter().all(|p| {
            let value = |s: SymId| p.get(&s).copied();
            let (a, b) = (cx.eval(full, &value), cx.eval(reduced, &value));
            a.is_finite() && b.is_finite() && (a - b).abs() <= 1e-9 * (1.0 + a.abs())
        })
    }

    /// `v` as a function of `own` alone: the other coordinates set to 0 (or, where
    /// 0 is singular, to 1/2), checked at the probe points; first tried with every
    /// coordinate set (a constant).
    fn local(&mut self, cx: &mut Context, v: &Vec3, own: &[SymId]) -> Option<Vec3> {
        self.reduce(cx, v, own)?.try_into().ok()
    }

    fn local_matrix(&mut self, cx: &mut Context, m: &Mat3, own: &[SymId]) -> Option<Mat3> {
        let flat: Vec<Id> = m.iter().flatten().copied().collect();
        let r = self.reduce(cx, &flat, own)?;
        Some([[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]])
    }

    fn local_scalar(&mut self, cx: &mut Context, e: Id, own: &[SymId]) -> Option<Id> {
        self.reduce(cx, &[e], own).map(|r| r[0])
    }

    fn reduce(&mut self, cx: &mut Context, v: &[Id], own: &[SymId]) -> Option<Vec<Id>> {
        self.calls += 1;
        for keep_own in [false, true] {
            for half in [false, true] {
                let at = if half {
                    cx.num(sym::Rational::new(1, 2))
                } else {
                    cx.zero()
                };
                let map: Vec<(SymId, Id)> = self
                    .coordinates
                    .iter()
                    .filter(|s| !(keep_own && own.contains(s)))
                    .map(|&s| (s, at))
                    .collect();
                let reduced: Vec<Id> = v
                    .iter()
                    .map(|&e| {
                        let r = cx.substitute(e, &map);
                        cx.simplify(r)
                    })
                    .collect();
                if v.iter().zip(&reduced).all(|(&a, &b)| self.agree(cx, a, b)) {
                    return Some(reduced);
                }
            }
        }
        None
    }
}

/// The orientation law of body `b`: absolute when its rotation depends on its own
/// coordinates alone, else relative to its parent's; planar rotations stay angles.
fn orientation(
    model: &mut Model,
    probe: &mut Probe,
    b: usize,
    parent: Option<usize>,
    rotations: &[Option<Mat3>],
    own: &[SymId],
) -> Option<(bool, Rotation)> {
    let cx = &mut model.cx;
    let Some(r) = &rotations[b] else {
        return Some((false, Rotation::identity(cx)));
    };
    let angle = |model: &mut Model, body: usize| {
        let a = model.bodies[body].placing_frame()?.planar_angle()?;
        Some(model.expand_definitions(a))
    };
    if model.is_planar() {
        if let Some(theta) = angle(model, b) {
            let cx = &mut model.cx;
            if let Some(a) = probe.local_scalar(cx, theta, own) {
                return Some((false, Rotation::about(cx, Axis::Z, a)));
            }
            let above = match parent {
                Some(p) if rotations[p].is_some() => angle(model, p)?,
                _ => return None,
            };
            let cx = &mut model.cx;
            let d = cx.sub(theta, above);
            let a = probe.local_scalar(cx, d, own)?;
            return Some((true, Rotation::about(cx, Axis::Z, a)));
        }
    }
    let cx = &mut model.cx;
    if let Some(m) = probe.local_matrix(cx, r, own) {
        return Some((false, Rotation::from_matrix(m)));
    }
    let identity = vector::identity(cx);
    let rot_p = parent.and_then(|p| rotations[p]).unwrap_or(identity);
    let rel = vector::product(cx, &vector::transpose(&rot_p), r);
    let m = probe.local_matrix(cx, &rel, own)?;
    Some((true, Rotation::from_matrix(m)))
}
