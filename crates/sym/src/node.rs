//! The nodes of the expression DAG and their handles.

use crate::rational::Rational;
use crate::symbol::SymId;

/// Handle of an interned expression. Two expressions are equal exactly when their
/// ids are equal: construction puts every expression in canonical form and the
/// arena stores each canonical form once.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Id(pub(crate) u32);

impl Id {
    /// Position in the arena (allocation order; not the canonical order).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Elementary functions of one argument.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Func {
    /// sine
    Sin,
    /// cosine
    Cos,
    /// tangent
    Tan,
    /// natural exponential
    Exp,
    /// natural logarithm
    Ln,
    /// absolute value
    Abs,
    /// sign: −1, 0 or 1
    Sign,
}

impl Func {
    /// The function's name in the input syntax.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Abs => "abs",
            Func::Sign => "sign",
        }
    }

    /// Looks a function up by its input-syntax name (`sgn` and `log` are accepted aliases).
    pub fn from_name(name: &str) -> Option<Func> {
        Some(match name {
            "sin" => Func::Sin,
            "cos" => Func::Cos,
            "tan" => Func::Tan,
            "exp" => Func::Exp,
            "ln" | "log" => Func::Ln,
            "abs" => Func::Abs,
            "sign" | "sgn" => Func::Sign,
            _ => return None,
        })
    }
}

/// One node of the DAG, always in canonical form (see [`Context`](crate::Context)).
#[derive(Clone, PartialEq, Eq, Debug)]
pub enum Node {
    /// An exact rational number.
    Num(Rational),
    /// A symbol.
    Sym(SymId),
    /// A sum of at least two terms, none of them a sum; at most one number (last);
    /// no two terms differ only by their numeric coefficient.
    Add(Box<[Id]>),
    /// A product: an optional numeric coefficient (first, never 0 or 1) and at least
    /// one other factor; no factor is a product or a number; bases are distinct.
    Mul(Box<[Id]>),
    /// `base ^ exponent` with a rational exponent other than 0 and 1.
    Pow(Id, Rational),
    /// An elementary function applied to an argument.
    Fun(Func, Id),
    /// The result of an undefined operation (division by zero); absorbs everything.
    Undefined,
}

/// Tags of the hashed node kinds (the hash is written by hand so that a sum or a
/// product can be looked up from a slice before a node is allocated for it).
pub(crate) const TAG_ADD: u8 = 2;
/// See [`TAG_ADD`].
pub(crate) const TAG_MUL: u8 = 3;

impl std::hash::Hash for Node {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        match self {
            Node::Num(q) => {
                h.write_u8(0);
                q.hash(h);
            }
            Node::Sym(s) => {
                h.write_u8(1);
                s.hash(h);
            }
            Node::Add(ts) => hash_seq(TAG_ADD, ts, h),
            Node::Mul(fs) => hash_seq(TAG_MUL, fs, h),
            Node::Pow(b, e) => {
                h.write_u8(4);
                b.hash(h);
                e.hash(h);
            }
            Node::Fun(f, x) => {
                h.write_u8(5);
                f.hash(h);
                x.hash(h);
            }
            Node::Undefined => h.write_u8(6),
        }
    }
}

/// The hash of a sum or product with these children.
pub(crate) fn hash_seq<H: std::hash::Hasher>(tag: u8, ids: &[Id], h: &mut H) {
    h.write_u8(tag);
    h.write_usize(ids.len());
    for id in ids {
        h.write_u32(id.0);
    }
}
