//! Hamilton's form of the equations for the methods that need it: the state
//! (q, p) with p = ∂L/∂q̇ = M q̇ + b, its rates q̇ = M⁻¹ (p − b) and
//! ṗ = ∂L/∂q + Q, and the nonconservative power beside them. A Runge–Kutta
//! method is symplectic in these variables (Gauss–Legendre is), not in (q, q̇)
//! when M depends on q. Compiled only for models with that form: no
//! constraints (their multipliers are unknowns beside q̈), no Coulomb friction
//! (its forces depend on q̈), and the dense equations derived.

use crate::bind::Binder;
use crate::error::SetupError;
use crate::linalg::lu_solve;
use crate::program::Program;
use crate::slots::Slots;
use mech::{Derivation, Model};
use sym::Id;

/// The programs of Hamilton's form.
pub(crate) struct Canonical {
    n: usize,
    slots: Slots,
    /// M(q, t) row-major, then p(q, q̇, t).
    mass_momenta: Program,
    /// ṗ = ∂L/∂q + Q in (q, q̇, t), then the nonconservative power.
    rates: Program,
}

/// One thread's registers and scratch for [`Canonical`].
pub(crate) struct CanonicalScratch {
    mass_momenta: Vec<f64>,
    rates: Vec<f64>,
    out_mass: Vec<f64>,
    out_rates: Vec<f64>,
    perm: Vec<usize>,
}

impl Canonical {
    /// Compiles Hamilton's form of `d`, `None` where the model has none.
    pub(crate) fn compile(
        model: &mut Model,
        d: &Derivation,
        binder: &Binder,
        power: Id,
        tree_only: bool,
    ) -> Result<Option<Canonical>, SetupError> {
        if tree_only || mech::hamiltonian_form_blocked(model, d).is_some() {
            return Ok(None);
        }
        let n = model.coordinates.len();
        let mut mass_momenta: Vec<Id> = d.mass_matrix.iter().flatten().copied().collect();
        mass_momenta.extend(d.terms.iter().map(|t| t.momentum));
        let mut rates: Vec<Id> = (0..n)
            .map(|i| {
                model
                    .cx
                    .add2(d.terms[i].coordinate_derivative, d.generalized_forces[i])
            })
            .collect();
        rates.push(power);
        Ok(Some(Canonical {
            n,
            slots: binder.layout,
            mass_momenta: binder.compile(model, "the momenta", mass_momenta, vec![])?,
            rates: binder.compile(model, "the momenta's rates", rates, vec![])?,
        }))
    }

    /// Registers for one thread.
    pub(crate) fn scratch(&self) -> CanonicalScratch {
        CanonicalScratch {
            mass_momenta: self.mass_momenta.registers(),
            rates: self.rates.registers(),
            out_mass: vec![0.0; self.n * self.n + self.n],
            out_rates: vec![0.0; self.n + 1],
            perm: vec![0; self.n],
        }
    }

    /// p at the state the inputs hold.
    pub(crate) fn momenta(&self, s: &mut CanonicalScratch, inputs: &[f64], p: &mut [f64]) {
        self.mass_momenta
            .eval(inputs, &mut s.mass_momenta, &mut s.out_mass);
        p.copy_from_slice(&s.out_mass[self.n * self.n..]);
    }

    /// q̇, ṗ and the nonconservative power at (t, q, p): `inputs` hold t and q
    /// (their rates are overwritten with q̇); `None` when M is singular there.
    pub(crate) fn rates(
        &self,
        s: &mut CanonicalScratch,
        inputs: &mut [f64],
        p: &[f64],
        qd: &mut [f64],
        pdot: &mut [f64],
    ) -> Option<f64> {
        let (n, slots) = (self.n, self.slots);
        for i in 0..n {
            inputs[slots.qd(i)] = 0.0;
        }
        self.mass_momenta
            .eval(inputs, &mut s.mass_momenta, &mut s.out_mass);
        // q̇ = M⁻¹ (p − b), b the momenta at rest
        for i in 0..n {
            qd[i] = p[i] - s.out_mass[n * n + i];
        }
        lu_solve(&mut s.out_mass[..n * n], n, qd, &mut s.perm).ok()?;
        for i in 0..n {
            inputs[slots.qd(i)] = qd[i];
        }
        self.rates.eval(inputs, &mut s.rates, &mut s.out_rates);
        pdot.copy_from_slice(&s.out_rates[..n]);
        Some(s.out_rates[n])
    }
}
