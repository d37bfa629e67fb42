//! The pieces of a sentence ([`Inline`]) in each format, prose in LaTeX, and
//! a marked span of the user's text.

use crate::document::{Inline, Mark};
use sym::Context;

/// Unicode text for a terminal.
pub(crate) fn text(cx: &Context, pieces: &[Inline]) -> String {
    pieces.iter().map(|p| text_piece(cx, p)).collect()
}

fn text_piece(cx: &Context, p: &Inline) -> String {
    match p {
        Inline::Text(s) | Inline::Name(s) => s.clone(),
        Inline::Code(s) => format!("`{s}`"),
        Inline::Math(e) => cx.to_unicode(*e),
        Inline::Plain(e) => cx.to_plain(*e),
        Inline::Dimension(d) => d.to_string(),
        Inline::Aligned(p, width) => format!("{:<width$}", text_piece(cx, p)),
    }
}

/// Markdown: names and code in backquotes, expressions in Unicode.
pub(crate) fn markdown(cx: &Context, pieces: &[Inline]) -> String {
    pieces.iter().map(|p| markdown_piece(cx, p)).collect()
}

fn markdown_piece(cx: &Context, p: &Inline) -> String {
    match p {
        Inline::Text(s) => s.clone(),
        Inline::Name(s) | Inline::Code(s) => format!("`{s}`"),
        Inline::Math(e) => cx.to_unicode(*e),
        Inline::Plain(e) => format!("`{}`", cx.to_plain(*e)),
        Inline::Dimension(d) => d.to_string(),
        Inline::Aligned(p, _) => markdown_piece(cx, p),
    }
}

/// LaTeX: prose with its mathematics as math, names and code in typewriter.
pub(crate) fn latex(cx: &Context, pieces: &[Inline]) -> String {
    pieces.iter().map(|p| latex_piece(cx, p)).collect()
}

fn latex_piece(cx: &Context, p: &Inline) -> String {
    match p {
        Inline::Text(s) => latex_prose(s),
        Inline::Name(s) | Inline::Code(s) => format!("\\texttt{{{}}}", latex_prose(s)),
        Inline::Math(e) => format!("${}$", cx.to_latex(*e)),
        Inline::Plain(e) => format!("\\texttt{{{}}}", latex_prose(&cx.to_plain(*e))),
        Inline::Dimension(d) => format!("${}$", d.to_latex()),
        Inline::Aligned(p, _) => latex_piece(cx, p),
    }
}

/// Line and column (1-based, in characters) of a byte offset.
///
/// ```
/// assert_eq!(report::line_column("ab\ncd", 4), (2, 2));
/// ```
pub fn line_column(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

/// The mark as a diagnostic: `message` over the file's lines with the span
/// underlined and labelled (what the CLI prints for errors in a model file).
pub(crate) fn diagnostic(cx: &Context, m: &Mark) -> String {
    let d = model::ModelError::new(
        &m.file,
        &m.source,
        m.span.clone(),
        text(cx, &m.message),
        m.label.clone(),
        None,
    );
    format!("{:?}", miette::Report::new(d))
}

/// The mark's statement on one line (continuations folded), the marked span
/// between `open` and `close`, each part passed through `escape`.
fn marked(m: &Mark, escape: &dyn Fn(&str) -> String, open: &str, close: &str) -> String {
    let src = &m.source;
    let clamp = |x: usize| x.min(src.len());
    let (c0, c1) = (clamp(m.context.start), clamp(m.context.end));
    let (s0, s1) = (clamp(m.span.start).max(c0), clamp(m.span.end).min(c1));
    let fold = |t: &str| t.replace("\\\n", " ").replace('\n', " ");
    let piece = |a: usize, b: usize| src.get(a..b).map(fold).unwrap_or_default();
    if s0 >= s1 {
        return escape(piece(c0, c1).trim());
    }
    let out = format!(
        "{}{open}{}{close}{}",
        escape(&piece(c0, s0)),
        escape(&piece(s0, s1)),
        escape(&piece(s1, c1))
    );
    out.trim().to_string()
}

/// Where a mark is: line and column of its span (the file is the
/// document's: the model, or the hand derivation it names).
fn place(m: &Mark) -> (usize, usize) {
    line_column(&m.source, m.span.start)
}

/// The mark in Markdown: its message and place, then the statement with the
/// span in bold (Markdown's own marks escaped).
pub(crate) fn markdown_mark(cx: &Context, m: &Mark) -> String {
    let escape = |t: &str| {
        t.replace('\\', "\\\\")
            .replace('*', "\\*")
            .replace('_', "\\_")
            .replace('^', "\\^")
    };
    let (line, column) = place(m);
    format!(
        "{} (line {line}, column {column}: {}):\n\n{}\n\n",
        markdown(cx, &m.message),
        m.label,
        marked(m, &escape, "**", "**")
    )
}

/// The mark in LaTeX: its message and place, then the statement in
/// typewriter with the span underlined.
pub(crate) fn latex_mark(cx: &Context, m: &Mark) -> String {
    let (line, column) = place(m);
    let text = marked(m, &latex_prose, "\\underline{", "}");
    format!(
        "{} (line {line}, column {column}: {}):\n\n\\texttt{{{text}}}\n\n",
        latex(cx, &m.message),
        latex_prose(&m.label),
    )
}

pub(crate) fn latex_escape_text(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        match c {
            '_' => out.push_str("\\_"),
            '&' => out.push_str("\\&"),
            '%' => out.push_str("\\%"),
            '#' => out.push_str("\\#"),
            '$' => out.push_str("\\$"),
            '{' => out.push_str("\\{"),
            '}' => out.push_str("\\}"),
            '^' => out.push_str("\\^{}"),
            '~' => out.push_str("\\~{}"),
            '\\' => out.push_str("\\textbackslash{}"),
            _ => out.push(c),
        }
    }
    out
}

/// Prose in LaTeX: the Unicode mathematics of the notes (names such as `θ₁`,
/// `ẋ`, and symbols such as `Σ`, `∂`, `≤`) set as math.
pub(crate) fn latex_prose(s: &str) -> String {
    let escaped = latex_escape_text(s);
    let chars: Vec<char> = escaped.chars().collect();
    let mut out = String::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        i += 1;
        // a letter with the dots and subscript digits that follow it
        let (c, mut dots) = match c {
            'Ṙ' => ('R', 1),
            'ẋ' => ('x', 1),
            'ẏ' => ('y', 1),
            'ġ' => ('g', 1),
            c => (c, 0),
        };
        let mut tilde = false;
        let mut transposed = false;
        let mut sub = String::new();
        while let Some(&m) = chars.get(i) {
            match m {
                '\u{307}' => dots = 1,
                '\u{308}' => dots = 2,
                '\u{303}' => tilde = true,
                'ᵀ' => transposed = true,
                '₀'..='₉' => sub.push(char::from(b'0' + (m as u32 - '₀' as u32) as u8)),
                'ᵢ' => sub.push('i'),
                'ₖ' => sub.push('k'),
                'ₜ' => sub.push('t'),
                _ => break,
            }
            i += 1;
        }
        let base = match c {
            'Σ' => Some("\\Sigma".to_string()),
            '∂' => Some("\\partial".into()),
            '½' => Some("\\frac12".into()),
            '²' => Some("^2".into()),
            '≤' => Some("\\le".into()),
            '≥' => Some("\\ge".into()),
            '∓' => Some("\\mp".into()),
            '⁺' => Some("^{+}".into()),
            '·' => Some("\\cdot".into()),
            '|' => Some("|".into()),
            '×' => Some("\\times".into()),
            '→' => Some("\\to".into()),
            '±' => Some("\\pm".into()),
            // what dimension messages print
            '⁻' => Some("^{-}".into()),
            '¹' => Some("^{1}".into()),
            '³' => Some("^{3}".into()),
            '⁴' => Some("^{4}".into()),
            _ => sym::latex_of_greek(c).map(str::to_string),
        };
        let base = match base {
            Some(b) => b,
            None if dots > 0 || tilde || transposed || !sub.is_empty() => c.to_string(),
            None => {
                match c {
                    '−' => out.push('-'),
                    '–' => out.push_str("--"),
                    '—' => out.push_str("---"),
                    'ᐟ' => out.push('/'),
                    c if c.is_ascii() => out.push(c),
                    _ => out.push('?'),
                }
                continue;
            }
        };
        let mut math = if dots > 0 {
            sym::latex_derivative(&base, dots)
        } else {
            base
        };
        if tilde {
            math = format!("\\tilde{{{math}}}");
        }
        if !sub.is_empty() {
            math.push_str(&format!("_{{{sub}}}"));
        }
        if transposed {
            math.push_str("^{\\mathsf{T}}");
        }
        out.push_str(&format!("${math}$"));
    }
    out
}
