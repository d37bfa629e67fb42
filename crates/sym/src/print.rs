//! Printers for people: the plain input syntax (parseable back), Unicode for
//! terminals and LaTeX. All three share one layout: a sum is printed term by term
//! with its signs pulled out; a term as `coefficient · numerator / denominator`.

use crate::context::Context;
use crate::names::{latex_derivative, latex_name, unicode_name};
use crate::node::{Func, Id, Node};
use crate::rational::Rational;
use crate::symbol::SymbolKind;

/// Output notation of [`Context::print`].
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Style {
    /// The input syntax: `l*m*cos(theta)*theta_dot/2`. Parses back to the same id.
    Plain,
    /// Terminal math: `l·m·cos θ·θ̇/2`.
    Unicode,
    /// LaTeX math mode: `\frac{l m \cos\theta \dot{\theta}}{2}`.
    Latex,
}

/// A term split for printing: |coefficient|, factors with positive and negative exponents.
struct TermParts {
    negative: bool,
    coeff: Rational,
    numer: Vec<(Id, Rational)>,
    denom: Vec<(Id, Rational)>,
}

/// Binding strength of the context a subexpression is printed in.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
}

struct Printer<'a> {
    cx: &'a Context,
    style: Style,
    rename: Option<&'a dyn Fn(Id) -> Option<String>>,
}

impl Context {
    /// Prints `e` in the given style.
    ///
    /// ```
    /// use sym::Style;
    /// let mut cx = sym::Context::new();
    /// cx.coordinate("theta");
    /// let e = cx.parse("m*l^2/3*theta_ddot").unwrap();
    /// assert_eq!(cx.print(e, Style::Plain), "l^2*m*theta_ddot/3");
    /// assert_eq!(cx.print(e, Style::Unicode), "l²·m·θ\u{308}/3");
    /// assert_eq!(cx.print(e, Style::Latex), "\\frac{l^{2} m \\ddot{\\theta}}{3}");
    /// ```
    pub fn print(&self, e: Id, style: Style) -> String {
        let p = Printer {
            cx: self,
            style,
            rename: None,
        };
        let mut out = String::new();
        p.expr(e, Prec::Sum, &mut out);
        out
    }

    /// Prints `e`, printing any subexpression for which `rename` answers as that name
    /// (used to print the temporaries of a CSE).
    pub fn print_with(&self, e: Id, style: Style, rename: &dyn Fn(Id) -> Option<String>) -> String {
        let p = Printer {
            cx: self,
            style,
            rename: Some(rename),
        };
        let mut out = String::new();
        p.expr(e, Prec::Sum, &mut out);
        out
    }

    /// `e` in the plain input syntax.
    pub fn to_plain(&self, e: Id) -> String {
        self.print(e, Style::Plain)
    }

    /// `e` in Unicode.
    pub fn to_unicode(&self, e: Id) -> String {
        self.print(e, Style::Unicode)
    }

    /// `e` in LaTeX.
    pub fn to_latex(&self, e: Id) -> String {
        self.print(e, Style::Latex)
    }
}

impl Printer<'_> {
    fn expr(&self, e: Id, prec: Prec, out: &mut String) {
        if let Some(name) = self.rename.and_then(|r| r(e)) {
            out.push_str(&name);
            return;
        }
        match self.cx.node(e) {
            Node::Add(ts) => {
                let paren = prec > Prec::Sum;
                if paren {
                    out.push_str(self.open());
                }
                for (i, &t) in ts.iter().enumerate() {
                    let parts = self.split(t);
                    match (i, parts.negative) {
                        (0, true) => out.push_str(self.minus_prefix()),
                        (0, false) => {}
                        (_, true) => out.push_str(self.minus_infix()),
                        (_, false) => out.push_str(" + "),
                    }
                    self.term(&parts, out);
                }
                if paren {
                    out.push_str(self.close());
                }
            }
            _ => {
                let parts = self.split(e);
                let paren = prec == Prec::Product && parts.negative;
                if paren {
                    out.push_str(self.open());
                }
                if parts.negative {
                    out.push_str(self.minus_prefix());
                }
                self.term(&parts, out);
                if paren {
                    out.push_str(self.close());
                }
            }
        }
    }

    fn split(&self, e: Id) -> TermParts {
        let mut parts = TermParts {
            negative: false,
            coeff: Rational::ONE,
            numer: Vec::new(),
            denom: Vec::new(),
        };
        let push = |parts: &mut TermParts, f: Id| {
            if self.rename.and_then(|r| r(f)).is_some() {
                parts.numer.push((f, Rational::ONE));
                return;
            }
            let (b, q) = self.cx.base_exp(f);
            if q.is_negative() {
                parts.denom.push((b, q.neg()));
            } else {
                parts.numer.push((b, q));
            }
        };
        match self.cx.node(e) {
            Node::Num(q) => parts.coeff = q.clone(),
            Node::Mul(fs) => {
                for &f in fs.iter() {
                    match self.cx.node(f) {
                        Node::Num(q) => parts.coeff = q.clone(),
                        _ => push(&mut parts, f),
                    }
                }
            }
            _ => push(&mut parts, e),
        }
        if parts.coeff.is_negative() {
            parts.negative = true;
            parts.coeff = parts.coeff.neg();
        }
        parts
    }

    fn term(&self, parts: &TermParts, out: &mut String) {
        let (p, q) = parts.coeff.numer_denom();
        let p_one = p == 1.into();
        let q_one = q == 1.into();
        let has_den = !q_one || !parts.denom.is_empty();
        match self.style {
            Style::Latex => {
                let mut num = String::new();
                if !p_one || parts.numer.is_empty() {
                    num.push_str(&p.to_string());
                }
                self.factors(&parts.numer, &mut num, !p_one);
                if has_den {
                    let mut den = String::new();
                    if !q_one {
                        den.push_str(&q.to_string());
                    }
                    self.factors(&parts.denom, &mut den, !q_one);
                    out.push_str(&format!("\\frac{{{num}}}{{{den}}}"));
                } else {
                    out.push_str(&num);
                }
            }
            Style::Plain | Style::Unicode => {
                if !p_one || parts.numer.is_empty() {
                    out.push_str(&p.to_string());
                }
                self.factors(&parts.numer, out, !p_one);
                if has_den {
                    out.push('/');
                    let count = parts.denom.len() + usize::from(!q_one);
                    if count > 1 {
                        out.push('(');
                    }
                    if !q_one {
                        out.push_str(&q.to_string());
                    }
                    self.factors(&parts.denom, out, !q_one);
                    if count > 1 {
                        out.push(')');
                    }
                }
            }
        }
    }

    fn times(&self) -> &'static str {
        match self.style {
            Style::Plain => "*",
            Style::Unicode => "·",
            Style::Latex => " ",
        }
    }

    fn factors(&self, fs: &[(Id, Rational)], out: &mut String, mut started: bool) {
        // a lone sum as the whole numerator or denominator of \frac needs no parentheses
        if let ([(b, q)], false, Style::Latex) = (fs, started, self.style) {
            if q.is_one() && matches!(self.cx.node(*b), Node::Add(_)) {
                self.expr(*b, Prec::Sum, out);
                return;
            }
        }
        for (b, q) in fs {
            if started {
                // a number followed by a number needs an explicit product in LaTeX
                let numeric_base = matches!(self.cx.node(*b), Node::Num(_));
                if self.style == Style::Latex && numeric_base {
                    out.push_str(" \\cdot ");
                } else {
                    out.push_str(self.times());
                }
            }
            started = true;
            self.power(*b, q, out);
        }
    }

    fn power(&self, b: Id, q: &Rational, out: &mut String) {
        if q.is_one() {
            self.base(b, false, out);
            return;
        }
        let half = *q == Rational::new(1, 2);
        let renamed = self.rename.and_then(|r| r(b)).is_some();
        // functions to integer powers print as sin²θ in the pretty styles
        if let (Node::Fun(f, x), Some(k), false) = (self.cx.node(b), q.to_i64(), renamed) {
            if self.style != Style::Plain && k > 0 && matches!(f, Func::Sin | Func::Cos | Func::Tan)
            {
                self.function(*f, *x, Some(k), out);
                return;
            }
        }
        match self.style {
            Style::Plain => {
                self.base(b, true, out);
                out.push('^');
                if q.is_integer() && !q.is_negative() {
                    out.push_str(&q.to_string());
                } else {
                    out.push_str(&format!("({q})"));
                }
            }
            Style::Unicode => {
                if half {
                    out.push('√');
                    self.base(b, true, out);
                } else {
                    self.base(b, true, out);
                    match q.to_i64() {
                        Some(k) => out.push_str(&superscript(k)),
                        None => out.push_str(&format!("^({q})")),
                    }
                }
            }
            Style::Latex => {
                if half {
                    let mut inner = String::new();
                    self.expr(b, Prec::Sum, &mut inner);
                    out.push_str(&format!("\\sqrt{{{inner}}}"));
                } else {
                    self.base(b, true, out);
                    out.push_str(&format!("^{{{q}}}"));
                }
            }
        }
    }

    fn function(&self, f: Func, x: Id, power: Option<i64>, out: &mut String) {
        let simple_arg =
            matches!(self.cx.node(x), Node::Sym(_)) && self.rename.and_then(|r| r(x)).is_none();
        match self.style {
            Style::Plain => {
                out.push_str(f.name());
                out.push('(');
                self.expr(x, Prec::Sum, out);
                out.push(')');
            }
            Style::Unicode => {
                if f == Func::Abs {
                    out.push('|');
                    self.expr(x, Prec::Sum, out);
                    out.push('|');
                    return;
                }
                out.push_str(match f {
                    Func::Sign => "sgn",
                    _ => f.name(),
                });
                if let Some(k) = power {
                    out.push_str(&superscript(k));
                }
                if simple_arg {
                    if power.is_none() {
                        out.push(' ');
                    }
                    self.atom(x, out);
                } else {
                    out.push('(');
                    self.expr(x, Prec::Sum, out);
                    out.push(')');
                }
            }
            Style::Latex => {
                let mut arg = String::new();
                self.expr(x, Prec::Sum, &mut arg);
                match f {
                    Func::Abs => out.push_str(&format!("\\left|{arg}\\right|")),
                    Func::Exp => out.push_str(&format!("e^{{{arg}}}")),
                    _ => {
                        out.push_str(match f {
                            Func::Sin => "\\sin",
                            Func::Cos => "\\cos",
                            Func::Tan => "\\tan",
                            Func::Ln => "\\ln",
                            _ => "\\operatorname{sgn}",
                        });
                        if let Some(k) = power {
                            out.push_str(&format!("^{{{k}}}"));
                        }
                        if simple_arg && f != Func::Sign {
                            if !arg.starts_with('\\') {
                                out.push(' ');
                            }
                            out.push_str(&arg);
                        } else {
                            out.push_str(&format!("\\left({arg}\\right)"));
                        }
                    }
                }
            }
        }
    }

    fn leaf_symbol(&self, s: crate::SymId, out: &mut String) {
        let sym = self.cx.symbol(s);
        match self.style {
            Style::Plain => out.push_str(&sym.name),
            Style::Unicode => out.push_str(&unicode_name(&sym.name)),
            Style::Latex => match (&sym.latex, &sym.kind) {
                (Some(l), _) => out.push_str(l),
                (None, SymbolKind::Derivative { of, order })
                    if self.cx.symbol(*of).latex.is_some() =>
                {
                    let base = self.cx.symbol(*of).latex.as_deref().unwrap_or_default();
                    out.push_str(&latex_derivative(base, (*order).into()));
                }
                _ => out.push_str(&latex_name(&sym.name)),
            },
        }
    }

    fn open(&self) -> &'static str {
        if self.style == Style::Latex {
            "\\left("
        } else {
            "("
        }
    }

    fn close(&self) -> &'static str {
        if self.style == Style::Latex {
            "\\right)"
        } else {
            ")"
        }
    }

    fn minus_prefix(&self) -> &'static str {
        if self.style == Style::Unicode {
            "−"
        } else {
            "-"
        }
    }

    fn minus_infix(&self) -> &'static str {
        if self.style == Style::Unicode {
            " − "
        } else {
            " - "
        }
    }
}

impl Printer<'_> {
    /// A factor of a product (`in_power == false`) or the base of a power.
    fn base(&self, b: Id, in_power: bool, out: &mut String) {
        if let Some(name) = self.rename.and_then(|r| r(b)) {
            out.push_str(&name);
            return;
        }
        let wrap = |out: &mut String| {
            out.push_str(self.open());
            self.expr(b, Prec::Sum, out);
            out.push_str(self.close());
        };
        match self.cx.node(b) {
            Node::Add(_) => wrap(out),
            Node::Mul(_) | Node::Pow(..) if in_power => wrap(out),
            Node::Mul(_) | Node::Pow(..) => self.expr(b, Prec::Product, out),
            Node::Num(q) if in_power && (q.is_negative() || !q.is_integer()) => wrap(out),
            _ => self.atom(b, out),
        }
    }

    /// A symbol, function call, number or the undefined marker.
    fn atom(&self, e: Id, out: &mut String) {
        if let Some(name) = self.rename.and_then(|r| r(e)) {
            out.push_str(&name);
            return;
        }
        match self.cx.node(e) {
            Node::Sym(s) => self.leaf_symbol(*s, out),
            Node::Fun(f, x) => self.function(*f, *x, None, out),
            Node::Undefined => out.push_str("undefined"),
            Node::Num(q) => out.push_str(&q.to_string()),
            _ => self.expr(e, Prec::Sum, out),
        }
    }
}

fn superscript(k: i64) -> String {
    k.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            d => char::from_u32(0x2070 + d.to_digit(10).unwrap_or(0)).unwrap_or(d),
        })
        .collect()
}
