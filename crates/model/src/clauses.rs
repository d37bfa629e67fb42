//! The syntax inside one statement: its head and its `keyword value` clauses, and
//! the values a clause holds — names, strings, expressions, vectors. Nothing here
//! knows what a name refers to; expressions are parsed, not yet built.

use crate::source::{Source, R};
use crate::syntax::{matching_close, Statement, Tok, TokKind};
use std::ops::Range;
use sym::Ast;

/// Words that start statements.
pub const STATEMENTS: &[&str] = &[
    "parameter",
    "let",
    "coordinate",
    "input",
    "particle",
    "body",
    "point",
    "joint",
    "gravity",
    "spring",
    "damper",
    "potential",
    "force",
    "moment",
    "friction",
    "torsion",
    "constraint",
    "rolling",
    "contact",
    "limit",
];

/// Words that start clauses inside statements. A clause word is read as a clause
/// only in the statements that take it; elsewhere it may be a declared name.
pub const CLAUSES: &[&str] = &[
    "unit",
    "latex",
    "rate",
    "mass",
    "inertia",
    "at",
    "angle",
    "on",
    "pin",
    "slider",
    "along",
    "coefficient",
    "radius",
    "normal",
    "stiffness",
    "between",
    "length",
    "reaction",
    "products",
    "rotation",
    "axis",
    "distance",
    "from",
    "to",
    "ball",
    "static",
    "offset",
    "guess",
    "restitution",
    "friction",
    "plane",
    "line",
    "through",
];

/// Byte range from the first to the last token.
pub(crate) fn span_of(toks: &[Tok]) -> Range<usize> {
    match (toks.first(), toks.last()) {
        (Some(a), Some(b)) => a.span.start..b.span.end,
        _ => 0..0,
    }
}

/// A parsed expression and where it is in the file.
#[derive(Clone, Debug)]
pub(crate) struct Expr {
    /// The syntax tree; its spans are relative to `offset`.
    pub ast: Ast,
    /// Byte offset of the expression's text in the file.
    pub offset: usize,
    /// Byte range of the whole expression.
    pub span: Range<usize>,
}

impl Expr {
    /// Every name in the expression with its span in the file, in text order.
    pub fn names(&self) -> Vec<(&str, Range<usize>)> {
        self.ast
            .names()
            .into_iter()
            .map(|(n, s)| (n, s.start + self.offset..s.end + self.offset))
            .collect()
    }
}

/// `(x, y)` or `s*(x, y)`, with any number of components (checked where used).
#[derive(Clone, Debug)]
pub(crate) struct Vector {
    pub parts: Vec<Expr>,
    pub scale: Option<Expr>,
    pub span: Range<usize>,
}

/// A name that refers to something declared elsewhere.
#[derive(Clone, Debug)]
pub(crate) struct NameRef {
    pub name: String,
    pub span: Range<usize>,
}

/// A statement split into its head (the tokens before the first clause) and its
/// clauses.
pub(crate) struct Clauses<'s> {
    pub head: &'s [Tok],
    items: Vec<(&'s str, Range<usize>, &'s [Tok])>,
}

impl<'s> Clauses<'s> {
    /// The value of clause `kw`, if given.
    pub fn get(&self, kw: &str) -> Option<&'s [Tok]> {
        self.items
            .iter()
            .find(|(k, _, _)| *k == kw)
            .map(|(_, _, t)| *t)
    }

    /// The span of the keyword of clause `kw`, if given.
    pub fn keyword_span(&self, kw: &str) -> Option<Range<usize>> {
        self.items
            .iter()
            .find(|(k, _, _)| *k == kw)
            .map(|(_, s, _)| s.clone())
    }
}

/// Reads the clauses of one statement.
pub(crate) struct ClauseReader<'a> {
    pub src: &'a Source,
    /// Is this word a declared name (so that a clause word which the statement
    /// does not take may still be a name)?
    pub is_name: &'a dyn Fn(&str) -> bool,
}

impl ClauseReader<'_> {
    /// Splits `toks` (the statement after its keyword, and after its name for a
    /// declaration) into a head and clauses; `allowed` are the clauses that
    /// statement `kind` takes.
    pub fn split<'s>(&self, toks: &'s [Tok], kind: &str, allowed: &[&str]) -> R<Clauses<'s>> {
        let mut depth = 0i32;
        let mut starts: Vec<(usize, &'s str)> = Vec::new();
        for (k, t) in toks.iter().enumerate() {
            match &t.kind {
                TokKind::Open => depth += 1,
                TokKind::Close => depth -= 1,
                TokKind::Word(w) if depth == 0 && CLAUSES.contains(&w.as_str()) => {
                    if !allowed.contains(&w.as_str()) {
                        if (self.is_name)(w) {
                            continue;
                        }
                        return Err(self.src.err(
                            t.span.clone(),
                            format!("`{w}` does not belong in a `{kind}` statement"),
                            "not expected here",
                            Some(if allowed.is_empty() {
                                format!("`{kind}` takes no clauses")
                            } else {
                                format!("`{kind}` takes: {}", allowed.join(", "))
                            }),
                        ));
                    }
                    if starts.iter().any(|(_, k2)| *k2 == w.as_str()) {
                        let also = if (self.is_name)(w) {
                            format!(" (`{w}` is also a declared name: a name that is a keyword of this statement cannot be used in it)")
                        } else {
                            String::new()
                        };
                        return Err(self.src.err(
                            t.span.clone(),
                            format!("`{w}` is given twice{also}"),
                            "again here",
                            None,
                        ));
                    }
                    starts.push((k, w.as_str()));
                }
                _ => {}
            }
        }
        let head_end = starts.first().map_or(toks.len(), |&(k, _)| k);
        let mut items = Vec::new();
        for (n, &(k, w)) in starts.iter().enumerate() {
            let end = starts.get(n + 1).map_or(toks.len(), |&(k2, _)| k2);
            let value = &toks[k + 1..end];
            if value.is_empty() && w != "normal" {
                return Err(self.src.err(
                    toks[k].span.clone(),
                    format!("`{w}` needs a value"),
                    "nothing follows",
                    None,
                ));
            }
            items.push((w, toks[k].span.clone(), value));
        }
        Ok(Clauses {
            head: &toks[..head_end],
            items,
        })
    }

    /// The value of a clause the statement cannot do without.
    pub fn required<'s>(
        &self,
        c: &Clauses<'s>,
        kw: &str,
        st: &Statement,
        example: &str,
    ) -> R<&'s [Tok]> {
        c.get(kw).ok_or_else(|| {
            let first = span_of(&st.toks[..st.toks.len().min(2)]);
            self.src.err(
                first,
                format!(
                    "`{}` needs `{kw}`",
                    st.toks[0].word().unwrap_or("statement")
                ),
                format!("no `{kw}` given"),
                Some(format!("add e.g. `{example}`")),
            )
        })
    }

    /// A single name.
    pub fn name(&self, toks: &[Tok], what: &str, at: Range<usize>) -> R<NameRef> {
        match toks {
            [t] => match t.word() {
                Some(w) => Ok(NameRef {
                    name: w.to_string(),
                    span: t.span.clone(),
                }),
                None => Err(self.src.err(
                    t.span.clone(),
                    format!("expected a {what} name"),
                    "not a name",
                    None,
                )),
            },
            [] => Err(self
                .src
                .err(at, format!("expected a {what} name"), "missing", None)),
            _ => Err(self.src.err(
                span_of(toks),
                format!("expected a single {what} name"),
                "more than a name",
                None,
            )),
        }
    }

    /// A double-quoted string.
    pub fn string(&self, toks: &[Tok]) -> R<String> {
        match toks {
            [Tok {
                kind: TokKind::Str(s),
                ..
            }] => Ok(s.clone()),
            _ => Err(self.src.err(
                span_of(toks),
                "expected a quoted string",
                "not a string",
                Some("e.g. latex \"\\mu_{s}\"".into()),
            )),
        }
    }

    /// An expression (parsed, with its place in the file).
    pub fn expr(&self, toks: &[Tok], missing_at: Range<usize>) -> R<Expr> {
        if toks.is_empty() {
            return Err(self
                .src
                .err(missing_at, "expected an expression", "nothing here", None));
        }
        let span = span_of(toks);
        let offset = span.start;
        let ast = sym::parse_expression(&self.src.text[span.clone()]).map_err(|e| {
            let sp = e.span.start + offset..e.span.end + offset;
            self.src.err(sp, e.message.clone(), "here", e.hint.clone())
        })?;
        Ok(Expr { ast, offset, span })
    }

    /// The comma-separated expressions of a parenthesized list `(a, b, …)`
    /// (one or more; `toks` is the list from its `(` to its `)`).
    pub fn vector_parts(&self, toks: &[Tok], at: Range<usize>) -> R<Vec<Expr>> {
        self.components(toks, at)
    }

    fn components(&self, toks: &[Tok], at: Range<usize>) -> R<Vec<Expr>> {
        let inner = &toks[1..toks.len().saturating_sub(1).max(1)];
        let mut depth = 0i32;
        let mut commas: Vec<usize> = Vec::new();
        for (k, t) in inner.iter().enumerate() {
            match t.kind {
                TokKind::Open => depth += 1,
                TokKind::Close => depth -= 1,
                TokKind::Comma if depth == 0 => commas.push(k),
                _ => {}
            }
        }
        let mut parts = Vec::with_capacity(commas.len() + 1);
        let mut from = 0;
        for &c in commas.iter().chain(std::iter::once(&inner.len())) {
            let here = if from == 0 {
                at.clone()
            } else {
                inner[from - 1].span.clone()
            };
            parts.push(self.expr(&inner[from..c], here)?);
            from = c + 1;
        }
        Ok(parts)
    }

    /// `(x, y, …)` or `scalar*(x, y, …)`.
    pub fn vector(&self, toks: &[Tok], missing_at: Range<usize>) -> R<Vector> {
        if toks.is_empty() {
            return Err(self.src.err(
                missing_at,
                "expected a vector `(x, y)` or `(x, y, z)`",
                "nothing here",
                None,
            ));
        }
        let not_vector = || {
            self.src.err(
                span_of(toks),
                "expected a vector `(x, y)` or `(x, y, z)`",
                "not a vector",
                Some("write positions and forces as `(x, y)`, optionally scaled: `f*(cos(a), sin(a))`".into()),
            )
        };
        let last = toks.len() - 1;
        if !matches!(toks[last].kind, TokKind::Close) {
            return Err(not_vector());
        }
        // the `(` matching the final `)`
        let open = (0..=last)
            .rev()
            .find(|&k| {
                matches!(toks[k].kind, TokKind::Open) && matching_close(toks, k) == Some(last)
            })
            .ok_or_else(not_vector)?;
        if open > 0 && toks[open - 1].word().is_some() {
            // `f(x, y)`: a call, not a vector
            return Err(not_vector());
        }
        let parts = self.components(&toks[open..], toks[open].span.clone())?;
        if parts.len() == 1 {
            return Err(self.src.err(
                span_of(toks),
                "expected a vector `(x, y)` or `(x, y, z)`: found one component",
                "not a vector",
                Some("separate the components with commas".into()),
            ));
        }
        let scale = if open == 0 {
            None
        } else if open >= 2 && matches!(toks[open - 1].kind, TokKind::Op('*')) {
            Some(self.expr(&toks[..open - 1], toks[0].span.clone())?)
        } else {
            return Err(not_vector());
        };
        Ok(Vector {
            parts,
            scale,
            span: span_of(toks),
        })
    }
}
