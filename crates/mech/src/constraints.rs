//! Constraints between the coordinates, with Lagrange multipliers.
//!
//! A holonomic constraint g(q, t) = 0 and a constraint on the rates
//! a(q, t)·q̇ + b(q, t) = 0 (rolling, a knife edge) both become, at the velocity
//! level, A q̇ + b = 0 with A = ∂(ġ)/∂q̇, and at the acceleration level
//! A q̈ + c = 0. The constraint forces are −Aᵀ λ on the coordinates, so the
//! equations of motion read M q̈ + Aᵀ λ = f. Each λ is the force (or moment) the
//! constraint exerts per unit of its measure: write g as a length and λ is a force.

use crate::error::{settled, DeriveError};
use crate::geometry::{vector, Vec3};
use crate::kinematics::BodyKinematics;
use crate::model::{Model, Origin};
use sym::{Id, SymId};

/// What a constraint holds to zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConstraintKind {
    /// g(q, t) = 0.
    Holonomic,
    /// a(q, t)·q̇ + b(q, t) = 0, linear in the rates.
    Rate,
}

/// A constraint of the model.
#[derive(Clone, Debug)]
pub struct Constraint {
    /// Its name (the CSV columns are `lambda_NAME` and `g_NAME`).
    pub name: String,
    /// Holonomic or on the rates.
    pub kind: ConstraintKind,
    /// g(q, t), or the rate expression a·q̇ + b.
    pub expression: Id,
    /// The multiplier's symbol λ.
    pub multiplier: SymId,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// A wheel that rolls without slipping on a fixed plane: the velocity of its
/// contact point is zero. The contact point is the point of the rim nearest the
/// plane; a disk whose axis is `axis` (body frame) and whose centre is its mass
/// centre.
#[derive(Clone, Debug)]
pub struct Rolling {
    /// Its name (its constraints are `NAME_1`, `NAME_2`).
    pub name: String,
    /// The rolling body.
    pub body: usize,
    /// The rim's radius.
    pub radius: Id,
    /// The disk's axis in body axes.
    pub axis: Vec3,
    /// The plane's unit normal (pointing away from the ground).
    pub normal: Vec3,
    /// Its declaration.
    pub origin: Option<Origin>,
}

/// A constraint in the forms the equations and the simulator use.
#[derive(Clone, Debug)]
pub struct ConstraintForm {
    /// The constraint's name.
    pub name: String,
    /// Holonomic or on the rates.
    pub kind: ConstraintKind,
    /// g(q, t) for a holonomic constraint; the rate expression otherwise.
    pub expression: Id,
    /// A q̇ + b: the constraint at the velocity level.
    pub velocity: Id,
    /// A's row: the coefficients of the rates in [`ConstraintForm::velocity`].
    pub jacobian: Vec<Id>,
    /// b: the rest of the velocity level.
    pub velocity_rest: Id,
    /// c in A q̈ + c = 0: the rest of the acceleration level.
    pub acceleration_rest: Id,
    /// λ.
    pub multiplier: SymId,
    /// The statement it came from.
    pub origin: Option<Origin>,
}

/// The constraints of a rolling wheel: the velocity of its contact point along
/// two directions in the plane. Its height above the plane must follow from its
/// coordinates already (the normal velocity of the contact point must vanish
/// identically).
pub fn rolling_constraints(
    model: &mut Model,
    kin: &[BodyKinematics],
) -> Result<Vec<(Rolling, Vec<Id>)>, DeriveError> {
    let mut out = Vec::new();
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
        let vc = vector::simplified(cx, vc);
        let vn = vector::dot(cx, vc, r.normal);
        if !cx.is_zero(vn) {
            return Err(DeriveError::RollingHeight {
                name: r.name.clone(),
            });
        }
        // two directions spanning the plane
        let (e1, e2) = plane_directions(cx, r.normal);
        let c1 = vector::dot(cx, vc, e1);
        let c2 = vector::dot(cx, vc, e2);
        let mut cs = Vec::new();
        for c in [c1, c2] {
            let c = cx.simplify(c);
            if !cx.is_zero(c) {
                cs.push(c);
            }
        }
        settled(cx, &cs, || format!("the rolling of `{}`", r.name), r.origin)?;
        out.push((r, cs));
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
    for (r, cs) in rolling_constraints(model, kin)? {
        for (i, c) in cs.into_iter().enumerate() {
            let name = format!("{}_{}", r.name, i + 1);
            let lambda = model.cx.parameter(&format!("lambda_{name}"));
            let multiplier = model
                .cx
                .as_symbol(lambda)
                .unwrap_or_else(|| unreachable!("a parameter is a symbol"));
            all.push(Constraint {
                name,
                kind: ConstraintKind::Rate,
                expression: c,
                multiplier,
                origin: r.origin,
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
            origin: c.origin,
        });
    }
    Ok(out)
}

/// The equations of motion in as many coordinates as are independent: with the
/// dependent coordinates' rates and accelerations eliminated through the
/// constraints (A_w q̇_w = −A_u q̇_u − b, A_w q̈_w = −A_u q̈_u − c) and the equations
/// projected on the admissible motions (the columns of B = [I; −A_w⁻¹ A_u]), the
/// multipliers drop out: M_u q̈_u = f_u. Dependent coordinates themselves stay
/// in the result (they follow from the constraints).
#[derive(Clone, Debug)]
pub struct MinimalForm {
    /// The independent coordinates, by index.
    pub independent: Vec<usize>,
    /// The dependent rates in terms of the independent ones.
    pub dependent_rates: Vec<(SymId, Id)>,
    /// The minimal equations Eᵤ = 0 (d'Alembert's principle on admissible motions).
    pub equations: Vec<Id>,
    /// M_u.
    pub mass_matrix: Vec<Vec<Id>>,
    /// f_u.
    pub forcing: Vec<Id>,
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
    Ok(MinimalForm {
        independent: independent.to_vec(),
        dependent_rates,
        equations: minimal,
        mass_matrix: mass,
        forcing,
    })
}
