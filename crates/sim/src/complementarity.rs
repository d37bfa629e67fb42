//! The small complementarity problems of contacts, solved exactly by
//! enumerating their modes: which of the contacts that touch carry a force (or
//! an impulse), and with friction whether each sticks or slides which way.
//!
//! The same problem serves the impact (velocity level: the unknowns are the
//! rates' jump Δq̇ and the impulses) and resting contact (acceleration level:
//! q̈ and the forces):
//!
//! ```text
//! M x + Aᵀ λ − Σ_closed Gₖᵀ zₖ = b        (λ: the constraints', z: the contacts')
//! A x = a
//! Jₖ x = rₖ                               for a closed contact (and J_t,k x = r_t,k stuck)
//! ```
//!
//! with Gₖ = Jₖ for a contact without friction or stuck (then a second column
//! J_t,k carries its tangential force), Gₖ = Jₖ − μ s J_t,k sliding in the
//! direction s. A mode is consistent when an open contact does not close
//! (Jₖ x − rₖ ≥ 0: v⁺ + e v⁻ ≥ 0 at an impact, g̈ ≥ 0 at rest), a closed one
//! pushes (zₖ ≥ 0), a stuck one stays in its friction cone (|z_t| ≤ μ zₖ) and a
//! sliding one moves the way its friction assumes. For the frictionless problem
//! this is the linear complementarity problem w = W z + q, w, z ≥ 0, wᵀz = 0 of
//! Newton's law with W = J M⁻¹ Jᵀ positive semidefinite; its solution exists
//! and the velocities it gives are unique, and a solution exists whose active
//! rows are independent (the impulse Gᵀ z fixes w, so dependent active rows can
//! be traded off until they are not), which is why the nonsingular active sets
//! alone are searched. Enumerating them is exact — every candidate is a linear
//! solve, every consistency test a sign — and for the few contacts that touch
//! at one instant (2^m sets without friction, 4^m with, m ≤ [`MAX_TOUCHING`])
//! cheaper than a pivoting method's bookkeeping; Lemke's method would be the
//! choice for many more. Candidates are tried in a fixed order (open before
//! closed, stuck before sliding), so that where friction leaves the problem
//! more than one solution the same one is always taken.

use crate::linalg::lu_solve;

/// Most contacts that may touch at one instant.
pub const MAX_TOUCHING: usize = 8;

/// What one contact does in a mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Choice {
    /// No force: the gap opens (or stays open).
    Open,
    /// A normal force and, with friction, stuck (its tangential velocity held).
    Closed,
    /// A normal force, sliding in direction ±1 against friction.
    Slide(i8),
}

/// One touching contact's part of a problem.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Touching<'a> {
    /// J (n).
    pub normal: &'a [f64],
    /// J_t (n), with friction.
    pub tangent: Option<&'a [f64]>,
    /// r: the value J x takes when closed.
    pub rn: f64,
    /// r_t: the value J_t x takes when stuck.
    pub rt: f64,
    /// μ.
    pub mu: f64,
    /// Already sliding (resting contact with a tangential velocity): its
    /// direction is that velocity's, whatever its acceleration; a sliding
    /// choice is tested only when the contact starts to slide (at an impact,
    /// or from rest).
    pub moving: bool,
}

/// A contact's candidate choices, in the order they are tried.
#[derive(Clone, Debug)]
pub(crate) struct Allowed(pub Vec<Choice>);

impl Allowed {
    /// Every choice of a contact (with friction: stuck or sliding either way).
    pub fn all(frictional: bool) -> Allowed {
        if frictional {
            Allowed(vec![
                Choice::Open,
                Choice::Closed,
                Choice::Slide(1),
                Choice::Slide(-1),
            ])
        } else {
            Allowed(vec![Choice::Open, Choice::Closed])
        }
    }
}

/// The problem's fixed parts.
pub(crate) struct Problem<'a> {
    /// Number of coordinates.
    pub n: usize,
    /// M (n × n, rows first).
    pub mass: &'a [f64],
    /// b.
    pub rhs: &'a [f64],
    /// A (m × n) and a (m) of the bilateral constraints.
    pub constraints: (&'a [f64], &'a [f64]),
    /// The touching contacts.
    pub touching: &'a [Touching<'a>],
}

/// A consistent mode and its solution.
#[derive(Clone, Debug, Default)]
pub(crate) struct Solution {
    /// Each touching contact's choice.
    pub choices: Vec<Choice>,
    /// x (n).
    pub x: Vec<f64>,
    /// Each contact's normal and tangential force (or impulse).
    pub force: Vec<(f64, f64)>,
}

/// Preallocated room for the solves.
pub(crate) struct Scratch {
    matrix: Vec<f64>,
    rhs: Vec<f64>,
    perm: Vec<usize>,
}

impl Scratch {
    /// For n coordinates, m constraints and k contacts.
    pub fn new(n: usize, m: usize, k: usize) -> Scratch {
        let size = n + m + 2 * k.min(MAX_TOUCHING);
        Scratch {
            matrix: vec![0.0; size * size],
            rhs: vec![0.0; size],
            perm: vec![0; size],
        }
    }
}

/// Why no mode was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum NoMode {
    /// More contacts touch than [`MAX_TOUCHING`].
    TooMany,
    /// No candidate is consistent.
    Inconsistent,
}

/// The first consistent mode, trying every combination of the `allowed`
/// choices (one list per touching contact) in order.
pub(crate) fn solve(p: &Problem, allowed: &[Allowed], s: &mut Scratch) -> Result<Solution, NoMode> {
    let k = p.touching.len();
    if k > MAX_TOUCHING {
        return Err(NoMode::TooMany);
    }
    let mut index = vec![0usize; k];
    let mut choices = vec![Choice::Open; k];
    loop {
        for (c, (&i, a)) in choices.iter_mut().zip(index.iter().zip(allowed)) {
            *c = a.0[i];
        }
        if let Some(sol) = attempt(p, &choices, s) {
            return Ok(sol);
        }
        // the next combination, the last contact's choice changing fastest
        let mut d = k;
        loop {
            if d == 0 {
                return Err(NoMode::Inconsistent);
            }
            d -= 1;
            index[d] += 1;
            if index[d] < allowed[d].0.len() {
                break;
            }
            index[d] = 0;
        }
    }
}

/// The relative tolerance of the consistency tests (round-off of a small solve).
const TOLERANCE: f64 = 1e-9;

/// Solves the mode `choices` and tests it; `None` when singular or inconsistent.
fn attempt(p: &Problem, choices: &[Choice], s: &mut Scratch) -> Option<Solution> {
    let n = p.n;
    let (a, a_rhs) = p.constraints;
    let mc = a_rhs.len();
    let stuck = |k: usize| choices[k] == Choice::Closed && p.touching[k].tangent.is_some();
    let rows: usize = (0..choices.len())
        .map(|k| match choices[k] {
            Choice::Open => 0,
            _ if stuck(k) => 2,
            _ => 1,
        })
        .sum();
    let size = n + mc + rows;
    let (m, rhs) = (&mut s.matrix[..size * size], &mut s.rhs[..size]);
    m.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..n {
        m[i * size..i * size + n].copy_from_slice(&p.mass[i * n..i * n + n]);
        rhs[i] = p.rhs[i];
    }
    for c in 0..mc {
        let row = n + c;
        for i in 0..n {
            m[i * size + row] = a[c * n + i];
            m[row * size + i] = a[c * n + i];
        }
        rhs[row] = a_rhs[c];
    }
    let mut row = n + mc;
    for (k, t) in p.touching.iter().enumerate() {
        let slide = match choices[k] {
            Choice::Open => continue,
            Choice::Closed => 0.0,
            Choice::Slide(s) => f64::from(s),
        };
        for i in 0..n {
            let along = t.tangent.map_or(0.0, |jt| jt[i]);
            m[i * size + row] = -(t.normal[i] - t.mu * slide * along);
            m[row * size + i] = t.normal[i];
        }
        rhs[row] = t.rn;
        row += 1;
        if let (true, Some(jt)) = (stuck(k), t.tangent) {
            for i in 0..n {
                m[i * size + row] = -jt[i];
                m[row * size + i] = jt[i];
            }
            rhs[row] = t.rt;
            row += 1;
        }
    }
    lu_solve(m, size, rhs, &mut s.perm[..size]).ok()?;
    if rhs.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let x = rhs[..n].to_vec();
    let dot = |u: &[f64]| -> f64 { u.iter().zip(&x).map(|(a, b)| a * b).sum() };
    let mut force = Vec::with_capacity(choices.len());
    let mut row = n + mc;
    for (k, t) in p.touching.iter().enumerate() {
        let (zn, zt) = match choices[k] {
            Choice::Open => (0.0, 0.0),
            Choice::Closed if stuck(k) => {
                row += 2;
                (rhs[row - 2], rhs[row - 1])
            }
            Choice::Closed => {
                row += 1;
                (rhs[row - 1], 0.0)
            }
            Choice::Slide(s) => {
                row += 1;
                (rhs[row - 1], -t.mu * f64::from(s) * rhs[row - 1])
            }
        };
        force.push((zn, zt));
    }
    // the scales the tests are relative to
    let z_scale = force
        .iter()
        .fold(0.0f64, |m, &(a, b)| m.max(a.abs()).max(b.abs()));
    // the normal and the tangential velocities each on their own scale: a
    // ball's last bounces, 1e-10 m/s, must not pass for zero beside its sliding
    let normal_scale = p
        .touching
        .iter()
        .fold(0.0f64, |m, t| m.max(t.rn.abs()).max(dot(t.normal).abs()));
    let tangent_scale = p.touching.iter().fold(0.0f64, |m, t| {
        m.max(t.tangent.map_or(0.0, |jt| dot(jt).abs().max(t.rt.abs())))
    });
    let tol_z = TOLERANCE * z_scale.max(f64::MIN_POSITIVE);
    let (tol_w, tol_t) = (
        TOLERANCE * normal_scale.max(f64::MIN_POSITIVE),
        TOLERANCE * tangent_scale.max(f64::MIN_POSITIVE),
    );
    for (k, t) in p.touching.iter().enumerate() {
        let (zn, zt) = force[k];
        let consistent = match choices[k] {
            Choice::Open => dot(t.normal) - t.rn >= -tol_w,
            Choice::Closed => zn >= -tol_z && (!stuck(k) || zt.abs() <= t.mu * zn + tol_z),
            Choice::Slide(s) => {
                zn >= -tol_z
                    && (t.moving
                        || t.tangent
                            .is_none_or(|jt| f64::from(s) * (dot(jt) - t.rt) >= -tol_t))
            }
        };
        if !consistent {
            return None;
        }
    }
    Some(Solution {
        choices: choices.to_vec(),
        x,
        force,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit mass above two floors at once (a particle in a corner): pushed
    /// down-left it closes both; hand-solved.
    #[test]
    fn a_corner_closes_both_contacts_at_an_impact() {
        // M = I, two contacts y ≥ 0 and x ≥ 0, v⁻ = (−1, −2), e = 0.5: each
        // closes with Λ = (1 + e)|v⁻| (W = I): Λ = (1.5, 3), Δq̇ = (1.5, 3)
        let mass = [1.0, 0.0, 0.0, 1.0];
        let rhs = [0.0, 0.0];
        let (jx, jy) = ([1.0, 0.0], [0.0, 1.0]);
        let touching = [
            Touching {
                normal: &jx,
                tangent: None,
                rn: 1.5,
                rt: 0.0,
                mu: 0.0,
                moving: false,
            },
            Touching {
                normal: &jy,
                tangent: None,
                rn: 3.0,
                rt: 0.0,
                mu: 0.0,
                moving: false,
            },
        ];
        let p = Problem {
            n: 2,
            mass: &mass,
            rhs: &rhs,
            constraints: (&[], &[]),
            touching: &touching,
        };
        let mut s = Scratch::new(2, 0, 2);
        let sol = solve(&p, &[Allowed::all(false), Allowed::all(false)], &mut s).unwrap();
        assert_eq!(sol.choices, vec![Choice::Closed, Choice::Closed]);
        assert!((sol.force[0].0 - 1.5).abs() < 1e-15 && (sol.force[1].0 - 3.0).abs() < 1e-15);
        assert!((sol.x[0] - 1.5).abs() < 1e-15 && (sol.x[1] - 3.0).abs() < 1e-15);
    }

    /// A rod of unit mass and length 2 (I = 1/3) over (y, θ), its ends at
    /// x = ∓1 both touching: J₁ = (1, −1), J₂ = (1, 1), W = J M⁻¹ Jᵀ =
    /// [[4, −2], [−2, 4]]. End 1 hits at −2 (θ̇⁻ = 1, ẏ⁻ = −1), end 2 is at rest,
    /// e = 0: closing end 1 alone would drive end 2 down (w₂ = −2·½ < 0), so
    /// both close: 4z₁ − 2z₂ = 2, −2z₁ + 4z₂ = 0, z = (2/3, 1/3), and both stop.
    /// With I = 1 instead (W diagonal) end 2 takes nothing and stays open.
    #[test]
    fn a_contact_at_rest_that_an_impulse_would_drive_in_closes_too() {
        let rhs = [0.0, 0.0];
        let (j1, j2) = ([1.0, -1.0], [1.0, 1.0]);
        let touching = [
            Touching {
                normal: &j1,
                tangent: None,
                rn: 2.0,
                rt: 0.0,
                mu: 0.0,
                moving: false,
            },
            Touching {
                normal: &j2,
                tangent: None,
                rn: 0.0,
                rt: 0.0,
                mu: 0.0,
                moving: false,
            },
        ];
        let mut s = Scratch::new(2, 0, 2);
        let allowed = [Allowed::all(false), Allowed::all(false)];
        let mass = [1.0, 0.0, 0.0, 1.0 / 3.0];
        let p = Problem {
            n: 2,
            mass: &mass,
            rhs: &rhs,
            constraints: (&[], &[]),
            touching: &touching,
        };
        let sol = solve(&p, &allowed, &mut s).unwrap();
        assert_eq!(sol.choices, vec![Choice::Closed, Choice::Closed]);
        assert!(
            (sol.force[0].0 - 2.0 / 3.0).abs() < 1e-15,
            "{:?}",
            sol.force
        );
        assert!(
            (sol.force[1].0 - 1.0 / 3.0).abs() < 1e-15,
            "{:?}",
            sol.force
        );
        let mass = [1.0, 0.0, 0.0, 1.0];
        let p = Problem {
            n: 2,
            mass: &mass,
            rhs: &rhs,
            constraints: (&[], &[]),
            touching: &touching,
        };
        let sol = solve(&p, &allowed, &mut s).unwrap();
        // W = 2 I: z₁ = 1, Δq̇ = J₁ᵀ = (1, −1), end 2 after: J₂ Δq̇ = 0 ≥ 0
        assert_eq!(sol.choices, vec![Choice::Closed, Choice::Open]);
        assert!((sol.force[0].0 - 1.0).abs() < 1e-15);
        assert!((sol.x[0] - 1.0).abs() < 1e-15 && (sol.x[1] + 1.0).abs() < 1e-15);
    }

    /// Friction: a unit mass hitting a floor obliquely sticks when μ is large and
    /// slides when it is small (hand-solved: stuck needs |Λ_t| = |v_t⁻| ≤ μ Λ).
    #[test]
    fn an_oblique_impact_sticks_or_slides_by_coulombs_law() {
        let mass = [1.0, 0.0, 0.0, 1.0];
        let rhs = [0.0, 0.0];
        let (jn, jt) = ([0.0, 1.0], [1.0, 0.0]);
        // v⁻ = (2, −1), e = 0: Λ = 1; stuck needs Λ_t = −2
        for (mu, stuck) in [(3.0, true), (0.5, false)] {
            let touching = [Touching {
                normal: &jn,
                tangent: Some(&jt),
                rn: 1.0,
                rt: -2.0,
                mu,
                moving: false,
            }];
            let p = Problem {
                n: 2,
                mass: &mass,
                rhs: &rhs,
                constraints: (&[], &[]),
                touching: &touching,
            };
            let mut s = Scratch::new(2, 0, 1);
            let sol = solve(&p, &[Allowed::all(true)], &mut s).unwrap();
            if stuck {
                assert_eq!(sol.choices[0], Choice::Closed);
                assert!((sol.force[0].1 + 2.0).abs() < 1e-15);
            } else {
                // sliding on (+1): Λ_t = −μ Λ = −0.5, v_t⁺ = 2 − 0.5 = 1.5 > 0
                assert_eq!(sol.choices[0], Choice::Slide(1));
                assert!((sol.x[0] + 0.5).abs() < 1e-15);
            }
        }
    }

    /// A unit mass resting on y = 0 under g, sliding along +x with μ = 0.2:
    /// friction decelerates it, ẍ = −μ g, ÿ = 0, λ = g. Already moving, that is
    /// its motion; starting to slide from rest it is not (friction would have
    /// to drive it the way it slides).
    #[test]
    fn a_block_already_sliding_decelerates_by_its_friction() {
        let (mass, rhs) = ([1.0, 0.0, 0.0, 1.0], [0.0, -9.81]);
        let (jn, jt) = ([0.0, 1.0], [1.0, 0.0]);
        for moving in [true, false] {
            let touching = [Touching {
                normal: &jn,
                tangent: Some(&jt),
                rn: 0.0,
                rt: 0.0,
                mu: 0.2,
                moving,
            }];
            let p = Problem {
                n: 2,
                mass: &mass,
                rhs: &rhs,
                constraints: (&[], &[]),
                touching: &touching,
            };
            let mut s = Scratch::new(2, 0, 1);
            let sliding = Allowed(vec![Choice::Open, Choice::Slide(1)]);
            let sol = solve(&p, &[sliding], &mut s);
            if moving {
                let sol = sol.expect("a consistent mode");
                assert_eq!(sol.choices, vec![Choice::Slide(1)]);
                assert!((sol.x[0] + 0.2 * 9.81).abs() < 1e-14 && sol.x[1].abs() < 1e-14);
                assert!((sol.force[0].0 - 9.81).abs() < 1e-14);
                assert!((sol.force[0].1 + 0.2 * 9.81).abs() < 1e-14);
            } else {
                assert_eq!(sol.err(), Some(NoMode::Inconsistent));
            }
        }
    }
}
