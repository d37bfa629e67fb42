//! What a derivation produces, in the order a textbook shows it: data only (the
//! algorithms that fill it are in `derive`, `constraints`, `friction`, …).

use crate::element::Load;
use crate::geometry::{vector, Vec3};
use crate::motion::BodyKinematics;
use crate::parts::{ConstraintForce, ConstraintKind, ContactPoint, Origin};
use sym::{Id, SymId};

/// The three Lagrange terms of one coordinate.
#[derive(Clone, Debug)]
pub struct LagrangeTerms {
    /// ∂L/∂q̇ᵢ
    pub momentum: Id,
    /// d/dt ∂L/∂q̇ᵢ
    pub momentum_rate: Id,
    /// ∂L/∂qᵢ
    pub coordinate_derivative: Id,
}

/// The reaction at a joint: the force its parent exerts on its child.
#[derive(Clone, Debug)]
pub struct Reaction {
    /// Index into the model's joints.
    pub joint: usize,
    /// In (q, q̇, q̈, t).
    pub force: Vec3,
    /// In (q, q̇, t) after eliminating q̈ with the equations of motion; filled by
    /// [`eliminate_accelerations`](crate::eliminate_accelerations) for systems of
    /// at most [`MAX_SYMBOLIC_SOLVE`](crate::linsolve::MAX_SYMBOLIC_SOLVE)
    /// coordinates.
    pub eliminated: Option<Vec3>,
}

/// The sticking condition of one friction joint.
#[derive(Clone, Debug)]
pub struct Holding {
    /// τ: the effort (moment in a pin, force in a slider) the locked joint must
    /// transmit to the child.
    pub moment: Id,
    /// N while locked.
    pub normal: Id,
    /// q̈ while locked.
    pub accelerations: Vec<Id>,
}

/// One friction joint in its sliding modes.
#[derive(Clone, Debug)]
pub struct FrictionMode {
    /// Index into the model's frictions.
    pub friction: usize,
    /// Index into the model's joints.
    pub joint: usize,
    /// The symbol s of the sliding direction.
    pub direction: SymId,
    /// w: the joint's relative rate (ω_rel in a pin, the sliding speed in a slider).
    pub relative_rate: Id,
    /// N in (q, q̇, q̈, t): R·u, or |R⊥| for the resultant models.
    pub normal: Id,
    /// For the resultant models, the symbol standing for |R⊥| in the equations
    /// (it is not linear in q̈, so it stays an unknown solved with them).
    pub normal_symbol: Option<SymId>,
    /// The friction effort on the relative motion in a sliding mode: −μ e s N (pin)
    /// or −μ s N (slider).
    pub moment: Id,
    /// Its generalized force on each coordinate.
    pub generalized_force: Vec<Id>,
    /// Sticking condition, when small enough to solve symbolically.
    pub holding: Option<Holding>,
}

/// Everything the derivation produced, in the order a textbook shows it.
#[derive(Clone, Debug)]
pub struct Derivation {
    /// Positions, velocities and accelerations of every body.
    pub kinematics: Vec<BodyKinematics>,
    /// Kinetic energy of each body.
    pub body_kinetic_energies: Vec<Id>,
    /// T.
    pub kinetic_energy: Id,
    /// V.
    pub potential_energy: Id,
    /// L = T − V.
    pub lagrangian: Id,
    /// Lagrange terms per coordinate.
    pub terms: Vec<LagrangeTerms>,
    /// Qᵢ per coordinate (friction included; may contain q̈ through a reaction).
    pub generalized_forces: Vec<Id>,
    /// Eᵢ = d/dt ∂L/∂q̇ᵢ − ∂L/∂qᵢ − Qᵢ; the equations of motion are Eᵢ = 0.
    pub equations: Vec<Id>,
    /// M(q) in M q̈ = f.
    pub mass_matrix: Vec<Vec<Id>>,
    /// f(q, q̇, t).
    pub forcing: Vec<Id>,
    /// Reactions at every joint.
    pub reactions: Vec<Reaction>,
    /// Coulomb friction at joints, in sliding modes, with the sticking condition.
    pub frictions: Vec<FrictionMode>,
    /// Is M symmetric (it is without friction)?
    pub symmetric: bool,
    /// The constraints with their velocity and acceleration forms; the equations
    /// of motion are then M q̈ + Aᵀ λ = f.
    pub constraints: Vec<ConstraintForm>,
    /// The equations in independent coordinates, the multipliers eliminated,
    /// when asked for ([`crate::constraints::eliminate_dependent`]).
    pub minimal: Option<MinimalForm>,
    /// The unilateral contacts with their velocity and acceleration forms and
    /// their impact law; in resting contact the equations are M q̈ = f + Jᵀ λ.
    pub contacts: Vec<ContactForm>,
    /// The normal force of each rolling contact whose wheel carries no other
    /// contact and hangs from no joint, by Newton's law on the wheel's subtree.
    pub normals: Vec<RollingNormal>,
}

/// The ground's force on a rolling wheel along the plane's normal (its part in
/// the plane is the contact's multipliers): N = n·(Σ m a − Σ F), over the
/// wheel and the bodies it carries, in (q, q̇, q̈, t).
#[derive(Clone, Debug)]
pub struct RollingNormal {
    /// The rolling contact, by index into `Model::rolling`.
    pub rolling: usize,
    /// N.
    pub force: Id,
}

impl Derivation {
    /// Whether Lagrange's equations were derived: false for the energies alone
    /// ([`crate::derive_energies`]: the kinematics, V and the generalized
    /// forces, what the recursive right-hand side of a long tree needs).
    ///
    /// ```
    /// let mut model = mech::Model::new("p");
    /// let x = model.coordinate("x");
    /// let zero = model.cx.zero();
    /// let one = model.cx.one();
    /// model.add_particle("p", one, [x, zero]);
    /// assert!(mech::derive(&mut model).unwrap().has_equations());
    /// assert!(!mech::derive_energies(&mut model).unwrap().has_equations());
    /// ```
    pub fn has_equations(&self) -> bool {
        self.equations.len() == self.generalized_forces.len()
    }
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
    /// Where its force acts (see [`Constraint::forces`](crate::Constraint::forces)).
    pub forces: Vec<ConstraintForce>,
    /// The statement it came from.
    pub origin: Option<Origin>,
}

impl ConstraintForm {
    /// The loads its force applies, with the multiplier as the unknown: −λ·u on
    /// each body it acts on.
    pub fn loads(&self, cx: &mut sym::Context) -> Vec<Load> {
        let lambda = cx.sym(self.multiplier);
        let minus = cx.neg(lambda);
        self.forces
            .iter()
            .map(|f| Load::Force {
                body: Some(f.body),
                point: f.point,
                force: vector::scale(cx, minus, f.direction),
            })
            .collect()
    }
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

/// A unilateral contact g(q, t) ≥ 0 in the forms the impact law, the resting
/// contact and the simulator use: its normal velocity ġ = J q̇ + b, its normal
/// acceleration g̈ = J q̈ + c. Its force on the coordinates is Jᵀ λ (λ ≥ 0), its
/// impulse Jᵀ Λ (Λ ≥ 0).
#[derive(Clone, Debug)]
pub struct ContactForm {
    /// The contact's name.
    pub name: String,
    /// g(q, t) ≥ 0.
    pub gap: Id,
    /// J = ∂ġ/∂q̇, in coordinate order.
    pub jacobian: Vec<Id>,
    /// ġ = J q̇ + b, the normal velocity.
    pub velocity: Id,
    /// b.
    pub velocity_rest: Id,
    /// c in g̈ = J q̈ + c.
    pub acceleration_rest: Id,
    /// Newton's coefficient of restitution e.
    pub restitution: Id,
    /// Coulomb's coefficient μ, with friction.
    pub friction: Option<Id>,
    /// With friction, the tangential velocity's forms.
    pub tangent: Option<TangentForm>,
    /// λ, the normal force in resting contact.
    pub multiplier: SymId,
    /// Λ, the normal impulse.
    pub impulse: SymId,
    /// Where its force acts (a point against a surface), if it acts at a point.
    pub point: Option<ContactPoint>,
    /// The impact of this contact alone, solved, for systems small enough to
    /// solve symbolically.
    pub impact: Option<ImpactLaw>,
    /// The statement it came from.
    pub origin: Option<Origin>,
}

/// The tangential velocity of a contact with friction, v_t = J_t q̇ + b_t (the
/// relative velocity of the contact point along the tangent), and its rate
/// v̇_t = J_t q̈ + c_t.
#[derive(Clone, Debug)]
pub struct TangentForm {
    /// J_t.
    pub jacobian: Vec<Id>,
    /// v_t.
    pub velocity: Id,
    /// b_t.
    pub velocity_rest: Id,
    /// c_t.
    pub acceleration_rest: Id,
    /// λ_t, the tangential (friction) force.
    pub multiplier: SymId,
    /// Λ_t, the tangential impulse.
    pub impulse: SymId,
}

/// The impact of one contact alone (no friction), from Lagrange's equations
/// integrated over the impact, M(q) (q̇⁺ − q̇⁻) = Jᵀ Λ, with Newton's law
/// v⁺ = −e v⁻: every expression in the rates just before the impact (q̇ = q̇⁻).
#[derive(Clone, Debug)]
pub struct ImpactLaw {
    /// M⁻¹ Jᵀ: the jump of the rates per unit impulse.
    pub rate_jump: Vec<Id>,
    /// W = J M⁻¹ Jᵀ, the inverse of the mass the contact point has along its normal.
    pub inverse_mass: Id,
    /// Λ = −(1 + e) v⁻ / W.
    pub impulse: Id,
    /// q̇⁺ = q̇⁻ + M⁻¹ Jᵀ Λ.
    pub rates_after: Vec<Id>,
    /// T⁻ − T⁺ = (1 + e) v⁻ ((1 − e) v⁻ − 2 b) / (2 W): (1 − e²) v⁻²/(2 W) for a
    /// surface at rest.
    pub energy_lost: Id,
}
