//! What a linearization is: the operating point, the matrices M₀, C₀, K₀, B₀,
//! the state space, and the two steps every linearization shares (the point as
//! a substitution, the state space from the matrices).

use crate::error::AnalysisError;
use mech::Model;
use nalgebra::DMatrix;
use sym::{Id, SymId};

/// Where to linearize: exact expressions for q, q̇ and the inputs, and time.
#[derive(Clone, Debug)]
pub struct Point {
    /// q₀, per coordinate.
    pub q: Vec<Id>,
    /// q̇₀, per coordinate.
    pub qd: Vec<Id>,
    /// u₀, per input of the model.
    pub u: Vec<Id>,
    /// t₀.
    pub t: Id,
}

impl Point {
    /// The point at rest at the given configuration, inputs 0 (or their
    /// definitions at t = 0), t = 0.
    pub fn at_rest(model: &mut Model, q: Vec<Id>) -> Point {
        let zero = model.cx.zero();
        let n = model.coordinates.len();
        let u = model
            .inputs
            .clone()
            .iter()
            .map(|i| match i.definition {
                Some(d) => {
                    let map = [(model.cx.time(), zero)];
                    let e = model.cx.substitute(d, &map);
                    model.cx.simplify(e)
                }
                None => zero,
            })
            .collect();
        Point {
            q,
            qd: vec![zero; n],
            u,
            t: zero,
        }
    }
}

/// M₀, C₀, K₀ and B₀ (rows per coordinate; B₀ has a column per input).
#[derive(Clone, Debug)]
pub struct Matrices<T> {
    /// ∂E/∂q̈.
    pub mass: Vec<Vec<T>>,
    /// ∂E/∂q̇.
    pub damping: Vec<Vec<T>>,
    /// ∂E/∂q.
    pub stiffness: Vec<Vec<T>>,
    /// −∂E/∂u.
    pub input: Vec<Vec<T>>,
}

/// The linearized equations, in both forms.
#[derive(Clone, Debug)]
pub struct Linearization {
    /// The point.
    pub point: Point,
    /// Is it an equilibrium (q̈₀ = 0 with q̇₀ = 0)?
    pub equilibrium: bool,
    /// The matrices in the parameters, when the point is an exact equilibrium.
    pub symbolic: Option<Matrices<Id>>,
    /// The matrices with the parameter values.
    pub numeric: Matrices<f64>,
    /// ẋ = A x + B u.
    pub a: DMatrix<f64>,
    /// ẋ = A x + B u.
    pub b: DMatrix<f64>,
    /// y = C x + D u.
    pub c: DMatrix<f64>,
    /// y = C x + D u.
    pub d: DMatrix<f64>,
    /// Names of the state components: the coordinates, then their rates.
    pub states: Vec<String>,
    /// Names of the inputs.
    pub inputs: Vec<String>,
    /// The outputs as written.
    pub outputs: Vec<String>,
}

/// The point as a substitution: q, q̇, the inputs (their rates 0) and t.
pub(crate) fn substitution(model: &mut Model, point: &Point) -> Vec<(SymId, Id)> {
    let coords = model.coordinates.clone();
    let inputs: Vec<SymId> = model.inputs.iter().map(|i| i.symbol).collect();
    let mut at: Vec<(SymId, Id)> = Vec::new();
    for (i, c) in coords.iter().enumerate() {
        at.push((c.symbol, point.q[i]));
        at.push((c.velocity, point.qd[i]));
    }
    let zero = model.cx.zero();
    for (k, &u) in inputs.iter().enumerate() {
        at.push((u, point.u.get(k).copied().unwrap_or(zero)));
        if let Some(du) = model.cx.derivative_symbol_of(u) {
            at.push((du, zero));
            if let Some(ddu) = model.cx.derivative_symbol_of(du) {
                at.push((ddu, zero));
            }
        }
    }
    at.push((model.cx.time(), point.t));
    at
}

/// ẋ = A x + B u with x = (δq, δq̇) from M₀, C₀, K₀, B₀.
pub(crate) fn state_space(
    numeric: &Matrices<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), AnalysisError> {
    let n = numeric.mass.len();
    let k_in = numeric.input.first().map_or(0, Vec::len);
    let mm = DMatrix::from_fn(n, n, |i, j| numeric.mass[i][j]);
    let lu = mm.lu();
    let kk = DMatrix::from_fn(n, n, |i, j| numeric.stiffness[i][j]);
    let cc = DMatrix::from_fn(n, n, |i, j| numeric.damping[i][j]);
    let bb = DMatrix::from_fn(n, k_in, |i, k| numeric.input[i][k]);
    let mk = lu.solve(&kk).ok_or(AnalysisError::SingularMass)?;
    let mc = lu.solve(&cc).ok_or(AnalysisError::SingularMass)?;
    let mb = lu.solve(&bb).ok_or(AnalysisError::SingularMass)?;
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    let mut b = DMatrix::zeros(2 * n, k_in);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(n + i, j)] = -mk[(i, j)];
            a[(n + i, n + j)] = -mc[(i, j)];
        }
        for k in 0..k_in {
            b[(n + i, k)] = mb[(i, k)];
        }
    }
    Ok((a, b))
}
