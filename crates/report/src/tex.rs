//! The LaTeX our printers write, read back as a tree of boxes: to estimate how
//! wide an equation sets (so that long ones are broken before they run off the
//! page) and to write the same equation as MathML for the web report.
//!
//! Only the subset the printers emit is understood (`\frac`, scripts, accents,
//! `\sqrt`, `\left…\right`, matrices, function names, Greek letters, `\mathrm`,
//! `\mathbf`); anything else is kept as an identifier, never an error.

/// A box of typeset mathematics.
#[derive(Clone, Debug, PartialEq)]
pub enum Tex {
    /// Boxes side by side.
    Row(Vec<Tex>),
    /// A variable: a letter, a Greek letter (as Unicode) or an upright word.
    Ident {
        text: String,
        upright: bool,
        bold: bool,
    },
    /// A number.
    Num(String),
    /// An operator or a delimiter: `+`, `−`, `=`, `(`, `,`.
    Op(String),
    /// A function name set upright: `sin`.
    Fun(String),
    /// `\frac{numerator}{denominator}`.
    Frac(Box<Tex>, Box<Tex>),
    /// A base with a subscript and/or a superscript.
    Scripts {
        base: Box<Tex>,
        sub: Option<Box<Tex>>,
        sup: Option<Box<Tex>>,
    },
    /// Dots over a base (`\dot`, `\ddot`, `\dddot`).
    Accent(Box<Tex>, usize),
    /// `\sqrt{…}`.
    Sqrt(Box<Tex>),
    /// `\left( … \right)`.
    Fenced(String, Box<Tex>, String),
    /// A matrix with its delimiters.
    Matrix {
        open: String,
        close: String,
        rows: Vec<Vec<Tex>>,
    },
    /// Horizontal space, in em.
    Space(f64),
}

/// Reads the LaTeX of one equation (or one side of it).
///
/// ```
/// let t = report::tex::parse("\\frac{l m}{2} \\dot{\\theta}^{2}");
/// assert!(report::tex::width(&t) > 2.0);
/// ```
pub fn parse(src: &str) -> Tex {
    let mut p = Parser {
        chars: src.chars().collect(),
        at: 0,
    };
    p.row(&[])
}

struct Parser {
    chars: Vec<char>,
    at: usize,
}

fn greek(name: &str) -> Option<char> {
    Some(match name {
        "alpha" => 'α',
        "beta" => 'β',
        "gamma" => 'γ',
        "delta" => 'δ',
        "epsilon" => 'ϵ',
        "varepsilon" => 'ε',
        "zeta" => 'ζ',
        "eta" => 'η',
        "theta" => 'θ',
        "vartheta" => 'ϑ',
        "iota" => 'ι',
        "kappa" => 'κ',
        "lambda" => 'λ',
        "mu" => 'μ',
        "nu" => 'ν',
        "xi" => 'ξ',
        "pi" => 'π',
        "rho" => 'ρ',
        "sigma" => 'σ',
        "tau" => 'τ',
        "upsilon" => 'υ',
        "phi" => 'ϕ',
        "varphi" => 'φ',
        "chi" => 'χ',
        "psi" => 'ψ',
        "omega" => 'ω',
        "Gamma" => 'Γ',
        "Delta" => 'Δ',
        "Theta" => 'Θ',
        "Lambda" => 'Λ',
        "Xi" => 'Ξ',
        "Pi" => 'Π',
        "Sigma" => 'Σ',
        "Upsilon" => 'Υ',
        "Phi" => 'Φ',
        "Psi" => 'Ψ',
        "Omega" => 'Ω',
        "partial" => '∂',
        _ => return None,
    })
}

impl Parser {
    fn peek(&self) -> Option<char> {
        self.chars.get(self.at).copied()
    }

    fn starts_with(&self, s: &str) -> bool {
        s.chars()
            .enumerate()
            .all(|(i, c)| self.chars.get(self.at + i) == Some(&c))
    }

    fn skip_spaces(&mut self) {
        while self.peek().is_some_and(char::is_whitespace) {
            self.at += 1;
        }
    }

    /// Boxes until the end, a `}` or one of `stops` (left unread).
    fn row(&mut self, stops: &[&str]) -> Tex {
        let mut items: Vec<Tex> = Vec::new();
        loop {
            self.skip_spaces();
            let Some(c) = self.peek() else { break };
            if c == '}' || stops.iter().any(|s| self.starts_with(s)) {
                break;
            }
            if c == '^' || c == '_' {
                self.at += 1;
                let script = self.argument();
                let base = items.pop().unwrap_or(Tex::Row(Vec::new()));
                let (base, mut sub, mut sup) = match base {
                    Tex::Scripts { base, sub, sup } => (base, sub, sup),
                    other => (Box::new(other), None, None),
                };
                if c == '^' {
                    sup = Some(Box::new(script));
                } else {
                    sub = Some(Box::new(script));
                }
                items.push(Tex::Scripts { base, sub, sup });
                continue;
            }
            items.push(self.atom());
        }
        if items.len() == 1 {
            items.pop().unwrap_or(Tex::Row(Vec::new()))
        } else {
            Tex::Row(items)
        }
    }

    /// A `{group}` or a single atom, as the argument of a command or script.
    fn argument(&mut self) -> Tex {
        self.skip_spaces();
        if self.peek() == Some('{') {
            self.at += 1;
            let r = self.row(&[]);
            if self.peek() == Some('}') {
                self.at += 1;
            }
            r
        } else {
            self.atom()
        }
    }

    /// The text of a `{group}` taken literally.
    fn literal(&mut self) -> String {
        self.skip_spaces();
        if self.peek() != Some('{') {
            return String::new();
        }
        self.at += 1;
        let mut depth = 1;
        let mut s = String::new();
        while let Some(c) = self.peek() {
            self.at += 1;
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
            s.push(c);
        }
        s.replace("\\_", "_")
    }

    fn command(&mut self) -> String {
        let mut name = String::new();
        while let Some(c) = self.peek() {
            if c.is_ascii_alphabetic() {
                name.push(c);
                self.at += 1;
            } else {
                break;
            }
        }
        if name.is_empty() {
            if let Some(c) = self.peek() {
                self.at += 1;
                name.push(c);
            }
        }
        name
    }

    fn delimiter(&mut self) -> String {
        self.skip_spaces();
        if self.peek() == Some('\\') {
            self.at += 1;
            let c = self.command();
            return match c.as_str() {
                "{" => "{".into(),
                "}" => "}".into(),
                "|" => "‖".into(),
                _ => String::new(),
            };
        }
        match self.peek() {
            Some('.') => {
                self.at += 1;
                String::new()
            }
            Some(c) => {
                self.at += 1;
                c.to_string()
            }
            None => String::new(),
        }
    }

    fn atom(&mut self) -> Tex {
        let Some(c) = self.peek() else {
            return Tex::Row(Vec::new());
        };
        self.at += 1;
        match c {
            '{' => {
                let r = self.row(&[]);
                if self.peek() == Some('}') {
                    self.at += 1;
                }
                r
            }
            '\\' => self.control(),
            '0'..='9' | '.' => {
                let mut s = c.to_string();
                while let Some(d) = self.peek().filter(|d| d.is_ascii_digit() || *d == '.') {
                    s.push(d);
                    self.at += 1;
                }
                Tex::Num(s)
            }
            '-' => Tex::Op("−".into()),
            '&' => Tex::Row(Vec::new()),
            c if c.is_alphabetic() => Tex::Ident {
                text: c.to_string(),
                upright: false,
                bold: false,
            },
            c => Tex::Op(c.to_string()),
        }
    }

    fn control(&mut self) -> Tex {
        let name = self.command();
        match name.as_str() {
            "frac" => {
                let n = self.argument();
                let d = self.argument();
                Tex::Frac(Box::new(n), Box::new(d))
            }
            "dot" | "ddot" | "dddot" => {
                let order = name.len() - 2;
                Tex::Accent(Box::new(self.argument()), order)
            }
            "sqrt" => Tex::Sqrt(Box::new(self.argument())),
            "left" => {
                let open = self.delimiter();
                let inner = self.row(&["\\right"]);
                let close = if self.starts_with("\\right") {
                    self.at += "\\right".len();
                    self.delimiter()
                } else {
                    String::new()
                };
                Tex::Fenced(open, Box::new(inner), close)
            }
            "bigl" | "Bigl" | "biggl" | "bigr" | "Bigr" | "biggr" | "big" | "Big" => {
                Tex::Op(self.delimiter())
            }
            "mathrm" | "text" | "operatorname" | "texttt" => {
                let text = self.literal();
                if name == "operatorname" {
                    Tex::Fun(text)
                } else {
                    Tex::Ident {
                        text,
                        upright: true,
                        bold: false,
                    }
                }
            }
            "mathbf" => {
                let text = self.literal();
                Tex::Ident {
                    text,
                    upright: true,
                    bold: true,
                }
            }
            "sin" | "cos" | "tan" | "ln" | "exp" | "sgn" => Tex::Fun(name),
            "cdot" => Tex::Op("·".into()),
            "times" => Tex::Op("×".into()),
            "le" => Tex::Op("≤".into()),
            "quad" => Tex::Space(1.0),
            "qquad" => Tex::Space(2.0),
            "," => Tex::Space(0.17),
            ";" => Tex::Space(0.28),
            " " => Tex::Space(0.25),
            "\\" => Tex::Row(Vec::new()),
            "_" => Tex::Ident {
                text: "_".into(),
                upright: false,
                bold: false,
            },
            "begin" => {
                let env = self.literal();
                let (open, close) = match env.as_str() {
                    "pmatrix" => ("(", ")"),
                    "bmatrix" => ("[", "]"),
                    "vmatrix" => ("|", "|"),
                    _ => ("", ""),
                };
                let rows = self.matrix_rows();
                Tex::Matrix {
                    open: open.into(),
                    close: close.into(),
                    rows,
                }
            }
            other => match greek(other) {
                Some(g) => Tex::Ident {
                    text: g.to_string(),
                    upright: false,
                    bold: false,
                },
                None => Tex::Ident {
                    text: other.to_string(),
                    upright: true,
                    bold: false,
                },
            },
        }
    }

    fn matrix_rows(&mut self) -> Vec<Vec<Tex>> {
        let mut rows = Vec::new();
        let mut row = Vec::new();
        loop {
            let cell = self.row(&["&", "\\\\", "\\end"]);
            row.push(cell);
            if self.starts_with("&") {
                self.at += 1;
            } else if self.starts_with("\\\\") {
                self.at += 2;
                rows.push(std::mem::take(&mut row));
            } else {
                if self.starts_with("\\end") {
                    self.at += "\\end".len();
                    let _ = self.literal();
                }
                // an unterminated matrix ends at the text's end or a stray `}`
                if self.peek() == Some('}') {
                    self.at += 1;
                }
                rows.push(row);
                return rows;
            }
        }
    }
}

/// Width of a box's content relative to the text size: script (7 pt) and
/// scriptscript (5 pt) fonts are drawn wider than their size (measured with
/// pdflatex on the reports' own equations).
fn smaller(scale: f64) -> f64 {
    if scale > 0.9 {
        0.78
    } else {
        0.62
    }
}

/// Estimated width in em of `t` set in display style, erring wide (Computer
/// Modern at 10 pt: letters about 0.55 em, binary operators 1 em with their
/// spacing).
pub fn width(t: &Tex) -> f64 {
    width_at(t, 1.0, true)
}

fn width_at(t: &Tex, scale: f64, display: bool) -> f64 {
    let w = match t {
        Tex::Row(items) => return items.iter().map(|i| width_at(i, scale, display)).sum(),
        Tex::Ident { text, upright, .. } => {
            let per = if *upright { 0.52 } else { 0.6 };
            per * text.chars().count() as f64
        }
        Tex::Num(s) => 0.5 * s.chars().count() as f64,
        Tex::Op(s) => match s.as_str() {
            "+" | "−" | "=" | "×" | "≤" => 1.0,
            "·" => 0.5,
            "," => 0.45,
            _ => 0.42,
        },
        Tex::Fun(s) => 0.5 * s.chars().count() as f64 + 0.2,
        Tex::Frac(n, d) => {
            let inner = if display { scale } else { smaller(scale) };
            return width_at(n, inner, false).max(width_at(d, inner, false)) + 0.3 * scale;
        }
        Tex::Scripts { base, sub, sup } => {
            let s = smaller(scale);
            let scripts = [sub, sup]
                .iter()
                .filter_map(|x| x.as_ref().map(|x| width_at(x, s, false)))
                .fold(0.0, f64::max);
            return width_at(base, scale, display) + scripts + 0.08 * scale;
        }
        Tex::Accent(b, _) => return width_at(b, scale, display),
        Tex::Sqrt(b) => return width_at(b, scale, display) + 0.9 * scale,
        Tex::Fenced(_, b, _) => return width_at(b, scale, display) + 0.9 * scale,
        Tex::Matrix { rows, .. } => {
            let columns = rows.iter().map(Vec::len).max().unwrap_or(0);
            let mut total = 1.0;
            for c in 0..columns {
                let widest = rows
                    .iter()
                    .filter_map(|r| r.get(c))
                    .map(|x| width_at(x, scale, false))
                    .fold(0.0, f64::max);
                total += widest + 1.0;
            }
            return total * scale;
        }
        Tex::Space(em) => *em,
    };
    w * scale
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `t` as presentation MathML (the content of a `<math>` element).
///
/// ```
/// let t = report::tex::parse("\\frac{1}{2} m \\dot{x}^{2}");
/// let m = report::tex::mathml(&t);
/// assert!(m.starts_with("<mrow><mfrac><mn>1</mn><mn>2</mn></mfrac>"));
/// assert!(m.contains("<mover accent=\"true\"><mi>x</mi><mo>˙</mo></mover>"));
/// ```
pub fn mathml(t: &Tex) -> String {
    let mut out = String::new();
    write_mathml(t, &mut out);
    out
}

fn write_mathml(t: &Tex, out: &mut String) {
    match t {
        Tex::Row(items) => {
            out.push_str("<mrow>");
            for i in items {
                write_mathml(i, out);
            }
            out.push_str("</mrow>");
        }
        Tex::Ident {
            text,
            upright,
            bold,
        } => {
            let variant = match (bold, upright, text.chars().count()) {
                (true, _, _) => " mathvariant=\"bold\"",
                (false, true, 1) => " mathvariant=\"normal\"",
                _ => "",
            };
            out.push_str(&format!("<mi{variant}>{}</mi>", escape(text)));
        }
        Tex::Num(s) => out.push_str(&format!("<mn>{}</mn>", escape(s))),
        Tex::Op(s) => {
            if s.is_empty() {
                return;
            }
            let stretch = if matches!(s.as_str(), "(" | ")" | "[" | "]") {
                " stretchy=\"false\""
            } else {
                ""
            };
            out.push_str(&format!("<mo{stretch}>{}</mo>", escape(s)));
        }
        Tex::Fun(s) => {
            // a thin space on either side, as TeX sets \sin
            out.push_str(&format!(
                "<mspace width=\"0.17em\"/><mi>{}</mi><mo>&#x2061;</mo><mspace width=\"0.1em\"/>",
                escape(s)
            ));
        }
        Tex::Frac(n, d) => {
            out.push_str("<mfrac>");
            write_mathml(n, out);
            write_mathml(d, out);
            out.push_str("</mfrac>");
        }
        Tex::Scripts { base, sub, sup } => {
            let tag = match (sub, sup) {
                (Some(_), Some(_)) => "msubsup",
                (Some(_), None) => "msub",
                _ => "msup",
            };
            out.push_str(&format!("<{tag}>"));
            write_mathml(base, out);
            for s in [sub, sup].into_iter().flatten() {
                write_mathml(s, out);
            }
            out.push_str(&format!("</{tag}>"));
        }
        Tex::Accent(b, order) => {
            let dots = match order {
                1 => "˙",
                2 => "¨",
                _ => "⃛",
            };
            out.push_str("<mover accent=\"true\">");
            write_mathml(b, out);
            out.push_str(&format!("<mo>{dots}</mo></mover>"));
        }
        Tex::Sqrt(b) => {
            out.push_str("<msqrt>");
            write_mathml(b, out);
            out.push_str("</msqrt>");
        }
        Tex::Fenced(open, b, close) => {
            out.push_str("<mrow>");
            if !open.is_empty() {
                out.push_str(&format!(
                    "<mo lspace=\"0\" rspace=\"0\">{}</mo>",
                    escape(open)
                ));
            }
            write_mathml(b, out);
            if !close.is_empty() {
                out.push_str(&format!(
                    "<mo lspace=\"0\" rspace=\"0\">{}</mo>",
                    escape(close)
                ));
            }
            out.push_str("</mrow>");
        }
        Tex::Matrix { open, close, rows } => {
            out.push_str("<mrow>");
            if !open.is_empty() {
                out.push_str(&format!("<mo>{}</mo>", escape(open)));
            }
            out.push_str("<mtable>");
            for r in rows {
                out.push_str("<mtr>");
                for c in r {
                    out.push_str("<mtd>");
                    write_mathml(c, out);
                    out.push_str("</mtd>");
                }
                out.push_str("</mtr>");
            }
            out.push_str("</mtable>");
            if !close.is_empty() {
                out.push_str(&format!("<mo>{}</mo>", escape(close)));
            }
            out.push_str("</mrow>");
        }
        Tex::Space(em) => out.push_str(&format!("<mspace width=\"{em}em\"/>")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripts_attach_to_the_box_before_them() {
        let t = parse("\\dot{\\theta}_{1}^{2}");
        let Tex::Scripts { base, sub, sup } = t else {
            panic!("not scripts: {t:?}")
        };
        assert!(matches!(*base, Tex::Accent(_, 1)));
        assert_eq!(sub.map(|s| *s), Some(Tex::Num("1".into())));
        assert_eq!(sup.map(|s| *s), Some(Tex::Num("2".into())));
    }

    #[test]
    fn a_matrix_keeps_its_shape() {
        let t = parse("\\begin{bmatrix} a & b \\\\ c & \\frac{1}{2} \\end{bmatrix}");
        let Tex::Matrix { rows, open, .. } = t else {
            panic!("not a matrix")
        };
        assert_eq!(open, "[");
        assert_eq!(rows.len(), 2);
        assert!(rows.iter().all(|r| r.len() == 2));
    }

    #[test]
    fn widths_grow_with_content_and_shrink_in_scripts() {
        let short = width(&parse("a + b"));
        let long = width(&parse("a + b + c + d"));
        assert!(long > 1.8 * short);
        let sup = width(&parse("x^{abc}"));
        assert!(sup < width(&parse("x abc")));
    }

    #[test]
    fn unknown_or_broken_input_is_kept_not_refused() {
        for s in [
            "\\foo{",
            "}",
            "\\left( a",
            "\\begin{pmatrix} a",
            "^",
            "\\frac{1}",
        ] {
            let _ = mathml(&parse(s));
        }
    }
}
