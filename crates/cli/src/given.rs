//! `check --given HAND`: the user's derivation step by step beside ours — text
//! with each slip underlined in the user's own line, and its Markdown and LaTeX reports
//! (the JSON is `report::check::json`).

use mech::verify::{Status, Step, StepKind, StepResult, WrittenValue};
use report::check::{kind_name, line_column, step_name};

fn verdict(status: &Status) -> String {
    match status {
        Status::Equal { rearranged: None } => "equal".into(),
        Status::Equal {
            rearranged: Some(how),
        } => format!("equal ({how})"),
        Status::FollowsFrom { line } => format!("wrong, but it follows from line {line}"),
        Status::Differs { first: true } => "DIFFERS: the first step where it leaves ours".into(),
        Status::Differs { first: false } => "DIFFERS".into(),
    }
}

fn layout(cx: &sym::Context, parts: &[sym::Id], step: &Step) -> String {
    let show = |e: &sym::Id| cx.to_unicode(*e);
    match &step.value {
        WrittenValue::Scalar(_) | WrittenValue::Equation { .. } => {
            parts.first().map(show).unwrap_or_default()
        }
        WrittenValue::Vector(_) => match step.kind {
            StepKind::Forcing(_) => format!(
                "[{}]",
                parts.iter().map(show).collect::<Vec<_>>().join(", ")
            ),
            _ => format!(
                "({})",
                parts.iter().map(show).collect::<Vec<_>>().join(", ")
            ),
        },
        WrittenValue::Matrix(rows) => {
            let n = rows.len().max(1);
            let rows: Vec<String> = parts
                .chunks(n)
                .map(|r| format!("[{}]", r.iter().map(show).collect::<Vec<_>>().join(", ")))
                .collect();
            format!("[{}]", rows.join(", "))
        }
    }
}

/// Prints each step's verdict, in the file's order.
pub fn print(file: &mut model::ModelFile, hand: &model::HandFile, results: &[StepResult]) {
    println!("Your derivation `{}`, step by step:", hand.file);
    for r in results {
        let step = &hand.steps[r.step];
        let name = step_name(&file.model, &step.kind);
        println!(
            "  line {:<4} {:<24} {}",
            step.line,
            name,
            verdict(&r.status)
        );
        if let Status::Differs { .. } = r.status {
            let cx = &file.model.cx;
            let equation = matches!(step.kind, StepKind::Equation(_));
            let (given, correct) = (layout(cx, &r.given, step), layout(cx, &r.correct, step));
            if equation {
                println!("      given:    {given} = 0");
                println!("      correct:  {correct} = 0");
            } else {
                println!("      given:    {given}");
                println!("      correct:  {correct}");
            }
            for f in &r.findings {
                let part = f
                    .part
                    .as_ref()
                    .map(|p| format!("{p}: "))
                    .unwrap_or_default();
                println!("      {part}{}", f.note);
                if let Some((_, Some(span))) = &f.given {
                    let d = model::ModelError::new(
                        &hand.file,
                        &hand.text,
                        span.clone(),
                        format!("line {}: {}", step.line, f.note),
                        kind_name(f.kind),
                        None,
                    );
                    println!("{:?}", miette::Report::new(d));
                }
            }
        }
    }
    for p in &hand.dimensions.problems {
        let d = model::ModelError::new(
            &hand.file,
            &hand.text,
            p.span.clone(),
            format!("dimensions: {}", p.message),
            &p.label,
            None,
        );
        println!("{:?}", miette::Report::new(d));
    }
    if !hand.dimensions.unknown.is_empty() {
        println!(
            "  dimensions not known in the hand derivation for: {}",
            hand.dimensions.unknown.join(", ")
        );
    }
}

/// The user's line with each term a finding points at marked by `open` and
/// `close` (continuation breaks folded).
fn marked_line(
    hand: &model::HandFile,
    step: &Step,
    r: &StepResult,
    open: &str,
    close: &str,
) -> String {
    let span = step.span.clone();
    let mut marks: Vec<std::ops::Range<usize>> = r
        .findings
        .iter()
        .filter_map(|f| f.given.as_ref().and_then(|g| g.1.clone()))
        .filter(|m| m.start >= span.start && m.end <= span.end)
        .collect();
    marks.sort_by_key(|m| m.start);
    marks.dedup();
    let mut pieces: Vec<(bool, &str)> = Vec::new();
    let mut at = span.start;
    for m in marks {
        if m.start < at {
            continue;
        }
        pieces.push((false, &hand.text[at..m.start]));
        pieces.push((true, &hand.text[m.clone()]));
        at = m.end;
    }
    pieces.push((false, &hand.text[at..span.end]));
    pieces
        .into_iter()
        .map(|(marked, t)| {
            let t = t.replace("\\\n", " ").replace('\n', " ");
            if marked {
                format!("{open}{t}{close}")
            } else {
                t
            }
        })
        .collect()
}

fn latex_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '\\' => out.push_str("\\textbackslash{}"),
            '{' | '}' | '_' | '#' | '&' | '%' | '$' => {
                out.push('\\');
                out.push(c);
            }
            '^' => out.push_str("\\^{}"),
            '~' => out.push_str("\\~{}"),
            // what dimension messages print
            '·' => out.push_str("$\\cdot$"),
            '−' => out.push_str("$-$"),
            '⁻' => out.push_str("$^{-}$"),
            '¹' => out.push_str("$^{1}$"),
            '²' => out.push_str("$^{2}$"),
            '³' => out.push_str("$^{3}$"),
            '⁴' => out.push_str("$^{4}$"),
            'ᐟ' => out.push('/'),
            _ => out.push(c),
        }
    }
    out
}

/// The check as a Markdown or LaTeX report: the two derivations compared, the
/// dimensions, and each given step beside the correct one, the user's line with
/// the slipped terms marked (bold in Markdown, underlined in LaTeX).
pub fn report(
    file: &mut model::ModelFile,
    r: &mech::CheckReport,
    derived_dims: &[mech::dimensions::DerivedDimensionProblem],
    hand: Option<&(model::HandFile, Vec<StepResult>)>,
    passed: bool,
    latex: bool,
) -> String {
    let cx = &file.model.cx;
    let math = |e: sym::Id| -> String {
        if latex {
            format!("${}$", cx.to_latex(e))
        } else {
            cx.to_unicode(e)
        }
    };
    let text = |s: &str| {
        if latex {
            latex_escape(s)
        } else {
            s.to_string()
        }
    };
    let code = |s: &str| {
        if latex {
            format!("\\texttt{{{}}}", latex_escape(s))
        } else {
            format!("`{s}`")
        }
    };
    let mut out = String::new();
    let para = |out: &mut String, s: String| {
        if latex {
            out.push_str(&format!("{s}\n\n"));
        } else {
            out.push_str(&format!("- {s}\n"));
        }
    };
    if latex {
        out.push_str("\\documentclass{article}\n\\usepackage[margin=2cm]{geometry}\n\\usepackage{amsmath}\n\\begin{document}\n");
        out.push_str(&format!(
            "\\section*{{Checking {}}}\n",
            code(&file.model.name)
        ));
    } else {
        out.push_str(&format!("# Checking {}\n\n", code(&file.model.name)));
    }
    for e in &r.equations {
        let verdict = if e.agrees {
            "agrees with Newton–Euler".to_string()
        } else {
            format!("DIFFERS from Newton–Euler by {}", math(e.difference))
        };
        para(
            &mut out,
            format!("The equation of {} {verdict}.", code(&e.coordinate)),
        );
    }
    if file.dimensions.problems.is_empty() && derived_dims.is_empty() {
        para(&mut out, "Dimensions are consistent.".into());
    }
    for p in &file.dimensions.problems {
        let (l, c) = line_column(&file.text, p.span.start);
        para(
            &mut out,
            format!(
                "Dimensions, line {l} column {c}, {}: {}.",
                code(&file.text[p.span.clone()]),
                text(&p.message)
            ),
        );
    }
    for p in derived_dims {
        para(
            &mut out,
            text(&format!(
                "Dimensions: {} is not consistent: {}.",
                p.what, p.problem
            )),
        );
    }
    if let Some((h, results)) = hand {
        if latex {
            out.push_str(&format!(
                "\\subsection*{{Your derivation {}}}\n\\begin{{itemize}}\n",
                code(&h.file)
            ));
        } else {
            out.push_str(&format!(
                "\n## Your derivation {}\n\n| line | step | verdict |\n|---|---|---|\n",
                code(&h.file)
            ));
            for res in results {
                let step = &h.steps[res.step];
                out.push_str(&format!(
                    "| {} | {} | {} |\n",
                    step.line,
                    code(&step_name(&file.model, &step.kind)),
                    verdict(&res.status)
                ));
            }
            out.push('\n');
        }
        for res in results {
            let step = &h.steps[res.step];
            let name = code(&step_name(&file.model, &step.kind));
            let differs = matches!(res.status, Status::Differs { .. });
            if latex {
                out.push_str(&format!(
                    "\\item Line {}, {name}: {}.\n",
                    step.line,
                    text(&verdict(&res.status))
                ));
            }
            if !differs {
                continue;
            }
            let list = |v: &[sym::Id]| v.iter().map(|&e| math(e)).collect::<Vec<_>>().join(", ");
            if latex {
                // the user's line, typewriter, with the slipped terms underlined
                let marked = marked_line(h, step, res, "\u{1}", "\u{2}");
                let escaped = latex_escape(&marked)
                    .replace('\u{1}', "\\underline{")
                    .replace('\u{2}', "}");
                out.push_str(&format!(
                    "\n\\texttt{{{escaped}}}\n\nGiven: {}\\\\\nCorrect: {}\\\\\nDifference (given $-$ correct): {}\n\\begin{{itemize}}\n",
                    list(&res.given),
                    list(&res.correct),
                    list(&res.difference)
                ));
                for f in &res.findings {
                    let part = f
                        .part
                        .as_ref()
                        .map(|p| format!("{}: ", latex_escape(p)))
                        .unwrap_or_default();
                    let given = format!("\\texttt{{{}}}", latex_escape(&f.given_text));
                    let words = mech::verify::render_note(
                        &latex_escape(&f.template)
                            .replace("\\{", "{")
                            .replace("\\}", "}"),
                        &given,
                        &f.args,
                        &|a| match a {
                            mech::verify::NoteArg::Expr(e) => format!("${}$", cx.to_latex(*e)),
                            mech::verify::NoteArg::Dimension(d) => format!("${}$", d.to_latex()),
                            mech::verify::NoteArg::Text(t) => latex_escape(t),
                        },
                    );
                    out.push_str(&format!("\\item {part}{words}\n"));
                }
                out.push_str("\\end{itemize}\n");
            } else {
                // the user's line as text (markdown's own marks escaped), the
                // slipped terms in bold
                let marked = marked_line(h, step, res, "\u{1}", "\u{2}")
                    .replace('\\', "\\\\")
                    .replace('*', "\\*")
                    .replace('_', "\\_")
                    .replace('^', "\\^")
                    .replace(['\u{1}', '\u{2}'], "**");
                out.push_str(&format!(
                    "### Line {}: {name}\n\n{}\n\n- given: {}\n- correct: {}\n- difference (given − correct): {}\n",
                    step.line,
                    marked.trim(),
                    list(&res.given),
                    list(&res.correct),
                    list(&res.difference)
                ));
                for f in &res.findings {
                    let part = f
                        .part
                        .as_ref()
                        .map(|p| format!("{p}: "))
                        .unwrap_or_default();
                    out.push_str(&format!("- {part}{}\n", f.note));
                }
                out.push('\n');
            }
        }
        if latex {
            out.push_str("\\end{itemize}\n");
        }
        for p in &h.dimensions.problems {
            let (l, c) = line_column(&h.text, p.span.start);
            para(
                &mut out,
                format!(
                    "Dimensions, line {l} column {c}, {}: {}.",
                    code(&h.text[p.span.clone()]),
                    text(&p.message)
                ),
            );
        }
    }
    let verdict = if passed {
        "All checks passed."
    } else {
        "Check FAILED."
    };
    if latex {
        out.push_str(&format!("\n\\textbf{{{verdict}}}\n\\end{{document}}\n"));
    } else {
        out.push_str(&format!("\n**{verdict}**\n"));
    }
    out
}
