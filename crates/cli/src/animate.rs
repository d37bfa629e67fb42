//! `lagrange animate MODEL [simulate options] -o motion.gif`: the mechanism's
//! motion as an animated GIF (for slides and READMEs), drawn like the web
//! report's animation: bodies as lines between their places, particles as discs,
//! springs as coils, dampers, joints and the ground.

use crate::html_report::{motion, Run};
use crate::load::Failure;
use plotters::prelude::*;
use report::Shape;
use std::process::ExitCode;

/// Command-line options of `animate`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub run: Run,
    /// The GIF file to write.
    #[arg(long, short)]
    pub out: String,
    /// Frames per second of the GIF (the motion plays in real time).
    #[arg(long, default_value_t = 25)]
    pub fps: u32,
    /// Width of the picture in pixels (its height is two thirds of it).
    #[arg(long, default_value_t = 480)]
    pub width: u32,
}

/// Most frames a GIF gets (a longer run is played faster).
const MAX_FRAMES: usize = 600;

/// A view of the plane, or of space turned to a fixed angle, fitted to the run.
struct View {
    planar: bool,
    scale: f64,
    centre: (f64, f64),
    size: (u32, u32),
}

impl View {
    fn project(&self, p: [f64; 3]) -> (f64, f64) {
        if self.planar {
            return (p[0], p[1]);
        }
        let (ca, sa) = (0.6f64.cos(), 0.6f64.sin());
        let (ce, se) = (0.35f64.cos(), 0.35f64.sin());
        let x = ca * p[0] - sa * p[1];
        let y = sa * p[0] + ca * p[1];
        (x, ce * p[2] - se * y)
    }

    fn fit(planar: bool, frames: &[Vec<[f64; 3]>], shapes: &[Shape], size: (u32, u32)) -> View {
        let mut v = View {
            planar,
            scale: 1.0,
            centre: (0.0, 0.0),
            size,
        };
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for f in frames {
            for &p in f {
                let (x, y) = v.project(p);
                if x.is_finite() && y.is_finite() {
                    (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
                }
            }
        }
        let wheel = shapes
            .iter()
            .filter_map(|s| match s {
                Shape::Wheel(_, r) => Some(*r),
                _ => None,
            })
            .fold(0.0, f64::max);
        if x0 > x1 {
            (x0, x1, y0, y1) = (-1.0, 1.0, -1.0, 1.0);
        }
        let (x0, x1, y0, y1) = (x0 - wheel, x1 + wheel, y0 - wheel, y1 + wheel);
        let span = (x1 - x0).max(y1 - y0).max(1e-9);
        let pad = 24.0;
        v.scale = ((f64::from(size.0) - 2.0 * pad) / (x1 - x0).max(0.2 * span))
            .min((f64::from(size.1) - 2.0 * pad) / (y1 - y0).max(0.2 * span));
        v.centre = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        v
    }

    fn pixel(&self, p: [f64; 3]) -> (i32, i32) {
        let (x, y) = self.project(p);
        let px = f64::from(self.size.0) / 2.0 + (x - self.centre.0) * self.scale;
        let py = f64::from(self.size.1) / 2.0 - (y - self.centre.1) * self.scale;
        (px.round() as i32, py.round() as i32)
    }
}

fn coil(a: (i32, i32), b: (i32, i32)) -> Vec<(i32, i32)> {
    let (dx, dy) = (f64::from(b.0 - a.0), f64::from(b.1 - a.1));
    let len = dx.hypot(dy).max(1.0);
    let (nx, ny) = (-dy / len, dx / len);
    let mut pts = vec![a];
    let turns = 10;
    for k in 1..2 * turns {
        let s = 0.1 + 0.8 * f64::from(k) / f64::from(2 * turns);
        let side = if k % 2 == 1 { 6.0 } else { -6.0 };
        pts.push((
            (f64::from(a.0) + s * dx + side * nx) as i32,
            (f64::from(a.1) + s * dy + side * ny) as i32,
        ));
    }
    pts.push(b);
    pts
}

/// What happened since the last frame, for a caption: the latest event in
/// (from, to] (`Impact at floor`), with how many there were when more than one.
fn caption(events: &[(f64, String)], from: f64, to: f64) -> Option<String> {
    let inside: Vec<&String> = events
        .iter()
        .filter(|(t, _)| *t > from && *t <= to)
        .map(|(_, what)| what)
        .collect();
    let last = inside.last()?;
    Some(match inside.len() {
        1 => (*last).clone(),
        n => format!("{last} (and {} more events)", n - 1),
    })
}

fn draw_frame<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    view: &View,
    drawing: &report::Drawing,
    at: &[[f64; 3]],
    t: f64,
    event: Option<&str>,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    area.fill(&WHITE).map_err(e)?;
    let px: Vec<(i32, i32)> = at.iter().map(|&p| view.pixel(p)).collect();
    let ink = RGBColor(0x33, 0x33, 0x33);
    let blue = RGBColor(0x00, 0x72, 0xB2);
    let orange = RGBColor(0xD5, 0x5E, 0x00);
    let green = RGBColor(0x00, 0x9E, 0x73);
    for s in &drawing.shapes {
        match *s {
            Shape::Link(a, b) => area
                .draw(&PathElement::new(vec![px[a], px[b]], ink.stroke_width(3)))
                .map_err(e)?,
            Shape::Spring(a, b) => area
                .draw(&PathElement::new(coil(px[a], px[b]), blue.stroke_width(2)))
                .map_err(e)?,
            Shape::Damper(a, b) => {
                area.draw(&PathElement::new(
                    vec![px[a], px[b]],
                    orange.stroke_width(2),
                ))
                .map_err(e)?;
                let m = ((px[a].0 + px[b].0) / 2, (px[a].1 + px[b].1) / 2);
                area.draw(&Rectangle::new(
                    [(m.0 - 6, m.1 - 6), (m.0 + 6, m.1 + 6)],
                    orange.filled(),
                ))
                .map_err(e)?;
            }
            Shape::Pin(a) => {
                area.draw(&Circle::new(px[a], 4, WHITE.filled()))
                    .map_err(e)?;
                area.draw(&Circle::new(px[a], 4, ink.stroke_width(1)))
                    .map_err(e)?;
            }
            Shape::Slider(a) => area
                .draw(&Rectangle::new(
                    [(px[a].0 - 9, px[a].1 - 6), (px[a].0 + 9, px[a].1 + 6)],
                    ink.stroke_width(1),
                ))
                .map_err(e)?,
            Shape::Ground(a) => {
                let (x, y) = px[a];
                area.draw(&PathElement::new(
                    vec![(x - 14, y + 6), (x + 14, y + 6)],
                    ink,
                ))
                .map_err(e)?;
                for h in (-12..=12).step_by(6) {
                    area.draw(&PathElement::new(
                        vec![(x + h, y + 6), (x + h - 5, y + 13)],
                        ink,
                    ))
                    .map_err(e)?;
                }
            }
            Shape::Surface(a, b) => area
                .draw(&PathElement::new(
                    vec![px[a], px[b]],
                    RGBColor(0x99, 0x99, 0x99).stroke_width(2),
                ))
                .map_err(e)?,
            Shape::Wheel(a, r) => {
                let r = (r * view.scale).round().max(1.0) as i32;
                area.draw(&Circle::new(px[a], r, green.stroke_width(2)))
                    .map_err(e)?;
            }
        }
    }
    for (m, &p) in drawing.markers.iter().zip(&px) {
        match m.kind {
            report::MarkerKind::Body { particle: true } => {
                area.draw(&Circle::new(p, 8, blue.filled())).map_err(e)?
            }
            report::MarkerKind::Body { particle: false } => {
                area.draw(&Circle::new(p, 4, ink.filled())).map_err(e)?
            }
            _ => {}
        }
    }
    area.draw(&Text::new(
        format!("t = {t:.2} s"),
        (8, 8),
        ("sans-serif", 14).into_font().color(&ink),
    ))
    .map_err(e)?;
    // an impact (or a friction event) since the last frame, said in its colour
    if let Some(what) = event {
        area.draw(&Text::new(
            what.to_string(),
            (8, 28),
            ("sans-serif", 14).into_font().color(&orange),
        ))
        .map_err(e)?;
    }
    area.present().map_err(e)
}

/// Runs `animate`.
pub fn run(args: Args) -> Result<ExitCode, Failure> {
    let ext = std::path::Path::new(&args.out)
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if ext.as_deref() != Some("gif") {
        return Err(Failure::Input(format!(
            "`{}`: the animation is written as a GIF: give a file ending in .gif",
            args.out
        )));
    }
    if !(1..=100).contains(&args.fps) {
        return Err(Failure::Input(format!(
            "--fps {}: frames per second must be within 1…100",
            args.fps
        )));
    }
    if !(64..=4096).contains(&args.width) {
        return Err(Failure::Input(format!(
            "--width {}: the width must be within 64…4096 pixels",
            args.width
        )));
    }
    let m = motion(&args.run, &args.out)?;
    let sim = &m.simulation;
    if sim.rows.is_empty() {
        return Err(Failure::Input("the simulation produced no samples".into()));
    }
    let size = (args.width, args.width * 2 / 3);
    let view = View::fit(m.drawing.planar, &sim.frames, &m.drawing.shapes, size);
    // frames at the GIF's own rate, each showing the latest sample before it
    let t_last = sim.rows.last().map_or(0.0, |r| r[0]);
    let asked = (t_last * f64::from(args.fps)).ceil() as usize + 1;
    let wanted = asked.min(MAX_FRAMES);
    if asked > MAX_FRAMES {
        eprintln!(
            "note: {asked} frames at {} fps are more than the {MAX_FRAMES} a GIF gets: it plays in real time at {:.1} fps (a shorter --t-end keeps the rate)",
            args.fps,
            (wanted - 1) as f64 / t_last.max(1e-9)
        );
    }
    let step = if wanted > 1 {
        t_last / (wanted - 1) as f64
    } else {
        0.0
    };
    let delay = ((1000.0 * step).round() as u32).max(10);
    crate::plot::register_font();
    // drawn beside the target and renamed over it when complete
    let staged = crate::outputs::Staged::new(&args.out)?;
    let area = BitMapBackend::gif(staged.path(), size, delay)
        .map_err(|e| Failure::Io(format!("cannot create `{}`: {e}", args.out)))?
        .into_drawing_area();
    let mut k = 0;
    for i in 0..wanted {
        let t = i as f64 * step;
        while k + 1 < sim.rows.len() && sim.rows[k + 1][0] <= t + 1e-12 {
            k += 1;
        }
        let event = caption(&sim.events, t - step, t);
        draw_frame(
            &area,
            &view,
            &m.drawing,
            &sim.frames[k],
            sim.rows[k][0],
            event.as_deref(),
        )
        .map_err(|e| Failure::Io(format!("cannot write `{}`: {e}", args.out)))?;
    }
    drop(area);
    staged.commit()?;
    eprintln!("wrote `{}`: {wanted} frames, {delay} ms apart", args.out);
    Ok(crate::html_report::stopped_early(sim))
}

#[cfg(test)]
mod tests {
    use super::caption;

    #[test]
    fn a_frame_says_the_events_since_the_frame_before() {
        let events = vec![
            (0.45, "Impact at floor".to_string()),
            (1.17, "Impact at floor".to_string()),
            (1.19, "Zeno at floor".to_string()),
        ];
        assert_eq!(
            caption(&events, 0.4, 0.5).as_deref(),
            Some("Impact at floor")
        );
        // the frame at 0.45 itself has it; the next does not again
        assert_eq!(
            caption(&events, 0.35, 0.45).as_deref(),
            Some("Impact at floor")
        );
        assert_eq!(caption(&events, 0.45, 0.55), None);
        assert_eq!(
            caption(&events, 1.0, 1.2).as_deref(),
            Some("Zeno at floor (and 1 more events)")
        );
    }
}
