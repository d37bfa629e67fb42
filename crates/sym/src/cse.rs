//! Common-subexpression elimination over a set of expressions.
//!
//! Hash-consing already stores every repeated subexpression once; CSE only has to
//! decide which shared nodes deserve a name. A node becomes a temporary when more
//! than one parent (or output) uses it and it is not a leaf.

use crate::context::Context;
use crate::node::{Id, Node};
use rustc_hash::FxHashMap;

/// The result of [`Context::cse`]: temporaries in evaluation order, then outputs.
#[derive(Debug, Clone)]
pub struct Cse {
    /// Shared subexpressions, each depending only on earlier ones.
    pub temporaries: Vec<Id>,
    /// The outputs as given.
    pub outputs: Vec<Id>,
    /// Position of each temporary in `temporaries`.
    pub index: FxHashMap<Id, usize>,
}

impl Cse {
    /// Name of a temporary, if `e` is one.
    pub fn temporary(&self, e: Id) -> Option<usize> {
        self.index.get(&e).copied()
    }
}

impl Context {
    /// Finds the shared subexpressions of `outputs`.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let a = cx.parse("sin(x)*y + 1").unwrap();
    /// let b = cx.parse("sin(x)*y*z").unwrap();
    /// let cse = cx.cse(&[a, b]);
    /// assert_eq!(cse.temporaries.len(), 1); // only sin(x) has two parents (leaves are never named)
    /// assert_eq!(cx.to_plain(cse.temporaries[0]), "sin(x)");
    /// ```
    pub fn cse(&self, outputs: &[Id]) -> Cse {
        let mut uses: FxHashMap<Id, u32> = FxHashMap::default();
        let mut order: Vec<Id> = Vec::new();
        // iterative post-order over the DAG, counting parents
        for &o in outputs {
            *uses.entry(o).or_insert(0) += 1;
            if uses[&o] > 1 {
                continue;
            }
            let mut stack: Vec<(Id, bool)> = vec![(o, false)];
            while let Some((x, expanded)) = stack.pop() {
                if expanded {
                    order.push(x);
                    continue;
                }
                stack.push((x, true));
                for c in self.children(x) {
                    let n = uses.entry(c).or_insert(0);
                    *n += 1;
                    if *n == 1 {
                        stack.push((c, false));
                    }
                }
            }
        }
        let is_leaf = |x: Id| matches!(self.node(x), Node::Num(_) | Node::Sym(_));
        let temporaries: Vec<Id> = order
            .into_iter()
            .filter(|&x| uses[&x] > 1 && !is_leaf(x))
            .collect();
        let index = temporaries
            .iter()
            .enumerate()
            .map(|(i, &x)| (x, i))
            .collect();
        Cse {
            temporaries,
            outputs: outputs.to_vec(),
            index,
        }
    }

    /// Arithmetic operations to evaluate `e` when the temporaries of `cse` are given:
    /// n−1 per n-ary sum or product (plus one for a coefficient), one per power
    /// or function. Comparable to SymPy's `count_ops` after `cse`.
    pub fn operation_count(&self, e: Id, cse: &Cse, top: bool) -> usize {
        if !top && cse.temporary(e).is_some() {
            return 0;
        }
        match self.node(e) {
            Node::Num(_) | Node::Sym(_) | Node::Undefined => 0,
            Node::Add(ts) | Node::Mul(ts) => {
                ts.len() - 1
                    + ts.iter()
                        .map(|&t| self.operation_count(t, cse, false))
                        .sum::<usize>()
            }
            Node::Pow(b, _) | Node::Fun(_, b) => 1 + self.operation_count(*b, cse, false),
        }
    }

    /// Total operations of all temporaries and outputs of `cse`.
    pub fn cse_operation_count(&self, cse: &Cse) -> usize {
        cse.temporaries
            .iter()
            .chain(cse.outputs.iter())
            .map(|&e| self.operation_count(e, cse, true))
            .sum()
    }
}
