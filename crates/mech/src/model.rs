//! The mechanical model: what a system is made of, as symbolic expressions.
//!
//! A [`Model`] owns the expression [`Context`] in which every position, mass and
//! force is written. It is built by the model-file reader or directly from Rust.

use sym::{Context, Id, SymId};

/// A 2-vector of expressions (x, y) in the ground frame (y up).
pub type Vec2 = [Id; 2];

/// Where a part of a model was declared: the index of its statement in the model
/// file, which the model crate maps back to file, line and column. Parts built
/// from Rust have none.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Origin(pub u32);

/// A parameter: a constant of the model, with an optional numeric value.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// Its symbol.
    pub symbol: SymId,
    /// Its value, when given (an exact expression of other parameters' values).
    pub value: Option<Id>,
    /// Its unit as written (`kg`, `N/m`), for reports.
    pub unit: Option<String>,
}

/// A derived quantity `let w = m*g`: kept as a symbol in the derivation, replaced by
/// its definition for numbers and comparisons.
#[derive(Clone, Debug)]
pub struct Definition {
    /// The defined symbol.
    pub symbol: SymId,
    /// What it stands for.
    pub value: Id,
}

/// A generalized coordinate with its velocity and acceleration symbols.
#[derive(Clone, Debug)]
pub struct Coordinate {
    /// q
    pub symbol: SymId,
    /// q̇
    pub velocity: SymId,
    /// q̈
    pub acceleration: SymId,
    /// Initial value q(0), if given.
    pub initial: Option<Id>,
    /// Initial rate q̇(0), if given.
    pub initial_rate: Option<Id>,
}

/// A named input f(t), with an optional default definition in terms of `t`.
#[derive(Clone, Debug)]
pub struct Input {
    /// Its symbol.
    pub symbol: SymId,
    /// Default definition (used by the simulator unless overridden).
    pub definition: Option<Id>,
}

/// A particle or a planar rigid body.
#[derive(Clone, Debug)]
pub struct Body {
    /// Name, unique among bodies.
    pub name: String,
    /// Mass.
    pub mass: Id,
    /// Centroidal moment of inertia (0 for a particle).
    pub inertia: Id,
    /// Mass-centre position.
    pub position: Vec2,
    /// Orientation angle from the ground frame, counter-clockwise (0 for a particle).
    pub angle: Id,
    /// A particle has no rotational inertia and no orientation.
    pub is_particle: bool,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// Where something is attached: a body or the ground.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Attachment {
    /// The fixed ground frame.
    Ground,
    /// A body, by index into [`Model::bodies`].
    Body(usize),
}

/// A named point fixed on a body (or on the ground).
#[derive(Clone, Debug)]
pub struct Point {
    /// Name, unique among points.
    pub name: String,
    /// The body it moves with.
    pub body: Attachment,
    /// Its position in the ground frame.
    pub position: Vec2,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// Kind of a joint.
#[derive(Clone, Debug)]
pub enum JointKind {
    /// A revolute pin.
    Pin,
    /// A prismatic slider along a direction.
    Slider {
        /// Direction of sliding (need not be unit length).
        axis: Vec2,
    },
}

/// A joint between a parent (towards the ground) and a child body. The reaction
/// at a joint is the force the parent exerts on the child.
#[derive(Clone, Debug)]
pub struct Joint {
    /// Name, unique among joints.
    pub name: String,
    /// Pin or slider.
    pub kind: JointKind,
    /// The side towards the ground.
    pub parent: Attachment,
    /// The side away from the ground: the reaction is computed on the subtree
    /// hanging from this body.
    pub child: usize,
    /// Location of the joint.
    pub position: Vec2,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// Uniform gravity acting on every body.
#[derive(Clone, Debug)]
pub struct Gravity {
    /// Field strength g.
    pub g: Id,
    /// Unit direction of the field (default (0, −1)).
    pub direction: Vec2,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// A linear spring.
#[derive(Clone, Debug)]
pub struct Spring {
    /// Stiffness k.
    pub stiffness: Id,
    /// Free length (0 when not given).
    pub free_length: Id,
    /// What it stretches.
    pub kind: SpringKind,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// What a spring or a linear damper acts on.
#[derive(Clone, Debug)]
pub enum SpringKind {
    /// A scalar expression of the coordinates (V = k (s − L₀)²/2); it has no place
    /// in space, so it adds nothing to joint reactions.
    On(Id),
    /// Two points (indices into [`Model::points`]): stretches their distance.
    Between(usize, usize),
}

/// An extra potential energy V(q).
#[derive(Clone, Debug)]
pub struct Potential {
    /// V.
    pub energy: Id,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// A viscous damper.
#[derive(Clone, Debug)]
pub struct Damper {
    /// Coefficient c.
    pub coefficient: Id,
    /// What it acts on.
    pub kind: DamperKind,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// What a damper resists.
#[derive(Clone, Debug)]
pub enum DamperKind {
    /// The rate of a scalar expression s: generalized force −c ṡ ∂s/∂q.
    On(Id),
    /// The rate of change of the distance between two points.
    Between(usize, usize),
    /// The relative rotation rate at a joint (index into [`Model::joints`]):
    /// moment −c ω_rel on the child, the reaction on the parent.
    Joint(usize),
}

/// A force applied at a point.
#[derive(Clone, Debug)]
pub struct Force {
    /// The body it acts on (for reactions), if known.
    pub body: Option<Attachment>,
    /// Point of application in the ground frame.
    pub position: Vec2,
    /// The force vector (may depend on q, q̇, t and inputs).
    pub vector: Vec2,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// A moment (torque) applied to a body.
#[derive(Clone, Debug)]
pub struct Moment {
    /// The body it turns.
    pub body: usize,
    /// The body that takes the equal and opposite moment, if any.
    pub reaction: Option<Attachment>,
    /// Counter-clockwise moment.
    pub value: Id,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// How the normal force of joint friction is taken from the joint reaction.
#[derive(Clone, Debug)]
pub enum NormalForce {
    /// N = R · u, the reaction's component along a direction (the lecture's model:
    /// along the rod, from its mass centre to the pivot).
    Along(Vec2),
    /// N = |R|, the journal-bearing model.
    Resultant,
}

/// Coulomb friction in a pin joint: a moment of magnitude μ e |N| opposing the
/// relative rotation, with N from the joint reaction.
#[derive(Clone, Debug)]
pub struct Friction {
    /// Index into [`Model::joints`].
    pub joint: usize,
    /// Friction coefficient μ.
    pub coefficient: Id,
    /// Pin radius e.
    pub radius: Id,
    /// How N is found.
    pub normal: NormalForce,
    /// Symbol standing for the sliding direction sgn(ω_rel) in the sliding-mode equations.
    pub direction: SymId,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// A planar mechanical system.
///
/// ```
/// use mech::{Model, Body};
/// let mut model = Model::new("pendulum");
/// let theta = model.coordinate("theta");
/// let text = "l*sin(theta)";
/// let x = model.cx.parse(text).unwrap();
/// let y = model.cx.parse("-l*cos(theta)").unwrap();
/// let m = model.cx.parse("m").unwrap();
/// model.add_particle("bob", m, [x, y]);
/// let g = model.cx.parse("g").unwrap();
/// model.set_gravity(g);
/// let d = mech::derive(&mut model).unwrap();
/// assert_eq!(model.cx.to_plain(d.mass_matrix[0][0]), "l^2*m");
/// # let _ = theta;
/// ```
#[derive(Debug)]
pub struct Model {
    /// The expressions' arena.
    pub cx: Context,
    /// Name of the system.
    pub name: String,
    /// Parameters, in declaration order.
    pub parameters: Vec<Parameter>,
    /// Derived quantities, in declaration order (later ones may use earlier ones).
    pub definitions: Vec<Definition>,
    /// Generalized coordinates, in declaration order.
    pub coordinates: Vec<Coordinate>,
    /// Inputs.
    pub inputs: Vec<Input>,
    /// Bodies.
    pub bodies: Vec<Body>,
    /// Named points.
    pub points: Vec<Point>,
    /// Joints.
    pub joints: Vec<Joint>,
    /// Gravity, if any.
    pub gravity: Option<Gravity>,
    /// Springs.
    pub springs: Vec<Spring>,
    /// Extra potential energies.
    pub potentials: Vec<Potential>,
    /// Dampers.
    pub dampers: Vec<Damper>,
    /// Applied forces.
    pub forces: Vec<Force>,
    /// Applied moments.
    pub moments: Vec<Moment>,
    /// Joint friction.
    pub frictions: Vec<Friction>,
}

impl Model {
    /// An empty model.
    pub fn new(name: &str) -> Model {
        Model {
            cx: Context::new(),
            name: name.to_string(),
            parameters: Vec::new(),
            definitions: Vec::new(),
            coordinates: Vec::new(),
            inputs: Vec::new(),
            bodies: Vec::new(),
            points: Vec::new(),
            joints: Vec::new(),
            gravity: None,
            springs: Vec::new(),
            potentials: Vec::new(),
            dampers: Vec::new(),
            forces: Vec::new(),
            moments: Vec::new(),
            frictions: Vec::new(),
        }
    }

    /// Declares a generalized coordinate (with its `_dot` and `_ddot` symbols).
    pub fn coordinate(&mut self, name: &str) -> Id {
        let q = self.cx.coordinate(name);
        let symbol = self.cx.as_symbol(q).expect("coordinate is a symbol");
        let velocity = self
            .cx
            .derivative_symbol_of(symbol)
            .expect("coordinates have rates");
        let acceleration = self
            .cx
            .derivative_symbol_of(velocity)
            .expect("and accelerations");
        self.coordinates.push(Coordinate {
            symbol,
            velocity,
            acceleration,
            initial: None,
            initial_rate: None,
        });
        q
    }

    /// Declares a parameter with an optional value.
    pub fn parameter(&mut self, name: &str, value: Option<Id>) -> Id {
        let p = self.cx.parameter(name);
        let symbol = self.cx.as_symbol(p).expect("parameter is a symbol");
        self.parameters.push(Parameter {
            symbol,
            value,
            unit: None,
        });
        p
    }

    /// Adds a particle; returns its index.
    pub fn add_particle(&mut self, name: &str, mass: Id, position: Vec2) -> usize {
        let zero = self.cx.zero();
        self.bodies.push(Body {
            name: name.to_string(),
            mass,
            inertia: zero,
            position,
            angle: zero,
            is_particle: true,
            origin: None,
        });
        self.bodies.len() - 1
    }

    /// Adds a rigid body; returns its index.
    pub fn add_rigid_body(
        &mut self,
        name: &str,
        mass: Id,
        inertia: Id,
        position: Vec2,
        angle: Id,
    ) -> usize {
        self.bodies.push(Body {
            name: name.to_string(),
            mass,
            inertia,
            position,
            angle,
            is_particle: false,
            origin: None,
        });
        self.bodies.len() - 1
    }

    /// Sets gravity g along (0, −1).
    pub fn set_gravity(&mut self, g: Id) {
        let zero = self.cx.zero();
        let down = self.cx.int(-1);
        self.gravity = Some(Gravity {
            g,
            direction: [zero, down],
            origin: None,
        });
    }

    /// Velocity symbols q̇, in coordinate order.
    pub fn velocities(&self) -> Vec<SymId> {
        self.coordinates.iter().map(|c| c.velocity).collect()
    }

    /// Acceleration symbols q̈, in coordinate order.
    pub fn accelerations(&self) -> Vec<SymId> {
        self.coordinates.iter().map(|c| c.acceleration).collect()
    }

    /// Replaces every derived quantity by its definition (repeatedly, so that
    /// definitions may use earlier ones).
    pub fn expand_definitions(&mut self, e: Id) -> Id {
        let mut e = e;
        for d in self.definitions.iter().rev() {
            e = self.cx.substitute(e, &[(d.symbol, d.value)]);
        }
        e
    }

    /// Numeric values of the parameters that have one, in their order (each
    /// value may use earlier parameters and the definitions); `overrides` replace
    /// the model's values. A value that cannot be evaluated (it uses a parameter
    /// without a value) is left out.
    ///
    /// ```
    /// let mut f = mech::Model::new("m");
    /// let one = f.cx.int(1);
    /// let a = f.parameter("a", Some(one));
    /// let two_a = f.cx.parse("2*a").unwrap();
    /// let b = f.parameter("b", Some(two_a));
    /// let values = f.parameter_values(&[]);
    /// let b = f.cx.as_symbol(b).unwrap();
    /// assert_eq!(values[&b], 2.0);
    /// # let _ = a;
    /// ```
    pub fn parameter_values(
        &mut self,
        overrides: &[(SymId, f64)],
    ) -> std::collections::HashMap<SymId, f64> {
        let mut values = std::collections::HashMap::new();
        for p in self.parameters.clone() {
            if let Some(&(_, v)) = overrides.iter().find(|(s, _)| *s == p.symbol) {
                values.insert(p.symbol, v);
            } else if let Some(v) = p.value {
                let v = self.expand_definitions(v);
                let x = self.cx.eval(v, &|s| values.get(&s).copied());
                if x.is_finite() {
                    values.insert(p.symbol, x);
                }
            }
        }
        values
    }

    /// Angle of an attachment (0 for the ground).
    pub fn angle_of(&mut self, a: Attachment) -> Id {
        match a {
            Attachment::Ground => self.cx.zero(),
            Attachment::Body(b) => self.bodies[b].angle,
        }
    }

    /// The bodies of the subtree hanging from `body` through joints (itself included).
    pub fn subtree(&self, body: usize) -> Vec<usize> {
        let mut out = vec![body];
        let mut i = 0;
        while i < out.len() {
            let b = out[i];
            for j in &self.joints {
                if j.parent == Attachment::Body(b) && !out.contains(&j.child) {
                    out.push(j.child);
                }
            }
            i += 1;
        }
        out.sort();
        out
    }
}
