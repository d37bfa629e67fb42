//! How symbol names are rendered: Greek letters from their names, subscripts from
//! trailing digits and `_`, dots for time derivatives.

use crate::symbol::split_derivative_name;

const GREEK: &[(&str, &str, &str)] = &[
    ("alpha", "α", "\\alpha"),
    ("beta", "β", "\\beta"),
    ("gamma", "γ", "\\gamma"),
    ("delta", "δ", "\\delta"),
    ("epsilon", "ε", "\\epsilon"),
    ("varepsilon", "ε", "\\varepsilon"),
    ("zeta", "ζ", "\\zeta"),
    ("eta", "η", "\\eta"),
    ("theta", "θ", "\\theta"),
    ("vartheta", "ϑ", "\\vartheta"),
    ("iota", "ι", "\\iota"),
    ("kappa", "κ", "\\kappa"),
    ("lambda", "λ", "\\lambda"),
    ("mu", "μ", "\\mu"),
    ("nu", "ν", "\\nu"),
    ("xi", "ξ", "\\xi"),
    ("pi", "π", "\\pi"),
    ("rho", "ρ", "\\rho"),
    ("sigma", "σ", "\\sigma"),
    ("tau", "τ", "\\tau"),
    ("upsilon", "υ", "\\upsilon"),
    ("phi", "φ", "\\phi"),
    ("varphi", "φ", "\\varphi"),
    ("chi", "χ", "\\chi"),
    ("psi", "ψ", "\\psi"),
    ("omega", "ω", "\\omega"),
    ("Gamma", "Γ", "\\Gamma"),
    ("Delta", "Δ", "\\Delta"),
    ("Theta", "Θ", "\\Theta"),
    ("Lambda", "Λ", "\\Lambda"),
    ("Xi", "Ξ", "\\Xi"),
    ("Pi", "Π", "\\Pi"),
    ("Sigma", "Σ", "\\Sigma"),
    ("Upsilon", "Υ", "\\Upsilon"),
    ("Phi", "Φ", "\\Phi"),
    ("Psi", "Ψ", "\\Psi"),
    ("Omega", "Ω", "\\Omega"),
];

fn greek(name: &str) -> Option<(&'static str, &'static str)> {
    GREEK
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|&(_, u, l)| (u, l))
}

/// The LaTeX command of a Greek letter as [`unicode_name`] writes it: `θ` → `\\theta`.
///
/// ```
/// assert_eq!(sym::latex_of_greek('θ'), Some("\\theta"));
/// assert_eq!(sym::latex_of_greek('x'), None);
/// ```
pub fn latex_of_greek(c: char) -> Option<&'static str> {
    let mut buf = [0u8; 4];
    let c = &*c.encode_utf8(&mut buf);
    GREEK.iter().find(|(_, u, _)| *u == c).map(|&(_, _, l)| l)
}

/// `theta12` → (`theta`, `12`); `x` → (`x`, ``).
fn split_trailing_digits(name: &str) -> (&str, &str) {
    let cut = name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    if cut == 0 {
        (name, "")
    } else {
        name.split_at(cut)
    }
}

fn subscript_digits(d: &str) -> String {
    d.chars()
        .map(|c| char::from_u32(0x2080 + c.to_digit(10).unwrap_or(0)).unwrap_or(c))
        .collect()
}

/// Unicode rendering of a name: `theta_dot` → `θ̇`, `theta2` → `θ₂`, `C_d` → `C_d`.
///
/// ```
/// assert_eq!(sym::unicode_name("theta_ddot"), "θ\u{308}");
/// assert_eq!(sym::unicode_name("phi1"), "φ₁");
/// ```
pub fn unicode_name(name: &str) -> String {
    if let Some((base, order)) = split_derivative_name(name) {
        let mark = match order {
            1 => "\u{307}",
            2 => "\u{308}",
            3 => "\u{20db}",
            _ => return format!("{}^({order})", unicode_name(base)),
        };
        return format!("{}{mark}", unicode_name(base));
    }
    let (head, sub) = match name.split_once('_') {
        Some((h, s)) if !h.is_empty() => (h, Some(s)),
        _ => (name, None),
    };
    let (stem, digits) = split_trailing_digits(head);
    let mut out = greek(stem).map_or_else(|| stem.to_string(), |(u, _)| u.to_string());
    out.push_str(&subscript_digits(digits));
    if let Some(s) = sub {
        out.push('_');
        out.push_str(&greek(s).map_or_else(|| s.to_string(), |(u, _)| u.to_string()));
    }
    out
}

/// LaTeX rendering of a name: `theta_dot` → `\dot{\theta}`, `C_d` → `C_{d}`,
/// `F0` → `F_{0}`, `omega_n` → `\omega_{n}`, `mass` → `\mathrm{mass}`.
///
/// ```
/// assert_eq!(sym::latex_name("X_ddot"), "\\ddot{X}");
/// assert_eq!(sym::latex_name("C_d"), "C_{d}");
/// ```
pub fn latex_name(name: &str) -> String {
    if let Some((base, order)) = split_derivative_name(name) {
        return latex_derivative(&latex_name(base), order.into());
    }
    let (head, sub) = match name.split_once('_') {
        Some((h, s)) if !h.is_empty() => (h, Some(s)),
        _ => (name, None),
    };
    let (stem, digits) = split_trailing_digits(head);
    let stem_tex = latex_word(stem);
    let mut subs: Vec<String> = Vec::new();
    if !digits.is_empty() {
        subs.push(digits.to_string());
    }
    if let Some(s) = sub {
        subs.push(
            s.split('_')
                .map(|p| greek(p).map_or_else(|| escape(p), |(_, l)| l.to_string()))
                .collect::<Vec<_>>()
                .join(","),
        );
    }
    if subs.is_empty() {
        stem_tex
    } else {
        format!("{stem_tex}_{{{}}}", subs.join(","))
    }
}

/// The `order`-th time derivative of a symbol written `base` in LaTeX: the dots
/// go over the symbol, not over its subscript (`\\dot{\\theta}_{1}`).
///
/// ```
/// assert_eq!(sym::latex_derivative("\\theta_{1}", 1), "\\dot{\\theta}_{1}");
/// assert_eq!(sym::latex_derivative("x", 2), "\\ddot{x}");
/// ```
pub fn latex_derivative(base: &str, order: usize) -> String {
    // a trailing `_{…}` outside any group is the subscript
    let mut depth = 0i32;
    let mut cut = None;
    for (i, c) in base.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            '_' if depth == 0 && base[i + 1..].starts_with('{') && base.ends_with('}') => {
                cut = Some(i)
            }
            _ => {}
        }
    }
    let (stem, sub) = match cut {
        Some(i) if i > 0 => base.split_at(i),
        _ => (base, ""),
    };
    match order {
        1 => format!("\\dot{{{stem}}}{sub}"),
        2 => format!("\\ddot{{{stem}}}{sub}"),
        3 => format!("\\dddot{{{stem}}}{sub}"),
        n => format!("{stem}^{{({n})}}{sub}"),
    }
}

fn latex_word(w: &str) -> String {
    if let Some((_, l)) = greek(w) {
        return l.to_string();
    }
    if w.chars().count() == 1 {
        w.to_string()
    } else {
        format!("\\mathrm{{{}}}", escape(w))
    }
}

fn escape(s: &str) -> String {
    s.replace('_', "\\_")
}

/// Edit distance, for "did you mean" suggestions.
///
/// ```
/// assert_eq!(sym::edit_distance("thta", "theta"), 1);
/// assert_eq!(sym::suggest("thta", ["theta", "X"]), Some("theta"));
/// ```
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The closest of `candidates` to `name`, if it is close enough to be a typo.
pub fn suggest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1) + 1;
    candidates
        .into_iter()
        .map(|c| (edit_distance(&name.to_lowercase(), &c.to_lowercase()), c))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, c)| (d, c.to_string()))
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latex_names() {
        assert_eq!(latex_name("theta"), "\\theta");
        assert_eq!(latex_name("theta_dot"), "\\dot{\\theta}");
        assert_eq!(latex_name("theta2_ddot"), "\\ddot{\\theta}_{2}");
        assert_eq!(latex_name("mu"), "\\mu");
        assert_eq!(latex_name("C_d"), "C_{d}");
        assert_eq!(latex_name("F0"), "F_{0}");
        assert_eq!(latex_name("k_theta"), "k_{\\theta}");
        assert_eq!(latex_name("mass"), "\\mathrm{mass}");
    }

    #[test]
    fn unicode_names() {
        assert_eq!(unicode_name("theta_dot"), "θ\u{307}");
        assert_eq!(unicode_name("X_dot"), "X\u{307}");
        assert_eq!(unicode_name("theta12"), "θ₁₂");
        assert_eq!(unicode_name("C_d"), "C_d");
    }
}
