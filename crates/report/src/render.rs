//! Renders any [`Document`] as terminal text, LaTeX or Markdown.

use crate::document::{Document, Item};
use crate::inline::{self, latex_escape_text, latex_prose};
use crate::tex;
use sym::{latex_name, unicode_name, Context, SymId};

fn acc_text(cx: &Context, s: SymId) -> String {
    unicode_name(&cx.symbol(s).name)
}

pub(crate) fn acc_latex(cx: &Context, s: SymId) -> String {
    let sym = cx.symbol(s);
    sym.latex.clone().unwrap_or_else(|| latex_name(&sym.name))
}

/// The heading: "Equations of motion of `cart_pendulum` by Lagrange's equations".
fn heading(doc: &Document) -> String {
    format!(
        "{} of `{}`{}",
        doc.subject,
        doc.title,
        doc.method.as_deref().unwrap_or("")
    )
}

fn text_rows(cx: &Context, out: &mut String, rows: &[Vec<sym::Id>]) {
    for row in rows {
        let r: Vec<String> = row.iter().map(|&e| cx.to_unicode(e)).collect();
        out.push_str(&format!("    [ {} ]\n", r.join(",  ")));
    }
}

fn text_item(cx: &Context, item: &Item, out: &mut String) {
    match item {
        Item::Note(n) => out.push_str(&format!("{n}\n")),
        Item::Scalar(l, e) => out.push_str(&format!("  {} = {}\n", l.text, cx.to_unicode(*e))),
        Item::Vector(l, v) => {
            let parts: Vec<String> = v.iter().map(|&e| cx.to_unicode(e)).collect();
            out.push_str(&format!("  {} = ({})\n", l.text, parts.join(", ")))
        }
        Item::Matrix(l, m) => {
            out.push_str(&format!("  {} =\n", l.text));
            let rows: Vec<Vec<sym::Id>> = m.iter().map(|r| r.to_vec()).collect();
            text_rows(cx, out, &rows);
        }
        Item::Relation(a, b) => out.push_str(&format!(
            "  {} = {}\n",
            cx.to_unicode(*a),
            cx.to_unicode(*b)
        )),
        Item::Table(l, m) => {
            out.push_str(&format!("  {} =\n", l.text));
            text_rows(cx, out, m);
        }
        Item::Numbers(l, m) => {
            out.push_str(&format!("  {} =\n", l.text));
            for row in m {
                let r: Vec<String> = row.iter().map(|&x| format!("{:>12}", number(x))).collect();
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
            text_rows(cx, out, mass);
            out.push_str("  f =\n");
            for &e in forcing {
                out.push_str(&format!("    [ {} ]\n", cx.to_unicode(e)));
            }
        }
        Item::Paragraph(p) => out.push_str(&format!("{}\n", inline::text(cx, p))),
        Item::Fact { level, text } => out.push_str(&format!(
            "{}{}\n",
            "  ".repeat(level + 1),
            inline::text(cx, text)
        )),
        Item::Mark(m) => out.push_str(&format!("{}\n", inline::diagnostic(cx, m))),
        Item::Verdict { text, .. } => out.push_str(&format!("{text}\n")),
    }
}

/// Unicode text for a terminal.
pub fn text(cx: &Context, doc: &Document) -> String {
    let mut out = format!("{}\n", heading(doc));
    for s in &doc.sections {
        if !s.title.is_empty() {
            out.push('\n');
            out.push_str(&s.title);
            out.push('\n');
            out.push_str(&"─".repeat(s.title.chars().count()));
            out.push('\n');
        }
        for item in &s.items {
            text_item(cx, item, &mut out);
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
    fixed(x, decimals)
}

/// `x` with `decimals` decimals, trailing zeros dropped, never `-0`.
fn fixed(x: f64, decimals: usize) -> String {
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

/// An axis tick at `x` among ticks `step` apart: as few digits as the step
/// needs, exponent form for very large or small values, and `0` for anything
/// within rounding of zero (never `-0`).
///
/// ```
/// assert_eq!(report::tick_label(-1e-17, 0.2), "0");
/// assert_eq!(report::tick_label(-0.4, 0.2), "-0.4");
/// assert_eq!(report::tick_label(2.5, 0.5), "2.5");
/// assert_eq!(report::tick_label(-2.5e-8, 5e-9), "-2.50e-8");
/// ```
pub fn tick_label(x: f64, step: f64) -> String {
    if x == 0.0 || x.abs() < step.abs() * 1e-9 {
        return "0".into();
    }
    if x.abs() >= 1e5 || x.abs() < 1e-3 {
        return format!("{x:.2e}");
    }
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).max(0.0) as usize + 1
    } else {
        4
    };
    fixed(x, decimals)
}

fn latex_number(x: f64) -> String {
    let s = number(x);
    match s.split_once('e') {
        Some((m, e)) => format!("{m} \\times 10^{{{}}}", e.trim_start_matches('+')),
        None => s,
    }
}

/// Width in em that a displayed line may take: the 6.5 in text width at 10 pt
/// is 47 em; the rest is margin for the error of the width estimate.
const LINE_EM: f64 = 42.0;

/// A left-hand side wider than this (in em) goes on lines of its own.
const WIDEST_LABEL_EM: f64 = 16.0;

/// Where a continuation line of a broken equation starts.
const CONTINUE: &str = " \\\\\n&\\quad ";

fn tex_width(s: &str) -> f64 {
    tex::width(&tex::parse(s))
}

/// `term` joined to a sum after others: ` + term` or ` - rest`.
fn signed(term: &str) -> String {
    match term.strip_prefix('-') {
        Some(rest) => format!(" - {rest}"),
        None => format!(" + {term}"),
    }
}

/// The LaTeX of `e` in lines of at most `room` em: a sum is broken between its
/// terms, a term too long for a line around its longest factor that is a sum
/// (`\frac{l m}{2} \Bigl( a + b \\ + c \Bigr)`). Lines after the first are
/// meant to follow a `\\ &\quad`.
fn broken_lines(cx: &mut Context, e: sym::Id, room: f64) -> Vec<String> {
    let whole = cx.to_latex(e);
    if tex_width(&whole) <= room {
        return vec![whole];
    }
    match cx.node(e).clone() {
        sym::Node::Add(ts) => {
            let mut lines: Vec<String> = Vec::new();
            let mut line = String::new();
            for (i, &t) in ts.iter().enumerate() {
                let parts = broken_lines(cx, t, room - 1.0);
                for (k, part) in parts.into_iter().enumerate() {
                    let piece = if i > 0 && k == 0 { signed(&part) } else { part };
                    let full = !line.is_empty() && tex_width(&format!("{line}{piece}")) > room;
                    if k > 0 || full {
                        // a continuation line starts with its term's sign: `+ c`
                        lines.push(std::mem::take(&mut line));
                        line = piece.trim_start().to_string();
                    } else {
                        line.push_str(&piece);
                    }
                }
            }
            if !line.is_empty() {
                lines.push(line);
            }
            lines
        }
        sym::Node::Mul(fs) => {
            // the factor to break inside: the widest sum, or power of a sum
            let widest = fs
                .iter()
                .copied()
                .filter_map(|f| {
                    let (sum, q) = breakable_sum(cx, f)?;
                    Some((tex_width(&cx.to_latex(sum)), f, sum, q))
                })
                .max_by(|a, b| a.0.total_cmp(&b.0));
            let Some((_, factor, sum, power)) = widest else {
                return vec![whole];
            };
            let rest: Vec<sym::Id> = fs.iter().copied().filter(|&f| f != factor).collect();
            let rest = cx.mul(&rest);
            let prefix = match cx.node(rest) {
                sym::Node::Num(q) if q.is_one() => vec![String::new()],
                sym::Node::Num(q) if q.neg().is_one() => vec!["-".into()],
                _ => broken_lines(cx, rest, room),
            };
            fenced_lines(cx, prefix, sum, &power, room).unwrap_or_else(|| vec![whole])
        }
        sym::Node::Pow(..) => match breakable_sum(cx, e) {
            Some((sum, power)) => fenced_lines(cx, vec![String::new()], sum, &power, room)
                .unwrap_or_else(|| vec![whole]),
            None => vec![whole],
        },
        _ => vec![whole],
    }
}

/// `f` as a sum to a power (`a + b`, `(a + b)^(1/2)`, `1/(a + b)`): the sum and the power.
fn breakable_sum(cx: &Context, f: sym::Id) -> Option<(sym::Id, sym::Rational)> {
    let (base, q) = match cx.node(f) {
        sym::Node::Pow(b, q) => (*b, q.clone()),
        _ => (f, sym::Rational::ONE),
    };
    matches!(cx.node(base), sym::Node::Add(_)).then_some((base, q))
}

/// `prefix \Bigl( sum \Bigr)^power` with the sum broken over lines (the
/// prefix already broken into `prefix`), or `None` when the sum does not break.
fn fenced_lines(
    cx: &mut Context,
    mut prefix: Vec<String>,
    sum: sym::Id,
    power: &sym::Rational,
    room: f64,
) -> Option<Vec<String>> {
    let last = prefix.pop().unwrap_or_default();
    let last_em = tex_width(&last);
    // a wide prefix (`\frac{1}{6}`, or a line of a long one) gets its line to itself
    let own_line = last_em > room / 3.0;
    let room_inside = if own_line {
        room - 2.0
    } else {
        room - last_em - 2.0
    };
    let mut inner = broken_lines(cx, sum, room_inside);
    if inner.len() < 2 && prefix.is_empty() && !own_line {
        return None;
    }
    if own_line {
        inner.insert(0, format!("{last} \\Bigl("));
    } else {
        inner[0] = format!("{last} \\Bigl({}", inner[0]);
    }
    if let Some(end) = inner.last_mut() {
        end.push_str("\\Bigr)");
        if !power.is_one() {
            end.push_str(&format!("^{{{power}}}"));
        }
    }
    prefix.extend(inner);
    Some(prefix)
}

/// `label &= e`, broken over lines as needed, with `label_em` the width of the
/// widest label of its group.
fn latex_equation(cx: &mut Context, label: &str, e: sym::Id, label_em: f64) -> String {
    let room = LINE_EM - label_em - 1.5;
    let lines = broken_lines(cx, e, room);
    format!("{label} &= {} \\\\\n", lines.join(CONTINUE))
}

/// The label of one entry of a vector or matrix: `(label)_{x}`.
fn entry_label(label: &str, index: &str) -> String {
    if label.contains('_') || label.contains('^') {
        format!("\\bigl({label}\\bigr)_{{{index}}}")
    } else {
        format!("{label}_{{{index}}}")
    }
}

/// The rows of a matrix as LaTeX: entries joined by `&`, rows by `\\`.
pub(crate) fn latex_rows(cx: &Context, rows: &[Vec<sym::Id>]) -> String {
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

/// A matrix item on one line when it fits, else entry by entry.
fn latex_matrix(
    cx: &mut Context,
    label: &str,
    rows: &[Vec<sym::Id>],
    env: &str,
    label_em: f64,
    indices: &dyn Fn(usize, usize) -> String,
) -> String {
    let whole = format!("\\begin{{{env}}} {} \\end{{{env}}}", latex_rows(cx, rows));
    if tex_width(label) + 1.5 + tex_width(&whole) <= LINE_EM {
        return format!("{label} &= {whole} \\\\\n");
    }
    let mut out = String::new();
    for (i, row) in rows.iter().enumerate() {
        for (j, &e) in row.iter().enumerate() {
            let l = entry_label(label, &indices(i, j));
            out.push_str(&latex_equation(cx, &l, e, label_em.max(tex_width(&l))));
        }
    }
    out
}

fn component_index(planar_or_spatial: usize) -> impl Fn(usize, usize) -> String {
    move |i, _| {
        if planar_or_spatial <= 3 {
            ["x", "y", "z"][i.min(2)].to_string()
        } else {
            (i + 1).to_string()
        }
    }
}

fn item_label_width(item: &Item, cx: &Context) -> f64 {
    match item {
        Item::Scalar(l, _)
        | Item::Vector(l, _)
        | Item::Matrix(l, _)
        | Item::Table(l, _)
        | Item::Numbers(l, _) => tex_width(&l.latex),
        Item::Relation(a, _) => tex_width(&cx.to_latex(*a)).min(WIDEST_LABEL_EM),
        _ => 0.0,
    }
}

/// Items that are not one line of an aligned display: they end a run of
/// equations that share a column.
fn ends_run(item: &Item) -> bool {
    !matches!(
        item,
        Item::Scalar(..)
            | Item::Vector(..)
            | Item::Matrix(..)
            | Item::Table(..)
            | Item::Numbers(..)
            | Item::Relation(..)
    )
}

/// Where LaTeX or Markdown output is: inside an aligned display, inside a
/// Markdown list.
struct Flow<'a> {
    out: &'a mut String,
    markdown: bool,
    in_align: bool,
    in_list: bool,
}

impl Flow<'_> {
    fn open(&mut self) {
        self.end_list();
        if !self.in_align {
            self.out.push_str(if self.markdown {
                "$$\n\\begin{aligned}\n"
            } else {
                "\\begin{align*}\n"
            });
            self.in_align = true;
        }
    }

    fn close(&mut self) {
        if self.in_align {
            self.out.push_str(if self.markdown {
                "\\end{aligned}\n$$\n\n"
            } else {
                "\\end{align*}\n"
            });
            self.in_align = false;
        }
    }

    /// A Markdown list ends with a blank line.
    fn end_list(&mut self) {
        if self.in_list {
            self.out.push('\n');
            self.in_list = false;
        }
    }

    /// A sentence of prose: Markdown as it is, LaTeX with its mathematics set.
    fn prose(&mut self, s: &str) {
        self.close();
        self.end_list();
        if self.markdown {
            self.out.push_str(&format!("{s}\n\n"));
        } else {
            self.out.push_str(&format!("{}\n\n", latex_prose(s)));
        }
    }
}

/// A sentence in the verdict's style: "All checks passed."
fn sentence(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(first) => format!("{}{}.", first.to_uppercase(), c.as_str()),
        None => String::new(),
    }
}

/// The items that are prose rather than displayed mathematics.
fn prose_item(cx: &Context, item: &Item, flow: &mut Flow) {
    flow.close();
    let md = flow.markdown;
    match item {
        Item::Note(n) => flow.prose(n),
        Item::Paragraph(p) => {
            flow.end_list();
            let s = if md {
                inline::markdown(cx, p)
            } else {
                inline::latex(cx, p)
            };
            flow.out.push_str(&format!("{s}\n\n"));
        }
        Item::Fact { level, text } if md => {
            flow.out.push_str(&format!(
                "{}- {}\n",
                "  ".repeat(*level),
                inline::markdown(cx, text)
            ));
            flow.in_list = true;
        }
        Item::Fact { level, text } => {
            let indent = if *level > 0 {
                format!("\\hspace*{{{}em}}", 2 * level)
            } else {
                String::new()
            };
            flow.out.push_str(&format!(
                "\\noindent{indent} {}\n\n",
                inline::latex(cx, text)
            ));
        }
        Item::Mark(m) => {
            flow.end_list();
            flow.out.push_str(&if md {
                inline::markdown_mark(cx, m)
            } else {
                inline::latex_mark(cx, m)
            });
        }
        Item::Verdict { text, .. } => {
            flow.end_list();
            flow.out.push_str(&if md {
                format!("**{}**\n\n", sentence(text))
            } else {
                format!("\\textbf{{{}}}\n\n", latex_prose(&sentence(text)))
            });
        }
        _ => {}
    }
}

/// `M q̈ = f` on one line when it fits, else M, q̈ and f entry by entry.
fn latex_matrix_form(
    cx: &mut Context,
    flow: &mut Flow,
    mass: &[Vec<sym::Id>],
    accelerations: &[SymId],
    forcing: &[sym::Id],
) {
    flow.close();
    flow.end_list();
    let rows = latex_rows(cx, mass);
    let qdd: Vec<String> = accelerations.iter().map(|&s| acc_latex(cx, s)).collect();
    let f: Vec<String> = forcing.iter().map(|&e| cx.to_latex(e)).collect();
    let body = format!(
        "\\begin{{bmatrix}} {} \\end{{bmatrix}}\n\\begin{{bmatrix}} {} \\end{{bmatrix}}\n=\n\\begin{{bmatrix}} {} \\end{{bmatrix}}\n",
        rows,
        qdd.join(" \\\\ "),
        f.join(" \\\\ ")
    );
    if tex_width(&body) <= LINE_EM {
        if flow.markdown {
            flow.out.push_str(&format!("$$\n{body}$$\n\n"));
        } else {
            flow.out
                .push_str(&format!("\\begin{{equation*}}\n{body}\\end{{equation*}}\n"));
        }
        return;
    }
    // too wide for one line: M, q̈ and f entry by entry
    flow.prose("M q̈ = f, entry by entry:");
    flow.open();
    let labels: Vec<String> = (0..mass.len())
        .flat_map(|i| (0..mass.len()).map(move |j| format!("M_{{{}{}}}", i + 1, j + 1)))
        .chain((0..forcing.len()).map(|i| format!("f_{{{}}}", i + 1)))
        .collect();
    let label_em = labels.iter().map(|l| tex_width(l)).fold(0.0, f64::max);
    flow.out.push_str(&format!(
        "\\ddot{{q}} &= \\begin{{pmatrix}} {} \\end{{pmatrix}} \\\\\n",
        qdd.join(" \\\\ ")
    ));
    for (i, row) in mass.iter().enumerate() {
        for (j, &e) in row.iter().enumerate() {
            let l = format!("M_{{{}{}}}", i + 1, j + 1);
            flow.out.push_str(&latex_equation(cx, &l, e, label_em));
        }
    }
    for (i, &e) in forcing.iter().enumerate() {
        let l = format!("f_{{{}}}", i + 1);
        flow.out.push_str(&latex_equation(cx, &l, e, label_em));
    }
    flow.close();
}

/// One line of an aligned display.
fn latex_display(cx: &mut Context, item: &Item, label_em: f64, flow: &mut Flow) {
    flow.open();
    let out = &mut *flow.out;
    match item {
        Item::Scalar(l, e) => out.push_str(&latex_equation(cx, &l.latex, *e, label_em)),
        Item::Vector(l, v) => {
            let column: Vec<Vec<sym::Id>> = v.iter().map(|&e| vec![e]).collect();
            let index = component_index(v.len());
            out.push_str(&latex_matrix(
                cx, &l.latex, &column, "pmatrix", label_em, &index,
            ));
        }
        Item::Matrix(l, m) => {
            let rows: Vec<Vec<sym::Id>> = m.iter().map(|r| r.to_vec()).collect();
            let index = |i: usize, j: usize| format!("{}{}", i + 1, j + 1);
            out.push_str(&latex_matrix(
                cx, &l.latex, &rows, "pmatrix", label_em, &index,
            ));
        }
        Item::Table(l, m) => {
            let index = |i: usize, j: usize| format!("{}{}", i + 1, j + 1);
            out.push_str(&latex_matrix(cx, &l.latex, m, "bmatrix", label_em, &index));
        }
        Item::Numbers(l, m) => {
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
            let lhs = cx.to_latex(*a);
            if tex_width(&lhs) <= WIDEST_LABEL_EM {
                out.push_str(&latex_equation(cx, &lhs, *b, label_em));
            } else {
                // a long left-hand side gets lines of its own, then `= rhs`
                let lhs_lines = broken_lines(cx, *a, LINE_EM - label_em - 1.5);
                out.push_str(&format!("& {} \\\\\n", lhs_lines.join(CONTINUE)));
                out.push_str(&latex_equation(cx, "", *b, label_em));
            }
        }
        _ => {}
    }
}

fn latex_lines(cx: &mut Context, items: &[Item], out: &mut String, markdown: bool) {
    let mut flow = Flow {
        out,
        markdown,
        in_align: false,
        in_list: false,
    };
    // the widest label of each run of displayed items: the column they share
    let mut label_em = vec![0.0; items.len()];
    let mut k = 0;
    while k < items.len() {
        let end = (k..items.len())
            .find(|&j| ends_run(&items[j]))
            .unwrap_or(items.len());
        let widest = items[k..end]
            .iter()
            .map(|i| item_label_width(i, cx))
            .fold(0.0, f64::max);
        for w in &mut label_em[k..end] {
            *w = widest;
        }
        k = end + 1;
    }
    for (item, &label_em) in items.iter().zip(&label_em) {
        match item {
            Item::MatrixForm {
                mass,
                accelerations,
                forcing,
            } => latex_matrix_form(cx, &mut flow, mass, accelerations, forcing),
            i if ends_run(i) => prose_item(cx, i, &mut flow),
            i => latex_display(cx, i, label_em, &mut flow),
        }
    }
    flow.close();
    flow.end_list();
}

/// A complete LaTeX document (article class, amsmath only) that compiles with a
/// stock `pdflatex`.
pub fn latex(cx: &mut Context, doc: &Document) -> String {
    let mut out = String::new();
    out.push_str("\\documentclass[10pt]{article}\n");
    out.push_str("\\usepackage{amsmath}\n");
    out.push_str("\\allowdisplaybreaks\n");
    out.push_str("\\setlength{\\textwidth}{6.5in}\\setlength{\\oddsidemargin}{0in}\n");
    out.push_str(&format!(
        "\\title{{{} of \\texttt{{{}}}{}}}\n\\date{{}}\n",
        latex_escape_text(&doc.subject),
        latex_escape_text(&doc.title),
        latex_prose(doc.method.as_deref().unwrap_or(""))
    ));
    out.push_str("\\begin{document}\n\\maketitle\n");
    for s in &doc.sections {
        if !s.title.is_empty() {
            out.push_str(&format!("\\section*{{{}}}\n", latex_prose(&s.title)));
        }
        latex_lines(cx, &s.items, &mut out, false);
    }
    out.push_str("\\end{document}\n");
    out
}

/// Markdown with `$$…$$` display math (GitHub, Pandoc, Jupyter).
pub fn markdown(cx: &mut Context, doc: &Document) -> String {
    let mut out = format!("# {}\n\n", heading(doc));
    for s in &doc.sections {
        if !s.title.is_empty() {
            out.push_str(&format!("## {}\n\n", s.title));
        }
        latex_lines(cx, &s.items, &mut out, true);
    }
    out
}
