//! Linear coefficient extraction (the mass matrix is the coefficient matrix of q̈).

use crate::context::Context;
use crate::node::Id;
use crate::symbol::SymId;

/// `e` is not linear in the requested symbols.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expression is not linear in `{symbol}`: its coefficient still contains `{contains}`")]
pub struct NotLinear {
    /// The symbol whose coefficient is not constant.
    pub symbol: String,
    /// A symbol of the list found in that coefficient.
    pub contains: String,
}

/// `e = Σ coefficients[i] · vars[i] + rest`, every part simplified.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LinearForm {
    /// One coefficient per variable, in the order asked.
    pub coefficients: Vec<Id>,
    /// What remains when every variable is 0.
    pub rest: Id,
}

impl Context {
    /// Splits `e` into its coefficients on `vars` and the rest, checking that no
    /// coefficient contains any of `vars` (that `e` is linear in them).
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let e = cx.parse("a*x + b*y*cos(z) + c").unwrap();
    /// let (x, y) = (cx.lookup("x").unwrap(), cx.lookup("y").unwrap());
    /// let lf = cx.linear_coefficients(e, &[x, y]).unwrap();
    /// assert_eq!(cx.to_plain(lf.coefficients[1]), "b*cos(z)");
    /// assert_eq!(cx.to_plain(lf.rest), "c");
    /// ```
    pub fn linear_coefficients(&mut self, e: Id, vars: &[SymId]) -> Result<LinearForm, NotLinear> {
        let mut coefficients = Vec::with_capacity(vars.len());
        for &v in vars {
            let d = self.diff(e, v);
            let c = self.simplify(d);
            if let Some(&w) = self.free_symbols(c).iter().find(|w| vars.contains(w)) {
                return Err(NotLinear {
                    symbol: self.symbol(v).name.clone(),
                    contains: self.symbol(w).name.clone(),
                });
            }
            coefficients.push(c);
        }
        let zero = self.zero();
        let zeros: Vec<(SymId, Id)> = vars.iter().map(|&v| (v, zero)).collect();
        let r = self.substitute(e, &zeros);
        let rest = self.simplify(r);
        Ok(LinearForm { coefficients, rest })
    }

    /// Is `e` linear (affine) in `vars`?
    pub fn is_linear_in(&mut self, e: Id, vars: &[SymId]) -> bool {
        self.linear_coefficients(e, vars).is_ok()
    }
}
