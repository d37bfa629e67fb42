//! Constraints between the coordinates, with Lagrange multipliers.
//!
//! A holonomic constraint g(q, t) = 0 and a constraint on the rates
//! a(q, t)·q̇ + b(q, t) = 0 (rolling, a knife edge) both become, at the velocity
//! level, A q̇ + b = 0 with A = ∂(ġ)/∂q̇, and at the acceleration level
//! A q̈ + c = 0. The constraint forces are −Aᵀ λ on the coordinates, so the
//! equations of motion read M q̈ + Aᵀ λ = f. Each λ is the force (or moment) the
//! constraint exerts per unit of its measure: write g as a length and λ is a force.

use crate::derivation::Derivation;
use crate::error::{settled, DeriveError};
use crate::geometry::{vector, Vec3};
use crate::model::Model;
use crate::motion::BodyKinematics;
use crate::parts::{Attachment, JointKind};
use sym::{Id, SymId};

pub use crate::derivation::{ConstraintForm, MinimalForm};
pub use crate::parts::{Constraint, ConstraintForce, ConstraintKind, Rolling};

/// A constraint's multiplier λ_NAME.
fn multiplier(model: &mut Model, name: &str) -> SymId {
    let lambda = model.cx.parameter(&format!("lambda_{name}"));
    model
        .cx
        .as_symbol(lambda)
        .unwrap_or_else(|| unreachable!("a parameter is a symbol"))
}

/// The constraints of the rolling wheels: the velocity of each contact point
/// along two directions in the plane (named `NAME_1`, `NAME_2`). A wheel's height
/// above the plane must follow from its coordinates already (the normal velocity
/// of the contact point must vanish identically).
pub fn rolling_constraints(
    model: &mut Model,
    kin: &[BodyKinematics],
) -> Result<Vec<Constraint>, DeriveError> {
    let mut out = Vec::new();
    if model.rolling.is_empty() {
        return Ok(out);
    }
    // the wheel stays on the side of the plane it starts on: |cos θ| is cos θ for
    // a wheel that starts upright
    let start = model.initial_values();
    for r in model.rolling.clone() {
        let cx = &mut model.cx;
        let k = &kin[r.body];
        let Some(rot) = &model.bodies[r.body].rotation else {
            return Err(DeriveError::RollingParticle {
                name: r.name.clone(),
            });
        };
        // the wheel's axis in the ground frame, and the direction in the wheel's
        // plane that points towards the ground plane: −(n − (n·a) a)/|…|
        let a = rot.to_ground(cx, r.axis);
        let na = vector::dot(cx, r.normal, a);
        let along = vector::scale(cx, na, a);
        let w = vector::sub(cx, r.normal, along);
        let ww = vector::dot(cx, w, w);
        let ww = cx.simplify(ww);
        let inv = cx.pow(ww, sym::Rational::new(-1, 2));
        let minus_r = cx.neg(r.radius);
        let s_ = cx.mul2(minus_r, inv);
        let arm = vector::scale(cx, s_, w);
        // v_C = v_G + ω × (r_C − r_G)
        let spin = vector::cross(cx, k.angular_velocity, arm);
        let vc = vector::add(cx, k.velocity, spin);
        let vc = vc.map(|x| {
            let x = cx.with_signs_at(x, &|s| start.get(&s).copied());
            cx.simplify(x)
        });
        let vn = vector::dot(cx, vc, r.normal);
        if !cx.is_zero(vn) {
            return Err(DeriveError::RollingHeight {
                name: r.name.clone(),
            });
        }
        // two directions spanning the plane; the contact force on the wheel is
        // −λ₁ e₁ − λ₂ e₂ at the contact point
        let contact = vector::add(cx, k.position, arm);
        let contact = contact.map(|x| {
            let x = cx.with_signs_at(x, &|s| start.get(&s).copied());
            cx.simplify(x)
        });
        let (e1, e2) = plane_directions(cx, r.normal);
        let mut cs = Vec::new();
        for e in [e1, e2] {
            let c = vector::dot(cx, vc, e);
            let c = cx.simplify(c);
            if !cx.is_zero(c) {
                cs.push((
                    c,
                    ConstraintForce {
                        body: Attachment::Body(r.body),
                        point: contact,
                        direction: e,
                    },
                ));
            }
        }
        let exprs: Vec<Id> = cs.iter().map(|c| c.0).collect();
        let cs: Vec<(String, Id, Vec<ConstraintForce>)> = cs
            .into_iter()
            .enumerate()
            .map(|(i, (c, f))| (format!("{}_{}", r.name, i + 1), c, vec![f]))
            .collect();
        settled(
            cx,
            &exprs,
            || format!("the rolling of `{}`", r.name),
            r.origin,
        )?;
        for (name, expression, forces) in cs {
            out.push(Constraint {
                multiplier: multiplier(model, &name),
                name,
                kind: ConstraintKind::Rate,
                expression,
                forces,
                origin: r.origin,
            });
        }
    }
    Ok(out)
}

/// The point of `a` at `offset` (in its frame, from its mass centre; for the
/// ground, ground coordinates), in the ground frame.
fn attached_point(
    cx: &mut sym::Context,
    kin: &[BodyKinematics],
    a: Attachment,
    offset: Vec3,
) -> Vec3 {
    match a {
        Attachment::Ground => offset,
        Attachment::Body(b) => {
            let k = &kin[b];
            let arm = match &k.rotation {
                Some(r) => vector::apply(cx, r, offset),
                None => offset,
            };
            let p = vector::add(cx, k.position, arm);
            vector::simplified(cx, p)
        }
    }
}

/// The constraints of the joints that close loops: the child's point minus the
/// parent's, per ground axis along which it does not vanish identically (named
/// `JOINT_x`, `JOINT_y`, `JOINT_z`); the joint's force on the child is −λ.
fn closure_constraints(
    model: &mut Model,
    kin: &[BodyKinematics],
) -> Result<Vec<Constraint>, DeriveError> {
    let planar = model.is_planar();
    let mut out = Vec::new();
    for joint in model.joints.clone() {
        let Some(closure) = joint.closure else {
            continue;
        };
        match joint.kind {
            JointKind::Ball => {}
            JointKind::Pin { .. } if planar => {}
            _ => {
                return Err(DeriveError::LoopJoint {
                    joint: joint.name.clone(),
                    detail: if matches!(joint.kind, JointKind::Slider { .. }) {
                        "a slider cannot close a loop yet: write its constraints with `constraint`"
                            .into()
                    } else {
                        "a pin closes a loop only in a planar model (in space it would also align the axes): use a `ball` joint, or write the constraints with `constraint`".into()
                    },
                });
            }
        }
        let cx = &mut model.cx;
        let child = Attachment::Body(joint.child);
        let pp = attached_point(cx, kin, joint.parent, closure.from);
        let pc = attached_point(cx, kin, child, closure.to);
        let gap = vector::sub(cx, pc, pp);
        let (z, o) = (cx.zero(), cx.one());
        let mut cs = Vec::new();
        for (axis, name) in ['x', 'y', 'z'].into_iter().enumerate() {
            let g = cx.simplify(gap[axis]);
            if cx.is_zero(g) {
                continue;
            }
            let mut e = [z, z, z];
            e[axis] = o;
            let minus_e = vector::neg(cx, e);
            cs.push((
                name,
                g,
                [
                    ConstraintForce {
                        body: child,
                        point: pc,
                        direction: e,
                    },
                    ConstraintForce {
                        body: joint.parent,
                        point: pp,
                        direction: minus_e,
                    },
                ],
            ));
        }
        let exprs: Vec<Id> = cs.iter().map(|c| c.1).collect();
        settled(
            cx,
            &exprs,
            || format!("the loop closed by `{}`", joint.name),
            joint.origin,
        )?;
        for (axis, expression, forces) in cs {
            let name = format!("{}_{axis}", joint.name);
            out.push(Constraint {
                multiplier: multiplier(model, &name),
                name,
                kind: ConstraintKind::Holonomic,
                expression,
                forces: forces.to_vec(),
                origin: joint.origin,
            });
        }
    }
    Ok(out)
}

/// Two unit directions in the plane with normal `n` (a coordinate axis, or any
/// direction, simplified).
fn plane_directions(cx: &mut sym::Context, n: Vec3) -> (Vec3, Vec3) {
    let (z, o) = (cx.zero(), cx.one());
    // a helper direction not along n
    let helper = if cx.is_zero(n[0]) && cx.is_zero(n[1]) {
        [o, z, z]
    } else {
        [z, z, o]
    };
    let e1 = vector::cross(cx, n, helper);
    let n1 = vector::dot(cx, e1, e1);
    let n1 = cx.simplify(n1);
    let inv = cx.pow(n1, sym::Rational::new(-1, 2));
    let e1 = vector::scale(cx, inv, e1);
    let e1 = vector::simplified(cx, e1);
    let e2 = vector::cross(cx, n, e1);
    (e1, vector::simplified(cx, e2))
}

/// The velocity and acceleration forms of every constraint of `model` (and of its
/// rolling wheels), in order: the declared constraints first.
pub fn constraint_forms(
    model: &mut Model,
    kin: &[BodyKinematics],
) -> Result<Vec<ConstraintForm>, DeriveError> {
    let mut all: Vec<Constraint> = model.constraints.clone();
    all.extend(closure_constraints(model, kin)?);
    all.extend(rolling_constraints(model, kin)?);
    for (i, c) in all.iter().enumerate() {
        if all[..i].iter().any(|o| o.name == c.name) {
            return Err(DeriveError::DuplicateConstraint {
                name: c.name.clone(),
            });
        }
    }
    let rates: Vec<SymId> = model.velocities();
    let accelerations: Vec<SymId> = model.accelerations();
    let mut out = Vec::with_capacity(all.len());
    for c in all {
        let cx = &mut model.cx;
        let velocity = match c.kind {
            ConstraintKind::Holonomic => cx.time_derivative(c.expression),
            ConstraintKind::Rate => c.expression,
        };
        let velocity = cx.simplify(velocity);
        let lf = cx.linear_coefficients(velocity, &rates).map_err(|e| {
            DeriveError::NotLinearInRates {
                constraint: c.name.clone(),
                detail: e.to_string(),
            }
        })?;
        let jacobian: Vec<Id> = lf.coefficients.iter().map(|&x| cx.simplify(x)).collect();
        let velocity_rest = cx.simplify(lf.rest);
        let acc = cx.time_derivative(velocity);
        let acc = cx.simplify(acc);
        let af = cx.linear_coefficients(acc, &accelerations).map_err(|e| {
            DeriveError::NotLinearInRates {
                constraint: c.name.clone(),
                detail: e.to_string(),
            }
        })?;
        let acceleration_rest = cx.simplify(af.rest);
        settled(
            cx,
            &[velocity, acceleration_rest],
            || format!("the constraint `{}`", c.name),
            c.origin,
        )?;
        if jacobian.iter().all(|&x| cx.is_zero(x)) {
            return Err(DeriveError::EmptyConstraint { constraint: c.name });
        }
        out.push(ConstraintForm {
            name: c.name,
            kind: c.kind,
            expression: c.expression,
            velocity,
            jacobian,
            velocity_rest,
            acceleration_rest,
            multiplier: c.multiplier,
            forces: c.forces,
            origin: c.origin,
        });
    }
    if let Some((k, earlier)) = repeated_constraint(model, &out) {
        return Err(DeriveError::RepeatedConstraint {
            constraint: out[k].name.clone(),
            earlier: earlier.map(|j| out[j].name.clone()),
        });
    }
    Ok(out)
}

/// The first constraint whose row of A (its gradient, or its rates'
/// coefficients) is a combination of the rows before it, with the earlier one
/// it is a multiple of when it is one: then its multiplier is not determined
/// ([M Aᵀ; A 0] is singular) and it constrains nothing the others do not.
/// A multiple is found exactly (row k − c·row j simplifies to zero, c the ratio
/// of their first nonzero entries); any other combination by elimination at
/// three random states, where the row must be dependent at every one: a row
/// independent anywhere is independent at almost every state (the minors are
/// analytic), so chance cannot make it look dependent at three; the tolerance,
/// 1e-9 of the row's size, is far above round-off (1e-16 times the few
/// operations of a row) and far below what an independent row leaves.
pub fn repeated_constraint(
    model: &mut Model,
    forms: &[ConstraintForm],
) -> Option<(usize, Option<usize>)> {
    if forms.len() < 2 {
        return None;
    }
    for k in 1..forms.len() {
        if let Some(j) =
            (0..k).find(|&j| is_multiple(&mut model.cx, &forms[k].jacobian, &forms[j].jacobian))
        {
            return Some((k, Some(j)));
        }
    }
    let rows: Vec<Vec<Id>> = forms
        .iter()
        .map(|f| {
            f.jacobian
                .iter()
                .map(|&x| model.expand_definitions(x))
                .collect()
        })
        .collect();
    let mut dependent: Option<Vec<bool>> = None;
    for values in random_states(model, 3) {
        let a: Vec<Vec<f64>> = rows
            .iter()
            .map(|r| {
                r.iter()
                    .map(|&x| model.cx.eval(x, &|s| values.get(&s).copied()))
                    .collect()
            })
            .collect();
        if a.iter().flatten().any(|v| !v.is_finite()) {
            continue;
        }
        let here = dependent_rows(&a);
        dependent = Some(match dependent {
            None => here,
            Some(d) => d.iter().zip(&here).map(|(a, b)| *a && *b).collect(),
        });
    }
    dependent?.iter().position(|&d| d).map(|k| (k, None))
}

/// Is `row` = c · `other` for an expression c (both nonzero rows)?
fn is_multiple(cx: &mut sym::Context, row: &[Id], other: &[Id]) -> bool {
    if row
        .iter()
        .zip(other)
        .any(|(&a, &b)| cx.is_zero(a) != cx.is_zero(b))
    {
        return false;
    }
    let Some(p) = other.iter().position(|&b| !cx.is_zero(b)) else {
        return false;
    };
    let inv = cx.powi(other[p], -1);
    let c = cx.mul2(row[p], inv);
    let c = cx.simplify(c);
    row.iter().zip(other).all(|(&a, &b)| {
        let cb = cx.mul2(c, b);
        let d = cx.sub(a, cb);
        let d = cx.simplify(d);
        cx.is_zero(d)
    })
}

/// Which rows are combinations of the rows before them, by elimination with
/// partial pivoting (relative tolerance 1e-9 of each row's size).
fn dependent_rows(a: &[Vec<f64>]) -> Vec<bool> {
    let mut basis: Vec<(usize, Vec<f64>)> = Vec::new();
    a.iter()
        .map(|row| {
            let size = row.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let mut r = row.clone();
            for (p, b) in &basis {
                let f = r[*p] / b[*p];
                for (x, y) in r.iter_mut().zip(b) {
                    *x -= f * y;
                }
            }
            let (p, big) = r.iter().enumerate().fold((0, 0.0f64), |acc, (i, v)| {
                if v.abs() > acc.1 {
                    (i, v.abs())
                } else {
                    acc
                }
            });
            if big > 1e-9 * size {
                basis.push((p, r));
                false
            } else {
                true
            }
        })
        .collect()
}

/// Values of every symbol at `count` reproducible random states: the
/// parameters' own values where they have them (else in [0.5, 1.5]), the
/// coordinates, rates, inputs and t in [−1, 1].
fn random_states(model: &mut Model, count: usize) -> Vec<std::collections::HashMap<SymId, f64>> {
    let given = model.parameter_values(&[]);
    let symbols: Vec<(SymId, bool)> = model
        .cx
        .symbols()
        .filter(|(_, s)| !matches!(s.kind, sym::SymbolKind::Constant(_)))
        .map(|(id, s)| (id, matches!(s.kind, sym::SymbolKind::Parameter)))
        .collect();
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move || {
        // splitmix64
        seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| {
            symbols
                .iter()
                .map(|&(s, parameter)| {
                    let u = next();
                    let v = match (given.get(&s), parameter) {
                        (Some(&v), _) => v,
                        (None, true) => 0.5 + u,
                        (None, false) => 2.0 * u - 1.0,
                    };
                    (s, v)
                })
                .collect()
        })
        .collect()
}

/// The reaction of every joint that closes a loop: the force its parent exerts
/// on its child, −λ along each axis it constrains.
pub fn closure_reactions(model: &mut Model, forms: &[ConstraintForm]) -> Vec<(usize, Vec3)> {
    let cx = &mut model.cx;
    let mut out = Vec::new();
    for (j, joint) in model.joints.iter().enumerate() {
        if joint.closure.is_none() {
            continue;
        }
        let mut r = vector::zero(cx);
        for (axis, name) in ["x", "y", "z"].iter().enumerate() {
            let full = format!("{}_{name}", joint.name);
            if let Some(f) = forms.iter().find(|f| f.name == full) {
                let l = cx.sym(f.multiplier);
                r[axis] = cx.neg(l);
            }
        }
        out.push((j, r));
    }
    out
}

/// Eliminates the dependent coordinates (all but `independent`), for systems
/// whose dependent block A_w is at most
/// [`MAX_SYMBOLIC_SOLVE`](crate::linsolve::MAX_SYMBOLIC_SOLVE) square.
pub fn eliminate(
    model: &mut Model,
    equations: &[Id],
    forms: &[ConstraintForm],
    independent: &[usize],
) -> Result<MinimalForm, DeriveError> {
    let n = model.coordinates.len();
    let dependent: Vec<usize> = (0..n).filter(|i| !independent.contains(i)).collect();
    if dependent.len() != forms.len() {
        return Err(DeriveError::Elimination {
            detail: format!(
                "{} constraints leave {} independent coordinates; {} were named",
                forms.len(),
                n - forms.len(),
                independent.len()
            ),
        });
    }
    let cx = &mut model.cx;
    let aw: Vec<Vec<Id>> = forms
        .iter()
        .map(|f| dependent.iter().map(|&j| f.jacobian[j]).collect())
        .collect();
    let coords = model.coordinates.clone();
    // q̇_w = A_w⁻¹ (−A_u q̇_u − b) and q̈_w = A_w⁻¹ (−A_u q̈_u − c)
    let rhs = |cx: &mut sym::Context,
               rest: &dyn Fn(&ConstraintForm) -> Id,
               sym: &dyn Fn(usize) -> SymId|
     -> Vec<Id> {
        forms
            .iter()
            .map(|f| {
                let mut terms = vec![cx.neg(rest(f))];
                for &i in independent {
                    let v = cx.sym(sym(i));
                    let t = cx.mul2(f.jacobian[i], v);
                    terms.push(cx.neg(t));
                }
                cx.add(&terms)
            })
            .collect()
    };
    let bv = rhs(cx, &|f| f.velocity_rest, &|i| coords[i].velocity);
    let ba = rhs(cx, &|f| f.acceleration_rest, &|i| coords[i].acceleration);
    let unsolvable = || {
        DeriveError::Elimination {
        detail: "the dependent coordinates' block of the constraint Jacobian is singular or too large to invert symbolically".into(),
    }
    };
    let wd = crate::linsolve::solve(cx, &aw, &bv).ok_or_else(unsolvable)?;
    let wdd = crate::linsolve::solve(cx, &aw, &ba).ok_or_else(unsolvable)?;
    let mut map: Vec<(SymId, Id)> = Vec::new();
    for (k, &j) in dependent.iter().enumerate() {
        map.push((coords[j].acceleration, cx.simplify(wdd[k])));
    }
    let dependent_rates: Vec<(SymId, Id)> = dependent
        .iter()
        .enumerate()
        .map(|(k, &j)| (coords[j].velocity, cx.simplify(wd[k])))
        .collect();
    // B's column for independent coordinate u: e_u on the independent rows and
    // ∂q̇_w/∂q̇_u on the dependent ones
    let mut minimal = Vec::with_capacity(independent.len());
    for &u in independent {
        let mut terms = vec![equations[u]];
        for (k, &j) in dependent.iter().enumerate() {
            let b = cx.diff(wd[k], coords[u].velocity);
            terms.push(cx.mul2(b, equations[j]));
        }
        let e = cx.add(&terms);
        let e = cx.substitute(e, &map);
        // the dependent rates left in it, in terms of the independent ones
        let e = cx.substitute(e, &dependent_rates);
        minimal.push(cx.simplify(e));
    }
    let acc: Vec<SymId> = independent
        .iter()
        .map(|&i| coords[i].acceleration)
        .collect();
    let mut mass = Vec::new();
    let mut forcing = Vec::new();
    for (row, &e) in minimal.iter().enumerate() {
        let lf = cx
            .linear_coefficients(e, &acc)
            .map_err(|err| DeriveError::Elimination {
                detail: format!("equation {row}: {err}"),
            })?;
        mass.push(lf.coefficients.iter().map(|&x| cx.simplify(x)).collect());
        let f = cx.neg(lf.rest);
        forcing.push(cx.simplify(f));
    }
    settled(cx, &minimal, || "the minimal equations".into(), None)?;
    let lambdas: Vec<SymId> = forms.iter().map(|f| f.multiplier).collect();
    if minimal
        .iter()
        .any(|&e| lambdas.iter().any(|&l| cx.depends_on(e, l)))
    {
        return Err(DeriveError::Elimination {
            detail: "friction takes its normal force from a constraint force, so the multipliers do not drop out".into(),
        });
    }
    Ok(MinimalForm {
        independent: independent.to_vec(),
        dependent_rates,
        equations: minimal,
        mass_matrix: mass,
        forcing,
    })
}

/// Independent coordinates for [`eliminate`]: as many as the constraints leave,
/// chosen so that the dependent block of A (at the initial state as written) is
/// nonsingular, preferring as dependent the coordinates whose initial values are
/// left out (the ones the constraints determine), then the later-declared ones.
pub fn choose_independent(model: &mut Model, forms: &[ConstraintForm]) -> Vec<usize> {
    let n = model.coordinates.len();
    let values = model.initial_values();
    let a: Vec<Vec<f64>> = forms
        .iter()
        .map(|f| {
            f.jacobian
                .iter()
                .map(|&x| {
                    let x = model.expand_definitions(x);
                    model.cx.eval(x, &|s| values.get(&s).copied())
                })
                .collect()
        })
        .collect();
    let mut order: Vec<usize> = (0..n).rev().collect();
    order.sort_by_key(|&i| model.coordinates[i].initial.is_some());
    // greedy: a column joins the dependent set when it raises the rank
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut dependent = Vec::new();
    let scale = a
        .iter()
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    for &i in &order {
        if dependent.len() == forms.len() {
            break;
        }
        let mut col: Vec<f64> = a.iter().map(|row| row[i]).collect();
        for b in &basis {
            let (p, _) = b.iter().enumerate().fold((0, 0.0f64), |acc, (k, v)| {
                if v.abs() > acc.1 {
                    (k, v.abs())
                } else {
                    acc
                }
            });
            let f = col[p] / b[p];
            for k in 0..col.len() {
                col[k] -= f * b[k];
            }
        }
        if col.iter().all(|v| v.is_finite()) && col.iter().any(|v| v.abs() > 1e-9 * scale) {
            basis.push(col);
            dependent.push(i);
        }
    }
    (0..n).filter(|i| !dependent.contains(i)).collect()
}

/// Adds the minimal equations to `d`: in the coordinates named `independent`
/// (by index), or in ones [`choose_independent`] picks.
///
/// A bead on the line y = x, by its two Cartesian coordinates:
///
/// ```
/// use mech::{Constraint, ConstraintKind, Model};
/// let mut m = Model::new("bead");
/// let x = m.coordinate("x");
/// let y = m.coordinate("y");
/// let one = m.cx.one();
/// m.add_particle("bead", one, [x, y]);
/// let g = m.cx.sub(y, x);
/// let lambda = m.cx.parameter("lambda_line");
/// m.constraints.push(Constraint {
///     name: "line".into(),
///     kind: ConstraintKind::Holonomic,
///     expression: g,
///     multiplier: m.cx.as_symbol(lambda).unwrap(),
///     forces: vec![],
///     origin: None,
/// });
/// let mut d = mech::derive(&mut m).unwrap();
/// mech::constraints::eliminate_dependent(&mut m, &mut d, Some(&[0])).unwrap();
/// let minimal = d.minimal.unwrap();
/// // T = ½ (ẋ² + ẏ²) with ẏ = ẋ: the bead's mass counts twice along x
/// assert_eq!(m.cx.to_plain(minimal.mass_matrix[0][0]), "2");
/// assert_eq!(m.cx.to_plain(minimal.dependent_rates[0].1), "x_dot");
/// ```
pub fn eliminate_dependent(
    model: &mut Model,
    d: &mut Derivation,
    independent: Option<&[usize]>,
) -> Result<(), DeriveError> {
    if d.constraints.is_empty() {
        return Err(DeriveError::Elimination {
            detail: "the model has no constraints: its equations are minimal already".into(),
        });
    }
    let chosen = match independent {
        Some(i) => i.to_vec(),
        None => choose_independent(model, &d.constraints),
    };
    let m = eliminate(model, &d.equations, &d.constraints, &chosen)?;
    d.minimal = Some(m);
    Ok(())
}
