//! Parser of expression text into a spanned syntax tree, and building that tree
//! into canonical expressions.
//!
//! Grammar (usual precedence, `^` binds tightest and is right-associative,
//! unary minus binds looser than `^`, so `-x^2` is `-(x^2)`):
//!
//! ```text
//! expr    := term (("+" | "-") term)*
//! term    := unary (("*" | "/") unary)*
//! unary   := ("-" | "+") unary | power
//! power   := primary (("^" | "**") unary)?
//! primary := number | name | name "(" expr ")" | "(" expr ")"
//! ```
//!
//! Hand-written rather than generated: it is small, and every error must carry a
//! precise byte span and a hint for the model-file diagnostics.

use crate::context::Context;
use crate::node::{Func, Id, Node};
use crate::rational::Rational;
use crate::symbol::{split_derivative_name, SymbolKind};
use std::ops::Range;

/// Byte range into the parsed text.
pub type Span = Range<usize>;

/// An error in expression text: where, what, and what to do about it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct ParseError {
    /// Byte range of the offending text (empty at the end of input).
    pub span: Span,
    /// What is wrong.
    pub message: String,
    /// How to fix it, when there is something useful to say.
    pub hint: Option<String>,
}

impl ParseError {
    fn new(span: Span, message: impl Into<String>) -> Self {
        ParseError {
            span,
            message: message.into(),
            hint: None,
        }
    }

    /// Adds a hint.
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    /// 1-based column of the error's start in a one-line `text` (in characters).
    pub fn column(&self, text: &str) -> usize {
        text[..self.span.start.min(text.len())].chars().count() + 1
    }
}

/// Characters that show as nothing (or as a space) in an editor.
fn is_invisible(ch: char) -> bool {
    ch.is_control()
        || matches!(
            ch,
            '\u{a0}' | '\u{ad}' | '\u{200b}'..='\u{200f}' | '\u{2028}'..='\u{202f}' | '\u{2060}' | '\u{feff}'
        )
}

/// The message and hint for a character that has no place in an expression or a
/// model file, naming its code point (and, for the invisible ones met in practice,
/// what it is).
///
/// ```
/// assert_eq!(sym::unexpected_character('\0').0, "unexpected invisible character U+0000 (NUL)");
/// ```
pub fn unexpected_character(ch: char) -> (String, &'static str) {
    let name = match ch {
        '\0' => Some("NUL"),
        '\u{a0}' => Some("no-break space"),
        '\u{ad}' => Some("soft hyphen"),
        '\u{200b}' => Some("zero-width space"),
        '\u{200c}' => Some("zero-width non-joiner"),
        '\u{200d}' => Some("zero-width joiner"),
        '\u{2028}' => Some("line separator"),
        '\u{2029}' => Some("paragraph separator"),
        '\u{feff}' => Some("byte-order mark"),
        c if c.is_control() => Some("control character"),
        _ => None,
    };
    let code = format!("U+{:04X}", ch as u32);
    let message = match name {
        Some(n) => format!("unexpected invisible character {code} ({n})"),
        None if is_invisible(ch) => format!("unexpected invisible character {code}"),
        None => format!("unexpected character `{ch}` ({code})"),
    };
    let hint = if ch.is_alphabetic() {
        "names are ASCII: write Greek letters by name (theta, mu, omega)"
    } else if is_invisible(ch) {
        "delete it: an invisible character, often pasted in with the text"
    } else {
        "expressions use + - * / ^, parentheses, names, numbers and function calls"
    };
    (message, hint)
}

/// Deepest nesting of parentheses, calls, unary signs and exponents an expression
/// may have. Real models nest a handful of levels; the limit keeps every recursive
/// pass over an expression (parsing, building, printing, differentiating) far from
/// the end of the stack.
pub const MAX_NESTING: usize = 100;

/// Longest number literal accepted, in characters.
pub const MAX_NUMBER_LENGTH: usize = 10_000;

/// Largest numerator or denominator of a numeric exponent (`x^1000`, `x^(1/1000)`).
pub const MAX_EXPONENT: i64 = 1000;

/// A node of the syntax tree with the span it was parsed from.
#[derive(Clone, Debug, PartialEq)]
pub struct Ast {
    /// What the node is.
    pub kind: AstKind,
    /// Where it is in the text.
    pub span: Span,
}

/// The kinds of syntax-tree nodes. Sums and products are n-ary, so that a long
/// flat sum is one node, not a chain as deep as it is long.
#[derive(Clone, Debug, PartialEq)]
pub enum AstKind {
    /// A number literal, exact.
    Number(Rational),
    /// A name.
    Name(String),
    /// A function call `name(arg, …)`.
    Call {
        /// Function name.
        name: String,
        /// Span of the name alone.
        name_span: Span,
        /// Arguments.
        args: Vec<Ast>,
    },
    /// Unary minus.
    Neg(Box<Ast>),
    /// `a + b - c`: the terms, each with `true` when it is subtracted.
    Sum(Vec<(bool, Ast)>),
    /// `a * b / c`: the factors, each with `true` when it divides.
    Product(Vec<(bool, Ast)>),
    /// `base ^ exponent`.
    Pow(Box<Ast>, Box<Ast>),
}

impl Ast {
    /// Every name used in the tree (not function names), with its span, in text order.
    pub fn names(&self) -> Vec<(&str, Span)> {
        let mut out = Vec::new();
        self.collect_names(&mut out);
        out
    }

    /// Every function call in the tree: the function's name and the span of that
    /// name, in text order.
    pub fn calls(&self) -> Vec<(&str, Span)> {
        let mut out = Vec::new();
        let mut stack = vec![self];
        while let Some(a) = stack.pop() {
            match &a.kind {
                AstKind::Number(_) | AstKind::Name(_) => {}
                AstKind::Call {
                    name,
                    name_span,
                    args,
                } => {
                    out.push((name.as_str(), name_span.clone()));
                    stack.extend(args.iter().rev());
                }
                AstKind::Neg(x) => stack.push(x),
                AstKind::Sum(items) | AstKind::Product(items) => {
                    stack.extend(items.iter().rev().map(|(_, x)| x))
                }
                AstKind::Pow(x, y) => {
                    stack.push(y);
                    stack.push(x);
                }
            }
        }
        out
    }

    fn collect_names<'a>(&'a self, out: &mut Vec<(&'a str, Span)>) {
        match &self.kind {
            AstKind::Number(_) => {}
            AstKind::Name(n) => out.push((n, self.span.clone())),
            AstKind::Call { args, .. } => args.iter().for_each(|a| a.collect_names(out)),
            AstKind::Neg(a) => a.collect_names(out),
            AstKind::Sum(items) | AstKind::Product(items) => {
                items.iter().for_each(|(_, a)| a.collect_names(out))
            }
            AstKind::Pow(a, b) => {
                a.collect_names(out);
                b.collect_names(out);
            }
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(Rational),
    Name(String),
    Op(char),
    LParen,
    RParen,
    Comma,
    End,
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Num(q) => format!("number `{q}`"),
        Tok::Name(n) => format!("`{n}`"),
        Tok::Op(c) => format!("`{c}`"),
        Tok::LParen => "`(`".into(),
        Tok::RParen => "`)`".into(),
        Tok::Comma => "`,`".into(),
        Tok::End => "end of expression".into(),
    }
}

/// End of the number literal starting at `start` (digits and `.`, then an optional
/// exponent `e[+-]digits`); shared with the model-file lexer.
pub fn number_end(bytes: &[u8], start: usize) -> usize {
    let mut i = start;
    while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
        i += 1;
    }
    if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
        let mut j = i + 1;
        if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
            j += 1;
        }
        if j < bytes.len() && bytes[j].is_ascii_digit() {
            i = j;
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
            }
        }
    }
    i
}

/// A number literal read exactly, when it is one a double-precision simulation can
/// represent: `1e400` would become infinite and `1e-400` zero, both silently.
fn number_literal(lit: &str, span: Span) -> Result<Rational, ParseError> {
    if lit.len() > MAX_NUMBER_LENGTH {
        return Err(ParseError::new(
            span,
            format!("number literal of {} characters is too long", lit.len()),
        )
        .with_hint(format!(
            "write at most {MAX_NUMBER_LENGTH} characters, with an exponent (`1.5e-3`)"
        )));
    }
    let q = Rational::parse_decimal(lit);
    let in_range = q.as_ref().is_some_and(in_double_range);
    match q {
        Some(q) if in_range => Ok(q),
        Some(_) | None if lit.bytes().filter(|&b| b == b'.').count() < 2 && looks_scaled(lit) => {
            Err(ParseError::new(
                span,
                format!("number `{lit}` is outside the range of double precision"),
            )
            .with_hint("numbers must lie between about 2.2e-308 and 1.8e308 in magnitude"))
        }
        _ => Err(ParseError::new(span, format!("malformed number `{lit}`"))),
    }
}

/// Is `q` a number double precision represents without overflow or underflow?
fn in_double_range(q: &Rational) -> bool {
    let v = q.to_f64();
    q.is_zero() || (v.is_finite() && v.abs() >= f64::MIN_POSITIVE)
}

/// Is `lit` a well-formed literal (digits, at most one point, an exponent)?
fn looks_scaled(lit: &str) -> bool {
    let mant = lit.split(['e', 'E']).next().unwrap_or("");
    !mant.is_empty() && mant != "." && mant.bytes().all(|b| b.is_ascii_digit() || b == b'.')
}

fn lex(text: &str) -> Result<Vec<(Tok, Span)>, ParseError> {
    let bytes = text.as_bytes();
    let mut toks = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        if c.is_ascii_digit() || (c == b'.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            i = number_end(bytes, i);
            let q = number_literal(&text[start..i], start..i)?;
            toks.push((Tok::Num(q), start..i));
            continue;
        }
        if c.is_ascii_alphabetic() || c == b'_' {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            toks.push((Tok::Name(text[start..i].to_string()), start..i));
            continue;
        }
        let tok = match c {
            b'+' | b'-' | b'/' | b'^' => Tok::Op(c as char),
            b'*' if bytes.get(i + 1) == Some(&b'*') => {
                i += 1;
                Tok::Op('^')
            }
            b'*' => Tok::Op('*'),
            b'(' => Tok::LParen,
            b')' => Tok::RParen,
            b',' => Tok::Comma,
            _ => {
                let ch = text[start..].chars().next().unwrap_or('?');
                let end = start + ch.len_utf8();
                let (message, hint) = unexpected_character(ch);
                return Err(ParseError::new(start..end, message).with_hint(hint));
            }
        };
        i += 1;
        toks.push((tok, start..i));
    }
    toks.push((Tok::End, text.len()..text.len()));
    Ok(toks)
}

struct Parser {
    toks: Vec<(Tok, Span)>,
    pos: usize,
    depth: usize,
}

impl Parser {
    fn peek(&self) -> &Tok {
        &self.toks[self.pos].0
    }

    fn span(&self) -> Span {
        self.toks[self.pos].1.clone()
    }

    fn bump(&mut self) -> (Tok, Span) {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }

    /// One level deeper (a parenthesis, a call, a sign, an exponent).
    fn enter(&mut self, at: Span) -> Result<(), ParseError> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            return Err(ParseError::new(
                at,
                format!("expression nested more than {MAX_NESTING} levels deep"),
            )
            .with_hint(format!(
                "the limit is {MAX_NESTING} levels of parentheses, calls, signs and exponents; \
                 name an inner part with `let` to split it"
            )));
        }
        Ok(())
    }

    fn leave(&mut self) {
        self.depth -= 1;
    }

    fn expr(&mut self) -> Result<Ast, ParseError> {
        let first = self.term()?;
        if !matches!(self.peek(), Tok::Op('+' | '-')) {
            return Ok(first);
        }
        let start = first.span.start;
        let mut terms = vec![(false, first)];
        while let Tok::Op(c @ ('+' | '-')) = *self.peek() {
            self.bump();
            terms.push((c == '-', self.term()?));
        }
        let end = terms.last().map_or(start, |(_, t)| t.span.end);
        Ok(Ast {
            kind: AstKind::Sum(terms),
            span: start..end,
        })
    }

    fn term(&mut self) -> Result<Ast, ParseError> {
        let first = self.unary()?;
        let start = first.span.start;
        let mut factors = vec![(false, first)];
        loop {
            match *self.peek() {
                Tok::Op(c @ ('*' | '/')) => {
                    self.bump();
                    factors.push((c == '/', self.unary()?));
                }
                Tok::Num(_) | Tok::Name(_) | Tok::LParen => {
                    let sp = self.span();
                    let next = describe(self.peek());
                    return Err(
                        ParseError::new(sp, format!("expected an operator before {next}"))
                            .with_hint("write products with `*`, e.g. `2*x`, `m*g`"),
                    );
                }
                _ => break,
            }
        }
        if factors.len() == 1 {
            return Ok(factors.pop().expect("one factor").1);
        }
        let end = factors.last().map_or(start, |(_, f)| f.span.end);
        Ok(Ast {
            kind: AstKind::Product(factors),
            span: start..end,
        })
    }

    fn unary(&mut self) -> Result<Ast, ParseError> {
        match *self.peek() {
            Tok::Op(c @ ('-' | '+')) => {
                let (_, sp) = self.bump();
                self.enter(sp.clone())?;
                let inner = self.unary()?;
                self.leave();
                if c == '+' {
                    return Ok(inner);
                }
                let span = sp.start..inner.span.end;
                Ok(Ast {
                    kind: AstKind::Neg(Box::new(inner)),
                    span,
                })
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Ast, ParseError> {
        let base = self.primary()?;
        if *self.peek() == Tok::Op('^') {
            let (_, sp) = self.bump();
            self.enter(sp)?;
            let exp = self.unary()?;
            self.leave();
            let span = base.span.start..exp.span.end;
            return Ok(Ast {
                kind: AstKind::Pow(Box::new(base), Box::new(exp)),
                span,
            });
        }
        Ok(base)
    }

    fn primary(&mut self) -> Result<Ast, ParseError> {
        let (tok, sp) = self.bump();
        match tok {
            Tok::Num(q) => Ok(Ast {
                kind: AstKind::Number(q),
                span: sp,
            }),
            Tok::Name(n) => {
                if *self.peek() != Tok::LParen {
                    return Ok(Ast {
                        kind: AstKind::Name(n),
                        span: sp,
                    });
                }
                self.bump();
                self.enter(sp.clone())?;
                let mut args = Vec::new();
                if *self.peek() != Tok::RParen {
                    loop {
                        args.push(self.expr()?);
                        if *self.peek() == Tok::Comma {
                            self.bump();
                            continue;
                        }
                        break;
                    }
                }
                let close = self.expect_close()?;
                self.leave();
                Ok(Ast {
                    kind: AstKind::Call {
                        name: n,
                        name_span: sp.clone(),
                        args,
                    },
                    span: sp.start..close.end,
                })
            }
            Tok::LParen => {
                self.enter(sp.clone())?;
                let inner = self.expr()?;
                let close = self.expect_close()?;
                self.leave();
                Ok(Ast {
                    kind: inner.kind,
                    span: sp.start..close.end,
                })
            }
            other => {
                let msg = format!(
                    "expected a number, a name or `(`, found {}",
                    describe(&other)
                );
                let err = ParseError::new(sp, msg);
                Err(match other {
                    Tok::End => err.with_hint("the expression ends too early"),
                    _ => err,
                })
            }
        }
    }

    fn expect_close(&mut self) -> Result<Span, ParseError> {
        if *self.peek() == Tok::RParen {
            return Ok(self.bump().1);
        }
        let sp = self.span();
        let found = describe(self.peek());
        Err(ParseError::new(sp, format!("expected `)`, found {found}"))
            .with_hint("a `(` earlier in the expression is never closed: add `)`"))
    }
}

/// Parses expression text into a syntax tree.
///
/// ```
/// let err = sym::parse_expression("sin(theta").unwrap_err();
/// assert_eq!(err.column("sin(theta"), 10);
/// assert!(err.message.contains("expected `)`"));
/// ```
pub fn parse_expression(text: &str) -> Result<Ast, ParseError> {
    let mut p = Parser {
        toks: lex(text)?,
        pos: 0,
        depth: 0,
    };
    let ast = p.expr()?;
    match p.peek() {
        Tok::End => Ok(ast),
        Tok::RParen => Err(ParseError::new(p.span(), "unmatched `)`")
            .with_hint("remove it, or add the `(` it closes")),
        t => {
            let msg = format!("unexpected {} after a complete expression", describe(t));
            Err(ParseError::new(p.span(), msg))
        }
    }
}

/// Names of the functions [`Context::build`] knows, for hints.
pub const FUNCTION_NAMES: &str = "sin, cos, tan, exp, ln, sqrt, abs, sign";

/// Is `name` a function [`Context::build`] knows (`sqrt`, `sgn` and `log` included)?
pub fn is_function_name(name: &str) -> bool {
    name == "sqrt" || Func::from_name(name).is_some()
}

impl Context {
    /// Builds a syntax tree into a canonical expression; `resolve` turns each name
    /// into an expression (or an error pointing at its span).
    pub fn build(
        &mut self,
        ast: &Ast,
        resolve: &mut dyn FnMut(&mut Context, &str, &Span) -> Result<Id, ParseError>,
    ) -> Result<Id, ParseError> {
        let e = self.build_node(ast, resolve)?;
        // constant folding may leave the range the simulation computes in
        // (1e300*1e300): such a number would silently become infinite
        let mut stack = vec![e];
        let mut seen = std::collections::HashSet::new();
        while let Some(x) = stack.pop() {
            if !seen.insert(x) {
                continue;
            }
            if let Node::Num(q) = self.node(x) {
                if !in_double_range(q) {
                    return Err(ParseError::new(
                        ast.span.clone(),
                        format!("the constant {q} in this expression is outside the range of double precision"),
                    )
                    .with_hint("numbers must lie between about 2.2e-308 and 1.8e308 in magnitude"));
                }
            }
            stack.extend(self.children(x));
        }
        Ok(e)
    }

    fn build_node(
        &mut self,
        ast: &Ast,
        resolve: &mut dyn FnMut(&mut Context, &str, &Span) -> Result<Id, ParseError>,
    ) -> Result<Id, ParseError> {
        let e = match &ast.kind {
            AstKind::Number(q) => self.num(q.clone()),
            AstKind::Name(n) => resolve(self, n, &ast.span)?,
            AstKind::Neg(a) => {
                let x = self.build_node(a, resolve)?;
                self.neg(x)
            }
            AstKind::Call {
                name,
                name_span,
                args,
            } => {
                let f = Func::from_name(name);
                if f.is_none() && name != "sqrt" {
                    return Err(ParseError::new(
                        name_span.clone(),
                        format!("unknown function `{name}`"),
                    )
                    .with_hint(format!("known functions: {FUNCTION_NAMES}")));
                }
                if args.len() != 1 {
                    return Err(ParseError::new(
                        ast.span.clone(),
                        format!("`{name}` takes 1 argument, {} given", args.len()),
                    ));
                }
                let x = self.build_node(&args[0], resolve)?;
                match f {
                    Some(f) => self.fun(f, x),
                    None => self.sqrt(x),
                }
            }
            AstKind::Sum(terms) => {
                let mut xs = Vec::with_capacity(terms.len());
                for (negated, t) in terms {
                    let x = self.build_node(t, resolve)?;
                    xs.push(if *negated { self.neg(x) } else { x });
                }
                self.add(&xs)
            }
            AstKind::Product(factors) => {
                let mut xs = Vec::with_capacity(factors.len());
                for (divides, f) in factors {
                    let x = self.build_node(f, resolve)?;
                    if *divides {
                        if matches!(self.node(x), Node::Num(q) if q.is_zero()) {
                            return Err(ParseError::new(f.span.clone(), "division by zero"));
                        }
                        xs.push(self.pow(x, Rational::MINUS_ONE));
                    } else {
                        xs.push(x);
                    }
                }
                self.mul(&xs)
            }
            AstKind::Pow(a, b) => {
                let x = self.build_node(a, resolve)?;
                let y = self.build_node(b, resolve)?;
                let Node::Num(q) = self.node(y) else {
                    return Err(ParseError::new(b.span.clone(), "exponent must be a number")
                        .with_hint("for a variable exponent write exp(b*ln(a))"));
                };
                let q = q.clone();
                let (p, r) = q.numer_denom();
                let small = |v: &num_bigint::BigInt| {
                    num_traits::ToPrimitive::to_i64(v)
                        .is_some_and(|v| v.unsigned_abs() <= MAX_EXPONENT as u64)
                };
                if let Some(b) = self.as_number(x) {
                    // b^q computed exactly would be a number of |q|·log10|b| digits
                    let digits = q.to_f64().abs() * b.to_f64().abs().log10();
                    if !b.is_zero() && digits.abs() > 308.2 {
                        return Err(ParseError::new(
                            ast.span.clone(),
                            format!("{b}^{q} is outside the range of double precision"),
                        )
                        .with_hint(
                            "numbers must lie between about 2.2e-308 and 1.8e308 in magnitude",
                        ));
                    }
                }
                if !(small(&p) && small(&r)) {
                    return Err(ParseError::new(
                        b.span.clone(),
                        format!("exponent `{q}` is too large"),
                    )
                    .with_hint(format!(
                        "numeric exponents have numerator and denominator of at most {MAX_EXPONENT}"
                    )));
                }
                self.pow(x, q)
            }
        };
        if matches!(self.node(e), Node::Undefined) {
            return Err(ParseError::new(
                ast.span.clone(),
                "undefined value (division by zero)",
            ));
        }
        Ok(e)
    }

    /// Parses and builds `text`. Names resolve to existing symbols of that name;
    /// `q_dot`, `q_ddot` to the derivatives of an existing coordinate or input `q`;
    /// `t` to time; any other name becomes a new parameter.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let a = cx.parse("(x + x*y)/4").unwrap();
    /// let b = cx.parse("0.25*(y*x + x)").unwrap();
    /// assert_eq!(a, b); // one canonical node
    /// assert_eq!(cx.to_plain(a), "(x + x*y)/4");
    /// ```
    pub fn parse(&mut self, text: &str) -> Result<Id, ParseError> {
        let ast = parse_expression(text)?;
        self.build(&ast, &mut |cx, name, _| Ok(cx.resolve_default(name)))
    }

    fn resolve_default(&mut self, name: &str) -> Id {
        if let Some(s) = self.lookup(name) {
            return self.sym(s);
        }
        if let Some((base, order)) = split_derivative_name(name) {
            if let Some(b) = self.lookup(base) {
                if matches!(
                    self.symbol(b).kind,
                    SymbolKind::Coordinate | SymbolKind::Input
                ) {
                    let mut s = b;
                    for _ in 0..order {
                        match self.derivative_symbol_of(s) {
                            Some(d) => s = d,
                            None => break,
                        }
                    }
                    return self.sym(s);
                }
            }
        }
        self.parameter(name)
    }
}
