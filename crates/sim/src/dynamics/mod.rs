//! How q̈ is computed from the state: the dense equations M q̈ = f with a
//! factorization of M (augmented by the constraints and the locks of stuck
//! friction joints where there are any), or the O(N) articulated-body sweeps over
//! a tree of joints. The choice is made once, when the system is compiled, and
//! keeps its reason.

pub(crate) mod augmented;
pub(crate) mod dense;
pub(crate) mod recursive;

pub use recursive::{NotPositiveDefinite, Recursive};

/// How q̈ is asked to be computed (`simulate --rhs`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RhsChoice {
    /// The cheaper of the two by the programs' measured sizes (the dense one
    /// wherever the model has no tree form).
    #[default]
    Auto,
    /// Dense M and f, then a factorization of M.
    Dense,
    /// The O(N) articulated-body sweeps over the kinematic tree (an error where
    /// the model has none).
    Recursive,
}

impl RhsChoice {
    /// Parses `auto`, `dense`, `recursive`.
    ///
    /// ```
    /// assert_eq!(sim::RhsChoice::from_name("dense"), Some(sim::RhsChoice::Dense));
    /// assert_eq!(sim::RhsChoice::from_name("fast"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<RhsChoice> {
        Some(match name {
            "auto" => RhsChoice::Auto,
            "dense" => RhsChoice::Dense,
            "recursive" => RhsChoice::Recursive,
            _ => return None,
        })
    }
}

/// Which right-hand side a compiled system runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RhsKind {
    /// M q̈ = f, M factored at each evaluation.
    Dense,
    /// The articulated-body sweeps over the tree of joints.
    Recursive,
    /// M q̈ + Aᵀ λ = f with A q̈ + c = 0, solved as one augmented system.
    Constrained,
}

impl RhsKind {
    /// `dense`, `recursive`, `constrained`.
    pub fn name(self) -> &'static str {
        match self {
            RhsKind::Dense => "dense",
            RhsKind::Recursive => "recursive",
            RhsKind::Constrained => "constrained",
        }
    }
}

impl std::fmt::Display for RhsKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The right-hand side chosen, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Choice {
    /// What runs.
    pub kind: RhsKind,
    /// Why: asked for, the only one possible, or the cheaper by how much.
    pub reason: String,
}

/// Coordinates from which `auto` takes a tree-structured model straight to the
/// recursive right-hand side, without the dense derivation: from here on the
/// sweeps cost less per evaluation than M and f with their factorization (the
/// chain's benchmark), and the derivation they skip grows as N³ and more.
pub const TREE_PATH_MIN: usize = 9;

/// The per-node cost of the recursive sweeps, in register-program operations
/// (counted from the sweeps' floating-point operations, planar and spatial, and
/// checked against timings of the chain at N = 1…100).
pub(crate) const SWEEP_COST_PLANAR: usize = 130;
pub(crate) const SWEEP_COST_SPATIAL: usize = 700;

/// The compiled dynamics.
pub(crate) enum Dynamics {
    /// M and f (also what constrained systems build their augmented solve on).
    Dense(dense::Dense),
    /// The sweeps; `dense` is kept when the derivation gave it (for M, which
    /// linearization and the definiteness check sample).
    Recursive {
        sweeps: Box<Recursive>,
        dense: Option<dense::Dense>,
    },
}

impl Dynamics {
    /// The dense equations, where compiled.
    pub fn dense(&self) -> Option<&dense::Dense> {
        match self {
            Dynamics::Dense(d) => Some(d),
            Dynamics::Recursive { dense, .. } => dense.as_ref(),
        }
    }
}
