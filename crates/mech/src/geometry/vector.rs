//! Vectors and matrices of expressions, in the ground frame unless said otherwise.
//! Every operation builds canonical expressions in the given [`Context`].

use sym::{Context, Id, SymId};

/// A 3-vector of expressions (x, y, z).
pub type Vec3 = [Id; 3];

/// A 3×3 matrix of expressions, rows first.
pub type Mat3 = [[Id; 3]; 3];

/// The zero vector.
pub fn zero(cx: &mut Context) -> Vec3 {
    let z = cx.zero();
    [z, z, z]
}

/// (x, y, 0): a planar vector in space.
///
/// ```
/// let mut cx = sym::Context::new();
/// let (x, y) = (cx.parse("a").unwrap(), cx.parse("b").unwrap());
/// let v = mech::geometry::vector::planar(&mut cx, x, y);
/// assert_eq!(cx.to_plain(v[2]), "0");
/// ```
pub fn planar(cx: &mut Context, x: Id, y: Id) -> Vec3 {
    [x, y, cx.zero()]
}

/// a + b.
pub fn add(cx: &mut Context, a: Vec3, b: Vec3) -> Vec3 {
    [
        cx.add2(a[0], b[0]),
        cx.add2(a[1], b[1]),
        cx.add2(a[2], b[2]),
    ]
}

/// a − b.
pub fn sub(cx: &mut Context, a: Vec3, b: Vec3) -> Vec3 {
    [cx.sub(a[0], b[0]), cx.sub(a[1], b[1]), cx.sub(a[2], b[2])]
}

/// s · v.
pub fn scale(cx: &mut Context, s: Id, v: Vec3) -> Vec3 {
    [cx.mul2(s, v[0]), cx.mul2(s, v[1]), cx.mul2(s, v[2])]
}

/// −v.
pub fn neg(cx: &mut Context, v: Vec3) -> Vec3 {
    [cx.neg(v[0]), cx.neg(v[1]), cx.neg(v[2])]
}

/// a · b.
pub fn dot(cx: &mut Context, a: Vec3, b: Vec3) -> Id {
    let t = [
        cx.mul2(a[0], b[0]),
        cx.mul2(a[1], b[1]),
        cx.mul2(a[2], b[2]),
    ];
    cx.add(&t)
}

/// a × b.
///
/// ```
/// let mut cx = sym::Context::new();
/// let (o, z) = (cx.one(), cx.zero());
/// let c = mech::geometry::vector::cross(&mut cx, [o, z, z], [z, o, z]);
/// assert_eq!(c, [z, z, o]); // x × y = z
/// ```
pub fn cross(cx: &mut Context, a: Vec3, b: Vec3) -> Vec3 {
    let c = |cx: &mut Context, i: usize, j: usize| {
        let p = cx.mul2(a[i], b[j]);
        let q = cx.mul2(a[j], b[i]);
        cx.sub(p, q)
    };
    [c(cx, 1, 2), c(cx, 2, 0), c(cx, 0, 1)]
}

/// Each component simplified.
pub fn simplified(cx: &mut Context, v: Vec3) -> Vec3 {
    [cx.simplify(v[0]), cx.simplify(v[1]), cx.simplify(v[2])]
}

/// d/dt of each component (chain rule on the coordinates), simplified.
pub fn rate(cx: &mut Context, v: Vec3) -> Vec3 {
    let d = [
        cx.time_derivative(v[0]),
        cx.time_derivative(v[1]),
        cx.time_derivative(v[2]),
    ];
    simplified(cx, d)
}

/// ∂v/∂s for each component.
pub fn partial(cx: &mut Context, v: Vec3, s: SymId) -> Vec3 {
    [cx.diff(v[0], s), cx.diff(v[1], s), cx.diff(v[2], s)]
}

/// Is every component identically zero (after simplification)?
pub fn is_zero(cx: &mut Context, v: Vec3) -> bool {
    v.iter().all(|&x| cx.is_zero(x))
}

/// The identity matrix.
pub fn identity(cx: &mut Context) -> Mat3 {
    let (o, z) = (cx.one(), cx.zero());
    [[o, z, z], [z, o, z], [z, z, o]]
}

/// Aᵀ.
pub fn transpose(a: &Mat3) -> Mat3 {
    let mut t = *a;
    for (i, row) in a.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            t[j][i] = x;
        }
    }
    t
}

/// A v.
pub fn apply(cx: &mut Context, a: &Mat3, v: Vec3) -> Vec3 {
    [dot(cx, a[0], v), dot(cx, a[1], v), dot(cx, a[2], v)]
}

/// A B, each entry simplified.
pub fn product(cx: &mut Context, a: &Mat3, b: &Mat3) -> Mat3 {
    let bt = transpose(b);
    let mut out = *a;
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            let d = dot(cx, a[i], bt[j]);
            *x = cx.simplify(d);
        }
    }
    out
}

/// d/dt of each entry.
pub fn matrix_rate(cx: &mut Context, a: &Mat3) -> Mat3 {
    let mut out = *a;
    for row in out.iter_mut() {
        for x in row.iter_mut() {
            *x = cx.time_derivative(*x);
        }
    }
    out
}
