//! The mechanism as a picture: the places to draw (mass centres, named points,
//! joints, the ends of springs and dampers) and the shapes between them, with
//! the places evaluated at any time and configuration.

use mech::{Attachment, JointKind, Model};
use serde_json::{json, Value};
use std::collections::HashMap;
use sym::{Id, SymId};

/// What a place of the drawing is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkerKind {
    /// A body's mass centre (`particle`: a point mass, drawn as a disc).
    Body {
        /// Whether the body is a particle.
        particle: bool,
    },
    /// A named point.
    Point,
    /// A joint.
    Joint,
    /// An end of a spring or a damper.
    Anchor,
}

/// A place to draw, moving with the mechanism.
#[derive(Clone, Debug)]
pub struct Marker {
    /// The body's, point's or joint's name (an anchor: its element's kind).
    pub name: String,
    /// What it is.
    pub kind: MarkerKind,
    position: [Id; 3],
}

/// A shape between places (indices into [`Drawing::markers`]).
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A line of a body, between two of its places.
    Link(usize, usize),
    /// A spring, drawn as a coil.
    Spring(usize, usize),
    /// A damper, drawn as a dashpot.
    Damper(usize, usize),
    /// A pin (or ball) joint.
    Pin(usize),
    /// A slider, drawn as a block.
    Slider(usize),
    /// A place fixed to the ground, drawn hatched.
    Ground(usize),
    /// A wheel of the given radius about a body's centre.
    Wheel(usize, f64),
}

/// What to draw of a model, and how to place it.
#[derive(Clone, Debug)]
pub struct Drawing {
    /// Whether the model moves in the plane (else it is shown in a rotatable 3-D view).
    pub planar: bool,
    /// The places.
    pub markers: Vec<Marker>,
    /// The shapes.
    pub shapes: Vec<Shape>,
    values: HashMap<SymId, f64>,
    coordinates: Vec<SymId>,
}

impl Drawing {
    /// The drawing of `model`, with the parameter values overridden by
    /// `parameters` and the inputs defined by `inputs` where given.
    ///
    /// ```
    /// let mut f = model::read_model("p.lag",
    ///     "parameter l = 2\ncoordinate th\nbody rod mass 1 inertia 1 at (l*sin(th)/2, -l*cos(th)/2) angle th\n\
    ///      joint pivot pin ground rod at (0, 0)").unwrap();
    /// let d = report::Drawing::new(&mut f.model, &[], &[]);
    /// let at = d.positions(&f.model.cx, 0.0, &[0.0]);
    /// assert_eq!(at[0], [0.0, -1.0, 0.0]); // the rod's centre hangs at l/2
    /// ```
    pub fn new(
        model: &mut Model,
        parameters: &[(String, f64)],
        inputs: &[(String, Id)],
    ) -> Drawing {
        let overrides = model.parameter_overrides(parameters);
        let values = model.parameter_values(&overrides);
        let input_map = model.input_substitutions(inputs);
        let place = |model: &mut Model, v: [Id; 3]| -> [Id; 3] {
            v.map(|e| {
                let e = model.expand_definitions(e);
                model.cx.substitute(e, &input_map)
            })
        };
        let mut markers = Vec::new();
        let mut shapes = Vec::new();
        let push = |markers: &mut Vec<Marker>, name: &str, kind, position| {
            markers.push(Marker {
                name: name.to_string(),
                kind,
                position,
            });
            markers.len() - 1
        };
        // what each body's lines join: its centre and every place on it
        let mut on_body: Vec<Vec<usize>> = vec![Vec::new(); model.bodies.len()];
        let mut on_ground: Vec<usize> = Vec::new();
        for (b, places) in on_body.iter_mut().enumerate() {
            let kind = MarkerKind::Body {
                particle: model.bodies[b].is_particle(),
            };
            let at = place(model, model.bodies[b].position);
            let name = model.bodies[b].name.clone();
            places.push(push(&mut markers, &name, kind, at));
        }
        let attach = |on_body: &mut Vec<Vec<usize>>, on_ground: &mut Vec<usize>, a, m| match a {
            Attachment::Body(b) => on_body[b].push(m),
            Attachment::Ground => on_ground.push(m),
        };
        for p in model.points.clone() {
            let at = place(model, p.position);
            let m = push(&mut markers, &p.name, MarkerKind::Point, at);
            attach(&mut on_body, &mut on_ground, p.body, m);
        }
        for j in model.joints.clone() {
            let at = place(model, j.position);
            let m = push(&mut markers, &j.name, MarkerKind::Joint, at);
            attach(&mut on_body, &mut on_ground, Attachment::Body(j.child), m);
            attach(&mut on_body, &mut on_ground, j.parent, m);
            shapes.push(match j.kind {
                JointKind::Slider { .. } => Shape::Slider(m),
                _ => Shape::Pin(m),
            });
        }
        let ends: Vec<(&'static str, mech::Anchor, mech::Anchor)> = model
            .elements
            .iter()
            .filter_map(|e| e.endpoints().map(|(a, b)| (e.kind(), a, b)))
            .collect();
        for (kind, a, b) in ends {
            let pa = place(model, a.position);
            let pb = place(model, b.position);
            let ma = push(&mut markers, kind, MarkerKind::Anchor, pa);
            let mb = push(&mut markers, kind, MarkerKind::Anchor, pb);
            attach(&mut on_body, &mut on_ground, a.body, ma);
            attach(&mut on_body, &mut on_ground, b.body, mb);
            shapes.push(if kind == "damper" {
                Shape::Damper(ma, mb)
            } else {
                Shape::Spring(ma, mb)
            });
        }
        for places in &on_body {
            let centre = places[0];
            for &p in &places[1..] {
                shapes.push(Shape::Link(centre, p));
            }
        }
        for &g in &on_ground {
            shapes.push(Shape::Ground(g));
        }
        for r in model.rolling.clone() {
            let radius = model.expand_definitions(r.radius);
            let radius = model.cx.eval(radius, &|s| values.get(&s).copied());
            if radius.is_finite() {
                shapes.push(Shape::Wheel(on_body[r.body][0], radius.abs()));
            }
        }
        Drawing {
            planar: model.is_planar(),
            markers,
            shapes,
            values,
            coordinates: model.coordinates.iter().map(|c| c.symbol).collect(),
        }
    }

    /// Where every marker is at time `t` in configuration `q` (x, y, z each).
    pub fn positions(&self, cx: &sym::Context, t: f64, q: &[f64]) -> Vec<[f64; 3]> {
        let time = cx.time();
        let value = |s: SymId| {
            if s == time {
                return Some(t);
            }
            if let Some(i) = self.coordinates.iter().position(|&c| c == s) {
                return q.get(i).copied();
            }
            self.values.get(&s).copied()
        };
        self.markers
            .iter()
            .map(|m| m.position.map(|e| cx.eval(e, &value)))
            .collect()
    }

    /// The drawing's structure as JSON for the web report: `markers` (name,
    /// kind) and `shapes` (kind and marker indices).
    pub fn to_json(&self) -> Value {
        let markers: Vec<Value> = self
            .markers
            .iter()
            .map(|m| {
                let kind = match m.kind {
                    MarkerKind::Body { particle: true } => "particle",
                    MarkerKind::Body { particle: false } => "body",
                    MarkerKind::Point => "point",
                    MarkerKind::Joint => "joint",
                    MarkerKind::Anchor => "anchor",
                };
                json!({"name": m.name, "kind": kind})
            })
            .collect();
        let shapes: Vec<Value> = self
            .shapes
            .iter()
            .map(|s| match *s {
                Shape::Link(a, b) => json!({"kind": "link", "a": a, "b": b}),
                Shape::Spring(a, b) => json!({"kind": "spring", "a": a, "b": b}),
                Shape::Damper(a, b) => json!({"kind": "damper", "a": a, "b": b}),
                Shape::Pin(a) => json!({"kind": "pin", "a": a}),
                Shape::Slider(a) => json!({"kind": "slider", "a": a}),
                Shape::Ground(a) => json!({"kind": "ground", "a": a}),
                Shape::Wheel(a, r) => json!({"kind": "wheel", "a": a, "radius": r}),
            })
            .collect();
        json!({"planar": self.planar, "markers": markers, "shapes": shapes})
    }
}
