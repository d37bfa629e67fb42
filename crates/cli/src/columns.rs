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
