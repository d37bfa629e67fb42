//! Linear coefficient extraction (the mass matrix is the coefficient matrix of q̈).

use crate::context::Context;
use crate::node::{Id, Node};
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
        let e = self.simplify(e);
        if let Some(form) = self.split_terms(e, vars) {
            return Ok(form);
        }
        self.linear_coefficients_by_derivatives(e, vars)
    }

    /// One pass over the terms of a simplified (expanded) sum: a term with one
    /// factor `vars[i]` to the first power goes to coefficient i, a term with none
    /// to the rest. `None` when a variable appears otherwise (in a power, inside a
    /// function, twice in a term), for the slower general path to judge.
    fn split_terms(&mut self, e: Id, vars: &[SymId]) -> Option<LinearForm> {
        let var_ids: Vec<Id> = vars.iter().map(|&v| self.sym(v)).collect();
        let terms: Vec<Id> = match self.node(e) {
            Node::Add(ts) => ts.to_vec(),
            _ => vec![e],
        };
        let mut parts: Vec<Vec<Id>> = vec![Vec::new(); vars.len()];
        let mut rest = Vec::new();
        for t in terms {
            let factors: Vec<Id> = match self.node(t) {
                Node::Mul(fs) => fs.to_vec(),
                _ => vec![t],
            };
            let mut found: Option<(usize, usize)> = None;
            for (k, &f) in factors.iter().enumerate() {
                if let Some(i) = var_ids.iter().position(|&v| v == f) {
                    if found.is_some() {
                        return None;
                    }
                    found = Some((i, k));
                } else if self.free_symbols(f).iter().any(|s| vars.contains(s)) {
                    return None;
                }
            }
            match found {
                Some((i, k)) => {
                    let others: Vec<Id> = factors
                        .iter()
                        .enumerate()
                        .filter(|&(j, _)| j != k)
                        .map(|(_, &f)| f)
                        .collect();
                    let c = self.mul(&others);
                    parts[i].push(c);
                }
                None => rest.push(t),
            }
        }
        let coefficients = parts
            .iter()
            .map(|p| {
                let c = self.add(p);
                self.simplify(c)
            })
            .collect();
        let r = self.add(&rest);
        let rest = self.simplify(r);
        Some(LinearForm { coefficients, rest })
    }

    /// The general path: each coefficient by differentiation, checked to be free
    /// of the variables.
    fn linear_coefficients_by_derivatives(
        &mut self,
        e: Id,
        vars: &[SymId],
    ) -> Result<LinearForm, NotLinear> {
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
