//! What the columns of a run are, for the people reading its plots: their units,
//! and whether its energy balance checks anything.

/// The unit of each column of a run, where the model's dimensions say it.
pub fn units(model: &mech::Model, columns: &[String]) -> Vec<Option<String>> {
    let joule = sym::Dimension::energy().to_string();
    columns
        .iter()
        .map(|c| {
            if c == "t" {
                return Some("s".into());
            }
            if ["T", "V", "E", "W_nc"].contains(&c.as_str()) {
                return Some("J".into());
            }
            if c.starts_with("R_") || c.starts_with("N_") {
                return Some("N".into());
            }
            // a rate's unit is its coordinate's per second (rad/s, not Hz)
            let (name, rate) = match c.strip_suffix("_dot") {
                Some(q) => (q, true),
                None => (c.as_str(), false),
            };
            let d = model.symbol_dimension(model.cx.lookup(name)?)?;
            let text = d.to_string();
            let text = if text == joule { "J".into() } else { text };
            Some(match (rate, text.as_str()) {
                (false, _) => text,
                (true, "1") => "1/s".into(),
                (true, _) => format!("{text}/s"),
            })
        })
        .collect()
}

/// Whether the model's bodies are moved by time itself (a prescribed support
/// motion or an input): then the work of what moves them is not in W_nc, and
/// E − E(0) − W_nc checks nothing.
pub fn moved_by_time(model: &mech::Model) -> bool {
    let time = model.cx.time();
    let inputs: Vec<sym::SymId> = model.inputs.iter().map(|i| i.symbol).collect();
    model.bodies.iter().any(|b| {
        b.position.iter().any(|&e| {
            model.cx.depends_on(e, time) || inputs.iter().any(|&i| model.cx.depends_on(e, i))
        })
    })
}

/// A note naming the quantities declared in units other than SI, whose values
/// the output gives in SI (`th in rad (declared in deg)`); `None` when all are SI.
pub fn si_note(model: &mech::Model) -> Option<String> {
    let mut parts = Vec::new();
    let mut note =
        |s: sym::SymId, unit: &Option<String>, scale: &sym::Scale, d: Option<sym::Dimension>| {
            if let (Some(u), Some(d), false) = (unit, d, scale.is_one()) {
                parts.push(format!(
                    "{} in {d} (declared in {u})",
                    model.cx.symbol(s).name
                ));
            }
        };
    for p in &model.parameters {
        note(p.symbol, &p.unit, &p.to_si, p.dimension);
    }
    for c in &model.coordinates {
        note(c.symbol, &c.unit, &c.to_si, c.dimension);
    }
    for i in &model.inputs {
        note(i.symbol, &i.unit, &i.to_si, i.dimension);
    }
    (!parts.is_empty()).then(|| format!("note: values are in SI units: {}", parts.join(", ")))
}
