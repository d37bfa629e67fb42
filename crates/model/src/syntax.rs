//! The statement layer of the model format: comments, tokens, statements.
//!
//! One statement per line; a line break inside parentheses, or after a trailing
//! `\`, continues the statement. `#` starts a comment. Expressions are kept as
//! byte ranges of the file so that their errors point into it.

use std::ops::Range;

/// Kinds of tokens.
#[derive(Clone, Debug, PartialEq)]
pub enum TokKind {
    /// A name or keyword.
    Word(String),
    /// A number literal (kept as text; expressions re-read it).
    Number,
    /// A double-quoted string (its contents).
    Str(String),
    /// `(`
    Open,
    /// `)`
    Close,
    /// `,`
    Comma,
    /// `=`
    Equals,
    /// `:`
    Colon,
    /// An arithmetic operator.
    Op(char),
    /// `>=`, in a contact's gap or a limit.
    AtLeast,
    /// `<=`, in a contact's gap or a limit.
    AtMost,
}

/// A token and where it is.
#[derive(Clone, Debug)]
pub struct Tok {
    /// What it is.
    pub kind: TokKind,
    /// Byte range in the file.
    pub span: Range<usize>,
}

impl Tok {
    /// The word, if this token is one.
    pub fn word(&self) -> Option<&str> {
        match &self.kind {
            TokKind::Word(w) => Some(w),
            _ => None,
        }
    }
}

/// The tokens of one statement.
#[derive(Clone, Debug)]
pub struct Statement {
    /// Its tokens, non-empty.
    pub toks: Vec<Tok>,
}

impl Statement {
    /// Byte range from the first to the last token.
    pub fn span(&self) -> Range<usize> {
        self.toks[0].span.start..self.toks[self.toks.len() - 1].span.end
    }
}

/// A lexical error: byte range, message, hint.
pub type LexError = (Range<usize>, String, Option<String>);

/// Splits a file into statements.
pub fn statements(text: &str) -> Result<Vec<Statement>, LexError> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut cur: Vec<Tok> = Vec::new();
    let mut opens: Vec<usize> = Vec::new();
    let mut i = 0;
    let push = |cur: &mut Vec<Tok>, kind, span| cur.push(Tok { kind, span });
    while i < bytes.len() {
        let c = bytes[i];
        let start = i;
        match c {
            b'#' => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'\n' => {
                i += 1;
                if opens.is_empty() && !cur.is_empty() {
                    out.push(Statement {
                        toks: std::mem::take(&mut cur),
                    });
                }
                continue;
            }
            b'\\' => {
                // continuation: only whitespace or a comment may follow on the line
                let mut j = i + 1;
                while j < bytes.len()
                    && (bytes[j] == b' ' || bytes[j] == b'\t' || bytes[j] == b'\r')
                {
                    j += 1;
                }
                if j < bytes.len() && bytes[j] != b'\n' && bytes[j] != b'#' {
                    return Err((
                        i..i + 1,
                        "unexpected `\\`".into(),
                        Some(
                            "a `\\` continues a statement on the next line and must end its line"
                                .into(),
                        ),
                    ));
                }
                while j < bytes.len() && bytes[j] != b'\n' {
                    j += 1;
                }
                i = j + 1;
                continue;
            }
            c if c.is_ascii_whitespace() => {
                i += 1;
                continue;
            }
            b'"' => {
                let mut j = i + 1;
                while j < bytes.len() && bytes[j] != b'"' && bytes[j] != b'\n' {
                    j += 1;
                }
                if j >= bytes.len() || bytes[j] != b'"' {
                    return Err((
                        i..j,
                        "unterminated string".into(),
                        Some("close it with `\"` on the same line".into()),
                    ));
                }
                push(&mut cur, TokKind::Str(text[i + 1..j].to_string()), i..j + 1);
                i = j + 1;
                continue;
            }
            b'(' => {
                opens.push(i);
                push(&mut cur, TokKind::Open, i..i + 1);
            }
            b')' => {
                if opens.pop().is_none() {
                    return Err((
                        i..i + 1,
                        "unmatched `)`".into(),
                        Some("remove it, or add the `(` it closes".into()),
                    ));
                }
                push(&mut cur, TokKind::Close, i..i + 1);
            }
            b',' => push(&mut cur, TokKind::Comma, i..i + 1),
            b'=' => push(&mut cur, TokKind::Equals, i..i + 1),
            b':' => push(&mut cur, TokKind::Colon, i..i + 1),
            b'+' | b'-' | b'*' | b'/' | b'^' => push(&mut cur, TokKind::Op(c as char), i..i + 1),
            b'<' | b'>' => {
                if bytes.get(i + 1) != Some(&b'=') {
                    return Err((
                        i..i + 1,
                        format!("`{}` alone is not a comparison of the format", c as char),
                        Some(format!(
                            "a contact's gap may close to zero: write `{}=` (e.g. `contact floor: y >= 0 restitution e`)",
                            c as char
                        )),
                    ));
                }
                let kind = if c == b'>' {
                    TokKind::AtLeast
                } else {
                    TokKind::AtMost
                };
                push(&mut cur, kind, i..i + 2);
                i += 2;
                continue;
            }
            c if c.is_ascii_digit() || c == b'.' => {
                i = sym::number_end(bytes, i);
                push(&mut cur, TokKind::Number, start..i);
                continue;
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    i += 1;
                }
                push(
                    &mut cur,
                    TokKind::Word(text[start..i].to_string()),
                    start..i,
                );
                continue;
            }
            _ => {
                let ch = text[i..].chars().next().unwrap_or('?');
                let end = i + ch.len_utf8();
                if ch == '\u{feff}' && i == 0 {
                    // a byte-order mark at the start of the file is not content
                    i = end;
                    continue;
                }
                let (message, hint) = sym::unexpected_character(ch);
                return Err((i..end, message, Some(hint.into())));
            }
        }
        i += 1;
    }
    if let Some(&open) = opens.last() {
        return Err((
            open..open + 1,
            "this `(` is never closed".into(),
            Some("add the matching `)`".into()),
        ));
    }
    if !cur.is_empty() {
        out.push(Statement { toks: cur });
    }
    Ok(out)
}

/// Index of the `)` matching the `(` at `open`.
pub fn matching_close(toks: &[Tok], open: usize) -> Option<usize> {
    let mut depth = 0usize;
    for (k, t) in toks.iter().enumerate().skip(open) {
        match t.kind {
            TokKind::Open => depth += 1,
            TokKind::Close => {
                depth -= 1;
                if depth == 0 {
                    return Some(k);
                }
            }
            _ => {}
        }
    }
    None
}
