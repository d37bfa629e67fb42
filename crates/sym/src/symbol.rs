//! Symbols: parameters, time, generalized coordinates and their derivatives, inputs.

/// Handle of a symbol in a [`Context`](crate::Context). Cheap to copy; compares by identity.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct SymId(pub(crate) u32);

impl SymId {
    /// Position of the symbol in its context's symbol table (dense, from 0).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// What a symbol stands for; decides its time derivative and its place in the
/// canonical order.
#[derive(Clone, Debug, PartialEq)]
pub enum SymbolKind {
    /// A constant of the model (mass, length, stiffness): d/dt = 0.
    Parameter,
    /// A named mathematical constant with a known value (π): d/dt = 0.
    Constant(f64),
    /// Time `t`: d/dt = 1.
    Time,
    /// A generalized coordinate q(t); its derivatives are [`SymbolKind::Derivative`] symbols.
    Coordinate,
    /// A named input f(t), a function of time given at run time.
    Input,
    /// The `order`-th time derivative of the coordinate or input `of`.
    Derivative {
        /// The underlying coordinate or input.
        of: SymId,
        /// 1 for a velocity q̇, 2 for an acceleration q̈, …
        order: u8,
    },
}

/// A symbol's name, kind and optional LaTeX rendering.
#[derive(Clone, Debug)]
pub struct Symbol {
    /// The name as written in the input syntax (`theta`, `theta_dot`, `C_d`).
    pub name: String,
    /// What it stands for.
    pub kind: SymbolKind,
    /// LaTeX override; when `None` the printer derives one from the name.
    pub latex: Option<String>,
    /// Cached symbol of the time derivative (for coordinates, inputs, derivatives).
    pub(crate) time_derivative: Option<SymId>,
}

impl Symbol {
    /// Rank of the symbol's kind in the canonical order: parameters first, then
    /// time, coordinates, inputs; derivatives after functions (see `order.rs`).
    pub(crate) fn rank(&self) -> u8 {
        match self.kind {
            SymbolKind::Parameter | SymbolKind::Constant(_) => 1,
            SymbolKind::Time => 2,
            SymbolKind::Coordinate => 3,
            SymbolKind::Input => 4,
            SymbolKind::Derivative { order, .. } => 6u8.saturating_add(order),
        }
    }
}

/// Suffix naming the `order`-th time derivative: `_dot`, `_ddot`, `_dddot`, `_d4`, …
pub fn derivative_suffix(order: u8) -> String {
    match order {
        1 => "_dot".into(),
        2 => "_ddot".into(),
        3 => "_dddot".into(),
        n => format!("_d{n}"),
    }
}

/// Splits `theta_ddot` into (`theta`, 2); `None` when the name has no derivative suffix.
///
/// ```
/// assert_eq!(sym::split_derivative_name("theta_ddot"), Some(("theta", 2)));
/// assert_eq!(sym::split_derivative_name("X_dot"), Some(("X", 1)));
/// assert_eq!(sym::split_derivative_name("theta"), None);
/// ```
pub fn split_derivative_name(name: &str) -> Option<(&str, u8)> {
    for (suffix, order) in [("_dddot", 3u8), ("_ddot", 2), ("_dot", 1)] {
        if let Some(base) = name.strip_suffix(suffix) {
            if !base.is_empty() {
                return Some((base, order));
            }
        }
    }
    let (base, n) = name.rsplit_once("_d")?;
    let order: u8 = n.parse().ok()?;
    (order >= 4 && !base.is_empty()).then_some((base, order))
}
