//! Rotations: simple rotations about the axes, sequences of them (body-fixed or
//! space-fixed, any order — the twelve Euler and Tait–Bryan orders among them),
//! axis–angle rotations, and rotations relative to another frame. The angular
//! velocity always follows from the rotation, ω̃ = Rᵀ Ṙ, never from a formula
//! the user writes.

use super::vector::{self, Mat3, Vec3};
use sym::{Context, Id};

/// A coordinate axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// x
    X,
    /// y
    Y,
    /// z
    Z,
}

impl Axis {
    /// The axis named by a letter (`x`, `y`, `z`, either case).
    pub fn from_letter(c: char) -> Option<Axis> {
        match c.to_ascii_lowercase() {
            'x' => Some(Axis::X),
            'y' => Some(Axis::Y),
            'z' => Some(Axis::Z),
            _ => None,
        }
    }
}

/// How the axes of a sequence of rotations are taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frame {
    /// Each rotation about an axis of the frame the previous ones produced
    /// (intrinsic): R = R₁ R₂ R₃.
    Body,
    /// Each rotation about an axis of the fixed frame (extrinsic): R = R₃ R₂ R₁.
    Space,
}

/// A rotation R that maps a body's frame to the ground frame: a vector with
/// body-frame components b has ground-frame components R b.
///
/// ```
/// use mech::geometry::{Axis, Frame, Rotation};
/// let mut cx = sym::Context::new();
/// for q in ["phi", "theta", "psi"] {
///     cx.coordinate(q);
/// }
/// let [phi, theta, psi] = ["phi", "theta", "psi"].map(|q| cx.parse(q).unwrap());
/// // Euler angles z-x-z, body-fixed: the classic body-frame angular velocity
/// let r = Rotation::sequence(&mut cx, Frame::Body, &[(Axis::Z, phi), (Axis::X, theta), (Axis::Z, psi)]);
/// let w = r.angular_velocity_body(&mut cx);
/// let expected = cx.parse("phi_dot*cos(theta) + psi_dot").unwrap();
/// assert!(cx.equivalent(w[2], expected));
/// ```
#[derive(Clone, Debug)]
pub struct Rotation {
    /// R, rows first.
    pub matrix: Mat3,
    /// The angle, when the rotation is about z (the planar case).
    planar: Option<Id>,
}

impl Rotation {
    /// No rotation.
    pub fn identity(cx: &mut Context) -> Rotation {
        Rotation {
            matrix: vector::identity(cx),
            planar: Some(cx.zero()),
        }
    }

    /// A rotation given by its matrix (not known to be about z).
    pub fn from_matrix(matrix: Mat3) -> Rotation {
        Rotation {
            matrix,
            planar: None,
        }
    }

    /// A rotation by `angle` about `axis` (counter-clockwise seen from its tip).
    pub fn about(cx: &mut Context, axis: Axis, angle: Id) -> Rotation {
        let (c, s) = (cx.cos(angle), cx.sin(angle));
        let ns = cx.neg(s);
        let (o, z) = (cx.one(), cx.zero());
        let matrix = match axis {
            Axis::X => [[o, z, z], [z, c, ns], [z, s, c]],
            Axis::Y => [[c, z, s], [z, o, z], [ns, z, c]],
            Axis::Z => [[c, ns, z], [s, c, z], [z, z, o]],
        };
        Rotation {
            matrix,
            planar: (axis == Axis::Z).then_some(angle),
        }
    }

    /// A sequence of simple rotations, the first applied first; `frame` says
    /// whether each turns about the axes it produced or about the fixed ones.
    pub fn sequence(cx: &mut Context, frame: Frame, steps: &[(Axis, Id)]) -> Rotation {
        let mut r = Rotation::identity(cx);
        for &(axis, angle) in steps {
            let step = Rotation::about(cx, axis, angle);
            r = match frame {
                Frame::Body => r.then(cx, &step),
                Frame::Space => step.then(cx, &r),
            };
        }
        r
    }

    /// A rotation by `angle` about the direction `axis` (need not be a unit
    /// vector), by Rodrigues' formula R = cos θ I + (1 − cos θ) u uᵀ + sin θ [u]×.
    pub fn axis_angle(cx: &mut Context, axis: Vec3, angle: Id) -> Rotation {
        // about ±z: the planar case, kept as an angle
        let in_plane = cx.is_zero(axis[0]) && cx.is_zero(axis[1]);
        if let (true, Some(q)) = (in_plane, cx.as_number(axis[2]).cloned()) {
            if !q.is_zero() {
                let a = if q.is_negative() {
                    cx.neg(angle)
                } else {
                    angle
                };
                return Rotation::about(cx, Axis::Z, a);
            }
        }
        let n2 = vector::dot(cx, axis, axis);
        let n2 = cx.simplify(n2);
        let inv = cx.pow(n2, sym::Rational::new(-1, 2));
        let u = vector::scale(cx, inv, axis);
        let (c, s) = (cx.cos(angle), cx.sin(angle));
        let one = cx.one();
        let v = cx.sub(one, c);
        let mut m = vector::identity(cx);
        // [u]× has rows (0, −u_z, u_y), (u_z, 0, −u_x), (−u_y, u_x, 0)
        let skew = |cx: &mut Context, i: usize, j: usize| -> Id {
            match (i, j) {
                (0, 1) => cx.neg(u[2]),
                (0, 2) => u[1],
                (1, 0) => u[2],
                (1, 2) => cx.neg(u[0]),
                (2, 0) => cx.neg(u[1]),
                (2, 1) => u[0],
                _ => cx.zero(),
            }
        };
        for (i, row) in m.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                let diag = if i == j { c } else { cx.zero() };
                let outer = cx.mul(&[v, u[i], u[j]]);
                let k = skew(cx, i, j);
                let sk = cx.mul2(s, k);
                let e = cx.add(&[diag, outer, sk]);
                *x = cx.simplify(e);
            }
        }
        Rotation {
            matrix: m,
            planar: None,
        }
    }

    /// `self` followed by `next` taken in the frame `self` produces: R = R_self R_next
    /// (a body rotated by `next` relative to a frame rotated by `self`).
    pub fn then(&self, cx: &mut Context, next: &Rotation) -> Rotation {
        let planar = match (self.planar, next.planar) {
            (Some(a), Some(b)) => {
                let s = cx.add2(a, b);
                Some(cx.simplify(s))
            }
            _ => None,
        };
        let matrix = match planar {
            // a product of rotations about z is the rotation by the summed angle
            Some(a) => Rotation::about(cx, Axis::Z, a).matrix,
            None => vector::product(cx, &self.matrix, &next.matrix),
        };
        Rotation { matrix, planar }
    }

    /// The angle about z, when this is a rotation about z.
    pub fn planar_angle(&self) -> Option<Id> {
        self.planar
    }

    /// R b: ground-frame components of a vector with body-frame components `b`.
    pub fn to_ground(&self, cx: &mut Context, b: Vec3) -> Vec3 {
        vector::apply(cx, &self.matrix, b)
    }

    /// Rᵀ v: body-frame components of a vector with ground-frame components `v`.
    pub fn to_body(&self, cx: &mut Context, v: Vec3) -> Vec3 {
        vector::apply(cx, &vector::transpose(&self.matrix), v)
    }

    /// The angular velocity in body-frame components, from ω̃ = Rᵀ Ṙ, simplified.
    /// For a rotation about z by φ this is (0, 0, φ̇) exactly, computed directly.
    pub fn angular_velocity_body(&self, cx: &mut Context) -> Vec3 {
        if let Some(a) = self.planar {
            let w = cx.time_derivative(a);
            let w = cx.simplify(w);
            let z = cx.zero();
            return [z, z, w];
        }
        let rd = vector::matrix_rate(cx, &self.matrix);
        let w = vector::product(cx, &vector::transpose(&self.matrix), &rd);
        [w[2][1], w[0][2], w[1][0]]
    }

    /// The angular velocity in ground-frame components, R ω_body, simplified.
    pub fn angular_velocity(&self, cx: &mut Context) -> Vec3 {
        let wb = self.angular_velocity_body(cx);
        if self.planar.is_some() {
            return wb;
        }
        let w = self.to_ground(cx, wb);
        vector::simplified(cx, w)
    }
}
