//! Where each quantity sits in the input vector every compiled program reads:
//! `[t | q | q̇ | q̈ | s | N | λ | λ_c | p]` — time, the coordinates, their rates
//! and accelerations, the sliding directions and normal-force magnitudes of the
//! friction joints, the constraints' multipliers, the contacts' normal and
//! tangential forces, and the parameters left free (given per run instead of
//! folded into the programs).

use std::ops::Range;

/// The layout of a system's program inputs.
///
/// ```
/// let s = sim::Slots { coordinates: 2, frictions: 1, multipliers: 1, contacts: 1, parameters: 1 };
/// assert_eq!(sim::Slots::TIME, 0);
/// assert_eq!((s.q(0), s.qd(0), s.qdd(1)), (1, 3, 6));
/// assert_eq!((s.direction(0), s.normal(0), s.multiplier(0)), (7, 8, 9));
/// assert_eq!((s.contact_force(0), s.contact_friction(0), s.parameter(0)), (10, 11, 12));
/// assert_eq!(s.len(), 13);
/// assert_eq!(s.state(), 1..5);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Slots {
    /// Number of coordinates n.
    pub coordinates: usize,
    /// Number of friction joints.
    pub frictions: usize,
    /// Number of constraint multipliers.
    pub multipliers: usize,
    /// Number of contacts (two slots each: the normal and the tangential force).
    pub contacts: usize,
    /// Number of free parameters.
    pub parameters: usize,
}

impl Slots {
    /// The slot of time.
    pub const TIME: usize = 0;

    /// Coordinate `i`.
    pub fn q(&self, i: usize) -> usize {
        1 + i
    }

    /// The rate of coordinate `i`.
    pub fn qd(&self, i: usize) -> usize {
        1 + self.coordinates + i
    }

    /// The acceleration of coordinate `i`.
    pub fn qdd(&self, i: usize) -> usize {
        1 + 2 * self.coordinates + i
    }

    /// The state (q, q̇): the slots an ODE state vector's first 2n entries fill.
    pub fn state(&self) -> Range<usize> {
        1..1 + 2 * self.coordinates
    }

    /// The accelerations q̈.
    pub fn accelerations(&self) -> Range<usize> {
        self.qdd(0)..self.qdd(self.coordinates)
    }

    /// The sliding direction (±1, 0 when stuck) of friction joint `j`.
    pub fn direction(&self, j: usize) -> usize {
        1 + 3 * self.coordinates + j
    }

    /// The sliding directions of every friction joint.
    pub fn directions(&self) -> Range<usize> {
        self.direction(0)..self.direction(self.frictions)
    }

    /// The normal-force magnitude of friction joint `j` (journal bearing).
    pub fn normal(&self, j: usize) -> usize {
        1 + 3 * self.coordinates + self.frictions + j
    }

    /// The multiplier of constraint `k`.
    pub fn multiplier(&self, k: usize) -> usize {
        1 + 3 * self.coordinates + 2 * self.frictions + k
    }

    /// The multipliers of every constraint.
    pub fn multipliers(&self) -> Range<usize> {
        self.multiplier(0)..self.multiplier(self.multipliers)
    }

    /// The normal force λ of contact `k`.
    pub fn contact_force(&self, k: usize) -> usize {
        1 + 3 * self.coordinates + 2 * self.frictions + self.multipliers + 2 * k
    }

    /// The tangential (friction) force λ_t of contact `k`.
    pub fn contact_friction(&self, k: usize) -> usize {
        self.contact_force(k) + 1
    }

    /// Free parameter `p`.
    pub fn parameter(&self, p: usize) -> usize {
        1 + 3 * self.coordinates + 2 * self.frictions + self.multipliers + 2 * self.contacts + p
    }

    /// The free parameters.
    pub fn parameters(&self) -> Range<usize> {
        self.parameter(0)..self.parameter(self.parameters)
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.parameter(self.parameters)
    }

    /// Never: time is always a slot.
    pub fn is_empty(&self) -> bool {
        false
    }
}
