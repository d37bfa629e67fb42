//! Printers for machines: Rust and C source for f64 evaluation.

use crate::context::Context;
use crate::node::{Func, Id, Node};
use crate::rational::Rational;
use crate::symbol::SymId;

/// Target language of [`Context::to_code`].
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Lang {
    /// Rust, `f64` methods (`x.sin()`, `x.powi(2)`); sign as a call to `sgn(x)`.
    Rust,
    /// C99 with `<math.h>` (`sin(x)`, `pow(x, 3)`); sign as a call to `sgn(x)`.
    C,
}

/// A `sgn` helper with sgn(0) = 0 for generated code, per language.
pub fn sign_helper(lang: Lang) -> &'static str {
    match lang {
        Lang::Rust => {
            "fn sgn(x: f64) -> f64 { if x > 0.0 { 1.0 } else if x < 0.0 { -1.0 } else { 0.0 } }"
        }
        Lang::C => "static double sgn(double x) { return (x > 0.0) - (x < 0.0); }",
    }
}

/// A floating-point literal that is the nearest f64 to `q` in both languages.
pub fn float_literal(q: &Rational) -> String {
    let v = q.to_f64();
    let s = format!("{v:?}");
    if s.contains(['.', 'e', 'E']) || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

impl Context {
    /// Source text evaluating `e` in f64. `symbol` names each symbol's variable;
    /// `temp` may name shared subexpressions (for example CSE temporaries).
    ///
    /// ```
    /// use sym::Lang;
    /// let mut cx = sym::Context::new();
    /// let e = cx.parse("m*g*l*sin(theta)^2/2").unwrap();
    /// let code = cx.to_code(e, Lang::Rust, &|s| cx.symbol(s).name.clone(), &|_| None);
    /// assert_eq!(code, "0.5*g*l*m*theta.sin().powi(2)");
    /// let c = cx.to_code(e, Lang::C, &|s| cx.symbol(s).name.clone(), &|_| None);
    /// assert_eq!(c, "0.5*g*l*m*(sin(theta)*sin(theta))");
    /// ```
    pub fn to_code(
        &self,
        e: Id,
        lang: Lang,
        symbol: &dyn Fn(SymId) -> String,
        temp: &dyn Fn(Id) -> Option<String>,
    ) -> String {
        let mut out = String::new();
        self.code(e, lang, symbol, temp, false, &mut out);
        out
    }

    fn code(
        &self,
        e: Id,
        lang: Lang,
        symbol: &dyn Fn(SymId) -> String,
        temp: &dyn Fn(Id) -> Option<String>,
        atomic: bool,
        out: &mut String,
    ) {
        if let Some(t) = temp(e) {
            out.push_str(&t);
            return;
        }
        match self.node(e) {
            Node::Num(q) => {
                let lit = float_literal(q);
                let wrap = atomic && (q.is_negative() || lang == Lang::Rust);
                if wrap && lang == Lang::Rust && !q.is_negative() {
                    out.push_str(&format!("{lit}_f64"));
                } else if wrap {
                    out.push_str(&format!("({lit})"));
                } else {
                    out.push_str(&lit);
                }
            }
            Node::Sym(s) => out.push_str(&symbol(*s)),
            Node::Undefined => out.push_str(match lang {
                Lang::Rust => "f64::NAN",
                Lang::C => "NAN",
            }),
            Node::Add(ts) => {
                if atomic {
                    out.push('(');
                }
                for (i, &t) in ts.iter().enumerate() {
                    if i > 0 {
                        if self.has_negative_sign(t) {
                            out.push_str(" - ");
                            let n = self.negated_term(t);
                            self.term_code(&n, lang, symbol, temp, out);
                            continue;
                        }
                        out.push_str(" + ");
                    }
                    self.code(t, lang, symbol, temp, false, out);
                }
                if atomic {
                    out.push(')');
                }
            }
            Node::Mul(_) => {
                if atomic {
                    out.push('(');
                }
                let fs = self.negated_term(e);
                if self.has_negative_sign(e) {
                    out.push('-');
                }
                self.term_code(&fs, lang, symbol, temp, out);
                if atomic {
                    out.push(')');
                }
            }
            Node::Pow(b, q) => self.pow_code(*b, q, lang, symbol, temp, out),
            Node::Fun(f, x) => {
                let name = match f {
                    Func::Sin => "sin",
                    Func::Cos => "cos",
                    Func::Tan => "tan",
                    Func::Exp => "exp",
                    Func::Ln => match lang {
                        Lang::Rust => "ln",
                        Lang::C => "log",
                    },
                    Func::Abs => match lang {
                        Lang::Rust => "abs",
                        Lang::C => "fabs",
                    },
                    Func::Sign => "sgn",
                };
                if lang == Lang::Rust && *f != Func::Sign {
                    self.code(*x, lang, symbol, temp, true, out);
                    out.push_str(&format!(".{name}()"));
                } else {
                    out.push_str(name);
                    out.push('(');
                    self.code(*x, lang, symbol, temp, false, out);
                    out.push(')');
                }
            }
        }
    }

    /// Factors of `|t|` (coefficient made positive), for printing after a minus sign.
    fn negated_term(&self, t: Id) -> Vec<(Option<Rational>, Id)> {
        let fs: Vec<Id> = match self.node(t) {
            Node::Mul(fs) => fs.to_vec(),
            _ => vec![t],
        };
        fs.into_iter()
            .map(|f| match self.node(f) {
                Node::Num(q) => (Some(q.abs()), f),
                _ => (None, f),
            })
            .collect()
    }

    fn term_code(
        &self,
        fs: &[(Option<Rational>, Id)],
        lang: Lang,
        symbol: &dyn Fn(SymId) -> String,
        temp: &dyn Fn(Id) -> Option<String>,
        out: &mut String,
    ) {
        let mut numer: Vec<String> = Vec::new();
        let mut denom: Vec<String> = Vec::new();
        for (q, f) in fs {
            if let Some(q) = q {
                if q.is_one() {
                    continue;
                }
                numer.push(float_literal(q));
                continue;
            }
            match self.node(*f) {
                Node::Pow(b, e) if e.is_negative() && temp(*f).is_none() => {
                    let mut s = String::new();
                    self.pow_code(*b, &e.neg(), lang, symbol, temp, &mut s);
                    denom.push(s);
                }
                _ => {
                    let mut s = String::new();
                    self.code(*f, lang, symbol, temp, true, &mut s);
                    numer.push(s);
                }
            }
        }
        if numer.is_empty() {
            numer.push("1.0".into());
        }
        out.push_str(&numer.join("*"));
        for d in denom {
            out.push('/');
            out.push_str(&d);
        }
    }

    fn pow_code(
        &self,
        b: Id,
        q: &Rational,
        lang: Lang,
        symbol: &dyn Fn(SymId) -> String,
        temp: &dyn Fn(Id) -> Option<String>,
        out: &mut String,
    ) {
        if q.is_one() {
            self.code(b, lang, symbol, temp, true, out);
            return;
        }
        let mut base = String::new();
        self.code(b, lang, symbol, temp, true, &mut base);
        let half = *q == Rational::new(1, 2);
        match (lang, q.to_i64()) {
            (Lang::Rust, Some(k)) => out.push_str(&format!("{base}.powi({k})")),
            (Lang::Rust, None) if half => out.push_str(&format!("{base}.sqrt()")),
            (Lang::Rust, None) => out.push_str(&format!("{base}.powf({})", float_literal(q))),
            (Lang::C, Some(k)) if (2..=3).contains(&k) => {
                let parts = vec![base.as_str(); k as usize];
                out.push_str(&format!("({})", parts.join("*")));
            }
            (Lang::C, Some(-1)) => out.push_str(&format!("(1.0/{base})")),
            (Lang::C, Some(k)) => out.push_str(&format!("pow({base}, {k})")),
            (Lang::C, None) if half => out.push_str(&format!("sqrt({base})")),
            (Lang::C, None) => out.push_str(&format!("pow({base}, {})", float_literal(q))),
        }
    }
}
