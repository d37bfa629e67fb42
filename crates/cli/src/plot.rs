//! Plots of a trajectory (plotters): coordinates and rates against time, the
//! energy balance's residual on an axis of its own, the energies, and phase
//! portraits; axes labelled with units, legends beside the data, events marked.
//! PNG or SVG by the file's extension; text is drawn with an embedded font, so no
//! system font is needed.

use crate::outputs::PlotFormat;
use plotters::prelude::*;
use sim::{System, VecSink};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Makes the embedded font the one plotters draws "sans-serif" text with.
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // the embedded font cannot fail to parse; if it did, text would be missing
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

type Series = (String, Vec<(f64, f64)>);

fn series(data: &VecSink, x: &str, ys: &[String]) -> Vec<Series> {
    let xs = data.column(x).unwrap_or_default();
    ys.iter()
        .filter_map(|y| {
            let v = data.column(y)?;
            Some((y.clone(), xs.iter().copied().zip(v).collect()))
        })
        .collect()
}

fn bounds(s: &[Series]) -> (f64, f64, f64, f64) {
    let mut b = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (_, pts) in s {
        for &(x, y) in pts {
            if x.is_finite() && y.is_finite() {
                b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y));
            }
        }
    }
    if !b.0.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |lo: f64, hi: f64| {
        let d = (hi - lo).abs().max(1e-12 * (1.0 + lo.abs()));
        (lo - 0.05 * d, hi + 0.05 * d)
    };
    let (x0, x1) = pad(b.0, b.1);
    let (y0, y1) = pad(b.2, b.3);
    (x0, x1, y0, y1)
}

/// What a run's plots show beside the samples.
#[derive(Clone, Debug, Default)]
pub struct Annotations {
    /// Unit of each column (in the samples' column order), where known.
    pub units: Vec<Option<String>>,
    /// Times of the friction events (stick, slip), marked on the time plots.
    pub events: Vec<f64>,
    /// Whether E − E(0) − W_nc is a check (not when supports move with time).
    pub balance_applies: bool,
}

/// Okabe–Ito colours: distinguishable with every common colour-vision deficiency.
const COLOURS: [RGBColor; 7] = [
    RGBColor(0x00, 0x72, 0xB2),
    RGBColor(0xD5, 0x5E, 0x00),
    RGBColor(0x00, 0x9E, 0x73),
    RGBColor(0xCC, 0x79, 0xA7),
    RGBColor(0xE6, 0x9F, 0x00),
    RGBColor(0x56, 0xB4, 0xE9),
    RGBColor(0x00, 0x00, 0x00),
];

/// Width in pixels of the legend beside each panel (never over the data).
const LEGEND_W: u32 = 150;

/// A tick label on an axis spanning `span` (plotters places about ten ticks).
fn tick_label(v: f64, span: f64) -> String {
    report::tick_label(v, span / 10.0)
}

/// One panel: `s` against x, the legend beside it, events as dashed lines.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    labels: (&str, &str),
    s: &[Series],
    events: &[f64],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let (xlabel, ylabel) = labels;
    let width = area.dim_in_pixel().0;
    let (plot_area, legend_area) = area.split_horizontally(width.saturating_sub(LEGEND_W));
    let (x0, x1, y0, y1) = bounds(s);
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    let (xspan, yspan) = (x1 - x0, y1 - y0);
    let x_format = move |v: &f64| tick_label(*v, xspan);
    let y_format = move |v: &f64| tick_label(*v, yspan);
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .x_label_formatter(&x_format)
        .y_label_formatter(&y_format)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| e.to_string())?;
    let grey = RGBColor(0x88, 0x88, 0x88);
    for &t in events.iter().filter(|&&t| t >= x0 && t <= x1) {
        chart
            .draw_series(DashedLineSeries::new(
                [(t, y0), (t, y1)],
                4,
                3,
                grey.stroke_width(1),
            ))
            .map_err(|e| e.to_string())?;
    }
    for (i, (_, pts)) in s.iter().enumerate() {
        let color = COLOURS[i % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(
                pts.iter().copied().filter(|p| p.1.is_finite()),
                color.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?;
    }
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    for (i, (name, _)) in s.iter().enumerate() {
        let color = COLOURS[i % COLOURS.len()];
        let y = 40 + 20 * i as i32;
        legend_area
            .draw(&PathElement::new(
                vec![(4, y), (24, y)],
                color.stroke_width(3),
            ))
            .map_err(e)?;
        legend_area
            .draw(&Text::new(name.clone(), (30, y - 7), ("sans-serif", 13)))
            .map_err(e)?;
    }
    if !events.is_empty() {
        let y = 40 + 20 * s.len() as i32;
        legend_area
            .draw(&PathElement::new(
                vec![(4, y), (24, y)],
                grey.stroke_width(1),
            ))
            .map_err(e)?;
        legend_area
            .draw(&Text::new("event", (30, y - 7), ("sans-serif", 13)))
            .map_err(e)?;
    }
    Ok(())
}

/// A panel that only says why it is empty.
fn note<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    text: &str,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    area.draw(&Text::new(title.to_string(), (80, 12), ("sans-serif", 18)))
        .map_err(e)?;
    area.draw(&Text::new(text.to_string(), (80, 60), ("sans-serif", 14)))
        .map_err(e)?;
    Ok(())
}

/// The units of `data`'s columns.
fn units<'a>(data: &'a VecSink, notes: &'a Annotations) -> report::ColumnUnits<'a> {
    report::ColumnUnits {
        columns: &data.columns,
        units: &notes.units,
    }
}

/// The unit the named columns share, as ` (unit)` for an axis label.
fn axis_unit(data: &VecSink, notes: &Annotations, names: &[String]) -> String {
    units(data, notes)
        .shared(names)
        .map(|u| format!(" ({u})"))
        .unwrap_or_default()
}

fn draw_on<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    data: &VecSink,
    sys: &System,
    notes: &Annotations,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let n = sys.coordinates().len();
    let rows = 2 + n.div_ceil(2);
    let areas = root.split_evenly((rows, 2));
    let q: Vec<String> = sys.coordinates().to_vec();
    let qd: Vec<String> = q.iter().map(|c| format!("{c}_dot")).collect();
    let labelled = |names: &[String]| -> Vec<Series> {
        series(data, "t", names)
            .into_iter()
            .map(|(name, pts)| (units(data, notes).labelled(&name), pts))
            .collect()
    };
    let t_label = "t (s)";
    panel(
        &areas[0],
        "coordinates",
        (
            t_label,
            &format!("coordinate{}", axis_unit(data, notes, &q)),
        ),
        &labelled(&q),
        &notes.events,
    )?;
    panel(
        &areas[1],
        "rates",
        (t_label, &format!("rate{}", axis_unit(data, notes, &qd))),
        &labelled(&qd),
        &notes.events,
    )?;
    // the balance on an axis of its own: its scale is far below the energies'
    let title = "energy balance residual E − E(0) − W_nc";
    if notes.balance_applies {
        let t = data.column("t").unwrap_or_default();
        let e = data.column("E").unwrap_or_default();
        let w = data.column("W_nc").unwrap_or_default();
        let e0 = e.first().copied().unwrap_or(0.0);
        let residual = vec![(
            "E − E(0) − W_nc".to_string(),
            t.iter()
                .zip(e.iter().zip(&w))
                .map(|(&t, (&e, &w))| (t, e - e0 - w))
                .collect(),
        )];
        panel(
            &areas[2],
            title,
            (t_label, "residual (J)"),
            &residual,
            &notes.events,
        )?;
    } else {
        note(
            &areas[2],
            title,
            "not applicable: supports or inputs move the bodies with time, and their work is not in W_nc",
        )?;
    }
    let energies: Vec<String> = ["T", "V", "E", "W_nc"].map(String::from).to_vec();
    panel(
        &areas[3],
        "energies",
        (
            t_label,
            &format!("energy{}", axis_unit(data, notes, &energies)),
        ),
        &series(data, "t", &energies),
        &notes.events,
    )?;
    for (i, c) in q.iter().enumerate() {
        let s = series(data, c, &[format!("{c}_dot")]);
        let x = units(data, notes).labelled(c);
        let y = units(data, notes).labelled(&format!("{c}_dot"));
        panel(
            &areas[4 + i],
            &format!("phase portrait of {c}"),
            (&x, &y),
            &s,
            &[],
        )?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws the plots of a trajectory to `path` in `format`.
pub fn draw(
    path: &str,
    format: PlotFormat,
    data: &VecSink,
    sys: &System,
    notes: &Annotations,
) -> Result<(), String> {
    register_font();
    let rows = 2 + sys.coordinates().len().div_ceil(2);
    let size = (1400, 320 * rows as u32);
    // drawn beside the target and renamed over it when complete
    let staged = crate::outputs::Staged::new(path).map_err(|_| "cannot create it".to_string())?;
    let drawn = match format {
        PlotFormat::Svg => draw_on(
            SVGBackend::new(staged.path(), size).into_drawing_area(),
            data,
            sys,
            notes,
        ),
        PlotFormat::Png => draw_on(
            BitMapBackend::new(staged.path(), size).into_drawing_area(),
            data,
            sys,
            notes,
        ),
    };
    drawn?;
    staged
        .commit()
        .map_err(|_| "cannot put it in place".to_string())
}

/// Draws the undamped mode shapes of a linearization: one line per mode over
/// the coordinates (numbered as listed in `names`).
pub fn mode_shapes(
    path: &str,
    format: PlotFormat,
    names: &[String],
    modes: &[(String, Vec<f64>)],
) -> Result<(), String> {
    register_font();
    let s: Vec<Series> = modes
        .iter()
        .map(|(label, shape)| {
            (
                label.clone(),
                shape
                    .iter()
                    .enumerate()
                    .map(|(i, &y)| ((i + 1) as f64, y))
                    .collect(),
            )
        })
        .collect();
    let xlabel = names
        .iter()
        .enumerate()
        .map(|(i, n)| format!("{} = {n}", i + 1))
        .collect::<Vec<_>>()
        .join(", ");
    match format {
        PlotFormat::Svg => draw_modes(
            SVGBackend::new(path, (900, 500)).into_drawing_area(),
            &xlabel,
            &s,
        ),
        PlotFormat::Png => draw_modes(
            BitMapBackend::new(path, (900, 500)).into_drawing_area(),
            &xlabel,
            &s,
        ),
    }
}

fn draw_modes<DB: DrawingBackend>(
    area: DrawingArea<DB, plotters::coord::Shift>,
    xlabel: &str,
    s: &[Series],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    panel(
        &area,
        "mode shapes (largest component 1)",
        (&format!("coordinate: {xlabel}"), "amplitude"),
        s,
        &[],
    )?;
    area.present().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::tick_label;

    #[test]
    fn ticks_never_read_minus_zero() {
        for v in [-0.0, -1e-17, 1e-17, 0.0] {
            assert_eq!(tick_label(v, 2.0), "0");
        }
        assert_eq!(tick_label(-0.5, 2.0), "-0.5");
        assert_eq!(tick_label(1.25, 2.0), "1.25");
        assert_eq!(tick_label(-2.5e-8, 3e-8), "-2.50e-8");
    }
}
