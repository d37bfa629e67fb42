//! The mechanical model: the lists of what a system is made of (the parts are in
//! [`parts`](crate::parts)), as symbolic expressions, and the builders and
//! look-ups over them.
//!
//! A [`Model`] owns the expression [`Context`] in which every position, mass and
//! load is written. It is built by the model-file reader or directly from Rust.
//! Vectors have three components in the ground frame (x right, y up, z out of the
//! plane); a planar model is one whose bodies move in z = 0 and turn about z.

use crate::element::Element;
use crate::geometry::{vector, Rotation};
use crate::parts::{Attachment, Constraint, Contact, Rolling};
use crate::parts::{
    Body, Coordinate, Definition, Friction, Inertia, Input, Joint, Parameter, Point,
};
use crate::rules::ValueRule;
use sym::{Context, Id, SymId};

/// A mechanical system.
///
/// ```
/// use mech::Model;
/// let mut model = Model::new("pendulum");
/// let theta = model.coordinate("theta");
/// let x = model.cx.parse("l*sin(theta)").unwrap();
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
    /// Parameters, in dependency order (each after the ones its value uses).
    pub parameters: Vec<Parameter>,
    /// Derived quantities, in dependency order (later ones may use earlier ones).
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
    /// Gravity, springs, dampers, forces, moments, potentials: everything that
    /// stores energy or does work, each through the one [`Element`] interface.
    pub elements: Vec<Box<dyn Element>>,
    /// Joint friction (its effort depends on the reactions, so it is derived with
    /// them rather than as an element).
    pub frictions: Vec<Friction>,
    /// Constraints between the coordinates, with multipliers.
    pub constraints: Vec<Constraint>,
    /// Wheels rolling without slipping (each generates constraints).
    pub rolling: Vec<Rolling>,
    /// Unilateral contacts: gaps that must stay ≥ 0 (impacts, resting contact).
    pub contacts: Vec<Contact>,
    /// What the parameter values must satisfy (masses positive, stiffnesses not
    /// negative, …), checked wherever values are given.
    pub value_rules: Vec<ValueRule>,
    /// A fingerprint of the bodies' poses and the coordinates for which every
    /// coordinate was found to move a body (0: none yet), so that the reader's
    /// check and the derivation's are one walk over the poses.
    pub(crate) poses_checked: std::sync::atomic::AtomicU64,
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
            elements: Vec::new(),
            frictions: Vec::new(),
            constraints: Vec::new(),
            rolling: Vec::new(),
            contacts: Vec::new(),
            value_rules: Vec::new(),
            poses_checked: Default::default(),
        }
    }

    /// Declares a generalized coordinate (with its `_dot` and `_ddot` symbols).
    pub fn coordinate(&mut self, name: &str) -> Id {
        let q = self.cx.coordinate(name);
        let symbol = self
            .cx
            .as_symbol(q)
            .unwrap_or_else(|| unreachable!("a coordinate is a symbol"));
        let velocity = self
            .cx
            .derivative_symbol_of(symbol)
            .unwrap_or_else(|| unreachable!("coordinates have rates"));
        let acceleration = self
            .cx
            .derivative_symbol_of(velocity)
            .unwrap_or_else(|| unreachable!("and accelerations"));
        self.coordinates.push(Coordinate {
            symbol,
            velocity,
            acceleration,
            initial: None,
            initial_rate: None,
            guess: None,
            dimension: None,
            unit: None,
            to_si: sym::Scale::ONE,
        });
        q
    }

    /// Declares a parameter with an optional value.
    pub fn parameter(&mut self, name: &str, value: Option<Id>) -> Id {
        let p = self.cx.parameter(name);
        let symbol = self
            .cx
            .as_symbol(p)
            .unwrap_or_else(|| unreachable!("a parameter is a symbol"));
        self.parameters.push(Parameter {
            symbol,
            value,
            unit: None,
            dimension: None,
            to_si: sym::Scale::ONE,
        });
        p
    }

    /// Adds a particle in the plane at (x, y); returns its index.
    pub fn add_particle(&mut self, name: &str, mass: Id, position: [Id; 2]) -> usize {
        let p = vector::planar(&mut self.cx, position[0], position[1]);
        let none = vector::zero(&mut self.cx);
        let inertia = Inertia::principal(&mut self.cx, none);
        self.bodies.push(Body {
            name: name.to_string(),
            mass,
            inertia,
            position: p,
            rotation: None,
            frame: None,
            origin: None,
        });
        self.bodies.len() - 1
    }

    /// Adds a planar rigid body at (x, y) turned by `angle` about z; returns its index.
    pub fn add_rigid_body(
        &mut self,
        name: &str,
        mass: Id,
        inertia: Id,
        position: [Id; 2],
        angle: Id,
    ) -> usize {
        let p = vector::planar(&mut self.cx, position[0], position[1]);
        let inertia = Inertia::planar(&mut self.cx, inertia);
        let rotation = Rotation::about(&mut self.cx, crate::geometry::Axis::Z, angle);
        self.bodies.push(Body {
            name: name.to_string(),
            mass,
            inertia,
            position: p,
            rotation: Some(rotation),
            frame: None,
            origin: None,
        });
        self.bodies.len() - 1
    }

    /// Sets gravity g along (0, −1, 0).
    pub fn set_gravity(&mut self, g: Id) {
        let zero = self.cx.zero();
        let down = self.cx.int(-1);
        self.elements.push(Box::new(crate::elements::Gravity {
            g,
            direction: [zero, down, zero],
            origin: None,
        }));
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

    /// The parameters named in `values` (by name, as a user writes them) with
    /// their symbols, for [`Model::parameter_values`]; unknown names are skipped.
    ///
    /// ```
    /// let mut m = mech::Model::new("m");
    /// m.parameter("k", None);
    /// let k = m.cx.lookup("k").unwrap();
    /// assert_eq!(m.parameter_overrides(&[("k".into(), 60.0), ("c".into(), 1.0)]), vec![(k, 60.0)]);
    /// ```
    ///
    /// The values are in the parameters' declared units and come back in SI
    /// (`--set m=500` for `parameter m = 1 unit kg`… `unit g` gives 0.5).
    pub fn parameter_overrides(&self, values: &[(String, f64)]) -> Vec<(SymId, f64)> {
        self.parameters
            .iter()
            .filter_map(|p| {
                let name = &self.cx.symbol(p.symbol).name;
                let v = values.iter().find(|(n, _)| n == name)?.1;
                Some((p.symbol, self.in_si(p.symbol, v)))
            })
            .collect()
    }

    /// The factor from the declared unit of a parameter, coordinate, rate
    /// (its coordinate's unit per second) or input to SI; one where none is declared.
    ///
    /// ```
    /// let mut f = mech::Model::new("m");
    /// let k = f.parameter("k", None);
    /// let k = f.cx.as_symbol(k).unwrap();
    /// f.parameters[0].to_si = sym::Unit::parse("kN/m").unwrap().scale;
    /// assert_eq!(f.in_si(k, 2.0), 2000.0);
    /// ```
    pub fn to_si(&self, s: SymId) -> &sym::Scale {
        if let Some(p) = self.parameters.iter().find(|p| p.symbol == s) {
            return &p.to_si;
        }
        if let Some(c) = self
            .coordinates
            .iter()
            .find(|c| c.symbol == s || c.velocity == s)
        {
            return &c.to_si;
        }
        match self.inputs.iter().find(|i| i.symbol == s) {
            Some(i) => &i.to_si,
            None => &sym::Scale::ONE,
        }
    }

    /// A number given at run time for `s` (in its declared unit) in SI.
    pub fn in_si(&self, s: SymId, v: f64) -> f64 {
        let scale = self.to_si(s);
        if scale.is_one() {
            v
        } else {
            v * scale.to_f64()
        }
    }

    /// What every defined input stands for (its definition, or the one given by
    /// name in `overrides`), with the rate of each input as the rate of its
    /// definition: the substitution that makes an expression a function of t and q.
    pub fn input_substitutions(&mut self, overrides: &[(String, Id)]) -> Vec<(SymId, Id)> {
        let mut map: Vec<(SymId, Id)> = Vec::new();
        for i in self.inputs.clone() {
            let name = self.cx.symbol(i.symbol).name.clone();
            let def = overrides
                .iter()
                .find(|(n, _)| *n == name)
                .map(|&(_, e)| e)
                .or(i.definition);
            if let Some(def) = def {
                map.push((i.symbol, def));
                if let Some(ds) = self.cx.derivative_symbol_of(i.symbol) {
                    let dd = self.cx.time_derivative(def);
                    map.push((ds, dd));
                }
            }
        }
        map
    }

    /// The values of the parameters, coordinates and rates at the initial state
    /// as written (a coordinate without an initial value at its guess, else 0).
    pub fn initial_values(&mut self) -> std::collections::HashMap<SymId, f64> {
        let mut values = self.parameter_values(&[]);
        for c in self.coordinates.clone() {
            for (s, e) in [
                (c.symbol, c.initial.or(c.guess)),
                (c.velocity, c.initial_rate),
            ] {
                let v = match e {
                    Some(e) => {
                        let e = self.expand_definitions(e);
                        self.cx.eval(e, &|s| values.get(&s).copied())
                    }
                    None => 0.0,
                };
                values.insert(s, v);
            }
        }
        values.insert(self.cx.time(), 0.0);
        values
    }

    /// Whether any parameter, coordinate or input declares a unit (else no
    /// dimension is known, time's included).
    pub fn declares_units(&self) -> bool {
        self.parameters.iter().any(|p| p.dimension.is_some())
            || self.coordinates.iter().any(|c| c.dimension.is_some())
            || self.inputs.iter().any(|i| i.dimension.is_some())
    }

    /// The dimension of a symbol of the model, from the units declared: a
    /// parameter's, a coordinate's (its rate's and acceleration's per second and
    /// per second squared), an input's, time's, a constant `let`'s from its
    /// definition; `None` when unknown.
    pub fn symbol_dimension(&self, s: SymId) -> Option<sym::Dimension> {
        use sym::{Dimension, Exponent};
        if s == self.cx.time() {
            // in a model that declares no unit at all, time is as unknown as
            // the rest: `exp(-t)` there is written in units of its own
            return self.declares_units().then(Dimension::time);
        }
        match self.cx.symbol(s).kind {
            sym::SymbolKind::Derivative { of, order } => {
                let d = self.symbol_dimension(of)?;
                return Some(d.over(Dimension::time().pow(Exponent::new(i32::from(order), 1))));
            }
            sym::SymbolKind::Constant(_) => return Some(Dimension::NONE),
            _ => {}
        }
        if let Some(p) = self.parameters.iter().find(|p| p.symbol == s) {
            return p.dimension;
        }
        if let Some(c) = self.coordinates.iter().find(|c| c.symbol == s) {
            return c.dimension;
        }
        if let Some(i) = self.inputs.iter().find(|i| i.symbol == s) {
            return i.dimension;
        }
        // a friction joint's sliding direction is a sign
        if self.frictions.iter().any(|f| f.direction == s) {
            return Some(Dimension::NONE);
        }
        if let Some(d) = self.definitions.iter().find(|d| d.symbol == s) {
            return self
                .cx
                .dimension_of(d.value, &|x| self.symbol_dimension(x))
                .ok()
                .flatten();
        }
        None
    }

    /// Does every body move in the plane z = 0 and turn about z only?
    pub fn is_planar(&self) -> bool {
        self.bodies.iter().all(|b| {
            self.cx
                .as_number(b.position[2])
                .is_some_and(|q| q.is_zero())
                && b.rotation
                    .as_ref()
                    .is_none_or(|r| r.planar_angle().is_some())
        }) && self.points.iter().all(|p| {
            self.cx
                .as_number(p.position[2])
                .is_some_and(|q| q.is_zero())
        })
    }

    /// The bodies of the subtree hanging from `body` through joints (itself included).
    pub fn subtree(&self, body: usize) -> Vec<usize> {
        let mut out = vec![body];
        let mut i = 0;
        while i < out.len() {
            let b = out[i];
            for j in &self.joints {
                if j.closure.is_none() && j.parent == Attachment::Body(b) && !out.contains(&j.child)
                {
                    out.push(j.child);
                }
            }
            i += 1;
        }
        out.sort();
        out
    }
}

impl Model {
    /// The first rule of [`Model::value_rules`] that the parameter values
    /// `values` (SI, as [`Model::parameter_values`] gives them) break. A
    /// quantity that also depends on something without a value (a coordinate,
    /// time, a parameter left unset) is not judged here.
    ///
    /// ```
    /// use mech::{Bound, ValueRule};
    /// let mut f = mech::Model::new("m");
    /// let m = f.parameter("m", None);
    /// f.value_rules.push(ValueRule { quantity: m, bound: Bound::Positive, what: "the mass of `p`".into(), origin: None });
    /// let m = f.cx.as_symbol(m).unwrap();
    /// let fine = f.parameter_values(&[(m, 2.0)]);
    /// assert!(f.broken_rule(&fine).is_none());
    /// let bad = f.parameter_values(&[(m, -1.0)]);
    /// let broken = f.broken_rule(&bad).unwrap();
    /// assert_eq!(broken.to_string(), "the mass of `p` would be -1 with the values given: it must be positive");
    /// // a quantity with no value is not judged
    /// assert!(f.broken_rule(&Default::default()).is_none());
    /// ```
    pub fn broken_rule(
        &mut self,
        values: &std::collections::HashMap<SymId, f64>,
    ) -> Option<crate::rules::BrokenRule> {
        for (index, rule) in self.value_rules.clone().into_iter().enumerate() {
            let q = self.expand_definitions(rule.quantity);
            let judged = self.cx.free_symbols(q).into_iter().all(|s| {
                values.contains_key(&s)
                    || matches!(self.cx.symbol(s).kind, sym::SymbolKind::Constant(_))
            });
            if !judged {
                continue;
            }
            let value = self.cx.eval(q, &|s| values.get(&s).copied());
            if !rule.bound.holds(value) {
                return Some(crate::rules::BrokenRule {
                    index,
                    what: rule.what,
                    bound: rule.bound,
                    value,
                });
            }
        }
        None
    }
}
