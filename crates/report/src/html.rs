//! The web report: one self-contained HTML page with the derivation as MathML,
//! the simulation's plots as inline SVG and an animation of the mechanism.
//! Nothing is fetched: the page's own policy forbids every request. Any
//! document also renders as an HTML fragment ([`fragment`]) for a page to embed.

use crate::document::{Document, Inline, Item, Label, Mark};
use crate::drawing::Drawing;
use crate::tex;
use crate::units::ColumnUnits;
use serde_json::json;
use sym::Context;

/// The simulation shown by the report.
#[derive(Clone, Debug, Default)]
pub struct Simulation {
    /// Column names, as in the CSV of `simulate`.
    pub columns: Vec<String>,
    /// The samples (t first).
    pub rows: Vec<Vec<f64>>,
    /// Events: time and what happened (friction sticking or slipping).
    pub events: Vec<(f64, String)>,
    /// Unit of each column (`m`, `rad`, `J`), where known.
    pub units: Vec<Option<String>>,
    /// Where the drawing's markers are at every sample.
    pub frames: Vec<Vec<[f64; 3]>>,
    /// Why the run stopped early, if it did.
    pub failure: Option<String>,
    /// What the run said beyond its events (an accumulation of impacts ended
    /// in resting contact).
    pub notes: Vec<String>,
    /// Whether constraints or supports move with time (then E − E(0) − W_nc is not
    /// a conservation check).
    pub time_dependent: bool,
}

const STYLE: &str = include_str!("../assets/report.css");
const SCRIPT: &str = include_str!("../assets/report.js");

/// Okabe–Ito colours: distinguishable with every common colour-vision deficiency.
const COLOURS: [&str; 8] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442",
];

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn math_block(latex: &str) -> String {
    format!(
        "<div class=\"eq\"><math display=\"block\">{}</math></div>\n",
        tex::mathml(&tex::parse(latex))
    )
}

fn equation(label: &Label, rhs: &str) -> String {
    math_block(&format!("{} = {rhs}", label.latex))
}

fn matrix(cx: &Context, rows: &[Vec<sym::Id>], env: &str) -> String {
    format!(
        "\\begin{{{env}}} {} \\end{{{env}}}",
        crate::render::latex_rows(cx, rows)
    )
}

fn inline_math(latex: &str) -> String {
    format!("<math>{}</math>", tex::mathml(&tex::parse(latex)))
}

/// Words, names and expressions as HTML.
fn inline(cx: &Context, pieces: &[Inline]) -> String {
    pieces
        .iter()
        .map(|p| match p {
            Inline::Text(s) => escape(s),
            Inline::Name(s) | Inline::Code(s) => format!("<code>{}</code>", escape(s)),
            Inline::Math(e) => inline_math(&cx.to_latex(*e)),
            Inline::Plain(e) => format!("<code>{}</code>", escape(&cx.to_plain(*e))),
            Inline::Dimension(d) => inline_math(&d.to_latex()),
            Inline::Aligned(p, _) => inline(cx, std::slice::from_ref(&**p)),
        })
        .collect()
}

/// The user's statement with the marked span underlined, after what was found.
fn mark(cx: &Context, m: &Mark) -> String {
    let src = &m.source;
    let clamp = |x: usize| x.min(src.len());
    let (c0, c1) = (clamp(m.context.start), clamp(m.context.end));
    let (s0, s1) = (
        clamp(m.span.start).max(c0),
        clamp(m.span.end).min(c1).max(c0),
    );
    let piece = |a: usize, b: usize| escape(src.get(a..b.max(a)).unwrap_or_default());
    let (line, column) = crate::inline::line_column(src, m.span.start);
    format!(
        "<p class=\"mark\">{} (line {line}, column {column}: {})</p>\n<pre><code>{}<u>{}</u>{}</code></pre>\n",
        inline(cx, &m.message),
        escape(&m.label),
        piece(c0, s0),
        piece(s0, s1),
        piece(s1.max(s0), c1)
    )
}

fn numbers(l: &Label, m: &[Vec<f64>]) -> String {
    let rows: Vec<String> = m
        .iter()
        .map(|r| {
            r.iter()
                .map(|&x| crate::render::number(x))
                .collect::<Vec<_>>()
                .join(" & ")
        })
        .collect();
    let rhs = format!(
        "\\begin{{bmatrix}} {} \\end{{bmatrix}}",
        rows.join(" \\\\ ")
    );
    equation(l, &rhs)
}

fn item(cx: &Context, item: &Item) -> String {
    match item {
        Item::Note(n) => format!("<p>{}</p>\n", escape(n)),
        Item::Scalar(l, e) => equation(l, &cx.to_latex(*e)),
        Item::Vector(l, v) => {
            let column: Vec<Vec<sym::Id>> = v.iter().map(|&e| vec![e]).collect();
            equation(l, &matrix(cx, &column, "pmatrix"))
        }
        Item::Matrix(l, m) => {
            let rows: Vec<Vec<sym::Id>> = m.iter().map(|r| r.to_vec()).collect();
            equation(l, &matrix(cx, &rows, "pmatrix"))
        }
        Item::Table(l, m) => equation(l, &matrix(cx, m, "bmatrix")),
        Item::Numbers(l, m) => numbers(l, m),
        Item::Relation(a, b) => math_block(&format!("{} = {}", cx.to_latex(*a), cx.to_latex(*b))),
        Item::MatrixForm {
            mass,
            accelerations,
            forcing,
        } => {
            let qdd: Vec<String> = accelerations
                .iter()
                .map(|&s| crate::render::acc_latex(cx, s))
                .collect();
            let qdd = format!("\\begin{{bmatrix}} {} \\end{{bmatrix}}", qdd.join(" \\\\ "));
            let f: Vec<Vec<sym::Id>> = forcing.iter().map(|&e| vec![e]).collect();
            math_block(&format!(
                "{} {} = {}",
                matrix(cx, mass, "bmatrix"),
                qdd,
                matrix(cx, &f, "bmatrix")
            ))
        }
        Item::Paragraph(p) => format!("<p>{}</p>\n", inline(cx, p)),
        Item::Fact { level, text } => format!(
            "<p class=\"fact\" style=\"margin-left: {}em\">{}</p>\n",
            2 * level,
            inline(cx, text)
        ),
        Item::Mark(m) => mark(cx, m),
        Item::Verdict { holds, text } => format!(
            "<p class=\"verdict {}\"><strong>{}</strong></p>\n",
            if *holds { "holds" } else { "fails" },
            escape(text)
        ),
    }
}

/// The document's sections as HTML with MathML equations.
fn sections(cx: &Context, doc: &Document) -> String {
    let mut out = String::new();
    for s in &doc.sections {
        out.push_str("<section class=\"step\">");
        if !s.title.is_empty() {
            out.push_str(&format!("<h3>{}</h3>", escape(&s.title)));
        }
        out.push('\n');
        for i in &s.items {
            out.push_str(&item(cx, i));
        }
        out.push_str("</section>\n");
    }
    out
}

/// Any document as an HTML fragment (its heading and sections, equations as
/// MathML) for a page to embed; it needs no script or style of its own.
///
/// ```
/// let mut f = model::read_model("p.lag", "coordinate x\nparticle p mass m at (x, 0)\nparameter m").unwrap();
/// let d = mech::derive(&mut f.model).unwrap();
/// let doc = report::document(&mut f.model, &d);
/// let html = report::html::fragment(&f.model.cx, &doc);
/// assert!(html.starts_with("<h2>Equations of motion of <code>p</code>"));
/// assert!(html.contains("<math display=\"block\">"));
/// ```
pub fn fragment(cx: &Context, doc: &Document) -> String {
    format!(
        "<h2>{} of <code>{}</code>{}</h2>\n{}",
        escape(&doc.subject),
        escape(&doc.title),
        escape(doc.method.as_deref().unwrap_or("")),
        sections(cx, doc)
    )
}

/// Round numbers for axis ticks between `lo` and `hi`: about five of them.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return vec![lo];
    }
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick label with a true minus sign.
fn tick_label(x: f64, step: f64) -> String {
    crate::render::tick_label(x, step).replace('-', "−")
}

/// Plot geometry in SVG pixels.
const PLOT_W: f64 = 720.0;
const PLOT_H: f64 = 230.0;
const LEFT: f64 = 78.0;
const RIGHT: f64 = 150.0;
const TOP: f64 = 12.0;
const BOTTOM: f64 = 40.0;

/// Most points drawn per line (more would only slow the page).
const MAX_POINTS: usize = 2000;

/// One plot of named series against t, as inline SVG with what the page's script needs
/// for the cursor and the values under the pointer.
fn plot(title: &str, y_label: &str, series: &[(String, Vec<f64>)], sim: &Simulation) -> String {
    let t: Vec<f64> = sim.rows.iter().map(|r| r[0]).collect();
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(1.0),
    );
    let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
    let finite = series
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .filter(|v| v.is_finite());
    let (mut lo, mut hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        (lo, hi) = (-1.0, 1.0);
    }
    if hi - lo <= 1e-12 * (1.0 + lo.abs().max(hi.abs())) {
        let pad = 0.5 * (1.0 + lo.abs());
        lo -= pad;
        hi += pad;
    } else {
        let pad = 0.05 * (hi - lo);
        lo -= pad;
        hi += pad;
    }
    let (w, h) = (PLOT_W - LEFT - RIGHT, PLOT_H - TOP - BOTTOM);
    let px = |x: f64| LEFT + (x - t0) / (t1 - t0) * w;
    let py = |y: f64| TOP + (hi - y) / (hi - lo) * h;
    let mut svg = format!(
        "<svg class=\"plot\" viewBox=\"0 0 {PLOT_W} {PLOT_H}\" role=\"img\" aria-label=\"{}\" data-t0=\"{t0}\" data-t1=\"{t1}\" data-left=\"{LEFT}\" data-width=\"{w}\" data-columns=\"{}\">\n",
        escape(title),
        escape(&series.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(","))
    );
    svg.push_str(&format!(
        "<rect class=\"frame\" x=\"{LEFT}\" y=\"{TOP}\" width=\"{w}\" height=\"{h}\"/>\n"
    ));
    let yt = ticks(lo, hi);
    let ystep = if yt.len() > 1 {
        yt[1] - yt[0]
    } else {
        (hi - lo).abs()
    };
    for &y in &yt {
        let p = py(y);
        svg.push_str(&format!(
            "<line class=\"grid\" x1=\"{LEFT}\" x2=\"{}\" y1=\"{p:.2}\" y2=\"{p:.2}\"/><text class=\"tick\" x=\"{}\" y=\"{:.2}\" text-anchor=\"end\">{}</text>\n",
            LEFT + w,
            LEFT - 6.0,
            p + 4.0,
            tick_label(y, ystep)
        ));
    }
    let xt = ticks(t0, t1);
    let xstep = if xt.len() > 1 { xt[1] - xt[0] } else { t1 - t0 };
    for &x in &xt {
        let p = px(x);
        svg.push_str(&format!(
            "<line class=\"grid\" x1=\"{p:.2}\" x2=\"{p:.2}\" y1=\"{TOP}\" y2=\"{}\"/><text class=\"tick\" x=\"{p:.2}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
            TOP + h,
            TOP + h + 16.0,
            tick_label(x, xstep)
        ));
    }
    svg.push_str(&format!(
        "<text class=\"axis\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">t (s)</text>\n",
        LEFT + w / 2.0,
        PLOT_H - 6.0
    ));
    svg.push_str(&format!(
        "<text class=\"axis\" transform=\"translate(16 {}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
        TOP + h / 2.0,
        escape(y_label)
    ));
    for (e_t, what) in &sim.events {
        let p = px(*e_t);
        svg.push_str(&format!(
            "<line class=\"event\" x1=\"{p:.2}\" x2=\"{p:.2}\" y1=\"{TOP}\" y2=\"{}\"><title>t = {e_t}: {}</title></line>\n",
            TOP + h,
            escape(what)
        ));
    }
    let stride = t.len().div_ceil(MAX_POINTS).max(1);
    for (k, (name, values)) in series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let mut points = String::new();
        for (i, (&x, &y)) in t.iter().zip(values).enumerate() {
            if (i % stride == 0 || i + 1 == t.len()) && y.is_finite() {
                points.push_str(&format!("{:.2},{:.2} ", px(x), py(y)));
            }
        }
        svg.push_str(&format!(
            "<polyline class=\"line\" stroke=\"{colour}\" points=\"{}\"/>\n",
            points.trim_end()
        ));
        // the legend sits beside the data, never over it
        let ly = TOP + 14.0 + 18.0 * k as f64;
        svg.push_str(&format!(
            "<line x1=\"{}\" x2=\"{}\" y1=\"{ly}\" y2=\"{ly}\" stroke=\"{colour}\" stroke-width=\"3\"/><text class=\"legend\" x=\"{}\" y=\"{}\">{}</text>\n",
            LEFT + w + 10.0,
            LEFT + w + 30.0,
            LEFT + w + 36.0,
            ly + 4.0,
            escape(name)
        ));
    }
    svg.push_str(&format!(
        "<line class=\"cursor\" x1=\"{LEFT}\" x2=\"{LEFT}\" y1=\"{TOP}\" y2=\"{}\"/>\n",
        TOP + h
    ));
    svg.push_str("</svg>\n");
    format!(
        "<figure><figcaption>{}</figcaption>{svg}<div class=\"readout\"></div></figure>\n",
        escape(title)
    )
}

fn column(sim: &Simulation, name: &str) -> Option<Vec<f64>> {
    let i = sim.columns.iter().position(|c| c == name)?;
    Some(sim.rows.iter().map(|r| r[i]).collect())
}

fn plots(sim: &Simulation, coordinates: &[String]) -> String {
    let mut out = String::new();
    let mut group = |title: &str, quantity: &str, names: Vec<String>| {
        let series: Vec<(String, Vec<f64>)> = names
            .iter()
            .filter_map(|n| Some((n.clone(), column(sim, n)?)))
            .collect();
        if series.is_empty() {
            return;
        }
        let units = ColumnUnits {
            columns: &sim.columns,
            units: &sim.units,
        };
        // units the columns do not share go to the legend: `X (m)`, `theta (rad)`
        let (label, series) = match units.shared(&names) {
            Some(unit) => (format!("{quantity} ({unit})"), series),
            None => (
                quantity.to_string(),
                series
                    .into_iter()
                    .map(|(name, values)| (units.labelled(&name), values))
                    .collect(),
            ),
        };
        out.push_str(&plot(title, &label, &series, sim));
    };
    group("Coordinates", "coordinate", coordinates.to_vec());
    group(
        "Rates",
        "rate",
        coordinates.iter().map(|c| format!("{c}_dot")).collect(),
    );
    group(
        "Energies",
        "energy",
        ["T", "V", "E", "W_nc"].map(String::from).to_vec(),
    );
    let by_prefix = |p: &str| -> Vec<String> {
        sim.columns
            .iter()
            .filter(|c| c.starts_with(p))
            .cloned()
            .collect()
    };
    // a contact has a gap column; its multiplier and mode are its own plots
    let contacts: Vec<String> = by_prefix("gap_")
        .iter()
        .map(|c| c["gap_".len()..].to_string())
        .collect();
    let of_contact = |c: &String, p: &str| {
        contacts
            .iter()
            .any(|k| *c == format!("{p}{k}") || *c == format!("{p}t_{k}"))
    };
    let split = |p: &str| -> (Vec<String>, Vec<String>) {
        by_prefix(p).into_iter().partition(|c| !of_contact(c, p))
    };
    let (multipliers, normal_forces) = split("lambda_");
    let (friction_modes, contact_modes) = split("mode_");
    group("Reactions at the joints", "force", by_prefix("R_"));
    group("Constraint multipliers", "λ", multipliers);
    group("Constraint residuals", "g", by_prefix("g_"));
    group("Contact gaps", "gap", by_prefix("gap_"));
    group("Contact forces while resting", "λ", normal_forces);
    group("Impulses at impacts", "Λ", by_prefix("impulse_"));
    group(
        "Contact modes (0 open, 1 resting or stuck, ±2 sliding)",
        "mode",
        contact_modes,
    );
    group(
        "Friction modes (+1, −1 sliding; 0 stuck)",
        "mode",
        friction_modes,
    );
    group("Friction: normal forces", "N", by_prefix("N_"));
    group(
        "Friction: efforts held while stuck",
        "effort",
        by_prefix("tau_"),
    );
    // the balance on an axis of its own: its scale is far below the energies'
    if sim.time_dependent {
        out.push_str("<p class=\"note\">The energy balance E − E(0) − W_nc is not applicable: the model has constraints or supports that move with time.</p>\n");
    } else if let (Some(e), Some(w)) = (column(sim, "E"), column(sim, "W_nc")) {
        let e0 = e.first().copied().unwrap_or(0.0);
        let residual: Vec<f64> = e.iter().zip(&w).map(|(e, w)| e - e0 - w).collect();
        out.push_str(&plot(
            "Energy balance residual E − E(0) − W_nc",
            "residual (J)",
            &[("E − E(0) − W_nc".into(), residual)],
            sim,
        ));
    }
    out
}

/// The page: `doc` (the derivation), `drawing` animated with `sim`'s samples,
/// and `sim`'s plots.
pub fn html(
    cx: &Context,
    doc: &Document,
    drawing: &Drawing,
    sim: &Simulation,
    coordinates: &[String],
) -> String {
    let data = json!({
        "columns": sim.columns,
        "rows": sim.rows,
        "frames": sim.frames.iter().map(|f| f.iter().flatten().copied().collect::<Vec<f64>>()).collect::<Vec<_>>(),
        "drawing": drawing.to_json(),
        "events": sim.events.iter().map(|(t, w)| json!({"t": t, "what": w})).collect::<Vec<_>>(),
    });
    // inside <script>, `</` would end the element
    let data = serde_json::to_string(&data)
        .unwrap_or_else(|_| "{}".into())
        .replace("</", "<\\/");
    let title = format!("{} of {}", doc.subject, doc.title);
    let failure = sim
        .failure
        .as_ref()
        .map(|f| {
            format!(
                "<p class=\"failure\">The simulation stopped early: {}</p>\n",
                escape(f)
            )
        })
        .unwrap_or_default();
    let notes: String = sim
        .notes
        .iter()
        .map(|n| format!("<p class=\"note\">{}</p>\n", escape(n)))
        .collect();
    let view_note = if drawing.planar {
        "The mechanism in its plane."
    } else {
        "Drag the picture to turn it."
    };
    format!(
        r##"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>
{STYLE}</style>
</head>
<body>
<header><h1>{title_h}</h1>
<nav><a href="#motion">Motion</a> · <a href="#plots">Plots</a> · <a href="#derivation">Derivation</a></nav></header>
<main>
<section id="motion"><h2>Motion</h2>
{failure}{notes}<p class="note">{view_note}</p>
<svg id="stage" viewBox="0 0 640 420" role="img" aria-label="animation of the mechanism"></svg>
<div class="controls">
<button id="play" type="button">Play</button>
<label>speed <select id="speed"><option value="0.25">¼×</option><option value="0.5">½×</option><option value="1" selected>1×</option><option value="2">2×</option><option value="4">4×</option></select></label>
<input id="time" type="range" min="0" max="{last}" step="1" value="0" aria-label="time">
<output id="clock">t = 0 s</output>
</div>
</section>
<section id="plots"><h2>Plots</h2>
{plots}</section>
<section id="derivation"><h2>Derivation</h2>
{derivation}</section>
</main>
<script type="application/json" id="data">{data}</script>
<script>
{SCRIPT}</script>
</body>
</html>
"##,
        title = escape(&title),
        title_h = escape(&title),
        last = sim.rows.len().saturating_sub(1),
        plots = plots(sim, coordinates),
        derivation = sections(cx, doc),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside() {
        let t = ticks(-0.13, 1.07);
        assert!(t.len() >= 4 && t.len() <= 8, "{t:?}");
        assert!(t.iter().all(|&x| (-0.13..=1.07).contains(&x)));
        assert!(t.contains(&0.0));
    }

    #[test]
    fn tick_labels_never_read_minus_zero() {
        for x in [-0.0, -1e-17, 1e-17] {
            assert_eq!(tick_label(x, 0.2), "0");
        }
        assert_eq!(tick_label(-0.4, 0.2), "−0.4");
        assert_eq!(tick_label(2.5, 0.5), "2.5");
    }
}
