//! The mechanism as a picture: the places to draw (mass centres, named points,
//! joints, the ends of springs and dampers) and the shapes between them, with
//! the places evaluated at any time and configuration.

use mech::geometry::vector;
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
    /// A stretch of a contact's surface, under its point, between two places.
    Surface(usize, usize),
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
        surfaces(model, &values, &place, &mut |name, at| {
            push(&mut markers, name, MarkerKind::Anchor, at)
        })
        .into_iter()
        .for_each(|(a, b)| shapes.push(Shape::Surface(a, b)));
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
                Shape::Surface(a, b) => json!({"kind": "surface", "a": a, "b": b}),
            })
            .collect();
        json!({"planar": self.planar, "markers": markers, "shapes": shapes})
    }
}

/// The stretch of each point contact's surface to draw in a planar model: from
/// the foot of the contact point on it, F = C − g n, half a length either way
/// along its tangent, so that it stays under the point as the point moves; the
/// length is the size of the mechanism at its start. `add` places a marker and
/// returns its index.
fn surfaces(
    model: &mut Model,
    values: &HashMap<SymId, f64>,
    place: &dyn Fn(&mut Model, [Id; 3]) -> [Id; 3],
    add: &mut dyn FnMut(&str, [Id; 3]) -> usize,
) -> Vec<(usize, usize)> {
    if !model.is_planar() || model.contacts.iter().all(|c| c.point.is_none()) {
        return Vec::new();
    }
    // the initial configuration, where it is given
    let mut start = values.clone();
    for c in model.coordinates.clone() {
        let q = match c.initial {
            Some(e) => {
                let e = model.expand_definitions(e);
                model.cx.eval(e, &|s| values.get(&s).copied())
            }
            None => 0.0,
        };
        start.insert(c.symbol, if q.is_finite() { q } else { 0.0 });
    }
    let mut spread = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for b in model.bodies.clone() {
        let [x, y] = [b.position[0], b.position[1]].map(|e| {
            let e = model.expand_definitions(e);
            model.cx.eval(e, &|s| start.get(&s).copied())
        });
        if x.is_finite() && y.is_finite() {
            spread = [
                spread[0].min(x),
                spread[1].max(x),
                spread[2].min(y),
                spread[3].max(y),
            ];
        }
    }
    let size = (spread[1] - spread[0]).max(spread[3] - spread[2]);
    let half = if size.is_finite() && size > 0.0 {
        size
    } else {
        1.0
    };
    let mut out = Vec::new();
    for c in model.contacts.clone() {
        let Some(p) = c.point else { continue };
        let cx = &mut model.cx;
        let away = vector::scale(cx, c.gap, p.normal);
        let foot = vector::sub(cx, p.point, away);
        let h = match sym::Rational::from_f64(half) {
            Some(r) => cx.num(r),
            None => cx.one(),
        };
        let along = vector::scale(cx, h, p.tangent);
        let ends = [vector::sub(cx, foot, along), vector::add(cx, foot, along)];
        let [a, b] = ends.map(|e| {
            let at = place(model, e);
            add(&c.name, at)
        });
        out.push((a, b));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{Drawing, MarkerKind, Shape};

    /// A ball over the floor y = 0 and a pendulum's bob by a wall x = 0: each
    /// surface is drawn under its point, the ball's at the foot (x, 0) ± 1 along
    /// the floor (the mechanism's size is 0: one body), the wall's at (0, y_bob)
    /// ± its size along the wall's tangent (n = (1, 0), t = (0, −1)).
    #[test]
    fn a_contact_s_surface_is_drawn_under_its_point() {
        let ball = "coordinate x = 0.3\ncoordinate y = 1\nparticle ball mass 1 at (x, y)\n\
                    point c on ball at (x, y)\ncontact floor: c on ground line (1, 0) restitution 0.5\n";
        let mut f = model::read_model("b.lag", ball).unwrap();
        let d = Drawing::new(&mut f.model, &[], &[]);
        let at = d.positions(&f.model.cx, 0.0, &[0.3, 0.7]);
        let ends: Vec<[f64; 3]> = d
            .shapes
            .iter()
            .filter_map(|s| match *s {
                Shape::Surface(a, b) => Some([a, b]),
                _ => None,
            })
            .flatten()
            .map(|i| {
                assert_eq!(d.markers[i].kind, MarkerKind::Anchor);
                assert_eq!(d.markers[i].name, "floor");
                at[i]
            })
            .collect();
        assert_eq!(ends, [[-0.7, 0.0, 0.0], [1.3, 0.0, 0.0]]);
        let wall = "coordinate th = 0.5\nparticle bob mass 1 at (sin(th), -cos(th))\n\
                    contact wall: bob on ground plane (1, 0, 0) restitution 0.5\n";
        let mut f = model::read_model("w.lag", wall).unwrap();
        let d = Drawing::new(&mut f.model, &[], &[]);
        let at = d.positions(&f.model.cx, 0.0, &[0.2]);
        let s = d
            .shapes
            .iter()
            .find(|s| matches!(s, Shape::Surface(..)))
            .unwrap();
        let Shape::Surface(a, b) = *s else {
            unreachable!()
        };
        let y = -(0.2f64).cos();
        // one body: size 0, half a length of 1
        for (p, dy) in [(at[a], 1.0), (at[b], -1.0)] {
            assert!(
                p[0].abs() < 1e-15 && (p[1] - (y + dy)).abs() < 1e-15,
                "{p:?}"
            );
        }
    }
}
