//! Renders a [`Document`] as terminal text, LaTeX or Markdown.

use crate::document::{Document, Item};
use sym::{latex_name, unicode_name, Context, SymId};

fn acc_text(cx: &Context, s: SymId) -> String {
    unicode_name(&cx.symbol(s).name)
}

fn acc_latex(cx: &Context, s: SymId) -> String {
    let sym = cx.symbol(s);
    sym.latex.clone().unwrap_or_else(|| latex_name(&sym.name))
}

/// Unicode text for a terminal.
pub fn text(cx: &Context, doc: &Document) -> String {
    let mut out = String::new();
    let by = if doc.subject == "Equations of motion" {
        " by Lagrange's equations"
    } else {
        ""
    };
    out.push_str(&format!("{} of `{}`{by}\n", doc.subject, doc.title));
    for s in &doc.sections {
        out.push('\n');
        out.push_str(&s.title);
        out.push('\n');
        out.push_str(&"─".repeat(s.title.chars().count()));
        out.push('\n');
        for item in &s.items {
            match item {
                Item::Note(n) => out.push_str(&format!("{n}\n")),
                Item::Scalar(l, e) => {
                    out.push_str(&format!("  {} = {}\n", l.text, cx.to_unicode(*e)))
                }
                Item::Vector(l, v) => {
                    let parts: Vec<String> = v.iter().map(|&e| cx.to_unicode(e)).collect();
                    out.push_str(&format!("  {} = ({})\n", l.text, parts.join(", ")))
                }
                Item::Matrix(l, m) => {
                    out.push_str(&format!("  {} =\n", l.text));
                    for row in m {
                        let r: Vec<String> = row.iter().map(|&e| cx.to_unicode(e)).collect();
                        out.push_str(&format!("    [ {} ]\n", r.join(",  ")));
                    }
                }
                Item::Relation(a, b) => out.push_str(&format!(
                    "  {} = {}\n",
                    cx.to_unicode(*a),
                    cx.to_unicode(*b)
                )),
                Item::Table(l, m) => {
                    out.push_str(&format!("  {} =\n", l.text));
                    for row in m {
                        let r: Vec<String> = row.iter().map(|&e| cx.to_unicode(e)).collect();
                        out.push_str(&format!("    [ {} ]\n", r.join(",  ")));
                    }
                }
                Item::Numbers(l, m) => {
                    out.push_str(&format!("  {} =\n", l.text));
                    for row in m {
                        let r: Vec<String> =
                            row.iter().map(|&x| format!("{:>12}", number(x))).collect();
                        out.push_str(&format!("    [{} ]\n", r.join(" ")));
                    }
                }
                Item::MatrixForm {
                    mass,
                    accelerations,
                    forcing,
                } => {
                    out.push_str("  M(q) q̈ = f(q, q̇, t) with\n");
                    let qdd: Vec<String> = accelerations.iter().map(|&s| acc_text(cx, s)).collect();
                    out.push_str(&format!("  q̈ = ({})\n", qdd.join(", ")));
                    out.push_str("  M =\n");
                    for row in mass {
                        let r: Vec<String> = row.iter().map(|&e| cx.to_unicode(e)).collect();
                        out.push_str(&format!("    [ {} ]\n", r.join(",  ")));
                    }
                    out.push_str("  f =\n");
                    for &e in forcing {
                        out.push_str(&format!("    [ {} ]\n", cx.to_unicode(e)));
                    }
                }
            }
        }
    }
    out
}

fn latex_escape_text(s: &str) -> String {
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

/// Prose in LaTeX: Unicode math symbols of the notes mapped to commands.
fn latex_prose(s: &str) -> String {
    let mut out = String::new();
    for c in latex_escape_text(s).chars() {
        match c {
            'Σ' => out.push_str("$\\Sigma$"),
            '½' => out.push_str("$\\frac12$"),
            '²' => out.push_str("$^2$"),
            'ω' => out.push_str("$\\omega$"),
            'φ' => out.push_str("$\\varphi$"),
            'μ' => out.push_str("$\\mu$"),
            'τ' => out.push_str("$\\tau$"),
            '∂' => out.push_str("$\\partial$"),
            '≤' => out.push_str("$\\le$"),
            '−' => out.push('-'),
            '·' => out.push_str("$\\cdot$"),
            '|' => out.push_str("$|$"),
            'ᵢ' => out.push_str("$_i$"),
            '̇' => out.push_str("$^{\\cdot}$"),
            '̈' => out.push_str("$^{\\cdot\\cdot}$"),
            '–' => out.push_str("--"),
            c if c.is_ascii() => out.push(c),
            _ => out.push('?'),
        }
    }
    out
}

/// A number to 6 significant digits (exponent form outside 1e-4 … 1e6), never `-0`.
///
/// ```
/// assert_eq!(report::number(3.14159265), "3.14159");
/// assert_eq!(report::number(-0.0), "0");
/// assert_eq!(report::number(2.0), "2");
/// assert_eq!(report::number(1.5e-7), "1.50000e-7");
/// assert_eq!(report::number(0.21333333), "0.213333");
/// ```
pub fn number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() && x.is_nan() {
        return if x.is_nan() { "NaN".into() } else { "0".into() };
    }
    if !x.is_finite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if x.abs() >= 1e6 || x.abs() < 1e-4 {
        return format!("{x:.5e}");
    }
    let decimals = (5 - x.abs().log10().floor() as i64).max(0) as usize;
    let s = format!("{x:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

fn latex_number(x: f64) -> String {
    let s = number(x);
    match s.split_once('e') {
        Some((m, e)) => format!("{m} \\times 10^{{{}}}", e.trim_start_matches('+')),
        None => s,
    }
}

/// Terms per line when a long sum is broken across lines of an `align*`.
const TERMS_PER_LINE: usize = 3;

/// LaTeX of `e`, a long sum broken after every few terms (`\\ &\quad`), so that
/// long equations stay on the page.
fn latex_broken(cx: &Context, e: sym::Id) -> String {
    let sym::Node::Add(ts) = cx.node(e) else {
        return cx.to_latex(e);
    };
    if ts.len() <= TERMS_PER_LINE + 1 {
        return cx.to_latex(e);
    }
    let mut out = String::new();
    for (i, &t) in ts.iter().enumerate() {
        let s = cx.to_latex(t);
        if i > 0 {
            if i % TERMS_PER_LINE == 0 {
                out.push_str(" \\\\\n&\\quad ");
            } else {
                out.push(' ');
            }
            if !s.starts_with('-') {
                out.push_str("+ ");
            } else {
                out.push_str("- ");
                out.push_str(&s[1..]);
                continue;
            }
        }
        out.push_str(&s);
    }
    out
}

/// The rows of a matrix as LaTeX: entries joined by `&`, rows by `\\`.
fn latex_rows(cx: &Context, rows: &[Vec<sym::Id>]) -> String {
    rows.iter()
        .map(|row| {
            row.iter()
                .map(|&e| cx.to_latex(e))
                .collect::<Vec<_>>()
                .join(" & ")
        })
        .collect::<Vec<_>>()
        .join(" \\\\ ")
}

fn latex_lines(cx: &Context, items: &[Item], out: &mut String, markdown: bool) {
    let mut in_align = false;
    let open = |out: &mut String, in_align: &mut bool| {
        if !*in_align {
            out.push_str(if markdown {
                "$$\n\\begin{aligned}\n"
            } else {
                "\\begin{align*}\n"
            });
            *in_align = true;
        }
    };
    let close = |out: &mut String, in_align: &mut bool| {
        if *in_align {
            out.push_str(if markdown {
                "\\end{aligned}\n$$\n\n"
            } else {
                "\\end{align*}\n"
            });
            *in_align = false;
        }
    };
    for item in items {
        match item {
            Item::Note(n) => {
                close(out, &mut in_align);
                if markdown {
                    out.push_str(&format!("{n}\n\n"));
                } else {
                    out.push_str(&format!("{}\n\n", latex_prose(n)));
                }
            }
            Item::Scalar(l, e) => {
                open(out, &mut in_align);
                out.push_str(&format!("{} &= {} \\\\\n", l.latex, latex_broken(cx, *e)));
            }
            Item::Vector(l, v) => {
                open(out, &mut in_align);
                let parts: Vec<String> = v.iter().map(|&e| cx.to_latex(e)).collect();
                out.push_str(&format!(
                    "{} &= \\begin{{pmatrix}} {} \\end{{pmatrix}} \\\\\n",
                    l.latex,
                    parts.join(" \\\\ ")
                ));
            }
            Item::Matrix(l, m) => {
                open(out, &mut in_align);
                let rows: Vec<Vec<sym::Id>> = m.iter().map(|r| r.to_vec()).collect();
                out.push_str(&format!(
                    "{} &= \\begin{{pmatrix}} {} \\end{{pmatrix}} \\\\\n",
                    l.latex,
                    latex_rows(cx, &rows)
                ));
            }
            Item::Table(l, m) => {
                open(out, &mut in_align);
                out.push_str(&format!(
                    "{} &= \\begin{{bmatrix}} {} \\end{{bmatrix}} \\\\\n",
                    l.latex,
                    latex_rows(cx, m)
                ));
            }
            Item::Numbers(l, m) => {
                open(out, &mut in_align);
                let rows: Vec<String> = m
                    .iter()
                    .map(|r| {
                        r.iter()
                            .map(|&x| latex_number(x))
                            .collect::<Vec<_>>()
                            .join(" & ")
                    })
                    .collect();
                out.push_str(&format!(
                    "{} &= \\begin{{bmatrix}} {} \\end{{bmatrix}} \\\\\n",
                    l.latex,
                    rows.join(" \\\\ ")
                ));
            }
            Item::Relation(a, b) => {
                open(out, &mut in_align);
                out.push_str(&format!(
                    "{} &= {} \\\\\n",
                    latex_broken(cx, *a),
                    latex_broken(cx, *b)
                ));
            }
            Item::MatrixForm {
                mass,
                accelerations,
                forcing,
            } => {
                close(out, &mut in_align);
                let rows = latex_rows(cx, mass);
                let qdd: Vec<String> = accelerations.iter().map(|&s| acc_latex(cx, s)).collect();
                let f: Vec<String> = forcing.iter().map(|&e| cx.to_latex(e)).collect();
                let body = format!(
                    "\\begin{{bmatrix}} {} \\end{{bmatrix}}\n\\begin{{bmatrix}} {} \\end{{bmatrix}}\n=\n\\begin{{bmatrix}} {} \\end{{bmatrix}}\n",
                    rows,
                    qdd.join(" \\\\ "),
                    f.join(" \\\\ ")
                );
                if markdown {
                    out.push_str(&format!("$$\n{body}$$\n\n"));
                } else {
                    out.push_str(&format!("\\begin{{equation*}}\n{body}\\end{{equation*}}\n"));
                }
            }
        }
    }
    close(out, &mut in_align);
}

/// A complete LaTeX document (article class, amsmath only) that compiles with a
/// stock `pdflatex`.
pub fn latex(cx: &Context, doc: &Document) -> String {
    let mut out = String::new();
    out.push_str("\\documentclass[10pt]{article}\n");
    out.push_str("\\usepackage{amsmath}\n");
    out.push_str("\\allowdisplaybreaks\n");
    out.push_str("\\setlength{\\textwidth}{6.5in}\\setlength{\\oddsidemargin}{0in}\n");
    out.push_str(&format!(
        "\\title{{{} of \\texttt{{{}}}}}\n\\date{{}}\n",
        latex_escape_text(&doc.subject),
        latex_escape_text(&doc.title)
    ));
    out.push_str("\\begin{document}\n\\maketitle\n");
    for s in &doc.sections {
        out.push_str(&format!("\\section*{{{}}}\n", latex_escape_text(&s.title)));
        latex_lines(cx, &s.items, &mut out, false);
    }
    out.push_str("\\end{document}\n");
    out
}

/// Markdown with `$$…$$` display math (GitHub, Pandoc, Jupyter).
pub fn markdown(cx: &Context, doc: &Document) -> String {
    let mut out = format!("# {} of `{}`\n\n", doc.subject, doc.title);
    for s in &doc.sections {
        out.push_str(&format!("## {}\n\n", s.title));
        latex_lines(cx, &s.items, &mut out, true);
    }
    out
}
