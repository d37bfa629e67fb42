//! Plots of a trajectory (plotters): coordinates and velocities against time,
//! the energy balance, and phase portraits. PNG or SVG by the file's extension;
//! text is drawn with an embedded font, so no system font is needed.

use crate::outputs::PlotFormat;
use plotters::prelude::*;
use sim::{System, VecSink};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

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

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    xlabel: &str,
    s: &[Series],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let (x0, x1, y0, y1) = bounds(s);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| e.to_string())?;
    for (i, (name, pts)) in s.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(
                pts.iter().copied().filter(|p| p.1.is_finite()),
                color.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

fn draw_on<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    data: &VecSink,
    sys: &System,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let n = sys.coordinates.len();
    let rows = 2 + n.div_ceil(2);
    let areas = root.split_evenly((rows, 2));
    let q: Vec<String> = sys.coordinates.clone();
    let qd: Vec<String> = q.iter().map(|c| format!("{c}_dot")).collect();
    panel(&areas[0], "coordinates", "t", &series(data, "t", &q))?;
    panel(&areas[1], "velocities", "t", &series(data, "t", &qd))?;
    // energy balance: E − E(0) and W_nc coincide when it holds
    let t = data.column("t").unwrap_or_default();
    let e = data.column("E").unwrap_or_default();
    let w = data.column("W_nc").unwrap_or_default();
    let e0 = e.first().copied().unwrap_or(0.0);
    let balance = vec![
        (
            "E - E(0)".to_string(),
            t.iter().zip(&e).map(|(&t, &e)| (t, e - e0)).collect(),
        ),
        (
            "W_nc".to_string(),
            t.iter().copied().zip(w.iter().copied()).collect(),
        ),
    ];
    panel(&areas[2], "energy balance", "t", &balance)?;
    panel(
        &areas[3],
        "energies",
        "t",
        &series(data, "t", &["T".into(), "V".into(), "E".into()]),
    )?;
    for (i, c) in q.iter().enumerate() {
        let s = series(data, c, &[format!("{c}_dot")]);
        panel(&areas[4 + i], &format!("phase portrait of {c}"), c, &s)?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws the plots of a trajectory to `path` in `format`.
pub fn draw(path: &str, format: PlotFormat, data: &VecSink, sys: &System) -> Result<(), String> {
    register_font();
    let rows = 2 + sys.coordinates.len().div_ceil(2);
    let size = (1200, 300 * rows as u32);
    match format {
        PlotFormat::Svg => draw_on(SVGBackend::new(path, size).into_drawing_area(), data, sys),
        PlotFormat::Png => draw_on(
            BitMapBackend::new(path, size).into_drawing_area(),
            data,
            sys,
        ),
    }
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
        &format!("coordinate: {xlabel}"),
        s,
    )?;
    area.present().map_err(|e| e.to_string())
}
