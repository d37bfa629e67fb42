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

/// Binary operators of the syntax.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `^`
    Pow,
}

/// A node of the syntax tree with the span it was parsed from.
#[derive(Clone, Debug, PartialEq)]
pub struct Ast {
    /// What the node is.
    pub kind: AstKind,
    /// Where it is in the text.
    pub span: Span,
}

/// The kinds of syntax-tree nodes.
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
    /// A binary operation.
    Binary(BinOp, Box<Ast>, Box<Ast>),
}

impl Ast {
    /// Every name used in the tree (not function names), with its span, in text order.
    pub fn names(&self) -> Vec<(&str, Span)> {
        let mut out = Vec::new();
        self.collect_names(&mut out);
        out
    }

    fn collect_names<'a>(&'a self, out: &mut Vec<(&'a str, Span)>) {
        match &self.kind {
            AstKind::Number(_) => {}
            AstKind::Name(n) => out.push((n, self.span.clone())),
            AstKind::Call { args, .. } => args.iter().for_each(|a| a.collect_names(out)),
            AstKind::Neg(a) => a.collect_names(out),
            AstKind::Binary(_, a, b) => {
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
            let lit = &text[start..i];
            let q = Rational::parse_decimal(lit)
                .ok_or_else(|| ParseError::new(start..i, format!("malformed number `{lit}`")))?;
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
                let err = ParseError::new(start..end, format!("unexpected character `{ch}`"));
                return Err(if ch.is_alphabetic() {
                    err.with_hint("names are ASCII: write Greek letters by name (theta, mu, omega)")
                } else {
                    err.with_hint(
                        "expressions use + - * / ^, parentheses, names, numbers and function calls",
                    )
                });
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

    fn expr(&mut self) -> Result<Ast, ParseError> {
        let mut lhs = self.term()?;
        while let Tok::Op(c @ ('+' | '-')) = *self.peek() {
            self.bump();
            let rhs = self.term()?;
            let op = if c == '+' { BinOp::Add } else { BinOp::Sub };
            lhs = binary(op, lhs, rhs);
        }
        Ok(lhs)
    }

    fn term(&mut self) -> Result<Ast, ParseError> {
        let mut lhs = self.unary()?;
        loop {
            match *self.peek() {
                Tok::Op(c @ ('*' | '/')) => {
                    self.bump();
                    let rhs = self.unary()?;
                    let op = if c == '*' { BinOp::Mul } else { BinOp::Div };
                    lhs = binary(op, lhs, rhs);
                }
                Tok::Num(_) | Tok::Name(_) | Tok::LParen => {
                    let sp = self.span();
                    let next = describe(self.peek());
                    return Err(
                        ParseError::new(sp, format!("expected an operator before {next}"))
                            .with_hint("write products with `*`, e.g. `2*x`, `m*g`"),
                    );
                }
                _ => return Ok(lhs),
            }
        }
    }

    fn unary(&mut self) -> Result<Ast, ParseError> {
        match *self.peek() {
            Tok::Op('-') => {
                let (_, sp) = self.bump();
                let inner = self.unary()?;
                let span = sp.start..inner.span.end;
                Ok(Ast {
                    kind: AstKind::Neg(Box::new(inner)),
                    span,
                })
            }
            Tok::Op('+') => {
                self.bump();
                self.unary()
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Ast, ParseError> {
        let base = self.primary()?;
        if *self.peek() == Tok::Op('^') {
            self.bump();
            let exp = self.unary()?;
            return Ok(binary(BinOp::Pow, base, exp));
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
                let inner = self.expr()?;
                let close = self.expect_close()?;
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

fn binary(op: BinOp, a: Ast, b: Ast) -> Ast {
    let span = a.span.start..b.span.end;
    Ast {
        kind: AstKind::Binary(op, Box::new(a), Box::new(b)),
        span,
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

impl Context {
    /// Builds a syntax tree into a canonical expression; `resolve` turns each name
    /// into an expression (or an error pointing at its span).
    pub fn build(
        &mut self,
        ast: &Ast,
        resolve: &mut dyn FnMut(&mut Context, &str, &Span) -> Result<Id, ParseError>,
    ) -> Result<Id, ParseError> {
        let e = match &ast.kind {
            AstKind::Number(q) => self.num(q.clone()),
            AstKind::Name(n) => resolve(self, n, &ast.span)?,
            AstKind::Neg(a) => {
                let x = self.build(a, resolve)?;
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
                let x = self.build(&args[0], resolve)?;
                match f {
                    Some(f) => self.fun(f, x),
                    None => self.sqrt(x),
                }
            }
            AstKind::Binary(op, a, b) => {
                let x = self.build(a, resolve)?;
                let y = self.build(b, resolve)?;
                match op {
                    BinOp::Add => self.add2(x, y),
                    BinOp::Sub => self.sub(x, y),
                    BinOp::Mul => self.mul2(x, y),
                    BinOp::Div => {
                        if matches!(self.node(y), Node::Num(q) if q.is_zero()) {
                            return Err(ParseError::new(b.span.clone(), "division by zero"));
                        }
                        self.div(x, y)
                    }
                    BinOp::Pow => match self.node(y) {
                        Node::Num(q) => {
                            let q = q.clone();
                            self.pow(x, q)
                        }
                        _ => {
                            return Err(ParseError::new(
                                b.span.clone(),
                                "exponent must be a number",
                            )
                            .with_hint("for a variable exponent write exp(b*ln(a))"))
                        }
                    },
                }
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
