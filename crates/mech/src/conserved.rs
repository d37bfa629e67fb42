//! Conserved quantities found and proved from the derivation: the momentum of
//! each cyclic coordinate (∂L/∂q = 0, no generalized force and no constraint
//! force along it, so ṗ = ∂L/∂q + Q = 0), and the Jacobi integral
//! h = Σ q̇ᵢ ∂L/∂q̇ᵢ − L, whose rate is −∂L/∂t + Σ Qᵢ q̇ᵢ plus the power of the
//! constraint forces: conserved when L does not depend on t, the generalized
//! forces do no work and no constraint moves with t. Writing T = T₂ + T₁ + T₀
//! by degree in the rates, h = T₂ − T₀ + V: it is the energy T + V exactly
//! when T₁ = T₀ = 0.

use crate::derivation::Derivation;
use crate::hamilton::{depends_on_time, momentum_symbol};
use crate::model::Model;
use sym::{Id, SymId};

/// Why a quantity is conserved.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Reason {
    /// The momentum of a cyclic coordinate: ∂L/∂q = 0 and Q = 0 (and no
    /// constraint acts along q).
    Cyclic {
        /// The coordinate's index.
        coordinate: usize,
    },
    /// The Jacobi integral: L does not depend on t, Σ Qᵢ q̇ᵢ = 0 and no
    /// constraint moves with t.
    Jacobi {
        /// Are the generalized forces all zero (else they are there but do no
        /// work, as gyroscopic forces)?
        no_forces: bool,
    },
}

/// How the Jacobi integral compares with the energy.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Energy {
    /// h = T + V: T is a quadratic form in the rates.
    Equal,
    /// h = T₂ − T₀ + V ≠ T + V: T has parts of degree 1 and 0 in the rates
    /// (the positions depend on t explicitly).
    Differs {
        /// T₁, the part of T linear in the rates.
        linear: Id,
        /// T₀, the part of T without rates.
        rest: Id,
    },
}

/// One conserved quantity.
#[derive(Clone, Debug)]
pub struct ConservedQuantity {
    /// Its name: `p_<q>` for a momentum, `h` for the Jacobi integral.
    pub name: String,
    /// The momentum's symbol, for a cyclic coordinate.
    pub symbol: Option<SymId>,
    /// Its value in (q, q̇, t).
    pub expression: Id,
    /// Why it is conserved.
    pub reason: Reason,
}

/// Why the Jacobi integral is not conserved.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum NotConserved {
    /// L depends on t explicitly (or through an input): ∂L/∂t.
    ExplicitTime {
        /// ∂L/∂t (0 when the dependence is through an input).
        rate: Id,
    },
    /// The generalized forces do work: Σ Qᵢ q̇ᵢ.
    Power {
        /// Σ Qᵢ q̇ᵢ.
        power: Id,
    },
    /// A constraint moves with t (its velocity form has b ≠ 0 or an input).
    MovingConstraint {
        /// The constraint's name.
        name: String,
    },
    /// Coulomb friction in a joint dissipates energy while it slides.
    Friction {
        /// The joint's name.
        joint: String,
    },
}

/// The Jacobi integral of a derivation, whether conserved or not.
#[derive(Clone, Debug)]
pub struct Jacobi {
    /// h = Σ q̇ᵢ ∂L/∂q̇ᵢ − L in (q, q̇, t).
    pub expression: Id,
    /// T₂, T₁, T₀: T by degree in the rates.
    pub kinetic_parts: [Id; 3],
    /// How it compares with T + V.
    pub energy: Energy,
    /// Why it is not conserved, when it is not.
    pub obstruction: Option<NotConserved>,
}

/// Why a coordinate is not cyclic.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum NotCyclic {
    /// ∂L/∂q ≠ 0.
    InLagrangian(Id),
    /// Q ≠ 0.
    Force(Id),
    /// A constraint's force acts along it.
    Constraint(String),
    /// The Coulomb friction in this joint acts along it.
    Friction(String),
}

/// What the derivation conserves, with the proofs.
#[derive(Clone, Debug)]
pub struct Conserved {
    /// Every quantity found conserved: the cyclic momenta in coordinate order,
    /// then h.
    pub quantities: Vec<ConservedQuantity>,
    /// Per coordinate, why it is not cyclic (`None` where it is).
    pub not_cyclic: Vec<Option<NotCyclic>>,
    /// The Jacobi integral.
    pub jacobi: Jacobi,
}

impl Conserved {
    /// The indices of the cyclic coordinates.
    pub fn cyclic(&self) -> Vec<usize> {
        (0..self.not_cyclic.len())
            .filter(|&i| self.not_cyclic[i].is_none())
            .collect()
    }
}

/// Why coordinate `i` is not cyclic, `None` when it is.
fn not_cyclic(model: &mut Model, d: &Derivation, i: usize) -> Option<NotCyclic> {
    let dl = d.terms[i].coordinate_derivative;
    let dl = model.expand_definitions(dl);
    if !model.cx.is_zero(dl) {
        return Some(NotCyclic::InLagrangian(d.terms[i].coordinate_derivative));
    }
    let q = model.expand_definitions(d.generalized_forces[i]);
    if !model.cx.is_zero(q) {
        return Some(NotCyclic::Force(d.generalized_forces[i]));
    }
    if let Some(f) = d
        .frictions
        .iter()
        .find(|f| !model.cx.is_zero(f.generalized_force[i]))
    {
        return Some(NotCyclic::Friction(model.joints[f.joint].name.clone()));
    }
    d.constraints
        .iter()
        .find(|c| !model.cx.is_zero(c.jacobian[i]))
        .map(|c| NotCyclic::Constraint(c.name.clone()))
}

/// T₂, T₁, T₀: the parts of `t` of degree 2, 1 and 0 in the rates.
fn by_degree(model: &mut Model, t: Id) -> [Id; 3] {
    let zero = model.cx.zero();
    let rates = model.velocities();
    let at_rest: Vec<(SymId, Id)> = rates.iter().map(|&v| (v, zero)).collect();
    let t0 = model.cx.substitute(t, &at_rest);
    let t0 = model.cx.simplify(t0);
    let linear: Vec<Id> = rates
        .iter()
        .map(|&v| {
            let dv = model.cx.diff(t, v);
            let dv = model.cx.substitute(dv, &at_rest);
            let vs = model.cx.sym(v);
            model.cx.mul2(dv, vs)
        })
        .collect();
    let t1 = model.cx.add(&linear);
    let t1 = model.cx.simplify(t1);
    let rest = model.cx.add2(t1, t0);
    let t2 = model.cx.sub(t, rest);
    [model.cx.simplify(t2), t1, t0]
}

/// The Jacobi integral of `d` and why it is or is not conserved.
fn jacobi(model: &mut Model, d: &Derivation) -> Jacobi {
    let terms: Vec<Id> = model
        .coordinates
        .clone()
        .iter()
        .zip(&d.terms)
        .map(|(c, t)| {
            let v = model.cx.sym(c.velocity);
            model.cx.mul2(v, t.momentum)
        })
        .collect();
    let sum = model.cx.add(&terms);
    let h = model.cx.sub(sum, d.lagrangian);
    let expression = model.cx.simplify(h);
    let kinetic_parts = by_degree(model, d.kinetic_energy);
    let [_, t1, t0] = kinetic_parts;
    let energy = if model.cx.is_zero(t1) && model.cx.is_zero(t0) {
        Energy::Equal
    } else {
        Energy::Differs {
            linear: t1,
            rest: t0,
        }
    };
    let obstruction = obstruction(model, d);
    Jacobi {
        expression,
        kinetic_parts,
        energy,
        obstruction,
    }
}

/// Why h is not conserved, `None` when it is.
fn obstruction(model: &mut Model, d: &Derivation) -> Option<NotConserved> {
    if depends_on_time(model, d.lagrangian) {
        let t = model.cx.time();
        let dt = model.cx.diff(d.lagrangian, t);
        return Some(NotConserved::ExplicitTime {
            rate: model.cx.simplify(dt),
        });
    }
    if let Some(f) = d.frictions.first() {
        return Some(NotConserved::Friction {
            joint: model.joints[f.joint].name.clone(),
        });
    }
    let power: Vec<Id> = model
        .coordinates
        .clone()
        .iter()
        .zip(&d.generalized_forces)
        .map(|(c, &q)| {
            let v = model.cx.sym(c.velocity);
            model.cx.mul2(q, v)
        })
        .collect();
    let power = model.cx.add(&power);
    let power = model.cx.simplify(power);
    let expanded = model.expand_definitions(power);
    if !model.cx.is_zero(expanded) || depends_on_time(model, power) {
        return Some(NotConserved::Power { power });
    }
    for c in &d.constraints {
        let rest = model.expand_definitions(c.velocity_rest);
        if !model.cx.is_zero(rest) || depends_on_time(model, c.velocity) {
            return Some(NotConserved::MovingConstraint {
                name: c.name.clone(),
            });
        }
    }
    None
}

/// The conserved quantities of `d`: the cyclic coordinates' momenta and the
/// Jacobi integral, each with its reason.
///
/// ```
/// // a particle on a frictionless turntable of radius-free polar coordinates:
/// // phi is cyclic, and with no time in L the Jacobi integral is the energy
/// let mut model = mech::Model::new("polar");
/// model.coordinate("r");
/// model.coordinate("phi");
/// let x = model.cx.parse("r*cos(phi)").unwrap();
/// let y = model.cx.parse("r*sin(phi)").unwrap();
/// let m = model.cx.parse("m").unwrap();
/// model.add_particle("p", m, [x, y]);
/// let d = mech::derive(&mut model).unwrap();
/// let c = mech::conserved(&mut model, &d);
/// assert_eq!(c.cyclic(), vec![1]);
/// let names: Vec<&str> = c.quantities.iter().map(|q| q.name.as_str()).collect();
/// assert_eq!(names, ["p_phi", "h"]);
/// assert_eq!(c.jacobi.energy, mech::Energy::Equal);
/// ```
pub fn conserved(model: &mut Model, d: &Derivation) -> Conserved {
    let n = model.coordinates.len().min(d.terms.len());
    let not_cyclic: Vec<Option<NotCyclic>> = (0..n).map(|i| not_cyclic(model, d, i)).collect();
    let mut quantities = Vec::new();
    for (i, why) in not_cyclic.iter().enumerate() {
        if why.is_none() {
            let s = momentum_symbol(model, i);
            quantities.push(ConservedQuantity {
                name: model.cx.symbol(s).name.clone(),
                symbol: Some(s),
                expression: d.terms[i].momentum,
                reason: Reason::Cyclic { coordinate: i },
            });
        }
    }
    let jacobi = jacobi(model, d);
    if jacobi.obstruction.is_none() {
        let no_forces = d.generalized_forces.iter().all(|&q| model.cx.is_zero(q));
        quantities.push(ConservedQuantity {
            name: "h".into(),
            symbol: None,
            expression: jacobi.expression,
            reason: Reason::Jacobi { no_forces },
        });
    }
    Conserved {
        quantities,
        not_cyclic,
        jacobi,
    }
}
