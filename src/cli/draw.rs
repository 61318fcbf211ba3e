//! Drawing an episode for a person: the frames an env's renderer recorded
//! (`rl_runner::render::Film`) as a filmstrip (SVG and PNG) and as an animation (an animated
//! SVG that any browser plays).

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;
use rl_core::{Result, RlError};
use rl_runner::render::Film;

/// Where a film's frames are drawn: each frame centred on its first segment's start (the
/// pelvis, the pivot), `spacing` metres apart, in a `y` range that holds every frame.
struct Layout {
    spacing: f64,
    half_width: f64,
    y: (f64, f64),
}

impl Layout {
    fn of(film: &Film) -> Self {
        let (mut half_width, mut lo, mut hi) = (0.3_f64, f64::INFINITY, f64::NEG_INFINITY);
        for f in &film.frames {
            let centre = f.segments.first().map_or(0.0, |s| s[0][0]);
            for p in f.segments.iter().flatten() {
                half_width = half_width.max((p[0] - centre).abs());
                (lo, hi) = (lo.min(p[1]), hi.max(p[1]));
            }
        }
        if film.style.floor {
            lo = lo.min(0.0);
        }
        if let Some(r) = film.style.reach {
            (half_width, lo, hi) = (half_width.max(r), lo.min(-r), hi.max(r));
        }
        let margin = 0.1 * (hi - lo).max(0.5);
        Self {
            spacing: 2.0 * half_width + 0.15,
            half_width: half_width + 0.05,
            y: (lo - 1.2 * margin, hi + margin),
        }
    }

    /// How far to move frame `i` (centred on `centre`) along x.
    fn shift(&self, i: usize, centre: f64) -> f64 {
        i as f64 * self.spacing - centre
    }
}

/// Draws the film's frames side by side, with the floor (for Cassie) and each frame's
/// caption, into an SVG file at `path` and the same filmstrip as PNG beside it.
///
/// # Errors
/// If there are no frames or a file cannot be written.
pub fn draw_filmstrip(film: &Film, title: &str, path: &Path) -> Result<()> {
    let io = |e: Box<dyn std::error::Error>| RlError::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(e.to_string()),
    };
    if film.frames.is_empty() {
        return Err(io("no frames to draw".into()));
    }
    let layout = Layout::of(film);
    let n = film.frames.len();
    let width_m = layout.spacing * n as f64;
    let px_per_m = 260.0 / layout.spacing;
    let height_px = ((layout.y.1 - layout.y.0) * px_per_m) as u32 + 70;
    let mut svg = String::new();
    let draw = |svg: &mut String| -> std::result::Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::with_string(svg, ((260 * n).max(420) as u32, height_px))
            .into_drawing_area();
        root.fill(&WHITE)?;
        let left = -layout.half_width;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .build_cartesian_2d(left..(width_m + left), layout.y.0..layout.y.1)?;
        if film.style.floor {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(left, 0.0), (width_m + left, 0.0)],
                BLACK.stroke_width(2),
            )))?;
        }
        let caption_y = layout.y.0 + 0.06 * (layout.y.1 - layout.y.0);
        for (i, f) in film.frames.iter().enumerate() {
            let shift = layout.shift(i, f.segments.first().map_or(0.0, |s| s[0][0]));
            let color = if f.fallen { RED } else { BLUE };
            chart.draw_series(f.segments.iter().map(|s| {
                PathElement::new(
                    vec![(s[0][0] + shift, s[0][1]), (s[1][0] + shift, s[1][1])],
                    color.stroke_width(3),
                )
            }))?;
            chart.draw_series(std::iter::once(Text::new(
                f.label.clone(),
                (i as f64 * layout.spacing + left + 0.03, caption_y),
                ("sans-serif", 13),
            )))?;
        }
        root.present()?;
        Ok(())
    };
    draw(&mut svg).map_err(io)?;
    rl_core::checkpoint::write_atomically(path, svg.as_bytes()).map_err(|source| RlError::Io {
        path: path.display().to_string(),
        source,
    })?;
    super::plot::write_png(&svg, &path.with_extension("png")).map_err(io)
}

/// Writes the film as an animated SVG at `path`: one frame after another at the episode's
/// own pace (looping), with the time and height as a caption; browsers play it as it is.
///
/// # Errors
/// If there are no frames or the file cannot be written.
pub fn write_animation(film: &Film, title: &str, path: &Path) -> Result<()> {
    let frames = &film.frames;
    let (Some(first), Some(last)) = (frames.first(), frames.last()) else {
        return Err(RlError::InvalidConfig("no frames to animate".into()));
    };
    let layout = Layout::of(film);
    let scale = 300.0; // px per metre
    let (w, h) = (
        (2.0 * layout.half_width * scale).max(360.0),
        (layout.y.1 - layout.y.0) * scale + 50.0,
    );
    let to_px = |p: [f64; 2], centre: f64| {
        (
            w / 2.0 + (p[0] - centre) * scale,
            30.0 + (layout.y.1 - p[1]) * scale,
        )
    };
    let total =
        ((last.step - first.step) as f64 * film.style.step_seconds).max(film.style.step_seconds);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        svg,
        r#"<text x="8" y="18" font-family="sans-serif" font-size="14">{}</text>"#,
        escape(title)
    );
    if film.style.floor {
        let (_, y) = to_px([0.0, 0.0], 0.0);
        let _ = writeln!(
            svg,
            r#"<line x1="0" y1="{y:.1}" x2="{w:.0}" y2="{y:.1}" stroke="black" stroke-width="2"/>"#
        );
    }
    for (i, f) in frames.iter().enumerate() {
        // Visible from this frame's time to the next one's (discrete keyTimes in [0, 1]).
        let start = (f.step - first.step) as f64 * film.style.step_seconds / total;
        let end = frames.get(i + 1).map_or(1.0, |n| {
            (n.step - first.step) as f64 * film.style.step_seconds / total
        });
        let centre = f.segments.first().map_or(0.0, |s| s[0][0]);
        let color = if f.fallen { "red" } else { "blue" };
        let _ = write!(svg, r#"<g opacity="0">"#);
        let _ = write!(
            svg,
            r#"<animate attributeName="opacity" calcMode="discrete" dur="{total:.3}s" repeatCount="indefinite" values="0;1;0;0" keyTimes="0;{start:.5};{end:.5};1"/>"#
        );
        for s in &f.segments {
            let ((x1, y1), (x2, y2)) = (to_px(s[0], centre), to_px(s[1], centre));
            let _ = write!(
                svg,
                r#"<line x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}" stroke="{color}" stroke-width="4" stroke-linecap="round"/>"#
            );
        }
        let _ = writeln!(
            svg,
            r#"<text x="8" y="{:.0}" font-family="sans-serif" font-size="13">{}</text></g>"#,
            h - 8.0,
            escape(&f.label)
        );
    }
    svg.push_str("</svg>\n");
    rl_core::checkpoint::write_atomically(path, svg.as_bytes()).map_err(|source| RlError::Io {
        path: path.display().to_string(),
        source,
    })
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
