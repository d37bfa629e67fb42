//! Checking a derivation written by hand, step by step: each step the user gives
//! (a position, T, ∂L/∂q̇, a generalized force, an equation, M and f, …) is
//! compared with ours, in derivation order. A step that differs is classified
//! (a wrong sign, a wrong numeric factor, sin for cos, a missing or extra term, a
//! factor too many or too few), and the user's own earlier steps are carried
//! forward, so that a later step that is wrong only because an earlier one was
//! is reported as following from it. Equations that are legitimate
//! rearrangements of ours — multiplied through, terms moved across, another
//! row, a combination of rows — are equal, and the rearrangement is named.

use crate::derivation::Derivation;
use crate::kinematics::body_kinematics;
use crate::lagrange::element_contributions;
use crate::mass_matrix::mass_matrix_form;
use crate::model::Model;
use crate::parts::NormalForce;
use std::collections::HashMap;
use std::ops::Range;
use sym::{Func, Id, Node, SymId};

/// An expression the user wrote, with where it is and its top-level terms.
#[derive(Clone, Debug)]
pub struct Written {
    /// The expression (its `let`s expanded).
    pub id: Id,
    /// Its byte span in the file.
    pub span: Range<usize>,
    /// Each top-level term as written: its span, its value and its text, so that
    /// a finding can point at the user's own text.
    pub terms: Vec<(Range<usize>, Id, String)>,
}

/// What a step is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StepKind {
    /// A body's mass-centre position.
    Position(usize),
    /// Its velocity.
    Velocity(usize),
    /// Its acceleration.
    Acceleration(usize),
    /// One body's kinetic energy.
    BodyKineticEnergy(usize),
    /// T.
    KineticEnergy,
    /// One element's potential energy (index into the model's elements).
    ElementPotential(usize),
    /// V.
    PotentialEnergy,
    /// L.
    Lagrangian,
    /// ∂L/∂q̇ᵢ.
    Momentum(usize),
    /// d/dt ∂L/∂q̇ᵢ.
    MomentumRate(usize),
    /// ∂L/∂qᵢ.
    CoordinateDerivative(usize),
    /// The normal force of a friction joint (index into the model's frictions).
    Normal(usize),
    /// A joint's reaction.
    Reaction(usize),
    /// Qᵢ.
    GeneralizedForce(usize),
    /// The equation of coordinate i.
    Equation(usize),
    /// M with its rows and columns in the given coordinate order.
    MassMatrix(Vec<usize>),
    /// f in the given order.
    Forcing(Vec<usize>),
}

/// What the user wrote for a step.
#[derive(Clone, Debug)]
pub enum WrittenValue {
    /// One expression.
    Scalar(Written),
    /// Components.
    Vector(Vec<Written>),
    /// Rows.
    Matrix(Vec<Vec<Written>>),
    /// `lhs = rhs`.
    Equation {
        /// Left side.
        lhs: Written,
        /// Right side.
        rhs: Written,
    },
}

/// One step of a hand derivation.
#[derive(Clone, Debug)]
pub struct Step {
    /// What it is.
    pub kind: StepKind,
    /// What the user wrote.
    pub value: WrittenValue,
    /// Its line in the file.
    pub line: usize,
    /// Its statement's span.
    pub span: Range<usize>,
}

/// How a step came out.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Status {
    /// It equals ours; `rearranged` names how it was rearranged, if it was.
    Equal {
        /// "multiplied through by 2", "terms moved across", …
        rearranged: Option<String>,
    },
    /// It differs from ours exactly as the user's earlier step on `line` makes it.
    FollowsFrom {
        /// The earlier step's line.
        line: usize,
    },
    /// It differs on its own; `first` when no earlier step had left ours.
    Differs {
        /// The first step at which the user's derivation leaves ours.
        first: bool,
    },
}

/// The kinds of slip a finding names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FindingKind {
    /// A term with the wrong sign.
    Sign,
    /// A term with the wrong numeric factor.
    NumericFactor,
    /// sin for cos, or cos for sin.
    TrigSwap,
    /// A term with a factor too many or too few (or one symbol for another).
    Factor,
    /// A term of ours that is not there.
    Missing,
    /// A term that should not be there.
    Extra,
    /// A term whose dimension is not that of the others (a moment added to a
    /// force).
    Dimension,
    /// A difference the classes above do not describe.
    Other,
}

/// One classified difference.
#[derive(Clone, Debug)]
pub struct Finding {
    /// Which part: a component (`y`), a row (`X`), an entry (`X, theta`).
    pub part: Option<String>,
    /// The class.
    pub kind: FindingKind,
    /// The user's term (with its span when it is one term as written).
    pub given: Option<(Id, Option<Range<usize>>)>,
    /// Ours.
    pub expected: Option<Id>,
    /// In words (expressions as Unicode).
    pub note: String,
    /// The same words with the user's term as `{given}` and the expressions and
    /// dimensions as `{0}`, `{1}`, …, for reports that typeset them.
    pub template: String,
    /// What `{0}`, `{1}`, … stand for.
    pub args: Vec<NoteArg>,
    /// The user's term as written (or as we print it, when it is not one term).
    pub given_text: String,
}

/// A value in a finding's words.
#[derive(Clone, Debug)]
pub enum NoteArg {
    /// An expression.
    Expr(Id),
    /// A dimension.
    Dimension(sym::Dimension),
    /// A name or a number, as text.
    Text(String),
}

/// A finding's words with the user's term and the arguments filled in by
/// `given` and `arg`.
pub fn render_note(
    template: &str,
    given: &str,
    args: &[NoteArg],
    arg: &dyn Fn(&NoteArg) -> String,
) -> String {
    let mut out = template.replace("{given}", given);
    for (k, a) in args.iter().enumerate() {
        out = out.replace(&format!("{{{k}}}"), &arg(a));
    }
    out
}

fn unicode_arg(cx: &sym::Context, a: &NoteArg) -> String {
    match a {
        NoteArg::Expr(e) => cx.to_unicode(*e),
        NoteArg::Dimension(d) => d.to_string(),
        NoteArg::Text(t) => t.clone(),
    }
}

impl Finding {
    fn new(
        cx: &sym::Context,
        part: Option<String>,
        kind: FindingKind,
        given: Option<(Id, Option<Range<usize>>)>,
        expected: Option<Id>,
        (template, args, given_text): (String, Vec<NoteArg>, String),
    ) -> Finding {
        let note = render_note(&template, &format!("`{given_text}`"), &args, &|a| {
            unicode_arg(cx, a)
        });
        Finding {
            part,
            kind,
            given,
            expected,
            note,
            template,
            args,
            given_text,
        }
    }
}

/// The verdict on one step.
#[derive(Clone, Debug)]
pub struct StepResult {
    /// Index into the steps.
    pub step: usize,
    /// How it came out.
    pub status: Status,
    /// The correct value (ours), per part in the step's layout.
    pub correct: Vec<Id>,
    /// The user's, in the same layout.
    pub given: Vec<Id>,
    /// Given − correct per part (0 where equal).
    pub difference: Vec<Id>,
    /// The slips found, when it differs.
    pub findings: Vec<Finding>,
}

/// Derivation order of the steps (stable within a rank).
fn rank(k: &StepKind) -> u8 {
    match k {
        StepKind::Position(_) => 0,
        StepKind::Velocity(_) => 1,
        StepKind::Acceleration(_) => 2,
        StepKind::BodyKineticEnergy(_) => 3,
        StepKind::KineticEnergy => 4,
        StepKind::ElementPotential(_) => 5,
        StepKind::PotentialEnergy => 6,
        StepKind::Lagrangian => 7,
        StepKind::Momentum(_) => 8,
        StepKind::MomentumRate(_) => 9,
        StepKind::CoordinateDerivative(_) => 10,
        StepKind::Normal(_) | StepKind::Reaction(_) => 11,
        StepKind::GeneralizedForce(_) => 12,
        StepKind::Equation(_) => 13,
        StepKind::MassMatrix(_) | StepKind::Forcing(_) => 14,
    }
}

/// A value in the derivation, carried forward from the user's steps when they
/// differ from ours: the value and the line of the step it comes from.
#[derive(Clone, Debug)]
struct Carried {
    parts: Vec<Id>,
    from: Option<usize>,
}

/// Compares the steps with the derivation `d` of `model`.
pub fn verify(model: &mut Model, d: &Derivation, steps: &[Step]) -> Vec<StepResult> {
    let mut order: Vec<usize> = (0..steps.len()).collect();
    order.sort_by_key(|&i| (rank(&steps[i].kind), steps[i].line));
    let directions = d
        .frictions
        .iter()
        .map(|f| (f.direction, model.cx.fun(Func::Sign, f.relative_rate)))
        .collect();
    let mut v = Verifier {
        model,
        d,
        user: HashMap::new(),
        element_potentials: None,
        departed: false,
        directions,
    };
    let mut results: Vec<StepResult> = order.iter().map(|&i| v.step(i, &steps[i])).collect();
    results.sort_by_key(|r| r.step);
    results
}

/// The key of a value that later steps are computed from.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Key {
    Position(usize),
    Velocity(usize),
    Acceleration(usize),
    BodyT(usize),
    T,
    ElementV(usize),
    V,
    L,
    Momentum(usize),
    MomentumRate(usize),
    Lq(usize),
    Normal(usize),
    Reaction(usize),
    Q(usize),
    Equation(usize),
}

struct Verifier<'a> {
    model: &'a mut Model,
    d: &'a Derivation,
    /// The user's values where they differ from ours (given or carried); `None`
    /// where a given step equals ours, so that what follows is computed from
    /// ours again.
    user: HashMap<Key, Option<Carried>>,
    element_potentials: Option<Vec<Option<Id>>>,
    departed: bool,
    /// Each friction joint's sliding-direction symbol s as sgn of its relative
    /// rate (the lecture's reading, N > 0), so that `sign(theta_dot)` written by
    /// hand compares with our s.
    directions: Vec<(SymId, Id)>,
}

impl Verifier<'_> {
    fn planar_len(&self) -> usize {
        if self.model.is_planar() {
            2
        } else {
            3
        }
    }

    fn element_potential(&mut self, e: usize) -> Option<Id> {
        if self.element_potentials.is_none() {
            let kin = body_kinematics(self.model);
            let c = element_contributions(self.model, &kin).ok();
            self.element_potentials = Some(c.map(|c| c.potentials).unwrap_or_default());
        }
        self.element_potentials
            .as_ref()
            .and_then(|p| p.get(e).copied().flatten())
    }

    /// Ours, for a key.
    fn ours(&mut self, k: &Key) -> Vec<Id> {
        let d = self.d;
        let n = self.planar_len();
        let zero = self.model.cx.zero();
        match *k {
            Key::Position(b) => d.kinematics[b].position[..n].to_vec(),
            Key::Velocity(b) => d.kinematics[b].velocity[..n].to_vec(),
            Key::Acceleration(b) => d.kinematics[b].acceleration[..n].to_vec(),
            Key::BodyT(b) => vec![d.body_kinetic_energies[b]],
            Key::T => vec![d.kinetic_energy],
            Key::ElementV(e) => vec![self.element_potential(e).unwrap_or(zero)],
            Key::V => vec![d.potential_energy],
            Key::L => vec![d.lagrangian],
            Key::Momentum(i) => vec![d.terms[i].momentum],
            Key::MomentumRate(i) => vec![d.terms[i].momentum_rate],
            Key::Lq(i) => vec![d.terms[i].coordinate_derivative],
            Key::Normal(k) => vec![d
                .frictions
                .iter()
                .find(|f| f.friction == k)
                .map_or(zero, |f| f.normal)],
            Key::Reaction(j) => d
                .reactions
                .iter()
                .find(|r| r.joint == j)
                .map_or(vec![zero; n], |r| r.force[..n].to_vec()),
            Key::Q(i) => vec![d.generalized_forces[i]],
            Key::Equation(i) => vec![d.equations[i]],
        }
    }

    /// The value of `k` computed from the user's earlier steps, when any of those
    /// it depends on differ from ours.
    fn carried(&mut self, k: &Key) -> Option<Carried> {
        if let Some(c) = self.user.get(k) {
            return c.clone();
        }
        let c = self.carry(k);
        self.user.insert(k.clone(), c.clone());
        c
    }

    /// The value a later step should have given the user's values: ours when
    /// nothing it depends on differs.
    fn expected(&mut self, k: &Key) -> (Vec<Id>, Option<usize>) {
        match self.carried(k) {
            Some(c) => (c.parts, c.from),
            None => (self.ours(k), None),
        }
    }

    /// A body's velocity (acceleration) carried from the user's position
    /// (velocity): its time derivative.
    fn carry_rate(&mut self, k: &Key, b: usize) -> Option<Carried> {
        let before = match k {
            Key::Velocity(_) => Key::Position(b),
            _ => Key::Velocity(b),
        };
        let c = self.carried(&before)?;
        let parts = c
            .parts
            .iter()
            .map(|&x| {
                let r = self.model.cx.time_derivative(x);
                self.model.cx.simplify(r)
            })
            .collect();
        Some(Carried {
            parts,
            from: c.from,
        })
    }

    fn carry(&mut self, k: &Key) -> Option<Carried> {
        let coords = self.model.coordinates.clone();
        match *k {
            Key::Velocity(b) | Key::Acceleration(b) => self.carry_rate(k, b),
            Key::BodyT(b) => {
                // ½ m |v|² changes with the user's velocity; the rest is ours
                let c = self.carried(&Key::Velocity(b))?;
                let ours_v = self.ours(&Key::Velocity(b));
                let cx = &mut self.model.cx;
                let m = self.model.bodies[b].mass;
                let half = cx.frac(1, 2);
                let square = |cx: &mut sym::Context, v: &[Id]| {
                    let t: Vec<Id> = v.iter().map(|&x| cx.mul2(x, x)).collect();
                    cx.add(&t)
                };
                let new = square(cx, &c.parts);
                let old = square(cx, &ours_v);
                let dv = cx.sub(new, old);
                let dt = cx.mul(&[half, m, dv]);
                let t = cx.add2(self.d.body_kinetic_energies[b], dt);
                Some(Carried {
                    parts: vec![cx.simplify(t)],
                    from: c.from,
                })
            }
            Key::T => self.sum_of((0..self.model.bodies.len()).map(Key::BodyT).collect()),
            Key::V => {
                let keys: Vec<Key> = (0..self.model.elements.len())
                    .filter(|&e| self.element_potential(e).is_some())
                    .map(Key::ElementV)
                    .collect();
                self.sum_of(keys)
            }
            Key::L => {
                let t = self.carried(&Key::T);
                let v = self.carried(&Key::V);
                if t.is_none() && v.is_none() {
                    return None;
                }
                let from = earliest(
                    t.as_ref().and_then(|c| c.from),
                    v.as_ref().and_then(|c| c.from),
                );
                let t = t.map_or(self.d.kinetic_energy, |c| c.parts[0]);
                let v = v.map_or(self.d.potential_energy, |c| c.parts[0]);
                let l = self.model.cx.sub(t, v);
                Some(Carried {
                    parts: vec![self.model.cx.simplify(l)],
                    from,
                })
            }
            Key::Momentum(i) | Key::Lq(i) => {
                let l = self.carried(&Key::L)?;
                let by = if matches!(k, Key::Momentum(_)) {
                    coords[i].velocity
                } else {
                    coords[i].symbol
                };
                let dl = self.model.cx.diff(l.parts[0], by);
                Some(Carried {
                    parts: vec![self.model.cx.simplify(dl)],
                    from: l.from,
                })
            }
            Key::MomentumRate(i) => {
                let p = self.carried(&Key::Momentum(i))?;
                let r = self.model.cx.time_derivative(p.parts[0]);
                Some(Carried {
                    parts: vec![self.model.cx.simplify(r)],
                    from: p.from,
                })
            }
            Key::Q(i) => {
                // friction's share changes with the user's normal forces
                let mut q = self.d.generalized_forces[i];
                let mut from = None;
                for f in self.d.frictions.clone() {
                    let Some(c) = self.carried(&Key::Normal(f.friction)) else {
                        continue;
                    };
                    from = earliest(from, c.from);
                    let user_n = c.parts[0];
                    let fr = self.model.frictions[f.friction].clone();
                    let cx = &mut self.model.cx;
                    q = match (f.normal_symbol, &fr.normal) {
                        (Some(sym), _) => {
                            let map = [(sym, user_n)];
                            cx.substitute(q, &map)
                        }
                        (None, NormalForce::Along(_)) | (None, NormalForce::Resultant) => {
                            // Q_f = −μ e s N ∂w/∂q̇ᵢ, linear in N
                            let dn = cx.sub(user_n, f.normal);
                            let lever = fr.lever(cx);
                            let s = cx.sym(f.direction);
                            let minus_mu = cx.neg(fr.coefficient);
                            let dw = cx.diff(f.relative_rate, coords[i].velocity);
                            let extra = cx.mul(&[minus_mu, lever, s, dn, dw]);
                            cx.add2(q, extra)
                        }
                    };
                }
                let from = from?;
                Some(Carried {
                    parts: vec![self.model.cx.simplify(q)],
                    from: Some(from),
                })
            }
            Key::Equation(i) => {
                let pd = self.carried(&Key::MomentumRate(i));
                let lq = self.carried(&Key::Lq(i));
                let q = self.carried(&Key::Q(i));
                let from = earliest(
                    earliest(
                        pd.as_ref().and_then(|c| c.from),
                        lq.as_ref().and_then(|c| c.from),
                    ),
                    q.as_ref().and_then(|c| c.from),
                );
                from?;
                let pd = pd.map_or(self.d.terms[i].momentum_rate, |c| c.parts[0]);
                let lq = lq.map_or(self.d.terms[i].coordinate_derivative, |c| c.parts[0]);
                let q = q.map_or(self.d.generalized_forces[i], |c| c.parts[0]);
                let cx = &mut self.model.cx;
                let e = cx.sub(pd, lq);
                let e = cx.sub(e, q);
                Some(Carried {
                    parts: vec![cx.simplify(e)],
                    from,
                })
            }
            Key::Position(_) | Key::ElementV(_) | Key::Normal(_) | Key::Reaction(_) => None,
        }
    }

    fn sum_of(&mut self, keys: Vec<Key>) -> Option<Carried> {
        let mut from = None;
        let mut any = false;
        let mut terms = Vec::new();
        for k in keys {
            match self.carried(&k) {
                Some(c) => {
                    any = true;
                    from = earliest(from, c.from);
                    terms.push(c.parts[0]);
                }
                None => terms.extend(self.ours(&k)),
            }
        }
        if !any {
            return None;
        }
        let s = self.model.cx.add(&terms);
        Some(Carried {
            parts: vec![self.model.cx.simplify(s)],
            from,
        })
    }

    /// `e` in the form compared: definitions expanded, sliding directions as
    /// signs, simplified.
    fn canon(&mut self, e: Id) -> Id {
        let e = self.model.expand_definitions(e);
        let e = self.model.cx.substitute(e, &self.directions);
        self.model.cx.simplify(e)
    }

    fn same(&mut self, a: Id, b: Id) -> bool {
        let d = self.model.cx.sub(a, b);
        let d = self.canon(d);
        self.model.cx.is_zero(d)
    }

    fn difference(&mut self, a: Id, b: Id) -> Id {
        let d = self.model.cx.sub(a, b);
        self.canon(d)
    }

    fn step(&mut self, index: usize, step: &Step) -> StepResult {
        let coord_names: Vec<String> = self
            .model
            .coordinates
            .iter()
            .map(|c| self.model.cx.symbol(c.symbol).name.clone())
            .collect();
        let axis_names = ["x", "y", "z"];
        let (key, layout): (Option<Key>, Vec<Option<String>>) = match &step.kind {
            StepKind::Position(b) | StepKind::Velocity(b) | StepKind::Acceleration(b) => {
                let k = match step.kind {
                    StepKind::Position(_) => Key::Position(*b),
                    StepKind::Velocity(_) => Key::Velocity(*b),
                    _ => Key::Acceleration(*b),
                };
                (
                    Some(k),
                    (0..self.planar_len())
                        .map(|i| Some(axis_names[i].to_string()))
                        .collect(),
                )
            }
            StepKind::Reaction(j) => (
                Some(Key::Reaction(*j)),
                (0..self.planar_len())
                    .map(|i| Some(axis_names[i].to_string()))
                    .collect(),
            ),
            StepKind::BodyKineticEnergy(b) => (Some(Key::BodyT(*b)), vec![None]),
            StepKind::KineticEnergy => (Some(Key::T), vec![None]),
            StepKind::ElementPotential(e) => (Some(Key::ElementV(*e)), vec![None]),
            StepKind::PotentialEnergy => (Some(Key::V), vec![None]),
            StepKind::Lagrangian => (Some(Key::L), vec![None]),
            StepKind::Momentum(i) => (Some(Key::Momentum(*i)), vec![None]),
            StepKind::MomentumRate(i) => (Some(Key::MomentumRate(*i)), vec![None]),
            StepKind::CoordinateDerivative(i) => (Some(Key::Lq(*i)), vec![None]),
            StepKind::Normal(k) => (Some(Key::Normal(*k)), vec![None]),
            StepKind::GeneralizedForce(i) => (Some(Key::Q(*i)), vec![None]),
            StepKind::Equation(i) => (Some(Key::Equation(*i)), vec![None]),
            StepKind::MassMatrix(_) | StepKind::Forcing(_) => (None, vec![]),
        };
        match (&step.kind, key) {
            (StepKind::Equation(i), _) => self.equation(index, step, *i, &coord_names),
            (StepKind::MassMatrix(order), _) | (StepKind::Forcing(order), _) => {
                self.matrix_form(index, step, order.clone(), &coord_names)
            }
            (_, Some(key)) => self.plain(index, step, key, layout),
            (_, None) => unreachable!("every other step has a key"),
        }
    }

    /// Values the user wrote, in the step's layout.
    fn written(step: &Step) -> Vec<&Written> {
        match &step.value {
            WrittenValue::Scalar(w) => vec![w],
            WrittenValue::Vector(v) => v.iter().collect(),
            WrittenValue::Matrix(rows) => rows.iter().flatten().collect(),
            WrittenValue::Equation { lhs, rhs } => vec![lhs, rhs],
        }
    }

    fn plain(
        &mut self,
        index: usize,
        step: &Step,
        key: Key,
        layout: Vec<Option<String>>,
    ) -> StepResult {
        let written = Self::written(step);
        let ours = self.ours(&key);
        let (expected, from) = self.expected(&key);
        let n = written.len().min(ours.len());
        let given: Vec<Id> = written.iter().map(|w| w.id).collect();
        let mut findings = Vec::new();
        let equal_ours =
            (0..n).all(|i| self.same(given[i], ours[i])) && written.len() == ours.len();
        let status = if equal_ours {
            // back on track: later steps are computed from ours again
            self.user.insert(key.clone(), None);
            Status::Equal { rearranged: None }
        } else {
            let follows = from.is_some()
                && written.len() == expected.len()
                && (0..n).all(|i| self.same(given[i], expected[i]));
            let user = Carried {
                parts: given.clone(),
                from: Some(from.filter(|_| follows).unwrap_or(step.line)),
            };
            self.user.insert(key.clone(), Some(user));
            if follows {
                Status::FollowsFrom {
                    line: from.unwrap_or(step.line),
                }
            } else {
                if written.len() != ours.len() {
                    findings.push(Finding::new(
                        &self.model.cx,
                        None,
                        FindingKind::Other,
                        None,
                        None,
                        (
                            format!(
                                "{} components given, {} expected",
                                written.len(),
                                ours.len()
                            ),
                            vec![],
                            String::new(),
                        ),
                    ));
                }
                let reference = if from.is_some() { &expected } else { &ours };
                for i in 0..n {
                    if !self.same(given[i], reference[i]) {
                        let part = layout.get(i).cloned().flatten();
                        findings.extend(self.classify(written[i], reference[i], part));
                    }
                }
                let first = !self.departed;
                self.departed = true;
                Status::Differs { first }
            }
        };
        let difference = (0..n).map(|i| self.difference(given[i], ours[i])).collect();
        StepResult {
            step: index,
            status,
            correct: ours,
            given,
            difference,
            findings,
        }
    }

    /// Classifies how `w` differs from `reference`, term by term.
    fn classify(&mut self, w: &Written, reference: Id, part: Option<String>) -> Vec<Finding> {
        let given = self.canon(w.id);
        let reference = self.canon(reference);
        let mut g = terms_of(&self.model.cx, given);
        let mut r = terms_of(&self.model.cx, reference);
        // terms in common
        let mut k = 0;
        while k < g.len() {
            if let Some(j) = r.iter().position(|&x| x == g[k]) {
                r.remove(j);
                g.remove(k);
            } else {
                k += 1;
            }
        }
        // the user's own term a difference comes from, when one written term is it
        let written_terms: Vec<(Range<usize>, Id, String)> = w
            .terms
            .iter()
            .map(|(sp, t, text)| (sp.clone(), self.canon(*t), text.clone()))
            .collect();
        // the user's term as written (its span and text), when one written term
        // is it (or its negation)
        let locate = |t: Id, cx: &mut sym::Context| -> (Option<Range<usize>>, Option<String>) {
            let minus = cx.neg(t);
            for target in [t, minus] {
                let found = written_terms.iter().find_map(|(sp, x, text)| {
                    let d = cx.sub(*x, target);
                    let d = cx.simplify(d);
                    cx.is_zero(d).then(|| (sp.clone(), text.clone()))
                });
                if let Some((sp, text)) = found {
                    return (Some(sp), Some(text.trim().to_string()));
                }
            }
            (None, None)
        };
        let mut out = Vec::new();
        if g.len() + r.len() > 12 {
            let d = self.model.cx.sub(given, reference);
            let d = self.model.cx.simplify(d);
            out.push(Finding::new(
                &self.model.cx,
                part,
                FindingKind::Other,
                None,
                None,
                (
                    "differs by {0}".into(),
                    vec![NoteArg::Expr(d)],
                    String::new(),
                ),
            ));
            return out;
        }
        // pair the user's terms with ours, the simplest relation first
        loop {
            let mut best: Option<(u32, usize, usize, FindingKind, String, Vec<NoteArg>)> = None;
            for (a, &tg) in g.iter().enumerate() {
                for (b, &tr) in r.iter().enumerate() {
                    if let Some((score, kind, template, args)) = self.relate(tg, tr) {
                        if best.as_ref().is_none_or(|x| score < x.0) {
                            best = Some((score, a, b, kind, template, args));
                        }
                    }
                }
            }
            let Some((_, a, b, kind, template, args)) = best else {
                break;
            };
            let (tg, tr) = (g.remove(a), r.remove(b));
            let (span, text) = locate(tg, &mut self.model.cx);
            let words = with_term(template, args, tg, text);
            out.push(Finding::new(
                &self.model.cx,
                part.clone(),
                kind,
                Some((tg, span)),
                Some(tr),
                words,
            ));
        }
        let wrong = self.wrong_dimensions(&out, &g, reference, &locate);
        for (tg, span, a, b) in wrong {
            let (_, text) = locate(tg, &mut self.model.cx);
            let words = with_term(
                "{given} is {0} where {1} is needed: a term of the wrong dimension".into(),
                vec![NoteArg::Dimension(a), NoteArg::Dimension(b)],
                tg,
                text,
            );
            out.push(Finding::new(
                &self.model.cx,
                part.clone(),
                FindingKind::Dimension,
                Some((tg, span)),
                None,
                words,
            ));
        }
        for tr in r {
            out.push(Finding::new(
                &self.model.cx,
                part.clone(),
                FindingKind::Missing,
                None,
                Some(tr),
                (
                    "the term {0} is missing".into(),
                    vec![NoteArg::Expr(tr)],
                    String::new(),
                ),
            ));
        }
        for tg in g {
            let (span, text) = locate(tg, &mut self.model.cx);
            let words = with_term(
                "the term {given} should not be there".into(),
                vec![],
                tg,
                text,
            );
            out.push(Finding::new(
                &self.model.cx,
                part.clone(),
                FindingKind::Extra,
                Some((tg, span)),
                None,
                words,
            ));
        }
        out
    }

    /// The terms of the wrong dimension among those paired (`out`) and the
    /// extra ones, each with where it is written, its dimension and the one needed.
    #[allow(clippy::type_complexity)]
    fn wrong_dimensions(
        &mut self,
        out: &[Finding],
        extra: &[Id],
        reference: Id,
        locate: &dyn Fn(Id, &mut sym::Context) -> (Option<Range<usize>>, Option<String>),
    ) -> Vec<(Id, Option<Range<usize>>, sym::Dimension, sym::Dimension)> {
        let want = crate::dimensions::dimension_in(self.model, reference)
            .ok()
            .flatten();
        let mut wrong = Vec::new();
        for f in out {
            let (Some((tg, span)), Some(tr)) = (&f.given, f.expected) else {
                continue;
            };
            let dg = crate::dimensions::dimension_in(self.model, *tg)
                .ok()
                .flatten();
            let dr = crate::dimensions::dimension_in(self.model, tr)
                .ok()
                .flatten();
            if let (Some(a), Some(b)) = (dg, dr) {
                if a != b {
                    wrong.push((*tg, span.clone(), a, b));
                }
            }
        }
        for &tg in extra {
            let dg = crate::dimensions::dimension_in(self.model, tg)
                .ok()
                .flatten();
            if let (Some(a), Some(b)) = (dg, want) {
                if a != b {
                    let (span, _) = locate(tg, &mut self.model.cx);
                    wrong.push((tg, span, a, b));
                }
            }
        }
        wrong
    }

    /// How a term the user wrote relates to one of ours, with a score (lower is a
    /// simpler explanation): a sign, a number, sin for cos, a factor.
    fn relate(&mut self, tg: Id, tr: Id) -> Option<(u32, FindingKind, String, Vec<NoteArg>)> {
        let cx = &mut self.model.cx;
        let sum = cx.add2(tg, tr);
        let sum = cx.simplify(sum);
        if cx.is_zero(sum) {
            return Some((
                0,
                FindingKind::Sign,
                "{given} has the wrong sign".into(),
                vec![],
            ));
        }
        let ratio = cx.div(tg, tr);
        let ratio = cx.simplify(ratio);
        if let Some(q) = cx.as_number(ratio) {
            return Some((
                1,
                FindingKind::NumericFactor,
                "{given} has the factor {0} where {1} is right".into(),
                vec![NoteArg::Text(q.to_string()), NoteArg::Expr(tr)],
            ));
        }
        for (from, to, what) in [
            (Func::Sin, Func::Cos, "sin for cos"),
            (Func::Cos, Func::Sin, "cos for sin"),
        ] {
            let swapped = swap_function(cx, tg, from, to);
            if swapped != tg {
                let d = cx.sub(swapped, tr);
                let d = cx.simplify(d);
                if cx.is_zero(d) {
                    return Some((
                        2,
                        FindingKind::TrigSwap,
                        format!("{{given}} has {what}"),
                        vec![],
                    ));
                }
                // with the sign wrong too
                let s = cx.add2(swapped, tr);
                let s = cx.simplify(s);
                if cx.is_zero(s) {
                    return Some((
                        3,
                        FindingKind::TrigSwap,
                        format!("{{given}} has {what} and the wrong sign"),
                        vec![],
                    ));
                }
            }
        }
        // a factor too many or too few, or one symbol written for another
        let factors = match cx.node(ratio) {
            Node::Mul(fs) => fs.iter().filter(|&&f| cx.as_number(f).is_none()).count(),
            Node::Num(_) => 0,
            _ => 1,
        };
        if factors == 0 || factors > 2 {
            return None;
        }
        let simple = |cx: &sym::Context, e: Id| -> bool {
            match cx.node(e) {
                Node::Mul(fs) => fs.iter().all(|&f| !matches!(cx.node(f), Node::Add(_))),
                Node::Add(_) => false,
                _ => true,
            }
        };
        if !simple(cx, ratio) {
            return None;
        }
        let (template, args) = match symbol_swap(cx, ratio) {
            Some((a, b)) => (
                "{given} has {0} where {1} is right".to_string(),
                vec![NoteArg::Expr(cx.sym(a)), NoteArg::Expr(cx.sym(b))],
            ),
            None => {
                let inverse = cx.pow(ratio, sym::Rational::int(-1));
                if cx.to_unicode(ratio).len() <= cx.to_unicode(inverse).len() {
                    (
                        "{given} has a factor {0} too many".to_string(),
                        vec![NoteArg::Expr(ratio)],
                    )
                } else {
                    (
                        "{given} lacks a factor {0}".to_string(),
                        vec![NoteArg::Expr(inverse)],
                    )
                }
            }
        };
        Some((4 + factors as u32, FindingKind::Factor, template, args))
    }

    /// An equation: equal up to a rearrangement, or following from earlier steps,
    /// or differing.
    fn equation(&mut self, index: usize, step: &Step, i: usize, names: &[String]) -> StepResult {
        let WrittenValue::Equation { lhs, rhs } = &step.value else {
            return self.plain(index, step, Key::Equation(i), vec![None]);
        };
        let residual = self.model.cx.sub(lhs.id, rhs.id);
        let residual = self.canon(residual);
        let ours = self.d.equations.clone();
        let (expected_i, from) = self.expected(&Key::Equation(i));
        let finish = |v: &mut Self, status: Status, findings: Vec<Finding>| {
            let difference = v.difference(residual, ours[i]);
            StepResult {
                step: index,
                status,
                correct: vec![ours[i]],
                given: vec![residual],
                difference: vec![difference],
                findings,
            }
        };
        if let Some(how) = self.rearrangement(residual, &ours, i, names, rhs) {
            self.user.insert(Key::Equation(i), None);
            return finish(self, Status::Equal { rearranged: how }, vec![]);
        }
        // carried forward from earlier slips: compare with the expected equations
        if from.is_some() {
            let mut carried = ours.clone();
            carried[i] = expected_i[0];
            for (j, c) in carried.iter_mut().enumerate() {
                if j != i {
                    if let Some(e) = self.carried(&Key::Equation(j)) {
                        *c = e.parts[0];
                    }
                }
            }
            if self
                .rearrangement(residual, &carried, i, names, rhs)
                .is_some()
            {
                self.user.insert(
                    Key::Equation(i),
                    Some(Carried {
                        parts: vec![residual],
                        from,
                    }),
                );
                return finish(
                    self,
                    Status::FollowsFrom {
                        line: from.unwrap_or(step.line),
                    },
                    vec![],
                );
            }
        }
        // a slip here: classify against ours (or the carried value), scaled the
        // way the user scaled the equation
        let reference = if from.is_some() {
            expected_i[0]
        } else {
            ours[i]
        };
        let scale = self.scale_of(residual, reference, i);
        let scaled = self.model.cx.mul2(scale, reference);
        let scaled = self.model.cx.simplify(scaled);
        let whole = Written {
            id: residual,
            span: lhs.span.start..rhs.span.end,
            terms: lhs
                .terms
                .iter()
                .cloned()
                .chain(rhs.terms.iter().map(|(sp, t, text)| {
                    let n = self.model.cx.neg(*t);
                    (sp.clone(), n, text.clone())
                }))
                .collect(),
        };
        let findings = self.classify(&whole, scaled, None);
        self.user.insert(
            Key::Equation(i),
            Some(Carried {
                parts: vec![residual],
                from: Some(step.line),
            }),
        );
        let first = !self.departed;
        self.departed = true;
        finish(self, Status::Differs { first }, findings)
    }

    /// The factor c with which the user's residual r matches c·E, read from the
    /// accelerations' coefficients: the coordinate's own first, then the others;
    /// the first ratio free of sums wins (1 when none can be read).
    fn scale_of(&mut self, r: Id, e: Id, i: usize) -> Id {
        let mut acc = self.model.accelerations();
        acc.swap(0, i);
        let mut first = None;
        for x in acc {
            let cx = &mut self.model.cx;
            let a = cx.diff(r, x);
            let b = cx.diff(e, x);
            let a = cx.simplify(a);
            let b = cx.simplify(b);
            if cx.is_zero(a) || cx.is_zero(b) {
                continue;
            }
            let c = cx.div(a, b);
            let c = cancel(cx, c);
            if !matches!(cx.node(c), Node::Add(_)) {
                return c;
            }
            first.get_or_insert(c);
        }
        first.unwrap_or_else(|| self.model.cx.one())
    }

    /// How the residual r is a rearrangement of equation i of `eqs` (or of the
    /// others): `Some(None)` as derived, `Some(Some(how))` rearranged; `None` when
    /// it is not one.
    fn rearrangement(
        &mut self,
        r: Id,
        eqs: &[Id],
        i: usize,
        names: &[String],
        rhs: &Written,
    ) -> Option<Option<String>> {
        if self.same(r, eqs[i]) {
            // which side is which: ours puts Q on the right
            let q = self.d.generalized_forces[i];
            let moved = !self.same(rhs.id, q);
            return Some(moved.then(|| "terms moved across".to_string()));
        }
        let minus = self.model.cx.neg(eqs[i]);
        if self.same(r, minus) {
            return Some(Some("both sides swapped (multiplied through by −1)".into()));
        }
        // c·E_j for one j
        for j in 0..eqs.len() {
            let c = self.scale_of(r, eqs[j], j);
            if is_one(&self.model.cx, c) && j == i {
                continue;
            }
            let acc: Vec<SymId> = self.model.accelerations();
            if acc.iter().any(|&a| self.model.cx.depends_on(c, a)) {
                continue;
            }
            let scaled = self.model.cx.mul2(c, eqs[j]);
            if self.same(r, scaled) && !self.is_zero(c) {
                let cs = self.model.cx.to_unicode(c);
                let mut how = Vec::new();
                if j != i {
                    how.push(format!(
                        "this is the equation of {} (rows swapped)",
                        names[j]
                    ));
                }
                if !is_one(&self.model.cx, c) {
                    how.push(format!("multiplied through by {cs}"));
                }
                return Some(Some(how.join(", ")));
            }
        }
        // Σ c_j E_j: c from the accelerations' coefficients, c = M⁻ᵀ a
        let n = eqs.len();
        if !(2..=crate::linsolve::MAX_SYMBOLIC_SOLVE).contains(&n) {
            return None;
        }
        let acc = self.model.accelerations();
        let (m, _) = mass_matrix_form(self.model, eqs).ok()?;
        let a: Vec<Id> = acc
            .iter()
            .map(|&x| {
                let d = self.model.cx.diff(r, x);
                self.model.cx.simplify(d)
            })
            .collect();
        let mt: Vec<Vec<Id>> = (0..n)
            .map(|row| (0..n).map(|col| m[col][row]).collect())
            .collect();
        let c = crate::linsolve::solve(&mut self.model.cx, &mt, &a)?;
        let c: Vec<Id> = c
            .into_iter()
            .map(|x| cancel(&mut self.model.cx, x))
            .collect();
        let parts: Vec<Id> = (0..n).map(|j| self.model.cx.mul2(c[j], eqs[j])).collect();
        let combo = self.model.cx.add(&parts);
        if self.same(r, combo) {
            let mut text: Vec<String> = Vec::new();
            for j in 0..n {
                if !self.model.cx.is_zero(c[j]) {
                    text.push(format!(
                        "({})·E_{}",
                        self.model.cx.to_unicode(c[j]),
                        names[j]
                    ));
                }
            }
            return Some(Some(format!(
                "a combination of the equations: {}",
                text.join(" + ")
            )));
        }
        None
    }

    fn is_zero(&mut self, e: Id) -> bool {
        let e = self.canon(e);
        self.model.cx.is_zero(e)
    }

    /// The factor a written row is the correct one multiplied through by, when
    /// it is one that may multiply a row: free of sums (and for f, of the motion).
    fn row_factor(&mut self, given: &[Id], correct: &[Id], is_mass: bool) -> Option<Id> {
        // a row multiplied through: the same factor across the row (M's
        // row and f's row are given separately, so only within each)
        let factor = (0..correct.len())
            .find(|&k| !self.is_zero(correct[k]))
            .map(|k| {
                let q = self.model.cx.div(given[k], correct[k]);
                let q = self.model.expand_definitions(q);
                self.model.cx.simplify(q)
            });
        // only a factor free of sums (and for f, of the motion) counts as
        // multiplying the row through: anything divides anything else
        factor.filter(|&q| {
            let monomial = !matches!(self.model.cx.node(q), Node::Add(_));
            let constant = self.model.cx.free_symbols(q).iter().all(|&s| {
                matches!(
                    self.model.cx.symbol(s).kind,
                    sym::SymbolKind::Parameter | sym::SymbolKind::Constant(_)
                )
            });
            monomial && (is_mass || constant)
        })
    }

    /// M or f in the user's order, from the equations (carried forward where
    /// the user's equations differ), row by row; a row may be multiplied through.
    fn matrix_form(
        &mut self,
        index: usize,
        step: &Step,
        order: Vec<usize>,
        names: &[String],
    ) -> StepResult {
        let is_mass = matches!(step.kind, StepKind::MassMatrix(_));
        let n = self.model.coordinates.len();
        let eqs: Vec<Id> = (0..n).map(|i| self.d.equations[i]).collect();
        let mut from = None;
        let mut user_eqs = eqs.clone();
        for (i, e) in user_eqs.iter_mut().enumerate() {
            if let Some(c) = self.carried(&Key::Equation(i)) {
                from = earliest(from, c.from);
                *e = c.parts[0];
            }
        }
        let (m_ours, f_ours) = (self.d.mass_matrix.clone(), self.d.forcing.clone());
        let carried = if from.is_some() {
            mass_matrix_form(self.model, &user_eqs).ok()
        } else {
            None
        };
        let written = Self::written(step);
        let rows = order.len();
        let cols = if is_mass { rows } else { 1 };
        let at = |r: usize, c: usize| r * cols + c;
        let pick = |m: &[Vec<Id>], f: &[Id], r: usize, c: usize| -> Id {
            if is_mass {
                m[order[r]][order[c]]
            } else {
                f[order[r]]
            }
        };
        let mut correct = Vec::new();
        let mut expected = Vec::new();
        for r in 0..rows {
            for c in 0..cols {
                correct.push(pick(&m_ours, &f_ours, r, c));
                expected.push(match &carried {
                    Some((m, f)) => pick(m, f, r, c),
                    None => pick(&m_ours, &f_ours, r, c),
                });
            }
        }
        let given: Vec<Id> = written.iter().map(|w| w.id).collect();
        let mut findings = Vec::new();
        let mut notes = Vec::new();
        let shape_ok = given.len() == correct.len();
        let mut equal = shape_ok;
        let mut follows = shape_ok && from.is_some();
        if shape_ok {
            for r in 0..rows {
                let row_of = |v: &[Id]| -> Vec<Id> { (0..cols).map(|c| v[at(r, c)]).collect() };
                let (g, c_, e_) = (row_of(&given), row_of(&correct), row_of(&expected));
                let row_equal = (0..cols).all(|k| self.same(g[k], c_[k]));
                if row_equal {
                    continue;
                }
                let factor = self.row_factor(&g, &c_, is_mass);
                if let Some(q) = factor {
                    let scaled_ok = (0..cols).all(|k| {
                        let s = self.model.cx.mul2(q, c_[k]);
                        self.same(g[k], s)
                    });
                    if scaled_ok && !self.is_zero(q) {
                        notes.push(format!(
                            "row {} multiplied through by {}",
                            names[order[r]],
                            self.model.cx.to_unicode(q)
                        ));
                        continue;
                    }
                }
                equal = false;
                let row_follows = (0..cols).all(|k| self.same(g[k], e_[k]));
                follows &= row_follows;
                if !row_follows {
                    let reference = if from.is_some() { e_ } else { c_ };
                    for k in 0..cols {
                        if !self.same(g[k], reference[k]) {
                            let part = if is_mass {
                                format!("{}, {}", names[order[r]], names[order[k]])
                            } else {
                                names[order[r]].clone()
                            };
                            findings.extend(self.classify(
                                written[at(r, k)],
                                reference[k],
                                Some(part),
                            ));
                        }
                    }
                }
            }
        } else {
            findings.push(Finding::new(
                &self.model.cx,
                None,
                FindingKind::Other,
                None,
                None,
                (
                    format!("{} entries given, {} expected", given.len(), correct.len()),
                    vec![],
                    String::new(),
                ),
            ));
        }
        let model_order: Vec<usize> = (0..n).collect();
        if order != model_order && equal {
            notes.insert(
                0,
                format!(
                    "in the order ({})",
                    order
                        .iter()
                        .map(|&i| names[i].as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
        }
        let status = if equal {
            Status::Equal {
                rearranged: (!notes.is_empty()).then(|| notes.join("; ")),
            }
        } else if follows && findings.is_empty() {
            Status::FollowsFrom {
                line: from.unwrap_or(step.line),
            }
        } else {
            let first = !self.departed;
            self.departed = true;
            Status::Differs { first }
        };
        let difference = (0..given.len().min(correct.len()))
            .map(|k| self.difference(given[k], correct[k]))
            .collect();
        StepResult {
            step: index,
            status,
            correct,
            given,
            difference,
            findings,
        }
    }
}

/// `e` as a single fraction with a common factor of numerator and denominator
/// cancelled when the numerator is a monomial multiple of the denominator
/// (2(m + M)/(m + M) → 2); else simplified.
fn cancel(cx: &mut sym::Context, e: Id) -> Id {
    let (n, d) = cx.together(e);
    let n = cx.simplify(n);
    let d = cx.simplify(d);
    if cx.is_zero(n) {
        return cx.zero();
    }
    let den_terms = terms_of(cx, d);
    if let Some(&lead) = den_terms.first() {
        for t in terms_of(cx, n) {
            let q = cx.div(t, lead);
            let q = cx.simplify(q);
            let qd = cx.mul2(q, d);
            let rest = cx.sub(n, qd);
            let rest = cx.simplify(rest);
            if cx.is_zero(rest) {
                return q;
            }
        }
    }
    let r = cx.div(n, d);
    cx.simplify(r)
}

/// A finding's words about the user's term `t`: as written (`{given}`) when
/// its text is known, else as an expression argument.
fn with_term(
    template: String,
    mut args: Vec<NoteArg>,
    t: Id,
    text: Option<String>,
) -> (String, Vec<NoteArg>, String) {
    match text {
        Some(text) => (template, args, text),
        None => {
            let k = args.len();
            args.push(NoteArg::Expr(t));
            (
                template.replace("{given}", &format!("{{{k}}}")),
                args,
                String::new(),
            )
        }
    }
}

fn is_one(cx: &sym::Context, e: Id) -> bool {
    cx.as_number(e).is_some_and(|q| q.is_one())
}

fn earliest(a: Option<usize>, b: Option<usize>) -> Option<usize> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

/// The terms of a sum (the expression itself otherwise).
fn terms_of(cx: &sym::Context, e: Id) -> Vec<Id> {
    match cx.node(e) {
        Node::Add(ts) => ts.to_vec(),
        Node::Num(q) if q.is_zero() => vec![],
        _ => vec![e],
    }
}

/// `e` with every `from(x)` replaced by `to(x)`.
fn swap_function(cx: &mut sym::Context, e: Id, from: Func, to: Func) -> Id {
    let mut map = rustc_hash::FxHashMap::default();
    let mut stack = vec![e];
    while let Some(x) = stack.pop() {
        if let Node::Fun(f, a) = *cx.node(x) {
            if f == from {
                let r = cx.fun(to, a);
                map.insert(x, r);
                continue;
            }
        }
        stack.extend(cx.children(x));
    }
    if map.is_empty() {
        return e;
    }
    cx.replace(e, &map)
}

/// For a ratio a/b of two symbols: (a, b).
fn symbol_swap(cx: &sym::Context, ratio: Id) -> Option<(SymId, SymId)> {
    let Node::Mul(fs) = cx.node(ratio) else {
        return None;
    };
    if fs.len() != 2 {
        return None;
    }
    let (mut up, mut down) = (None, None);
    for &f in fs.iter() {
        match cx.node(f) {
            Node::Sym(s) => up = Some(*s),
            Node::Pow(b, q) if *q == sym::Rational::int(-1) => {
                if let Node::Sym(s) = cx.node(*b) {
                    down = Some(*s);
                }
            }
            _ => return None,
        }
    }
    Some((up?, down?))
}
